"""What drives a run: the set-up (:class:`Mode`), a displacement input (:class:`Motion`) and the
valve commands (:class:`CommandSchedule`)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from cosim.inputs.signals import Signal


class Mode(str, Enum):
    """The set-up a run simulates, and so what its motion is.

    - ``RIG``: the strut alone, driven by its extension ``x`` (the seed's characterisation rig);
    - ``SDOF``: the strut under the 3186 kg ``SprungMassRig``, driven by the actuator ``z_road``;
    - ``QUARTER_CAR``: the strut between the body and the wheel of the ``QuarterCar``, its tyre on
      the road ``z_road``.
    """

    RIG = "rig"
    SDOF = "sdof"
    QUARTER_CAR = "quarter-car"

    @classmethod
    def parse(cls, value: "Mode | str", where: str = "mode") -> "Mode":
        try:
            return cls(value)
        except ValueError:
            raise ValueError(f"{where} = {value!r} must be one of {[m.value for m in cls]}") from None

    @property
    def road_driven(self) -> bool:
        """Driven by a road under a body (SDOF, quarter car), not by the strut's extension."""
        return self is not Mode.RIG

    @property
    def drives(self) -> str:
        """The column of a trace that is this mode's motion."""
        return "x" if self is Mode.RIG else "z_road"

    def __str__(self) -> str:
        return self.value


class Motion:
    """A displacement input: its value at t and the rate to hold over a step [ta, tb]."""

    def at(self, t: float) -> float:
        raise NotImplementedError

    def rate(self, ta: float, tb: float) -> float:
        raise NotImplementedError

    def on_grid(self, times: np.ndarray) -> tuple[list[float], list[float]]:
        """Displacement and rate at every grid point, at once (the step loop reads lists)."""
        raise NotImplementedError

    def describe(self) -> dict:
        return {"kind": type(self).__name__}


class SampledMotion(Motion):
    """Samples, linear in between and held beyond the ends; the rate as recorded, or the secant."""

    def __init__(self, time, displacement, rate=None, source: str = ""):
        self.time = np.asarray(time, dtype=float)
        self.d = np.asarray(displacement, dtype=float)
        self.v = None if rate is None else np.asarray(rate, dtype=float)
        self.source = source

    def at(self, t: float) -> float:
        return float(np.interp(t, self.time, self.d))

    def rate(self, ta: float, tb: float) -> float:
        if self.v is not None:
            return float(np.interp(ta, self.time, self.v))
        return (self.at(tb) - self.at(ta)) / (tb - ta)

    def on_grid(self, times: np.ndarray) -> tuple[list[float], list[float]]:
        d = np.interp(times, self.time, self.d)
        if self.v is not None:
            v = np.interp(times, self.time, self.v)
        else:
            v = np.empty_like(d)
            v[:-1] = np.diff(d) / np.diff(times)
            v[-1] = v[-2]  # a grid has two points at least
        return d.tolist(), v.tolist()

    def describe(self) -> dict:
        return {"kind": "samples", "source": self.source, "rate": "recorded" if self.v is not None else "secant"}


class SignalMotion(Motion):
    """An analytic (or sampled) :data:`Signal`: displacement and rate straight from it."""

    def __init__(self, signal: Signal, description: str = ""):
        self.signal, self.description = signal, description

    def at(self, t: float) -> float:
        return self.signal(t)[0]

    def rate(self, ta: float, tb: float) -> float:
        return self.signal(ta)[1]

    def on_grid(self, times: np.ndarray) -> tuple[list[float], list[float]]:
        values = [self.signal(t) for t in times.tolist()]
        return [s[0] for s in values], [s[1] for s in values]

    def describe(self) -> dict:
        return {"kind": "signal", "description": self.description}


@dataclass
class CommandSchedule:
    """A valve command held between switches: ``initial`` from t0, ``values[i]`` from ``times[i]``."""

    initial: int
    times: tuple[float, ...] = ()
    values: tuple[int, ...] = ()

    @classmethod
    def constant(cls, value: int) -> "CommandSchedule":
        return cls(int(value))

    def from_start(self, t0: float) -> "CommandSchedule":
        """The same schedule with every switch at or before t0 folded into its initial state."""
        initial, times, values = self.initial, [], []
        for t, value in zip(self.times, self.values):
            if t <= t0:
                initial = value
            else:
                times.append(t)
                values.append(value)
        return CommandSchedule(int(initial), tuple(times), tuple(values))

    @classmethod
    def from_samples(cls, time, values) -> "CommandSchedule":
        """Zero-order hold of sampled commands: a change at sample i switches at ``time[i]``.

        Switches before a run's start fold into its initial state (:meth:`from_start`)."""
        time = np.asarray(time, dtype=float)
        values = np.asarray(values, dtype=int)
        changes = np.flatnonzero(np.diff(values)) + 1
        return cls(int(values[0]), tuple(time[changes].tolist()), tuple(values[changes].tolist()))
