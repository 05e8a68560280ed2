"""Input signals of the seed's test protocols.

Conventions. x is the strut extension from its static length (+ = rebound), z_road the actuator
displacement (+ = up); with the strut's top held still x = -z_road. A ``Signal`` is a callable
``t -> (displacement, velocity, acceleration)`` in SI units, analytic where possible.

Duration. Every generator that returns a Signal returns one with a ``duration`` attribute [s]:
the time, counted from t = 0 (so it includes any start delay t0), at which the protocol's motion
ends; from then on the signal holds its last displacement with zero velocity and acceleration
(the servo step only approaches its end value; see ``actuator_step``). ``SampledSignal`` has the
same attribute: the time of its last sample, which it holds beyond. ``workspace_test`` returns a
table instead, with the duration in ``frame.attrs["duration"]`` and as its last time.
``to_frame`` samples any Signal onto a time grid, by default up to its duration.
"""

from __future__ import annotations

import math
import numbers
from typing import TYPE_CHECKING, Callable

import numpy as np

from cosim.common.checks import finite, number, positive, require

if TYPE_CHECKING:
    import pandas as pd

Signal = Callable[[float], tuple[float, float, float]]  # t -> (displacement, velocity, acceleration)

# ISO 8608 road classes: the geometric mean of each class's displacement PSD Gd(n0) [m^3] at
# n0 = 0.1 cycles/m, waviness w = 2. Each class spans a factor of 2 either side of its mean.
ISO8608_N0 = 0.1
ISO8608_GD_N0 = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6, "F": 16384e-6,
                 "G": 65536e-6, "H": 262144e-6}

# The units in which a road's coefficient C may be read: S(n) = C n^-w per cycle/m, or
# S(Omega) = C Omega^-w per rad/m (Omega = 2 pi n), which is S(n) = 2 pi C (2 pi n)^-w per cycle/m.
ROUGHNESS_UNITS = ("cycles/m", "rad/m")
# The reading of the seed's unitless C = 2e-5 that its measured RMS body accelerations support
# (``strut-cosim demo``'s road-roughness table: rad/m is within 0.2 in log ratio of the seed's
# four values over eight roads, cycles/m 0.7 off).
ROUGHNESS_UNIT = "rad/m"
# The seed's rig reproduced the recorded road coherently up to about 1.44 cycles/m (seed 5.3.3).
ACTUATOR_COHERENCE_N = 1.44


class TimedSignal:
    """A Signal with its length: ``signal(t) -> (displacement, velocity, acceleration)`` and
    ``signal.duration`` [s], the time from t = 0 at which its motion ends (see the module doc)."""

    __slots__ = ("_function", "duration")

    def __init__(self, function: Signal, duration: float):
        self._function = function
        self.duration = float(duration)

    def __call__(self, t: float) -> tuple[float, float, float]:
        return self._function(t)


def actuator_step(amplitude: float = 0.03, t0: float = 0.1, f_n: float = 6.0, zeta: float = 0.5,
                  overshoot: bool = True, rise_time: float | None = None) -> TimedSignal:
    """Road displacement of a servo actuator answering a step command at t0.

    The seed stepped its rig actuator by 30 mm under the 3186 kg mass; the actuator's own
    response overshot. By default (``overshoot=True``) this is a second-order response (natural
    frequency f_n [Hz], damping ratio zeta) that overshoots by ``exp(-pi zeta / sqrt(1 - zeta^2))``
    (16 % by default), as the seed's rig did. ``duration`` is then t0 plus the time after which
    the response's envelope bounds it within 2 % of the amplitude,
    ``ln(1 / (0.02 sqrt(1 - zeta^2))) / (zeta 2 pi f_n)`` (0.11 s by default); the response only
    approaches the amplitude, it never holds it exactly.

    ``overshoot=False`` gives a step without overshoot instead: a cosine ramp
    ``amplitude (1 - cos(pi (t - t0) / rise_time)) / 2`` that reaches the amplitude at
    ``t0 + rise_time`` (= ``duration``) and holds it. The default rise time 1 / (2 f_n) makes the
    ramp half a period of a cosine at the servo's f_n: the same time scale, and a peak velocity,
    ``amplitude pi / (2 rise_time)``, near the servo's (0.57 against 0.62 m/s by default); zeta
    is not used then.
    Velocity and acceleration jump at the ramp's ends (the servo's acceleration jumps at t0 too).

    Displacement, velocity and acceleration are analytic, so a stiff solver can follow them.
    """
    if overshoot:
        if not (0.0 < zeta < 1.0 and f_n > 0.0):
            raise ValueError(f"actuator_step: zeta = {number(zeta)} must lie in (0, 1) and f_n = {number(f_n)} Hz "
                             "be > 0")
        if rise_time is not None:
            raise ValueError(f"actuator_step: rise_time = {number(rise_time)} s applies only to overshoot=False")
    finite("actuator_step", "amplitude", amplitude)
    finite("actuator_step", "t0", t0)
    if not overshoot:
        if rise_time is None:
            positive("actuator_step", "f_n", f_n)
            rise_time = 0.5 / f_n
        positive("actuator_step", "rise_time", rise_time)
        return _cosine_ramp(amplitude, t0, rise_time)
    return _servo_response(amplitude, t0, f_n, zeta)


