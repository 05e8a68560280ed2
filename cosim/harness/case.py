"""One case as the master takes it (:class:`RunSetup`), and the one function that makes it from
what describes a case (:func:`run_setup`): a trace file, whose sidecar gives the mode, the strut's
charge and the parameter layers and whose columns give the motion and the valve schedules, or a
named protocol of the seed's programme. ``strut-cosim run``, ``validate``, ``sweep``,
``calibrate`` and the reference programme all go through :func:`run_setup`, then
:func:`cosim.harness.master.simulate`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from cosim.common.checks import number
from cosim.harness.controllers import Controller
from cosim.fmu.model_exchange import DEFAULT_RTOL
from cosim.harness.coupling import INTERFACES, VALVES
from cosim.harness.traces import Trace
from cosim.inputs.motion import CommandSchedule, Mode, Motion, SampledMotion
from cosim.inputs.presets import DEFAULT_PRESET, preset as preset_values
from cosim.inputs.protocols import Protocol

DEFAULT_H = 1e-3  # s: the communication step of a case that names none
FMI_VERSIONS = (2, 3)


def parameter_layers(parameters: dict | list[dict] | tuple[dict, ...] | None) -> tuple[dict, ...]:
    """Parameter values as layers, later ones winning: none, one mapping, or several."""
    if parameters is None:
        return ()
    if isinstance(parameters, dict):
        return (dict(parameters),)
    return tuple(dict(layer) for layer in parameters)


@dataclass(frozen=True)
class RunSetup:
    """Everything one run is made of but the FMU files: what drives it (``mode``, ``motion``, the
    valve ``commands`` and ``controller``), its grid (``t0`` to ``t_end`` every ``h``), the strut's
    charge (``preset``, for the record) and the ``parameters`` (layers, later ones winning; see
    :func:`cosim.harness.parameters.route_parameters`), and which FMUs (``flavour``, the FMI
    version ``fmi``) through which interface (``interface``: ``cs``, or ``me`` for the strut
    through Model Exchange, integrated by CVode to the relative tolerance ``rtol``).

    ``step_time`` (when a step input starts, for the step response) and ``trace`` (the file the
    case replays: its measured channels, checksum and sidecar) are for the summary, not for the
    master. Make one with :func:`run_setup`; change one with :meth:`but`."""

    mode: Mode
    motion: Motion
    t_end: float
    h: float = DEFAULT_H
    t0: float = 0.0
    commands: dict[str, CommandSchedule] = field(default_factory=dict)
    controller: Controller | None = None
    parameters: tuple[dict, ...] = ()
    preset: str | None = None
    description: str = ""
    flavour: str = "native"
    interface: str = "cs"
    fmi: int = 2
    rtol: float = DEFAULT_RTOL
    step_time: float | None = None
    trace: Trace | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "mode", Mode.parse(self.mode))
        object.__setattr__(self, "commands", dict(self.commands or {}))
        object.__setattr__(self, "parameters", parameter_layers(self.parameters))

    def but(self, **changes) -> "RunSetup":
        """A copy with ``changes`` (field names as keywords)."""
        return replace(self, **changes)

    def layered(self, *layers: dict) -> "RunSetup":
        """A copy with parameter ``layers`` above this one's."""
        return replace(self, parameters=(*self.parameters, *parameter_layers(list(layers))))


