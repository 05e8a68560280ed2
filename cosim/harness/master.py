"""The harness's co-simulation master: a fixed-step loop over the strut FMU and what drives it.

- Exact grid: communication points ``t_k = t0 + k h`` (never ``t += h``); every row of the
  results belongs to one ``t_k``.
- The set-up is a :class:`~cosim.harness.coupling.Coupling` chosen by the :class:`Mode`: the
  strut alone, driven by its extension (rig mode), or under a body FMU, driven by the road
  (SDOF mode). The loop below is the same for every coupling.
- Real inputs are linear between the samples of a trace (or a :data:`cosim.inputs.signals.Signal`
  evaluated directly). A displacement without a recorded rate is given, over each step, the
  rate of the secant to the next point, so that the FMU's input hold (``x + v h``) lands on the
  next sample.
- Valve commands are held and switched at their own times: a switch inside a communication step
  splits that step there (the FMUs take any step size), so the valve's delay starts at the
  recorded instant, not at the next grid point. Split points are not recorded.
- A controller (:mod:`cosim.harness.controllers`) runs at every grid point on the signals the rig
  measures; its commands are applied at that point.
- If an FMU fails, the rows up to the last good point are kept and the failure is reported
  with the FMU's own message (:class:`Failure`); nothing computed is lost. Ctrl-C ends the run
  at the next communication point the same way (:mod:`cosim.common.interrupt`).
"""

from __future__ import annotations

import math
import time as wallclock
import warnings
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

from cosim.common import interrupt
from cosim.common.files import sha256_of
from cosim.common.progress import Progress
from cosim.fmu.hosting import FmuError, FmuInstance
from cosim.harness.case import DEFAULT_H, RunSetup
from cosim.harness.controllers import MEASURED, Command, Controller, Estimator, Measurement, Passive
from cosim.harness.coupling import STRUT_STATES, VALVES, Coupling, coupling_for
from cosim.harness.traces import seconds, write_trace
from cosim.inputs.motion import CommandSchedule, Mode, Motion

_EVENT_TOLERANCE = 1e-9  # of h: an event this close to a grid point happens at the grid point
_PROGRESS_EVERY = 250  # steps between progress-bar updates (cheap enough for the inner loop)


class EquilibriumWarning(UserWarning):
    """The strut's charge does not carry the body's static force: the run starts off equilibrium."""


@dataclass
class Failure:
    """Why a run ended early: the FMU (or the user) and its last messages."""

    time: float
    instance: str
    call: str
    status: str | None
    message: str
    messages: list[str] = field(default_factory=list)

    @property
    def interrupted(self) -> bool:
        return self.instance == "harness" and self.call == "interrupt"

    @classmethod
    def from_fmu_error(cls, t: float, exc: FmuError) -> "Failure":
        status = FmuError.STATUS[exc.status] if exc.status is not None and 0 <= exc.status < 6 else None
        return cls(float(t), exc.instance, exc.call, status,
                   exc.messages[-1] if exc.messages else str(exc), list(exc.messages[-10:]))

    @classmethod
    def user_interrupt(cls, t: float) -> "Failure":
        return cls(float(t), "harness", "interrupt", None, "interrupted by the user (Ctrl-C)")