def _servo_response(amplitude: float, t0: float, f_n: float, zeta: float) -> TimedSignal:
    """The second-order answer to a step at t0, settled (within 2 %) at its ``duration``."""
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

    settle = math.log(1.0 / (0.02 * math.sqrt(1.0 - zeta * zeta))) / s
    return TimedSignal(road, t0 + settle)


def _cosine_ramp(amplitude: float, t0: float, rise_time: float) -> TimedSignal:
    k = math.pi / rise_time
    t1 = t0 + rise_time

    def road(t: float) -> tuple[float, float, float]:
        if t < t0:
            return 0.0, 0.0, 0.0
        if t >= t1:
            return amplitude, 0.0, 0.0
        phase = k * (t - t0)
        return (0.5 * amplitude * (1.0 - math.cos(phase)), 0.5 * amplitude * k * math.sin(phase),
                0.5 * amplitude * k * k * math.cos(phase))

    return TimedSignal(road, t1)


def sine_by_speed(speed: float, amplitude: float = 0.1, cycles: int = 2, t0: float = 0.0) -> TimedSignal:
    """Strut displacement x of the seed's passive spring characterisation: a sine by its speed.

    The seed moved the strut sinusoidally through about 100 mm amplitude and named each test by
    its "excitation speed", which we read as the piston speed through the static position, the
    sine's peak speed: ``speed = 2 pi f amplitude``, so ``f = speed / (2 pi amplitude)``
    (1.6 mHz, a 628 s period, at the seed's 0.001 m/s and 100 mm).

    The displacement returned is the strut's x, not the road: compression first,
    ``x = -amplitude sin(2 pi f (t - t0))`` from t0 for ``cycles`` whole cycles (default 2: the
    first starts from the static state, the second repeats the loop from the first's end), so
    x passes the static position at -speed at t0 and at every full cycle. Before t0 and from
    ``duration = t0 + cycles / f`` on it is 0 (the sine ends at x = 0, where its velocity jumps
    from -speed to 0, as it jumps from 0 to -speed at t0). With the strut's top held still the
    actuator's displacement is z_road = -x.
    """
    positive("sine_by_speed", "speed", speed)
    positive("sine_by_speed", "amplitude", amplitude)
    return sine(amplitude, speed / (2.0 * math.pi * amplitude), cycles, t0)


def sine_series(amplitude: float, speeds, cycles: int = 2, t0: float = 0.0) -> TimedSignal:
    """Strut displacement x of the seed's damper characterisation (section 4.4.2): sines of one
    amplitude at rising peak speeds, back to back.

    One :func:`sine_by_speed` of ``cycles`` whole cycles per entry of ``speeds`` [m/s], each
    starting where the one before ended (x = 0, compression first), from t0; the seed read the
    damper force where the strut passes the static position at the sine's peak speed. Zero before
    t0 and after the last sine (``duration``).
    """
    function = "sine_series"
    positive(function, "amplitude", amplitude)
    speeds = tuple(float(s) for s in speeds)
    require(function, "speeds", speeds, len(speeds) >= 1, "at least one speed")
    for speed in speeds:
        positive(function, "speed", speed)
    pieces, start = [], float(t0)
    for speed in speeds:
        piece = sine_by_speed(speed, amplitude, cycles, start)
        pieces.append((start, piece))
        start = piece.duration
    starts = [piece_start for piece_start, _ in pieces]

    def x(t: float) -> tuple[float, float, float]:
        if t < t0 or t >= start:
            return 0.0, 0.0, 0.0
        i = max(0, int(np.searchsorted(starts, t, side="right")) - 1)
        return pieces[i][1](t)

    return TimedSignal(x, start)


