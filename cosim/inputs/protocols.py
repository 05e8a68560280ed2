"""The seed's test programme by name: what ``strut-cosim run --protocol NAME`` drives.

Each protocol gives the mode (``sdof``: strut on the 3186 kg rig, driven by the road;
``rig``: strut alone, driven by its displacement, as on the characterisation rig), the motion,
any valve signals it brings (the workspace test switches the spring valve), its length, and the
strut parameters of its rig: the characterisation rig's charge for the rig-mode tests (the seed
ran them on ``hidropsim.m``'s 6.33 MPa, 0.33 l + 0.70 l, without a damper), the defaults
(the SDOF rig) otherwise. ``--param`` overrides them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from cosim.inputs import signals
from cosim.inputs.presets import DEFAULT_PRESET, preset
from cosim.inputs.motion import CommandSchedule, Mode, Motion, SampledMotion, SignalMotion

STEP_SETTLE = 6.0  # s simulated after a step: five cycles of the soft spring's ~1 Hz


@dataclass
class Protocol:
    name: str
    mode: Mode
    description: str
    motion: Motion
    t_end: float
    commands: dict[str, CommandSchedule] = field(default_factory=dict)
    step_time: float | None = None  # for step responses: when the step starts
    preset: str = DEFAULT_PRESET  # the strut charge of the protocol's rig (cosim.inputs.presets)

    @property
    def parameters(self) -> dict:
        """The strut parameter values of the protocol's charge."""
        return preset(self.preset)


def _step(amplitude_mm: int) -> Callable[[], Protocol]:
    def make() -> Protocol:
        road = signals.actuator_step(amplitude_mm * 1e-3)
        description = f"{amplitude_mm} mm actuator step (servo overshoot), seed section 4.6.1"
        return Protocol(f"step-{amplitude_mm}", Mode.SDOF, description, SignalMotion(road, description),
                        0.1 + STEP_SETTLE, step_time=0.1)
    return make


def _belgian(speed_kmh: int) -> Callable[[], Protocol]:
    def make() -> Protocol:
        road = signals.random_road(speed_kmh=float(speed_kmh))
        description = (f"Belgian paving at {speed_kmh} km/h: 100 m, S(n) = 2e-5 n^-2 (our reading of the seed), "
                       "seed 0")
        return Protocol(f"belgian-{speed_kmh}", Mode.SDOF, description, SignalMotion(road, description), road.duration)
    return make


def belgian(speed_kmh: float = 25.0, seed: int = 0, length: float = 100.0) -> Protocol:
    """The Belgian paving of any realisation and speed: ``length`` m of ``S(n) = 2e-5 n^-2``
    (:func:`cosim.inputs.signals.random_road`) with the phases of ``seed``, driven at ``speed_kmh``
    in SDOF mode with the defaults (the SDOF rig). ``belgian(25, 0)`` is the ``belgian-25`` protocol's
    road; a study varies ``seed`` for the road's realisations."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"belgian: seed = {seed!r} must be an integer >= 0")
    road = signals.random_road(speed_kmh=float(speed_kmh), length=float(length), seed=int(seed))
    description = (f"Belgian paving at {float(speed_kmh):g} km/h: {float(length):g} m, S(n) = 2e-5 n^-2 (our reading "
                   f"of the seed), seed {int(seed)}")
    return Protocol(f"belgian-{float(speed_kmh):g}-seed{int(seed)}", Mode.SDOF, description,
                    SignalMotion(road, description), road.duration)


def _sweep() -> Protocol:
    road = signals.sine_sweep()
    description = "sine sweep, 15 mm, 0.1-15 Hz linear over 78 s (seed D.3)"
    return Protocol("sweep", Mode.SDOF, description, SignalMotion(road, description), road.duration)


def _sine(speed: float, amplitude_mm: int = 95) -> Callable[[], Protocol]:
    why = {95: "95 mm keeps clear of the 100 mm end stops",
           50: "for the stiff spring: 95 mm would sweep 0.31 l of accumulator 1's 0.33 l of gas"}[amplitude_mm]
    name = f"sine-{speed}" + ("" if amplitude_mm == 95 else f"-{amplitude_mm}mm")

    def make() -> Protocol:
        x = signals.sine_by_speed(speed, amplitude=amplitude_mm * 1e-3, cycles=1)
        description = (f"passive spring characteristic: {amplitude_mm} mm sine at {speed} m/s through static, "
                       f"characterisation rig (seed 4.3; {why})")
        return Protocol(name, Mode.RIG, description, SignalMotion(x, description), x.duration,
                        preset="characterisation_rig")
    return make


def _workspace(speed: float) -> Callable[[], Protocol]:
    def make() -> Protocol:
        dt = 0.01 if speed < 0.1 else 0.001
        frame = signals.workspace_test(speed, dt=dt)
        time = frame["time"].to_numpy()
        description = (f"workspace test at {speed} m/s: 200 mm peak to peak in quarter strokes, characterisation "
                       "rig (seed 5.2.2)")
        # x is piecewise linear on its samples, so the secant rate is exact: no rate column needed.
        motion = SampledMotion(time, frame["x"].to_numpy(), source=description)
        commands = {name: CommandSchedule.from_samples(time, frame[name]) for name in ("spring_cmd", "damper_cmd")}
        return Protocol(f"workspace-{speed}", Mode.RIG, description, motion, float(time[-1]), commands,
                        preset="characterisation_rig")
    return make


PROTOCOLS: dict[str, Callable[[], Protocol]] = {
    "step-30": _step(30), "step-43": _step(43), "step-60": _step(60),
    "belgian-25": _belgian(25), "belgian-20": _belgian(20),
    "sweep": _sweep,
    "sine-0.01": _sine(0.01), "sine-0.01-50mm": _sine(0.01, 50),
    "workspace-0.001": _workspace(0.001), "workspace-0.01": _workspace(0.01), "workspace-0.1": _workspace(0.1),
}


def protocol(name: str) -> Protocol:
    if name not in PROTOCOLS:
        raise ValueError(f"protocol {name!r} is not one of {list(PROTOCOLS)}")
    return PROTOCOLS[name]()
