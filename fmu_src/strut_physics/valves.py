"""Switching valves with a variable transport delay (seed sections 3.2.4, 3.2.5 and 4.5).

The seed models each valve as switching instantaneously halfway through its measured 5 %-95 %
response, ``state(t) = command(t - delay(t))`` with ``delay = 0.5 t_response`` and the response
time a fitted function of the operating condition, clipped to the measured range:

- spring valve: linear in the force difference across it, ``A |p_J - p2|``;
- damper valve: a parabola in the strut speed ``|v|``.

The seed's fit plots are lost; the coefficients are parameters whose defaults reproduce the
ranges it quotes (docs/model.md, section 2.5).

Direction. Each valve has one law for closing (a switch to state 1: the spring valve isolating
accumulator 2, the damper's bypass closing) and one for opening (a switch to state 0). The
seed measured one direction of each (seed 4.5.2): the spring valve opening (Figure 4-10, "on
to off"), the damper valve closing (Figure 4-11, "off to on"); the other direction of each is an
assumption (``docs/parameters.md``). A queued switch is timed by the law of its own direction.

Start-up and ordering: the valve starts in its initial state with no command pending. Each
change of the command is queued with its time and applied, in order, at the first update at
which ``t - delay(t)`` has reached it. A queued switch is never undone by a later shrinking of
the delay (a physical valve does not un-switch), unlike a bare Simulink variable delay.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InvalidParameterError

# A command counts as reached when t - delay is within this of its time (round-off of t0 + k h).
_TIME_EPS = 1e-12


def _clip(value: float, low: float, high: float) -> float:
    return low if value < low else high if value > high else value


@dataclass(frozen=True)
class LinearResponseTime:
    """Spring valve: ``t = t_at_zero - slope |dF|`` [s], clipped to ``[t_min, t_max]``; dF in N."""

    t_at_zero: float = 0.170
    slope: float = 1.0e-5
    t_min: float = 0.070
    t_max: float = 0.170

    def __post_init__(self):
        _check_range("spring valve", self.t_min, self.t_max)
        if not (math.isfinite(self.t_at_zero) and math.isfinite(self.slope)):
            raise InvalidParameterError(
                f"spring valve law: t_at_zero = {self.t_at_zero!r}, slope = {self.slope!r} must be finite"
            )

    def __call__(self, force_difference: float) -> float:
        return _clip(self.t_at_zero - self.slope * abs(force_difference), self.t_min, self.t_max)


@dataclass(frozen=True)
class ParabolicResponseTime:
    """Damper valve: ``t = t_fast + curvature (|v| - v_knee)^2`` for ``|v| < v_knee``, else
    ``t_fast`` [s], clipped to ``[t_min, t_max]``; v in m/s."""

    t_fast: float = 0.040
    curvature: float = 0.42
    v_knee: float = 0.5
    t_min: float = 0.040
    t_max: float = 0.145

    def __post_init__(self):
        _check_range("damper valve", self.t_min, self.t_max)
        if not (math.isfinite(self.t_fast) and math.isfinite(self.curvature) and self.v_knee > 0.0):
            raise InvalidParameterError(
                f"damper valve law: t_fast = {self.t_fast!r}, curvature = {self.curvature!r}, "
                f"v_knee = {self.v_knee!r} (must be finite, v_knee > 0)"
            )

    def __call__(self, speed: float) -> float:
        s = abs(speed)
        d = s - self.v_knee  # squared as d * d, not pow: as valves.c
        t = self.t_fast + self.curvature * (d * d) if s < self.v_knee else self.t_fast
        return _clip(t, self.t_min, self.t_max)


def _check_range(name: str, t_min: float, t_max: float) -> None:
    if not (math.isfinite(t_min) and math.isfinite(t_max) and 0.0 <= t_min <= t_max):
        raise InvalidParameterError(
            f"{name} law: response-time limits t_min = {t_min!r} s, t_max = {t_max!r} s "
            "must be finite with 0 <= t_min <= t_max"
        )


class DelayedValve:
    """A two-position valve that follows its command after ``delay_fraction * t_response``.

    ``response_time`` times the switches to 0 (opening) and, unless ``closing_time`` is given,
    the switches to 1 (closing) too; ``closing_time`` times the switches to 1."""

    def __init__(self, name: str, response_time, state: int, delay_fraction: float = 0.5, closing_time=None):
        if state not in (0, 1):
            raise InvalidParameterError(f"{name}_cmd_start = {state!r} must be 0 or 1")
        if not (math.isfinite(delay_fraction) and 0.0 <= delay_fraction <= 1.0):
            raise InvalidParameterError(f"valve delay_fraction = {delay_fraction!r} must lie in [0, 1]")
        self.name = name
        self.response_time = response_time
        self.closing_time = response_time if closing_time is None else closing_time
        self.delay_fraction = delay_fraction
        self.state = state
        self.last_command = state
        self.pending: list[tuple[float, int]] = []

    def command(self, t: float, value: int) -> None:
        """Register the command at time t; a change is queued for its delayed switch."""
        if value != self.last_command:
            self.pending.append((t, value))
            self.last_command = value

    def delay(self, condition: float, value: int = 0) -> float:
        """Transport delay [s] of a switch to ``value`` (0 opening, 1 closing) at the operating
        condition (force difference or speed)."""
        law = self.closing_time if value == 1 else self.response_time
        return self.delay_fraction * law(condition)

    def update(self, t: float, condition: float) -> bool:
        """Apply every queued switch that is due at time t; return True if the state changed."""
        if not self.pending:
            return False
        reached = (t - self.delay(condition, 0) + _TIME_EPS, t - self.delay(condition, 1) + _TIME_EPS)
        changed = False
        while self.pending and self.pending[0][0] <= reached[self.pending[0][1]]:
            self.state = self.pending.pop(0)[1]
            changed = True
        return changed

    def get_state(self) -> tuple:
        return (self.state, self.last_command, tuple(self.pending))

    def set_state(self, saved: tuple) -> None:
        self.state, self.last_command, pending = saved
        self.pending = [tuple(item) for item in pending]