def triangle_vertices(speed: float, amplitude: float, cycles: int, t0: float = 0.0) -> tuple[list, list]:
    """Turning points ``(times, x)`` of a triangular strut displacement at constant ``speed``
    [m/s] between ``-amplitude`` and ``+amplitude`` [m], compression first from x = 0 at t0, for
    ``cycles`` whole cycles (the seed's valve-timing input, section 4.5.2: constant speed between
    turning points). Linear between the points, it passes x = 0 at ``t0 + 2 k amplitude / speed``,
    k = 0 .. 2 cycles: in compression for even k, in rebound for odd k."""
    positive("triangle_vertices", "speed", speed)
    positive("triangle_vertices", "amplitude", amplitude)
    quarter = amplitude / speed
    xs = [0.0] + [-amplitude, 0.0, amplitude, 0.0] * int(cycles)
    return [t0 + i * quarter for i in range(len(xs))], xs


def sine_sweep(amplitude: float = 0.015, f0: float = 0.1, f1: float = 15.0, duration: float = 78.0) -> TimedSignal:
    """Road displacement of the seed's sine sweep: a linear chirp of constant amplitude.

    The seed swept the rig actuator at 15 mm amplitude from 0.1 Hz to 15 Hz in 78 s under the
    3186 kg mass. We read it as the linear chirp
    ``z_road = amplitude sin(2 pi (f0 t + (f1 - f0) t^2 / (2 duration)))`` for 0 <= t <= duration,
    whose instantaneous frequency ``f0 + (f1 - f0) t / duration`` rises linearly from f0 to f1.
    Velocity and acceleration are the analytic derivatives. Before t = 0 the road is 0; after
    ``duration`` it holds the sweep's last displacement at rest (no jump in displacement; the
    velocity drops to 0 there, as it jumps from 0 to ``2 pi f0 amplitude`` at t = 0). f1 < f0
    sweeps down.
    """
    function = "sine_sweep"
    finite(function, "amplitude", amplitude)
    positive(function, "f0", f0)
    positive(function, "f1", f1)
    positive(function, "duration", duration)
    rate = (f1 - f0) / duration  # Hz/s
    two_pi = 2.0 * math.pi

    def chirp(tau: float) -> tuple[float, float, float]:
        phase = two_pi * (f0 * tau + 0.5 * rate * tau * tau)
        omega = two_pi * (f0 + rate * tau)
        sn, c = math.sin(phase), math.cos(phase)
        return amplitude * sn, amplitude * omega * c, amplitude * (two_pi * rate * c - omega * omega * sn)

    z_end = chirp(duration)[0]

    def road(t: float) -> tuple[float, float, float]:
        if t < 0.0:
            return 0.0, 0.0, 0.0
        if t > duration:
            return z_end, 0.0, 0.0
        return chirp(t)

    return TimedSignal(road, duration)


