"""Input signals of the seed's test protocols (more arrive with the harness, issue 4)."""

from __future__ import annotations

import math
from typing import Callable

Signal = Callable[[float], tuple[float, float, float]]  # t -> (displacement, velocity, acceleration)


def actuator_step(amplitude: float = 0.03, t0: float = 0.1, f_n: float = 6.0, zeta: float = 0.5) -> Signal:
    """Road displacement of a servo actuator answering a step command at t0.

    A second-order response (natural frequency f_n [Hz], damping ratio zeta) that overshoots by
    ``exp(-pi zeta / sqrt(1 - zeta^2))`` (16 % by default), as the seed's rig did on its 30 mm
    step. Displacement, velocity and acceleration are analytic, so a stiff solver can follow it.
    """
    if not (0.0 < zeta < 1.0 and f_n > 0.0):
        raise ValueError(f"actuator_step: zeta = {zeta!r} must lie in (0, 1) and f_n = {f_n!r} Hz be > 0")
    w = 2.0 * math.pi * f_n
    wd = w * math.sqrt(1.0 - zeta * zeta)
    s = zeta * w

    def road(t: float) -> tuple[float, float, float]:
        if t < t0:
            return 0.0, 0.0, 0.0
        tau = t - t0
        e = math.exp(-s * tau)
        c, sn = math.cos(wd * tau), math.sin(wd * tau)
        return (amplitude * (1.0 - e * (c + s / wd * sn)),
                amplitude * e * (w * w / wd) * sn,
                amplitude * (w * w / wd) * e * (wd * c - s * sn))

    return road


class SampledSignal:
    """A signal given on a uniform time grid, linearly interpolated (held beyond its ends).

    Callable as ``signal(t) -> (displacement, velocity, acceleration)`` like the analytic signals;
    on the grid itself it returns the samples exactly.
    """

    def __init__(self, dt: float, displacement, velocity, acceleration=None):
        import numpy as np

        self.dt = float(dt)
        self.z = np.asarray(displacement, dtype=float)
        self.v = np.asarray(velocity, dtype=float)
        if not (self.z.shape == self.v.shape and self.z.ndim == 1 and len(self.z) >= 2):
            raise ValueError("SampledSignal: displacement and velocity must be 1-D, of one length >= 2")
        self.a = np.gradient(self.v, self.dt) if acceleration is None else np.asarray(acceleration, dtype=float)
        if self.a.shape != self.z.shape:
            raise ValueError("SampledSignal: acceleration must have the displacement's length")
        self._z, self._v, self._a = self.z.tolist(), self.v.tolist(), self.a.tolist()  # fast scalar access
        self.duration = self.dt * (len(self.z) - 1)

    def __call__(self, t: float) -> tuple[float, float, float]:
        u = t / self.dt
        i = int(u)
        if i < 0:
            return self._z[0], self._v[0], self._a[0]
        if i >= len(self._z) - 1:
            return self._z[-1], self._v[-1], self._a[-1]
        f = u - i
        if f < 1e-9:
            return self._z[i], self._v[i], self._a[i]
        return (self._z[i] + f * (self._z[i + 1] - self._z[i]), self._v[i] + f * (self._v[i + 1] - self._v[i]),
                self._a[i] + f * (self._a[i + 1] - self._a[i]))


def random_road(speed_kmh: float = 25.0, length: float = 100.0, C: float = 2.0e-5, w: float = 2.0,
                n_max: float = 2.0, dt: float = 1.0e-3, seed: int = 0) -> SampledSignal:
    """A random road of spatial PSD ``S(n) = C n^-w`` [m^3], n in cycles/m, driven at a speed.

    Defaults: the seed's Belgian paving (C = 2e-5, w = 2, 100 m) at 25 km/h. The profile is a sum
    of cosines at n_k = k / length up to ``n_max`` with amplitudes ``sqrt(2 S(n_k) / length)``
    and phases drawn from ``numpy.random.default_rng(seed)``: periodic over the track, with the
    PSD exact at every line. n_max = 2 cycles/m (wavelengths down to 0.5 m, 14 Hz at 25 km/h)
    stands in for the rig actuator's bandwidth.
    """
    import numpy as np

    for name, value in (("speed_kmh", speed_kmh), ("length", length), ("C", C), ("n_max", n_max), ("dt", dt)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"random_road: {name} = {value!r} must be finite and > 0")
    speed = speed_kmh / 3.6
    duration = length / speed
    n_lines = int(math.floor(n_max * length))
    if n_lines < 1:
        raise ValueError(f"random_road: n_max = {n_max!r} cycles/m is below the track's lowest line 1/{length} m")
    k = np.arange(1, n_lines + 1)
    n = k / length
    amplitude = np.sqrt(2.0 * C * n ** (-w) / length)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n_lines)
    t = np.arange(int(math.floor(duration / dt)) + 1) * dt
    omega = 2.0 * np.pi * n * speed  # rad/s of each line at this speed
    arg = np.outer(t, omega) + phase
    z = np.cos(arg) @ amplitude
    v = -np.sin(arg) @ (amplitude * omega)
    a = -np.cos(arg) @ (amplitude * omega**2)
    return SampledSignal(dt, z - z[0], v, a)
