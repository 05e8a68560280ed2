"""The seed's test programme by name: what ``strut-cosim run --protocol NAME`` drives.

Each protocol gives the mode (``sdof``: strut on the 3186 kg rig, driven by the road;
``rig``: strut alone, driven by its displacement, as on the characterisation rig), the motion,
any valve signals it brings (the workspace test switches the spring valve), its length, and the
strut parameters of its rig: the characterisation rig's charge for the rig-mode tests (the seed
ran them on ``hidropsim.m``'s 6.33 MPa, 0.33 l + 0.70 l, without a damper), the defaults
(the SDOF rig) otherwise; the valve-timing and damper tests need the damper, so they run in rig
mode on the defaults. ``--param`` overrides them.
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


READING_SUFFIX = {"cycles/m": "-cycles", "rad/m": "-rad"}  # a protocol's name in a reading not the default


def _belgian(speed_kmh: int, roughness_unit: str | None = None) -> Callable[[], Protocol]:
    """The Belgian paving in the default reading of the seed's C (``signals.ROUGHNESS_UNIT``), or in
    ``roughness_unit``, whose suffix ("-rad": ``S(Omega) = 2e-5 Omega^-2``, 2 pi lower per cycle/m
    than "-cycles": ``S(n) = 2e-5 n^-2``) goes into the name."""
    suffix = "" if roughness_unit is None else READING_SUFFIX[roughness_unit]
    roughness_unit = roughness_unit or signals.ROUGHNESS_UNIT
    reading = {"cycles/m": "S(n) = 2e-5 n^-2",
               "rad/m": "S(Omega) = 2e-5 Omega^-2, Omega in rad/m"}[roughness_unit]

    def make() -> Protocol:
        road = signals.random_road(speed_kmh=float(speed_kmh), roughness_unit=roughness_unit)
        description = f"Belgian paving at {speed_kmh} km/h: 100 m, {reading} (our reading of the seed), seed 0"
        return Protocol(f"belgian-{speed_kmh}{suffix}", Mode.SDOF, description, SignalMotion(road, description),
                        road.duration)
    return make


def belgian(speed_kmh: float = 25.0, seed: int = 0, length: float = 100.0,
            roughness_unit: str | None = None) -> Protocol:
    """The Belgian paving of any realisation and speed: ``length`` m of the seed's roughness C = 2e-5, w = 2
    (:func:`cosim.inputs.signals.random_road`) with the phases of ``seed``, driven at ``speed_kmh``
    in SDOF mode with the defaults (the SDOF rig). ``belgian(25, 0)`` is the ``belgian-25`` protocol's
    road; a study varies ``seed`` for the road's realisations. ``roughness_unit`` "rad/m" reads the
    seed's C per rad/m (the default, ``signals.ROUGHNESS_UNIT``), "cycles/m" per cycle/m."""
    roughness_unit = roughness_unit or signals.ROUGHNESS_UNIT
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"belgian: seed = {seed!r} must be an integer >= 0")
    road = signals.random_road(speed_kmh=float(speed_kmh), length=float(length), seed=int(seed),
                               roughness_unit=roughness_unit)
    reading = {"cycles/m": "S(n) = 2e-5 n^-2", "rad/m": "S(Omega) = 2e-5 Omega^-2, Omega in rad/m"}[roughness_unit]
    suffix = "" if roughness_unit == signals.ROUGHNESS_UNIT else READING_SUFFIX[roughness_unit]
    description = (f"Belgian paving at {float(speed_kmh):g} km/h: {float(length):g} m, {reading} (our reading "
                   f"of the seed), seed {int(seed)}")
    return Protocol(f"belgian-{float(speed_kmh):g}-seed{int(seed)}{suffix}", Mode.SDOF, description,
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


VALVE_TIMING_SPEEDS = (0.05, 0.1, 0.2, 0.4)  # m/s: the parabola's range, 0 to 0.5 m/s (seed 4.5.2)
VALVE_TIMING_AMPLITUDE = 0.04  # m: at 0.4 m/s the 100 ms to a turning point outlast the longest delay, 85 ms
DAMPER_SINE_SPEEDS = (0.05, 0.1, 0.25, 0.5, 0.75, 1.0)  # m/s: peak speeds through static (seed 4.4.2)
DAMPER_SINE_AMPLITUDE = 0.05  # m


def _valve_timing() -> Protocol:
    """Seed 4.5.2: a triangular displacement (constant speed between turning points), both valves
    switched on and off in compression and in rebound at each speed. Per speed, three cycles;
    the commands toggle as the strut passes x = 0 mid-stroke: on in rebound, off in compression,
    (a pass left out), on in compression, off in rebound."""
    times, xs, switch_times = [0.0], [0.0], []
    for speed in VALVE_TIMING_SPEEDS:
        t, x = signals.triangle_vertices(speed, VALVE_TIMING_AMPLITUDE, 3, times[-1])
        t = [round(ti, 9) for ti in t]  # on the whole-ms grid of the runs, not a round-off before it
        passes = t[::2]  # x = 0 at every other vertex: rebound for odd k, compression for even k
        switch_times += [passes[k] for k in (1, 2, 4, 5)]
        times += t[1:]
        xs += x[1:]
    values = tuple((i + 1) % 2 for i in range(len(switch_times)))  # on, off, on, off, ...
    schedule = CommandSchedule(0, tuple(switch_times), values)
    speeds = ", ".join(f"{s:g}" for s in VALVE_TIMING_SPEEDS)
    description = (f"valve timing: triangular displacement, {VALVE_TIMING_AMPLITUDE * 1e3:g} mm at {speeds} m/s, "
                   "both valves switched on and off in compression and rebound (seed 4.5.2)")
    motion = SampledMotion(times, xs, source=description)  # piecewise linear: the secant rate is exact
    return Protocol("valve-timing", Mode.RIG, description, motion, times[-1],
                    {"spring_cmd": schedule, "damper_cmd": schedule})


def _damper_sine() -> Protocol:
    """Seed 4.4.2: sines through the static position at rising peak speeds; the damper force is
    the strut force less the spring force (A p_junction) where the speed is greatest."""
    x = signals.sine_series(DAMPER_SINE_AMPLITUDE, DAMPER_SINE_SPEEDS, cycles=2)
    speeds = ", ".join(f"{s:g}" for s in DAMPER_SINE_SPEEDS)
    description = (f"damper characteristic: {DAMPER_SINE_AMPLITUDE * 1e3:g} mm sines, two cycles each at peak "
                   f"speeds {speeds} m/s, SDOF rig's charge with the damper (seed 4.4.2)")
    return Protocol("damper-sine", Mode.RIG, description, SignalMotion(x, description), x.duration)


PROTOCOLS: dict[str, Callable[[], Protocol]] = {
    "step-30": _step(30), "step-43": _step(43), "step-60": _step(60),
    "belgian-25": _belgian(25), "belgian-20": _belgian(20),
    "belgian-25-rad": _belgian(25, "rad/m"), "belgian-20-rad": _belgian(20, "rad/m"),
    "belgian-25-cycles": _belgian(25, "cycles/m"), "belgian-20-cycles": _belgian(20, "cycles/m"),
    "sweep": _sweep,
    "sine-0.01": _sine(0.01), "sine-0.01-50mm": _sine(0.01, 50),
    "workspace-0.001": _workspace(0.001), "workspace-0.01": _workspace(0.01), "workspace-0.1": _workspace(0.1),
    "valve-timing": _valve_timing, "damper-sine": _damper_sine,
}


def protocol(name: str) -> Protocol:
    if name not in PROTOCOLS:
        raise ValueError(f"protocol {name!r} is not one of {list(PROTOCOLS)}")
    return PROTOCOLS[name]()