def workspace_test(speed: float, stroke: float = 0.1, segments: int = 4, rest: float = 5.0,
                   dt: float = 0.01) -> pd.DataFrame:
    """The seed's workspace test (section 5.2.2) as a table of strut motion and valve commands.

    The seed: "the strut is first extended (positive displacement) and then compressed on the
    high characteristics for a quarter of the stroke. The spring valve is opened and the strut
    remains static for a few seconds. After the waiting period, the valve is again closed and
    another quarter compression stroke is performed. This process is continued, until a maximum
    stroke of approximately 100 mm is reached. The strut is extended in the same way as it was
    compressed, until a rebound displacement of 100 mm is reached. The strut is then returned to
    the static position." 200 mm peak to peak, at excitation speeds 0.001, 0.01 and 0.1 m/s.

    Our reading. From x = 0 the strut is compressed in ``segments`` ramps of stroke/segments to
    x = -stroke, extended in 2 segments ramps to x = +stroke and returned in ``segments`` ramps
    to 0: 4 segments ramps, each at the constant speed ``speed`` with the spring valve closed
    (spring_cmd = 1, the stiff "high characteristics"), each followed by ``rest`` seconds at
    rest with the valve open (spring_cmd = 0), the last one included. damper_cmd = 0 throughout.
    "First extended (positive displacement)" is ambiguous; we take it as the strut standing at
    its extended static length, not as a motion: the test starts with compression and makes no
    extension before it. The return to static position is done in quarter strokes with rests,
    like the rest of the test. The duration is ``4 stroke / speed + 4 segments rest`` (480 s at
    0.001 m/s with the defaults).

    Returns a pandas DataFrame on the grid t_k = k dt, k = 0..duration/dt, with columns time, x
    [m], v [m/s], spring_cmd, damper_cmd (ints), and ``attrs["duration"]``. dt must divide both
    the ramp time stroke / (segments speed) and ``rest`` (the default 0.01 s does, for the seed's
    speeds), so every ramp starts and ends on a sample: there the valve switches. The velocity
    is held over each sample interval [t_k, t_k+1): v_k is the ramp's speed on the ramp's first
    sample and 0 on its end sample, so spring_cmd is 1 exactly where v != 0, and
    x_k+1 = x_k + v_k dt holds exactly (up to rounding).
    """
    import pandas as pd  # noqa: PLC0415 - heavy; most signals need only numpy

    segments, n_ramp, n_rest = _workspace_samples(speed, stroke, segments, rest, dt)
    directions = [-1] * segments + [1] * (2 * segments) + [-1] * segments
    fraction = np.arange(n_ramp) / n_ramp
    x_parts, v_parts, cmd_parts = [], [], []
    level = 0  # position in units of stroke / segments
    for d in directions:
        x_parts += [stroke * (level + d * fraction) / segments, np.full(n_rest, stroke * (level + d) / segments)]
        v_parts += [np.full(n_ramp, d * speed), np.zeros(n_rest)]
        cmd_parts += [np.ones(n_ramp, dtype=np.int64), np.zeros(n_rest, dtype=np.int64)]
        level += d
    x = np.concatenate(x_parts + [np.zeros(1)])
    n = len(x)
    frame = pd.DataFrame({"time": np.arange(n) * dt, "x": x, "v": np.concatenate(v_parts + [np.zeros(1)]),
                          "spring_cmd": np.concatenate(cmd_parts + [np.zeros(1, dtype=np.int64)]),
                          "damper_cmd": np.zeros(n, dtype=np.int64)})
    frame.attrs["duration"] = (n - 1) * dt
    return frame


def _workspace_samples(speed: float, stroke: float, segments: int, rest: float, dt: float) -> tuple[int, int, int]:
    """The workspace test's arguments checked: segments, and the samples of a ramp and of a rest."""
    function = "workspace_test"
    positive(function, "speed", speed)
    positive(function, "stroke", stroke)
    require(function, "segments", segments, isinstance(segments, numbers.Integral) and not isinstance(segments, bool)
             and segments >= 1, "an integer >= 1")
    segments = int(segments)
    require(function, "rest", rest, math.isfinite(rest) and rest >= 0.0, "finite and >= 0")
    positive(function, "dt", dt)
    t_ramp = stroke / (segments * speed)
    n_ramp, n_rest = round(t_ramp / dt), round(rest / dt)
    if n_ramp < 1 or abs(n_ramp * dt - t_ramp) > 1e-9 * t_ramp:
        raise ValueError(f"{function}: dt = {number(dt)} s must divide the ramp time stroke / (segments speed) "
                         f"= {number(t_ramp)} s")
    if abs(n_rest * dt - rest) > 1e-9 * max(rest, dt):
        raise ValueError(f"{function}: dt = {number(dt)} s must divide rest = {number(rest)} s")
    return segments, n_ramp, n_rest