def run_setup(source: Trace | Protocol, *, mode: Mode | str | None = None, h: float | None = None,
              duration: float | None = None, layers: dict | list[dict] | None = None,
              controller: Controller | None = None, description: str | None = None,
              flavour: str = "native", interface: str = "cs", fmi: int = 2,
              rtol: float | None = None) -> RunSetup:
    """The case ``source`` describes (a loaded trace or a protocol), as the master takes it.

    ``mode`` overrides the trace's (``rig.mode``, else by its columns) or the protocol's (a road
    protocol may drive the quarter car instead of the rig); ``h`` defaults to the trace's
    ``rig.h``, else 1 ms; ``duration`` cuts the run to at most that long from its start (a trace
    still ends with its record); ``layers`` go above the trace's sidecar or the protocol's
    charge. The description defaults to the trace's name and provenance, or the protocol's.
    ``interface``, ``fmi`` and ``rtol``: see :class:`RunSetup` (checked here, by value)."""
    hosting = hosting_choice(flavour, interface, fmi, rtol)
    if isinstance(source, Protocol):
        setup = _protocol_setup(source, mode, DEFAULT_H if h is None else h)
        t_end = setup.t_end if duration is None else setup.t0 + duration
    else:
        setup = _trace_setup(source, mode, _trace_step(source) if h is None else h)
        t_end = setup.t_end if duration is None else min(setup.t_end, setup.t0 + duration)
    return setup.but(t_end=t_end, controller=controller, **hosting,
                     description=setup.description if description is None else description,
                     parameters=(*setup.parameters, *parameter_layers(layers)))


def hosting_choice(flavour: str, interface: str, fmi: int, rtol: float | None) -> dict:
    """The checked fields that say how the FMUs are hosted: flavour, interface, FMI version, rtol."""
    if interface not in INTERFACES:
        raise ValueError(f"interface = {interface!r}: choose one of {', '.join(INTERFACES)}")
    if isinstance(fmi, bool) or fmi not in FMI_VERSIONS:
        raise ValueError(f"fmi = {fmi!r}: choose FMI version 2 or 3")
    if flavour == "python" and (interface != "cs" or fmi != 2):
        raise ValueError(f"the python flavour is FMI 2.0 co-simulation only (pythonfmu has no Model Exchange and "
                         f"no FMI 3.0), not interface {interface!r} with FMI {fmi}: use the native flavour")
    rtol = DEFAULT_RTOL if rtol is None else rtol
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not 0.0 < rtol < 1.0:
        raise ValueError(f"rtol = {rtol!r} must be a number in (0, 1)")
    return {"flavour": flavour, "interface": interface, "fmi": int(fmi), "rtol": float(rtol)}


def _protocol_setup(protocol: Protocol, mode: Mode | str | None, h: float) -> RunSetup:
    chosen = protocol.mode if mode is None else Mode.parse(mode)
    # A road drives an SDOF protocol: the quarter car can take it instead of the rig.
    if chosen is not protocol.mode and not (protocol.mode is Mode.SDOF and chosen is Mode.QUARTER_CAR):
        raise ValueError(f"protocol {protocol.name!r} runs in {protocol.mode} mode, not {mode}")
    return RunSetup(chosen, protocol.motion, protocol.t_end, h, 0.0, protocol.commands,
                    parameters=({f"strut.{k}": v for k, v in protocol.parameters.items()},),
                    preset=protocol.preset, description=protocol.description, step_time=protocol.step_time)


def _trace_setup(trace: Trace, mode: Mode | str | None, h: float) -> RunSetup:
    setup = trace_setup(trace, mode)
    drive = drive_from_trace(trace, setup.mode)
    name = Path(trace.path).name if trace.path else "trace"
    return RunSetup(setup.mode, drive.motion, drive.t_end, h, drive.t0, drive.commands,
                    parameters=setup.parameters, preset=setup.preset,
                    description=f"trace {name} ({trace.provenance})", trace=trace)


def _trace_step(trace: Trace) -> float:
    """The communication step a trace's sidecar asks for (``rig.h``), else 1 ms."""
    where = trace.path if trace.path else "trace"
    h = trace.sidecar.get("rig", {}).get("h", DEFAULT_H)
    if isinstance(h, bool) or not isinstance(h, (int, float)) or not math.isfinite(h) or h < 0.0:
        raise ValueError(f"{where}: rig: h = {h!r} must be a finite number >= 0")
    if h <= 0.0:
        raise ValueError(f"{where}: rig.h = {number(h)} s must be > 0")
    return float(h)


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