@dataclass
class RunInfo:
    """What made a run, for its sidecar: inputs, every parameter value used, the FMUs, the speed."""

    mode: str
    t0: float
    t_end: float
    h: float
    steps: int
    description: str = ""
    split_steps: int = 0
    motion: dict = field(default_factory=dict)
    commands: dict = field(default_factory=dict)
    controller: dict | None = None
    parameters_set: dict = field(default_factory=dict)  # what the caller set, by FMU
    parameters: dict = field(default_factory=dict)  # every value each FMU held, by FMU
    preset: str | None = None  # the strut charge's name, where the run chose one
    static_forces: dict = field(default_factory=dict)  # SDOF: p_static A and the rig's static force
    fmus: dict = field(default_factory=dict)
    harness: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    wall_time_s: float = math.nan
    speed_sim_s_per_s: float = math.nan
    input_trace: dict | None = None
    interfaces: dict = field(default_factory=dict)  # the FMI interface of each role: cs or me
    rtol: float | None = None  # CVode's relative tolerance where a role runs Model Exchange
    me_events: int = 0  # event iterations of the Model Exchange instances after the start
    me_evaluations: int = 0  # their derivative and event-indicator evaluations (CVode's calls into the FMU)
    summary: dict = field(default_factory=dict)
    comparison: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class RunResult:
    """Results of one run: the rows up to the end (or up to the failure), and what made them."""

    frame: object  # pandas.DataFrame
    info: RunInfo
    failure: Failure | None = None

    @property
    def ok(self) -> bool:
        return self.failure is None

    @property
    def interrupted(self) -> bool:
        return self.failure is not None and self.failure.interrupted

    @property
    def mode(self) -> Mode:
        return Mode(self.info.mode)

    def sidecar(self) -> dict:
        """The results' sidecar: a harness run is ``simulated`` data; every parameter value it used."""
        info = self.info
        return {"provenance": {"kind": "simulated", "by": info.harness, "fmus": info.fmus,
                               "interrupted": self.interrupted},
                "rig": {"mode": info.mode, **({"preset": info.preset} if info.preset else {}),
                        "parameters": info.parameters.get("rig", {})},
                "parameters": info.parameters.get("strut", {}),
                "description": info.description,
                "run": {**info.as_dict(), "failure": asdict(self.failure) if self.failure else None}}

    def write(self, path: Path | str) -> Path:
        """Results as CSV or Parquet (by suffix) with a JSON sidecar of inputs, parameters, FMUs."""
        return write_trace(path, self.frame, self.sidecar())


def fmu_provenance(instance: FmuInstance) -> dict:
    md = instance.md
    flavour = "python" if (md.generationTool or "").startswith("PythonFMU") else "native"
    return {"file": str(instance.path), "sha256": sha256_of(instance.path), "flavour": flavour, "guid": md.guid,
            "generation_tool": md.generationTool, "fmi_version": md.fmiVersion, "interface": instance.interface}


def harness_versions() -> dict:
    def version(dist: str) -> str:
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            return "not installed"

    return {name: version(name) for name in ("hydropneumatic-strut-fmu", "fmpy", "pythonfmu", "numpy")}


def _grid(t0: float, t_end: float, h: float) -> np.ndarray:
    for name, value in (("t0", t0), ("t_end", t_end), ("h", h)):
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value!r} s must be finite")
    if not h > 0.0:
        raise ValueError(f"communication step h = {seconds(h)} must be > 0")
    if not t_end > t0:
        raise ValueError(f"t_end = {seconds(t_end)} must be after t0 = {seconds(t0)}")
    n = int(math.floor((t_end - t0) / h + _EVENT_TOLERANCE))
    if n < 1:
        raise ValueError(f"the run from {seconds(t0)} to {seconds(t_end)} is shorter than one step h = {seconds(h)}")
    return t0 + h * np.arange(n + 1)


def _events(schedules: dict[str, CommandSchedule], t0: float, h: float, n: int):
    """Per grid index k: switches due at t_k, and switches inside (t_k, t_k+1) with their times."""
    at_point: dict[int, list[tuple[str, int]]] = {}
    inside: dict[int, list[tuple[float, str, int]]] = {}
    for name, schedule in schedules.items():
        for t, value in zip(schedule.times, schedule.values):
            u = (t - t0) / h
            k = int(math.floor(u + _EVENT_TOLERANCE))
            if k > n:  # after the run (switches up to t0 are in the initial state)
                continue
            if abs(u - round(u)) <= _EVENT_TOLERANCE:
                at_point.setdefault(int(round(u)), []).append((name, value))
            elif k < n:
                inside.setdefault(k, []).append((t, name, value))
    for events in inside.values():
        events.sort()
    return at_point, inside