def to_frame(signal: Signal, duration: float | None = None, dt: float = 1.0e-3, column: str = "z_road",
             acceleration: bool = False) -> pd.DataFrame:
    """Sample a Signal on the grid t_k = k dt, k = 0..floor(duration / dt), into a DataFrame.

    ``duration`` defaults to the signal's own ``duration`` attribute. Columns: time, ``column``
    (the displacement) and its velocity, named by the displacement's: "z_<name>" -> "v_<name>"
    (so "z_road" -> "v_road"), "x" -> "v"; with ``acceleration=True`` also "a_<name>" or "a".
    """
    import pandas as pd  # noqa: PLC0415 - heavy; most signals need only numpy

    function = "to_frame"
    if duration is None:
        duration = getattr(signal, "duration", None)
        if duration is None:
            raise ValueError(f"{function}: duration = None, and the signal {signal!r} has no duration attribute")
    require(function, "duration", duration, math.isfinite(duration) and duration >= 0.0, "finite and >= 0")
    positive(function, "dt", dt)
    if column == "x":
        v_name, a_name = "v", "a"
    elif isinstance(column, str) and column.startswith("z_") and len(column) > 2:
        v_name, a_name = "v_" + column[2:], "a_" + column[2:]
    else:
        raise ValueError(f"{function}: column = {column!r} must be 'x' or 'z_<name>' such as 'z_road'")
    t = np.arange(int(math.floor(duration / dt + 1e-9)) + 1) * dt
    values = np.array([signal(float(tk)) for tk in t], dtype=float).reshape(len(t), 3)
    data = {"time": t, column: values[:, 0], v_name: values[:, 1]}
    if acceleration:
        data[a_name] = values[:, 2]
    return pd.DataFrame(data)


class SampledSignal:
    """A signal given on a uniform time grid, linearly interpolated (held beyond its ends).

    Callable as ``signal(t) -> (displacement, velocity, acceleration)`` like the analytic signals;
    on the grid itself it returns the samples exactly.
    """

    def __init__(self, dt: float, displacement, velocity, acceleration=None):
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

    def at_times(self, t: np.ndarray) -> np.ndarray:
        """The signal at each of the times ``t``, a row ``(displacement, velocity, acceleration)`` per
        time: the numbers a call at each time gives, bit for bit (the same operations, elementwise)."""
        u = np.asarray(t, dtype=float) / self.dt
        i = u.astype(np.int64)  # towards zero, as int()
        f = u - i
        last = len(self.z) - 1
        at = np.clip(i, 0, last - 1)
        rows = []
        for samples in (self.z, self.v, self.a):
            between = samples[at] + f * (samples[at + 1] - samples[at])
            on = np.where(f < 1e-9, samples[np.clip(i, 0, last)], between)
            rows.append(np.where(i < 0, samples[0], np.where(i >= last, samples[last], on)))
        return np.column_stack(rows)


def iso8608_coefficient(road_class: str, w: float = 2.0) -> float:
    """The coefficient C of ``S(n) = C n^-w`` [m^3 for w = 2] for an ISO 8608 road class.

    ISO 8608 writes the displacement PSD as ``Gd(n) = Gd(n0) (n / n0)^-w``, n0 = 0.1 cycles/m,
    w = 2, and classes roads A (very good) to H (very poor) by Gd(n0); we take each class's
    geometric mean (``ISO8608_GD_N0``: A 16e-6 m^3, then a factor of 4 per class up to
    H 262144e-6 m^3; the class limits lie a factor of 2 either side). So C = Gd(n0) n0^w, e.g.
    class D: 1024e-6 * 0.01 = 1.024e-5. The seed's Belgian paving, C = 2e-5, is
    Gd(n0) = 2e-5 / 0.1^2 = 2000e-6 m^3: at the top of class D, 2.3 % below the D/E class
    boundary 2048e-6 m^3 (C = 2.048e-5), i.e. practically on it. Case is ignored ("d" is "D").
    """
    key = road_class.strip().upper() if isinstance(road_class, str) else road_class
    if key not in ISO8608_GD_N0:
        raise ValueError(f"iso8608_coefficient: road_class = {road_class!r} is not an ISO 8608 class; "
                         f"valid: {', '.join(ISO8608_GD_N0)}")
    finite("iso8608_coefficient", "w", w)
    return ISO8608_GD_N0[key] * ISO8608_N0**w


