"""Steering manoeuvres for the vehicle: the double lane change of ISO 3888-1 as a path, and the
steer angle that follows it.

The path (:class:`LaneChangePath`) is the centre line through the gates of the ISO 3888-1 layout:
six sections of 15, 30, 25, 25, 15 and 15 m (entry lane, lane change, side lane, lane change back,
exit lane, run-out), the side lane 3.5 m to the left of the entry lane's centre, with the lane
widths ``1.1 b + 0.25``, ``b + 1`` and ``1.3 b + 0.25`` m for a vehicle of width ``b``
(:func:`iso3888_lane_widths`). Each lane change is a cycloid in x, ``y = A (s - sin(2 pi s) / (2 pi))``
with ``s`` running 0 to 1 over the section: its slope and its curvature are continuous, and the
curvature is zero where the lanes begin and end, so the steer needs no step.

The steer (:func:`path_steer`) is open loop: the road-wheel angle with which the linear single-track
model of the vehicle (its mass, yaw inertia, axle positions and axle cornering stiffnesses) follows
the centre line exactly at a constant speed, the inverse of that model. It is a stated input, not a
driver: nothing corrects the path when the real vehicle's tyres saturate or its load transfer costs
grip; the study measures how far it then runs off the line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cosim.common.checks import finite, positive
from cosim.inputs.signals import SampledSignal

ISO3888_SECTIONS = (15.0, 30.0, 25.0, 25.0, 15.0, 15.0)  # [m] ISO 3888-1 sections 1-6
ISO3888_OFFSET = 3.5  # [m] lateral offset of the side lane (section 3), to the left


def iso3888_lane_widths(vehicle_width: float) -> tuple[float, float, float]:
    """Widths [m] of the entry lane (section 1), the side lane (section 3) and the exit lane (5, 6)."""
    b = positive("iso3888_lane_widths", "vehicle_width", vehicle_width)
    return 1.1 * b + 0.25, b + 1.0, 1.3 * b + 0.25


def _cycloid(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unit step ``s - sin(2 pi s) / (2 pi)`` and its first two derivatives in s, for s clipped to [0, 1]."""
    inside = (s > 0.0) & (s < 1.0)
    s = np.clip(s, 0.0, 1.0)
    y = s - np.sin(2.0 * math.pi * s) / (2.0 * math.pi)
    return y, np.where(inside, 1.0 - np.cos(2.0 * math.pi * s), 0.0), np.where(
        inside, 2.0 * math.pi * np.sin(2.0 * math.pi * s), 0.0)