def _check_controller(controller: Controller | None, available: frozenset[str]) -> None:
    if controller is None:
        return
    unknown = set(controller.needs) - MEASURED
    if unknown:
        raise ValueError(f"controller {controller.name!r} needs {sorted(unknown)}, which no rig measures "
                         f"(measured: {sorted(MEASURED)})")
    missing = set(controller.needs) - available
    if missing:
        raise ValueError(f"controller {controller.name!r} needs {sorted(missing)}, not measured in this mode")


def _commands_setup(schedules: dict[str, CommandSchedule] | None, controller: Controller | None,
                    t0: float) -> tuple[dict[str, CommandSchedule], Controller | None]:
    unknown = sorted(set(schedules or {}) - set(VALVES))
    if unknown:
        raise ValueError(f"commands for {unknown}: the valves are {list(VALVES)}")
    schedules = {name: schedule.from_start(t0) for name, schedule in (schedules or {}).items()}
    if controller is not None:  # a valve held fixed is a schedule: it starts in that state
        for name in VALVES:
            value = getattr(controller.fixed, name)
            if value is not None:
                schedules[name] = CommandSchedule.constant(value)
        if isinstance(controller, Passive):  # nothing left for a law in the loop
            controller = None
    for name in VALVES:
        schedules.setdefault(name, CommandSchedule.constant(0))
    return schedules, controller


class _Loop:
    """The step loop of one run over a coupling, recording into preallocated arrays: a float64 row
    ``time, *coupling.columns`` and an int32 row ``spring_state, damper_state`` per grid point, the
    valve commands as a log of switches (the columns are filled from it afterwards)."""

    def __init__(self, coupling: Coupling, motion: Motion, times: np.ndarray, d_grid: list, v_grid: list,
                 schedules: dict[str, CommandSchedule], controller: Controller | None):
        self.coupling, self.motion, self.times = coupling, motion, times.tolist()
        self.controller = controller
        self.estimator = Estimator(float(times[1] - times[0])) if controller is not None else None
        self.cmd = {name: schedules[name].initial for name in VALVES}
        self.initial = dict(self.cmd)
        self.switches: list[tuple[int, str, int]] = []  # (first row, valve, command) of each switch
        self.override: dict[str, int] = {}  # valves the controller has taken over
        n_rows, columns = len(times), ("time", *coupling.columns)
        self.real = np.empty((n_rows, len(columns)))
        self.real[:, 0] = times
        self.real[:, columns.index(coupling.drives[0])] = d_grid
        self.real[:, columns.index(coupling.drives[1])] = v_grid
        self.states = np.zeros((n_rows, len(STRUT_STATES)), dtype=np.int32)
        self.scratch = np.empty(len(columns))  # the row of an exchange inside a step (not recorded)
        self.recorded = 0  # rows complete
        # Row k of each array is at base + k * stride: addresses for the coupling's FMI calls.
        self.real_at, self.real_stride = self.real.ctypes.data, self.real.strides[0]
        self.states_at, self.states_stride = self.states.ctypes.data, self.states.strides[0]
        self.states_into = coupling.states_into
        self.index = {name: i for i, name in enumerate(columns)}

    def switch(self, name: str, value: int, row: int) -> None:
        if self.cmd[name] != value:
            self.coupling.set_command(name, value)
            self.cmd[name] = value
            self.switches.append((row, name, value))

    def point(self, k: int, due: list[tuple[str, int]]) -> None:
        """Communication point k: exchange, switches due, the controller, the valve states."""
        self.coupling.exchange(self.real_at + k * self.real_stride)
        for name, value in due:
            if name not in self.override:
                self.switch(name, value, k)
        if self.controller is not None:
            self._control(k)
        self.states_into(self.states_at + k * self.states_stride)
        self.recorded = k + 1

    def _control(self, k: int) -> None:
        row, i = self.real[k], self.index
        a_body = float(row[i["a_body"]]) if "a_body" in i else math.nan
        x = float(row[i["x"]])
        v_body_est, v_rel_est = self.estimator.update(a_body, x)
        command: Command = self.controller.update(Measurement(
            self.times[k], a_body, x, float(row[i["p1"]]), float(row[i["p2"]]), v_body_est, v_rel_est,
            self.cmd["spring_cmd"], self.cmd["damper_cmd"]))
        for name, value in (("spring_cmd", command.spring_cmd), ("damper_cmd", command.damper_cmd)):
            if value is not None:
                self.override[name] = value
                self.switch(name, int(value), k)

    def step(self, k: int, inside: list[tuple[float, str, int]]) -> None:
        """From t_k to t_k+1, split at the valve switches that fall inside."""
        ta, t_next = self.times[k], self.times[k + 1]
        drive = self.index[self.coupling.drives[0]]
        for te, name, value in inside:
            if name in self.override:
                continue
            self.coupling.advance(ta, te - ta)
            self.scratch[drive], self.scratch[drive + 1] = self.motion.at(te), self.motion.rate(te, t_next)
            self.coupling.exchange(self.scratch.ctypes.data)
            self.switch(name, value, k + 1)
            ta = te
        self.coupling.advance(ta, t_next - ta)

    def frame(self, pd):
        """The recorded rows as a DataFrame: the floats, the valve commands, the valve states."""
        n = self.recorded
        frame = pd.DataFrame(self.real[:n], columns=list(self.index))
        for name in VALVES:
            frame[name] = self._commands(name, n)
        for j, name in enumerate(STRUT_STATES):
            frame[name] = self.states[:n, j].astype(int)
        return frame

    def _commands(self, name: str, n: int) -> np.ndarray:
        initial = self.initial[name]
        changes = [(row, value) for row, valve, value in self.switches if valve == name]
        rows = np.array([row for row, _ in changes], dtype=int)
        values = np.array([initial] + [value for _, value in changes], dtype=int)
        # The command of row k: the last switch at or before row k (the initial one before any).
        return values[np.searchsorted(rows, np.arange(n), side="right")]