def random_road(speed_kmh: float = 25.0, length: float = 100.0, C: float | None = None, w: float = 2.0,
                n_max: float = 2.0, dt: float = 1.0e-3, seed: int = 0, road_class: str | None = None,
                n_min: float | None = None, roughness_unit: str | None = None,
                lowpass_n: float | None = None, lowpass_order: int = 2) -> SampledSignal:
    """A random road of spatial PSD ``S(n) = C n^-w`` [m^3], n in cycles/m, driven at a speed.

    ``roughness_unit`` says in which unit C was given (seed 4.6.2 gives none): "cycles/m"
    takes ``S(n) = C n^-w`` as written; "rad/m" reads C as the coefficient of
    ``S(Omega) = C Omega^-w`` with Omega = 2 pi n rad/m, i.e. ``S(n) = 2 pi C (2 pi n)^-w``
    per cycle/m (for w = 2: ``C / (2 pi n^2)``, 2 pi lower). By default (None) the seed's own
    C = 2e-5 is read in ``ROUGHNESS_UNIT`` (rad/m: the reading its measured accelerations support),
    and a C or ISO class given here per cycle/m (ISO 8608's unit). ``lowpass_n`` [cycles/m], off by
    default, shapes the lines by a zero-phase Butterworth magnitude of order ``lowpass_order``,
    ``S(n) / (1 + (n / lowpass_n)^(2 order))``: the reach of the seed's rig actuator, whose
    coherence with the recorded road ended at about 1.44 cycles/m (``ACTUATOR_COHERENCE_N``,
    seed 5.3.3).

    Defaults: the seed's Belgian paving (C = 2e-5, w = 2, 100 m) at 25 km/h. Instead of C an
    ISO 8608 ``road_class`` ("A".."H", see ``iso8608_coefficient``) may be given, not both; the
    Belgian paving's C = 2e-5 is Gd(n0) = 2000e-6 m^3, at the D/E class boundary (2048e-6 m^3,
    2.3 % above; the paving is in class D at its top). The profile is a
    sum of cosines at n_k = k / length from ``n_min`` (default and lowest: the track's lowest
    line 1 / length) up to ``n_max`` with amplitudes ``sqrt(2 S(n_k) / length)`` and phases
    drawn from ``numpy.random.default_rng(seed)``: periodic over the track, with the one-sided
    PSD exact at every line and nothing outside [n_min, n_max]. n_max = 2 cycles/m (wavelengths
    down to 0.5 m, 14 Hz at 25 km/h) stands in for the rig actuator's bandwidth. The profile is
    one in space: at another speed the same seed gives the same road, traversed faster.
    """
    C, roughness_unit = _road_roughness(C, road_class, w, roughness_unit)
    _check_road(speed_kmh, length, C, n_max, dt, w, roughness_unit, lowpass_n, lowpass_order)
    speed = speed_kmh / 3.6
    duration = length / speed
    k = _road_lines(length, n_max, n_min)
    n = k / length
    amplitude = np.sqrt(2.0 * road_psd(n, C, w, roughness_unit, lowpass_n, lowpass_order) / length)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, len(k))
    t = np.arange(int(math.floor(duration / dt)) + 1) * dt
    omega = 2.0 * np.pi * n * speed  # rad/s of each line at this speed
    arg = np.outer(t, omega) + phase
    cos = np.cos(arg)  # once for z and a
    z = cos @ amplitude
    v = -np.sin(arg) @ (amplitude * omega)
    a = -cos @ (amplitude * omega**2)
    return SampledSignal(dt, z - z[0], v, a)


def _road_roughness(C: float | None, road_class: str | None, w: float,
                    roughness_unit: str | None) -> tuple[float, str]:
    """C and the unit it is read in: given, of an ISO class (per cycle/m), or the seed's."""
    if C is not None and road_class is not None:
        raise ValueError(f"random_road: give C = {number(C)} or road_class = {road_class!r}, not both")
    if road_class is not None:
        C = iso8608_coefficient(road_class, w)
    elif C is None:
        C = 2.0e-5
        roughness_unit = roughness_unit or ROUGHNESS_UNIT
    return C, roughness_unit or "cycles/m"


