"""Roads for the four wheels of a vehicle: a left and a right track, the rear wheels on the front
wheels' tracks, later by the time the vehicle takes to cover its wheelbase.

The two tracks are independent realisations of one spectrum (:func:`two_tracks`: the phases of
seeds ``2 seed`` and ``2 seed + 1``), not ISO 8608 with a coherence model: at the wavelengths that
excite roll (shorter than a few track widths) measured roads are nearly incoherent between the
tracks, and the longer waves, where they are coherent, excite heave and pitch alike either way.
"""

from __future__ import annotations

import numpy as np

from cosim.common.checks import finite, positive
from cosim.inputs.signals import Signal, random_road

CORNERS = ("fl", "fr", "rl", "rr")


def delayed(signal: Signal, delay: float) -> Signal:
    """``signal`` later by ``delay`` s; before that, at its start (the road there is the road at t = 0)."""
    finite("delayed", "delay", delay)
    if delay < 0.0:
        raise ValueError(f"delayed: delay = {delay!r} s must be >= 0")
    z0 = signal(0.0)[0]

    def later(t: float) -> tuple[float, float, float]:
        return signal(t - delay) if t >= delay else (z0, 0.0, 0.0)

    duration = getattr(signal, "duration", None)
    if duration is not None:
        later.duration = duration + delay
    at_times = getattr(signal, "at_times", None)
    if at_times is not None:  # at many times at once, as the signal is (bit for bit the calls' numbers)
        def later_at_times(t) -> np.ndarray:
            t = np.asarray(t, dtype=float)
            return np.where((t >= delay)[:, None], at_times(t - delay), np.array([z0, 0.0, 0.0]))

        later.at_times = later_at_times
    return later


def four_wheel_roads(left: Signal, right: Signal, wheelbase: float, speed: float) -> dict[str, Signal]:
    """The road under each wheel: front wheels on the tracks, rear wheels ``wheelbase / speed`` later."""
    positive("four_wheel_roads", "wheelbase", wheelbase)
    positive("four_wheel_roads", "speed", speed)
    lag = wheelbase / speed
    return {"fl": left, "fr": right, "rl": delayed(left, lag), "rr": delayed(right, lag)}


def two_tracks(speed_kmh: float = 25.0, length: float = 100.0, seed: int = 0, **road) -> tuple[Signal, Signal]:
    """Left and right tracks: independent realisations of :func:`cosim.inputs.signals.random_road`
    (seeds ``2 seed`` and ``2 seed + 1``) of one spectrum (``road``: C, road_class, roughness_unit, ...)."""
    left = random_road(speed_kmh=speed_kmh, length=length, seed=2 * seed, **road)
    right = random_road(speed_kmh=speed_kmh, length=length, seed=2 * seed + 1, **road)
    return left, right