def simulate(fmus: dict[str, Path], setup: RunSetup | Motion, t_end: float | None = None, h: float | None = None,
             t0: float | None = None, *, progress: bool = False, **fields) -> RunResult:
    """One co-simulation of ``setup`` (:class:`~cosim.harness.case.RunSetup`, from
    :func:`~cosim.harness.case.run_setup`) on the grid ``t0 + k h`` up to ``t_end``.

    ``fmus`` maps model identifiers to FMU files (``cosim.fmu.hosting.fmu_paths``); the setup's
    ``mode`` picks the coupling: in SDOF mode its motion is the road (actuator) displacement under
    the rig, in rig mode the strut extension ``x`` itself. Its ``commands`` give recorded valve
    signals; its ``controller`` overrides the valves it commands; its ``parameters`` go to the FMU
    that has each (``strut.NAME``/``rig.NAME`` where both do), in layers; ``preset`` only names
    the charge for the record.

    A quick run may give the setup's fields instead: ``simulate(fmus, motion, t_end, h, t0,
    mode=..., commands=..., controller=..., parameters=..., preset=..., description=...)``.
    """
    import pandas as pd  # noqa: PLC0415 - heavy: the results frame only

    setup = _as_setup(setup, t_end, h, t0, fields)
    times = _grid(setup.t0, setup.t_end, setup.h)
    coupling = coupling_for(setup.mode, fmus, setup.interface, setup.rtol)
    _check_controller(setup.controller, coupling.measured)
    schedules, controller = _commands_setup(setup.commands, setup.controller, setup.t0)
    at_point, inside = _events(schedules, setup.t0, setup.h, len(times) - 1)
    d_grid, v_grid = setup.motion.on_grid(times)
    if controller is not None:
        controller.reset(setup.t0, setup.h)
    info = _run_info(setup, coupling, times, schedules, inside, controller)
    started = wallclock.perf_counter()
    with interrupt.deferred(), Progress(len(times) - 1, progress, setup.description or coupling.mode.value,
                                        every=_PROGRESS_EVERY) as bar, coupling:
        loop = _Loop(coupling, setup.motion, times, d_grid, v_grid, schedules, controller)
        failure = _start(coupling, loop, setup.parameters, info)
        if failure is None:
            failure = _run_loop(loop, at_point, inside, bar)
    wall = wallclock.perf_counter() - started
    frame = loop.frame(pd)
    simulated = float(frame["time"].iloc[-1] - setup.t0) if len(frame) else 0.0
    info.wall_time_s, info.speed_sim_s_per_s = wall, simulated / wall if wall > 0 else math.nan
    _count_model_exchange(coupling, info)
    for message in info.warnings:
        warnings.warn(EquilibriumWarning(message), stacklevel=2)
    return RunResult(frame, info, failure)