def _check_road(speed_kmh: float, length: float, C: float, n_max: float, dt: float, w: float, roughness_unit: str,
                lowpass_n: float | None, lowpass_order: int) -> None:
    for name, value in (("speed_kmh", speed_kmh), ("length", length), ("C", C), ("n_max", n_max), ("dt", dt)):
        positive("random_road", name, value)
    finite("random_road", "w", w)
    if roughness_unit not in ROUGHNESS_UNITS:
        raise ValueError(f"random_road: roughness_unit = {roughness_unit!r} is not one of {ROUGHNESS_UNITS}")
    if lowpass_n is not None:
        positive("random_road", "lowpass_n", lowpass_n)
        require("random_road", "lowpass_order", lowpass_order,
                isinstance(lowpass_order, int) and not isinstance(lowpass_order, bool) and lowpass_order >= 1,
                "a whole number >= 1")


def _road_lines(length: float, n_max: float, n_min: float | None) -> np.ndarray:
    """The line numbers k of n_k = k / length from n_min (default: the lowest line) up to n_max."""
    k_max = int(math.floor(n_max * length))
    if k_max < 1:
        raise ValueError(f"random_road: n_max = {number(n_max)} cycles/m is below the track's lowest line "
                         f"1/{number(length)} m")
    k_min = 1
    if n_min is not None:
        if not (math.isfinite(n_min) and n_min * length >= 1.0 - 1e-9):
            raise ValueError(f"random_road: n_min = {number(n_min)} cycles/m must be at least the track's lowest line "
                             f"1/{number(length)} m (make the track longer)")
        k_min = int(math.ceil(n_min * length - 1e-9))
        if k_min > k_max:
            raise ValueError(f"random_road: n_min = {number(n_min)} cycles/m leaves no line up to "
                             f"n_max = {number(n_max)}")
    return np.arange(k_min, k_max + 1)


def road_psd(n, C: float, w: float = 2.0, roughness_unit: str = "cycles/m", lowpass_n: float | None = None,
             lowpass_order: int = 2):
    """The one-sided spatial PSD per cycle/m [m^3] that :func:`random_road` gives its lines at n
    [cycles/m]: ``C n^-w`` ("cycles/m") or ``2 pi C (2 pi n)^-w`` ("rad/m"), times the low-pass's
    ``1 / (1 + (n / lowpass_n)^(2 lowpass_order))`` when ``lowpass_n`` is given."""
    n = np.asarray(n, dtype=float)
    if roughness_unit == "cycles/m":
        S = C * n ** (-w)
    elif roughness_unit == "rad/m":
        S = 2.0 * np.pi * C * (2.0 * np.pi * n) ** (-w)
    else:
        raise ValueError(f"road_psd: roughness_unit = {roughness_unit!r} is not one of {ROUGHNESS_UNITS}")
    if lowpass_n is not None:
        S = S / (1.0 + (n / lowpass_n) ** (2 * lowpass_order))
    return S


def sine(amplitude: float, frequency: float, cycles: int, t0: float = 0.0) -> TimedSignal:
    """Strut displacement x of a sine by its frequency, compression first.

    ``x = -amplitude sin(2 pi frequency (t - t0))`` from t0 for ``cycles`` whole cycles: the sine
    that :func:`sine_by_speed` names by its peak speed ``2 pi frequency amplitude`` instead. Before
    t0 and from ``duration = t0 + cycles / frequency`` on it is 0 (the velocity jumps from 0 to
    ``-2 pi frequency amplitude`` at t0 and back at the end). The seed's polytropic-exponent runs
    (section 3.4, Figure 3-13) drive the strut with it.
    """
    function = "sine"
    positive(function, "amplitude", amplitude)
    positive(function, "frequency", frequency)
    require(function, "cycles", cycles, isinstance(cycles, (int, float)) and not isinstance(cycles, bool)
             and math.isfinite(cycles) and cycles >= 1 and float(cycles).is_integer(), "a whole number >= 1")
    require(function, "t0", t0, math.isfinite(t0) and t0 >= 0.0, "finite and >= 0")
    w = 2.0 * math.pi * frequency  # rad/s
    speed = w * amplitude
    t1 = t0 + int(cycles) / frequency

    def x(t: float) -> tuple[float, float, float]:
        if t < t0 or t >= t1:
            return 0.0, 0.0, 0.0
        phase = w * (t - t0)
        sn = math.sin(phase)
        return -amplitude * sn, -speed * math.cos(phase), speed * w * sn

    return TimedSignal(x, t1)
