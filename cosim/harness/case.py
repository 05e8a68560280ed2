"""A case as the master takes it, from what describes it: a trace file's set-up (mode, charge,
parameter layers from its sidecar) and what it drives (motion, valve schedules, time span).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from cosim.harness.coupling import VALVES
from cosim.harness.traces import Trace
from cosim.inputs.motion import CommandSchedule, Mode, Motion, SampledMotion
from cosim.inputs.presets import DEFAULT_PRESET, preset as preset_values


@dataclass(frozen=True)
class TraceSetup:
    """What a trace's sidecar says about the set-up: the mode, the strut charge, the parameters."""

    mode: Mode
    preset: str
    parameters: list[dict]  # layers, later ones win: the preset's, the sidecar's strut and rig values


def trace_setup(trace: Trace, mode: Mode | str | None = None) -> TraceSetup:
    """The set-up of a trace: ``rig.mode`` (else SDOF if it has ``z_road``, else rig), ``rig.preset``
    (default sdof_rig, the FMU's defaults), ``parameters`` (either FMU's, qualified where both have
    the name) and ``rig.parameters`` (the body FMU's)."""
    rig = trace.sidecar.get("rig", {})
    chosen = mode or rig.get("mode") or (Mode.SDOF if trace.has("z_road") else Mode.RIG)
    name = rig.get("preset", DEFAULT_PRESET)
    layers = [{f"strut.{k}": v for k, v in preset_values(name, "rig.preset").items()},
              dict(trace.sidecar.get("parameters", {})),
              {f"rig.{k}": v for k, v in rig.get("parameters", {}).items()}]
    return TraceSetup(Mode.parse(chosen, "mode"), name, layers)


@dataclass
class TraceDrive:
    """What a trace file drives: the motion, the valve schedules, and its time span."""

    motion: Motion
    commands: dict[str, CommandSchedule] = field(default_factory=dict)
    t0: float = 0.0
    t_end: float = 0.0


def drive_from_trace(trace: Trace, mode: Mode | str) -> TraceDrive:
    """Motion and commands of a trace for ``mode`` SDOF (``z_road``) or rig (``x``).

    In rig mode a trace with only ``z_road`` (the actuator's LVDT) drives ``x = -z_road``: the
    actuator pushes the strut's lower end up against the fixed frame, compressing it.
    """
    frame = trace.frame
    time = frame["time"].to_numpy()
    source = str(trace.path) if trace.path else "trace"
    mode = Mode.parse(mode)
    if mode.road_driven:
        if "z_road" not in frame:
            raise ValueError(f"{source}: an SDOF run needs a 'z_road' column (actuator displacement)")
        motion = SampledMotion(time, frame["z_road"], frame["v_road"] if "v_road" in frame else None, source)
    else:
        if "x" in frame:
            motion = SampledMotion(time, frame["x"], frame["v"] if "v" in frame else None, source)
        elif "z_road" in frame:
            motion = SampledMotion(time, -frame["z_road"].to_numpy(),
                                   -frame["v_road"].to_numpy() if "v_road" in frame else None, source)
        else:
            raise ValueError(f"{source}: a rig run needs an 'x' (strut) or 'z_road' (actuator) column")
    commands = {name: CommandSchedule.from_samples(time, frame[name]) for name in VALVES if name in frame}
    return TraceDrive(motion, commands, float(time[0]), float(time[-1]))