def _count_model_exchange(coupling: Coupling, info: RunInfo) -> None:
    """The events and right-hand-side evaluations of the roles that ran Model Exchange."""
    for instance in coupling.instances.values():
        if instance.interface == "me":
            info.me_events += instance.events
            info.me_evaluations += instance.solver.evaluations if instance.solver is not None else 0


def _as_setup(setup: RunSetup | Motion, t_end: float | None, h: float | None, t0: float | None,
              fields: dict) -> RunSetup:
    """The setup of a call to :func:`simulate`: the one given, or one made of a quick run's fields."""
    if isinstance(setup, RunSetup):
        if t_end is not None or h is not None or t0 is not None or fields:
            raise TypeError("simulate(fmus, setup): the setup holds t_end, h, t0 and the rest; give them to "
                            "run_setup or RunSetup.but instead")
        return setup
    return RunSetup(motion=setup, t_end=t_end, h=DEFAULT_H if h is None else h, t0=0.0 if t0 is None else t0,
                    **fields)


def _run_info(setup: RunSetup, coupling: Coupling, times: np.ndarray, schedules: dict[str, CommandSchedule],
              inside: dict, controller: Controller | None) -> RunInfo:
    return RunInfo(mode=coupling.mode.value, t0=setup.t0, t_end=float(times[-1]), h=setup.h, steps=len(times) - 1,
                   description=setup.description, split_steps=sum(len(e) for e in inside.values()),
                   motion=setup.motion.describe(), preset=setup.preset, harness=harness_versions(),
                   commands={name: {"initial": c.initial, "switches": len(c.times)} for name, c in schedules.items()},
                   controller=controller.describe() if controller is not None else None,
                   interfaces=coupling.interfaces,
                   rtol=setup.rtol if "me" in coupling.interfaces.values() else None)


def _start(coupling: Coupling, loop: _Loop, parameters: tuple[dict, ...], info: RunInfo) -> Failure | None:
    """Route the parameters, initialise the FMUs, record what they hold; the failure if one refused."""
    routed = coupling.route(parameters or {})
    # The valves start in the state first commanded, not switching through their delay at t0.
    routed.strut = {**{f"{name}_start": loop.initial[name] for name in VALVES}, **routed.strut}
    info.parameters_set = routed.as_dict()
    info.fmus = {role: fmu_provenance(instance) for role, instance in coupling.instances.items()}
    t0 = loop.times[0]
    try:
        coupling.initialise(t0, float(loop.real[0, loop.index[coupling.drives[0]]]),
                            float(loop.real[0, loop.index[coupling.drives[1]]]), routed)
        info.parameters = coupling.parameters_used()
        info.static_forces, info.warnings = coupling.start_check(info.parameters)
        for name in VALVES:
            coupling.set_command(name, loop.cmd[name])
    except FmuError as exc:
        return Failure.from_fmu_error(t0, exc)
    return None


def _run_loop(loop: _Loop, at_point: dict, inside: dict, bar: Progress) -> Failure | None:
    """Every communication point; the failure that ended the run early, if one did."""
    times, n = loop.times, len(loop.times) - 1
    flag = interrupt.FLAG
    point, step, no_events = loop.point, loop.step, ()
    k = 0
    try:
        for k in range(n + 1):
            point(k, at_point.get(k, no_events))
            if k == n:
                break
            if flag.requested:
                return Failure.user_interrupt(times[k])
            step(k, inside.get(k, no_events))
            bar.update(k)
    except FmuError as exc:
        return Failure.from_fmu_error(times[k], exc)
    return None