@dataclass(frozen=True)
class LaneChangePath:
    """The centre line of a double lane change: ``y(x)`` [m] to the left of the entry lane's centre."""

    offset: float = ISO3888_OFFSET
    sections: tuple[float, ...] = ISO3888_SECTIONS

    def __post_init__(self):
        finite("LaneChangePath", "offset", self.offset)
        if len(self.sections) != 6:
            raise ValueError(f"LaneChangePath: sections = {self.sections!r} must give the six section lengths")
        for i, length in enumerate(self.sections, 1):
            positive("LaneChangePath", f"section {i} length", length)

    @property
    def length(self) -> float:
        return float(sum(self.sections))

    def shape(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``y``, ``dy/dx`` and ``d2y/dx2`` at the distances ``x`` [m] from the start of section 1."""
        x = np.asarray(x, dtype=float)
        edges = np.cumsum((0.0, *self.sections))
        out, back = self.sections[1], self.sections[3]
        y1, d1, c1 = _cycloid((x - edges[1]) / out)
        y2, d2, c2 = _cycloid((x - edges[3]) / back)
        a = self.offset
        return a * (y1 - y2), a * (d1 / out - d2 / back), a * (c1 / out ** 2 - c2 / back ** 2)

    def curvature(self, x) -> np.ndarray:
        """Curvature [1/m] of the line at ``x``, + turning left."""
        _, slope, second = self.shape(x)
        return second / (1.0 + slope * slope) ** 1.5

    def gate_margin(self, x, vehicle_width: float) -> np.ndarray:
        """How far [m] a vehicle ``vehicle_width`` wide may stray from the centre line at ``x`` and stay
        inside the lane: half the lane's width less half the vehicle's in sections 1, 3, 5 and 6;
        infinite in the lane changes (sections 2 and 4, no gates) and beyond the layout."""
        x = np.asarray(x, dtype=float)
        edges = np.cumsum((0.0, *self.sections))
        entry, side, exit_ = iso3888_lane_widths(vehicle_width)
        margin = np.full(x.shape, np.inf)
        for (lo, hi), width in (((0, 1), entry), ((2, 3), side), ((4, 6), exit_)):
            margin[(x >= edges[lo]) & (x <= edges[hi])] = 0.5 * (width - vehicle_width)
        return margin

    def _arc(self) -> tuple[np.ndarray, np.ndarray]:
        """``x`` on a 5 cm grid and the distance along the line to each (trapezoidal)."""
        x = np.linspace(0.0, self.length, int(self.length * 20) + 1)
        _, slope, _ = self.shape(x)
        ds = np.sqrt(1.0 + slope * slope)
        return x, np.concatenate(([0.0], np.cumsum(0.5 * (ds[1:] + ds[:-1]) * np.diff(x))))

    @property
    def arc_length(self) -> float:
        """The length [m] of the line itself, longer than the layout by its lane changes' slopes."""
        return float(self._arc()[1][-1])

    def at_distance(self, s) -> tuple[np.ndarray, np.ndarray]:
        """``x`` and the curvature at the distances ``s`` [m] travelled along the line."""
        x, arc = self._arc()
        xs = np.interp(s, arc, x, right=np.nan)
        xs = np.where(np.isnan(xs), x[-1] + (np.asarray(s) - arc[-1]), xs)
        return xs, self.curvature(xs)


@dataclass(frozen=True)
class SingleTrack:
    """The linear single-track (bicycle) model a steer is worked out on: SI units."""

    mass: float          # [kg] the whole vehicle
    yaw_inertia: float   # [kg m2]
    a: float             # [m] centre of gravity to the front axle
    b: float             # [m] centre of gravity to the rear axle
    c_front: float       # [N/rad] front axle cornering stiffness (both tyres)
    c_rear: float        # [N/rad] rear axle

    def __post_init__(self):
        for name in ("mass", "yaw_inertia", "a", "b", "c_front", "c_rear"):
            positive("SingleTrack", name, getattr(self, name))


def inverse_steer(model: SingleTrack, speed: float, t: np.ndarray, a_y: np.ndarray) -> np.ndarray:
    """The steer [rad] with which ``model`` at ``speed`` [m/s] has the lateral acceleration ``a_y(t)``.

    With the rear axle force ``Fr = -c_r (v_y - b r) / U`` the front one is ``m a_y - Fr``, so the
    lateral velocity and yaw rate follow from ``a_y`` alone (the model's zero dynamics, stable for
    any positive parameters): ``dv_y/dt = a_y - U r``, ``I_z dr/dt = a m a_y - (a + b) Fr``; the
    steer is then ``(m a_y - Fr) / c_f + (v_y + a r) / U``. Solved as a linear system (``scipy.signal.lsim``).
    """
    from scipy import signal  # noqa: PLC0415 - scipy is heavy; only a manoeuvre needs it

    U = positive("inverse_steer", "speed", speed)
    m, iz, a, b, cf, cr = model.mass, model.yaw_inertia, model.a, model.b, model.c_front, model.c_rear
    wheelbase = a + b
    A = [[0.0, -U], [wheelbase * cr / (iz * U), -wheelbase * cr * b / (iz * U)]]
    B = [[1.0], [a * m / iz]]
    C = [[(cr / cf + 1.0) / U, (a - cr * b / cf) / U]]
    D = [[m / cf]]
    _, steer, _ = signal.lsim((A, B, C, D), np.asarray(a_y, dtype=float), np.asarray(t, dtype=float))
    return np.atleast_1d(steer)


def path_steer(path: LaneChangePath, model: SingleTrack, speed: float, duration: float,
               dt: float = 1.0e-3) -> SampledSignal:
    """The steer signal (angle, rate, its rate) that takes ``model`` along ``path`` at ``speed``,
    from the start of section 1 at t = 0, for ``duration`` s; the lateral acceleration it asks is
    ``speed^2`` times the curvature at the distance ``speed t`` along the line."""
    positive("path_steer", "duration", duration)
    t = np.arange(int(math.floor(duration / dt)) + 1) * dt
    _, kappa = path.at_distance(speed * t)
    steer = inverse_steer(model, speed, t, speed * speed * kappa)
    rate = np.gradient(steer, dt)
    return SampledSignal(dt, steer, rate, np.gradient(rate, dt))
