"""The harness's co-simulation master: a fixed-step loop over the strut FMU, alone or on the rig.

- Exact grid: communication points ``t_k = t0 + k h`` (never ``t += h``); every row of the
  results belongs to one ``t_k``.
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
  with the FMU's own message (:class:`RunResult`); nothing computed is lost.

Coupling in SDOF mode (Gauss-Seidel, as ``cosim.fmu.hosting.run_sdof``): road into the rig; the rig's
``x``, ``v`` (states, no feedthrough) into the strut; the strut's ``F`` into the rig; both step.
"""

from __future__ import annotations

import math
import time as wallclock
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np
from fmpy.fmi1 import FMICallException

from cosim.harness.controllers import MEASURED, Command, Controller, Estimator, Measurement, Passive
from cosim.fmu.hosting import FmuError, FmuInstance
from cosim.inputs.signals import Signal
from cosim.harness.traces import Trace, sha256_of, write_trace

VALVES = ("spring_cmd", "damper_cmd")
STRUT_REAL_OUTPUTS = ("F", "F_gas", "F_damper", "F_friction", "F_stop", "p1", "p2", "T1", "T2", "V1", "V2",
                      "Q1", "Q2", "p_junction")
STATES = ("spring_state", "damper_state")
RIG_OUTPUTS = ("z_body", "v_body", "a_body")
_EVENT_TOLERANCE = 1e-9  # of h: an event this close to a grid point happens at the grid point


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


@dataclass
class RunResult:
    """Results of one run: the rows up to the end (or up to the failure), and what made them."""

    frame: object  # pandas.DataFrame
    metadata: dict
    failure: dict | None = None

    @property
    def ok(self) -> bool:
        return self.failure is None

    def write(self, path: Path | str) -> Path:
        """Results as CSV or Parquet (by suffix) with a JSON sidecar of inputs, parameters, FMUs."""
        meta = self.metadata
        sidecar = {"provenance": {"kind": "simulated", "by": meta["harness"]},
                   "rig": {"mode": meta["mode"]}, "parameters": meta["strut_parameters"],
                   "description": meta.get("description", ""), "run": {**meta, "failure": self.failure}}
        return write_trace(path, self.frame, sidecar)


def fmu_provenance(instance: FmuInstance) -> dict:
    md = instance.md
    return {"file": str(instance.path), "sha256": sha256_of(instance.path), "guid": md.guid,
            "generation_tool": md.generationTool, "fmi_version": md.fmiVersion}


def _harness_version() -> dict:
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
        raise ValueError(f"communication step h = {h!r} s must be > 0")
    if not t_end > t0:
        raise ValueError(f"t_end = {t_end!r} s must be after t0 = {t0!r} s")
    n = int(math.floor((t_end - t0) / h + _EVENT_TOLERANCE))
    if n < 1:
        raise ValueError(f"the run from {t0} s to {t_end} s is shorter than one step h = {h} s")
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


class _Progress:
    """A tqdm bar updated every few hundred steps (cheap enough for the inner loop)."""

    EVERY = 250

    def __init__(self, total: int, enabled: bool, label: str):
        self.bar = None
        if enabled:
            from tqdm import tqdm  # noqa: PLC0415

            self.bar = tqdm(total=total, unit="step", desc=label, mininterval=0.5, leave=False)

    def update(self, k: int) -> None:
        if self.bar is not None and k % self.EVERY == 0:
            self.bar.n = k
            self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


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
                    strut_parameters: dict, t0: float) -> tuple[dict[str, CommandSchedule], Controller | None, dict]:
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
    # The valves start in the state first commanded, not switching through their delay at t0.
    parameters = {f"{name}_start": schedules[name].initial for name in VALVES}
    parameters.update(strut_parameters)
    return schedules, controller, parameters


def simulate(strut_fmu: Path, motion: Motion, t_end: float, h: float = 1e-3, t0: float = 0.0,
             rig_fmu: Path | None = None, commands: dict[str, CommandSchedule] | None = None,
             controller: Controller | None = None, strut_parameters: dict | None = None,
             rig_parameters: dict | None = None, progress: bool = False, description: str = "") -> RunResult:
    """One co-simulation on the grid ``t0 + k h`` up to ``t_end``.

    With ``rig_fmu`` (SDOF mode) ``motion`` is the road (actuator) displacement under the rig;
    without it (rig mode) it is the strut extension ``x`` itself, as on the characterisation rig.
    ``commands`` gives recorded valve signals; a ``controller`` overrides the valves it commands.
    """
    import pandas as pd  # noqa: PLC0415

    times = _grid(t0, t_end, h)
    n = len(times) - 1
    sdof = rig_fmu is not None
    _check_controller(controller, frozenset({"a_body", "x", "p1", "p2"} if sdof else {"x", "p1", "p2"}))
    schedules, controller, parameters = _commands_setup(commands, controller, dict(strut_parameters or {}), t0)
    at_point, inside = _events(schedules, t0, h, n)
    d_grid, v_grid = motion.on_grid(times)

    columns = (("time", "z_road", "v_road", "z_body", "v_body", "a_body", "x", "v") if sdof else ("time", "x", "v"))
    columns += STRUT_REAL_OUTPUTS + VALVES + STATES
    rows: list[tuple] = []
    failure = None
    started = wallclock.perf_counter()
    estimator = Estimator(h) if controller is not None else None
    if controller is not None:
        controller.reset(t0, h)

    strut = rig = None
    bar = _Progress(n, progress, description or ("SDOF" if sdof else "rig"))
    try:
        strut = FmuInstance(strut_fmu, "strut")
        rig = FmuInstance(rig_fmu, "rig") if sdof else None
        _check_parameters(strut, parameters)
        if rig is not None:
            _check_parameters(rig, rig_parameters or {})
        try:
            # On the rig the body starts at rest at z = 0, so the strut starts at x = -z_road(t0).
            sign = -1.0 if sdof else 1.0
            strut.initialize(t0, x=sign * d_grid[0], v=sign * v_grid[0], **parameters)
            if rig is not None:
                rig.initialize(t0, z_road=d_grid[0], v_road=v_grid[0], **(rig_parameters or {}))
        except FmuError as exc:
            failure = _fmu_failure(t0, exc)
            raise _Stop from exc

        sf = strut.fmu
        vr_strut_xv = [strut.vr("x"), strut.vr("v")]
        vr_out = [strut.vr(name) for name in STRUT_REAL_OUTPUTS]
        vr_states = [strut.vr(name) for name in STATES]
        vr_cmd = {name: [strut.vr(name)] for name in VALVES}
        i_F, i_p1, i_p2 = (STRUT_REAL_OUTPUTS.index(name) for name in ("F", "p1", "p2"))
        cmd = {name: schedules[name].initial for name in VALVES}
        for name in VALVES:
            sf.setInteger(vr_cmd[name], [cmd[name]])
        if sdof:
            rf = rig.fmu
            vr_road = [rig.vr("z_road"), rig.vr("v_road")]
            vr_rig_xv = [rig.vr("x"), rig.vr("v")]
            vr_rig_motion = [rig.vr(name) for name in RIG_OUTPUTS]
            vr_F_strut = [rig.vr("F_strut")]

        def exchange(d: float, rate: float):
            """Inputs at one communication point; returns the strut outputs (and the rig's)."""
            if sdof:
                rf.setReal(vr_road, [d, rate])
                x, v = rf.getReal(vr_rig_xv)
            else:
                x, v = d, rate
            sf.setReal(vr_strut_xv, [x, v])
            out = sf.getReal(vr_out)
            if sdof:
                rf.setReal(vr_F_strut, [out[i_F]])
                return x, v, out, rf.getReal(vr_rig_motion)
            return x, v, out, None

        def switch(name: str, value: int) -> None:
            if cmd[name] != value:
                sf.setInteger(vr_cmd[name], [value])
                cmd[name] = value

        def advance(ta: float, dt: float) -> None:
            strut.do_step(ta, dt)
            if rig is not None:
                rig.do_step(ta, dt)

        override: dict[str, int] = {}  # valves the controller has taken over
        for k in range(n + 1):
            t = times[k]
            try:
                x, v, out, body = exchange(d_grid[k], v_grid[k])
                for name, value in at_point.get(k, ()):
                    if name not in override:
                        switch(name, value)
                if controller is not None:
                    a_body = body[2] if body is not None else math.nan
                    v_body_est, v_rel_est = estimator.update(a_body, x)
                    command: Command = controller.update(Measurement(
                        t, a_body, x, out[i_p1], out[i_p2], v_body_est, v_rel_est, cmd["spring_cmd"],
                        cmd["damper_cmd"]))
                    for name, value in (("spring_cmd", command.spring_cmd), ("damper_cmd", command.damper_cmd)):
                        if value is not None:
                            override[name] = value
                            switch(name, int(value))
                states = sf.getInteger(vr_states)
                if sdof:
                    rows.append((t, d_grid[k], v_grid[k], *body, x, v, *out, cmd["spring_cmd"],
                                 cmd["damper_cmd"], *states))
                else:
                    rows.append((t, x, v, *out, cmd["spring_cmd"], cmd["damper_cmd"], *states))
                if k == n:
                    break
                ta = t
                for te, name, value in inside.get(k, ()):
                    if name in override:
                        continue
                    advance(ta, te - ta)
                    exchange(motion.at(te), motion.rate(te, times[k + 1]))
                    switch(name, value)
                    ta = te
                advance(ta, times[k + 1] - ta)
            except FmuError as exc:
                failure = _fmu_failure(t, exc)
                break
            except FMICallException as exc:  # a raw get/set refused (the FMUs never do this, but a host must cope)
                messages = strut.messages + (rig.messages if rig is not None else [])
                failure = _failure(t, "strut or rig", "get/set", exc.status, messages, str(exc))
                break
            except KeyboardInterrupt:
                failure = _failure(t, "harness", "run", None, [], "interrupted by the user")
                break
            bar.update(k)
    except _Stop:
        pass
    finally:
        bar.close()
        provenance = {role: fmu_provenance(instance) for role, instance in (("strut", strut), ("rig", rig))
                      if instance is not None}
        for instance in (strut, rig):
            if instance is not None:
                try:
                    instance.free()
                except Exception:  # noqa: BLE001 - a failed FMU may refuse to terminate; the results stand
                    pass
    wall = wallclock.perf_counter() - started
    frame = pd.DataFrame(rows, columns=list(columns))
    for name in VALVES + STATES:
        frame[name] = frame[name].astype(int)
    simulated = float(frame["time"].iloc[-1] - t0) if len(frame) else 0.0
    meta = {"mode": "sdof" if sdof else "rig", "t0": t0, "t_end": float(times[-1]), "h": h, "steps": n,
            "split_steps": sum(len(e) for e in inside.values()),
            "motion": motion.describe(),
            "commands": {name: {"initial": c.initial, "switches": len(c.times)} for name, c in schedules.items()},
            "controller": controller.describe() if controller is not None else None,
            "strut_parameters": parameters, "rig_parameters": dict(rig_parameters or {}),
            "fmus": provenance, "harness": _harness_version(), "description": description,
            "wall_time_s": wall, "speed_sim_s_per_s": simulated / wall if wall > 0 else math.nan}
    return RunResult(frame, meta, failure)


def _check_parameters(instance: FmuInstance, values: dict) -> None:
    known = [name for name, var in instance.variables.items() if var.causality == "parameter"]
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ValueError(f"{instance.md.coSimulation.modelIdentifier} has no parameter(s) {unknown}; "
                         f"its parameters are {known}")


class _Stop(Exception):
    """Initialisation failed: skip the loop, keep the failure."""


def _fmu_failure(t: float, exc: FmuError) -> dict:
    return _failure(t, exc.instance, exc.call, exc.status, exc.messages, None if exc.messages else str(exc))


def _failure(t: float, instance: str, call: str, status: int | None, messages: list[str],
             message: str | None = None) -> dict:
    """What went wrong, for RunResult.failure: the last message is the FMU's own unless given."""
    return {"time": float(t), "instance": instance, "call": call,
            "status": FmuError.STATUS[status] if status is not None and 0 <= status < 6 else None,
            "message": message or (messages[-1] if messages else "no message logged"),
            "messages": list(messages[-10:])}


# -- convenience: from trace files ------------------------------------------------------------------
@dataclass
class TraceDrive:
    """What a trace file drives: the motion, the valve schedules, and its time span."""

    motion: Motion
    commands: dict[str, CommandSchedule] = field(default_factory=dict)
    t0: float = 0.0
    t_end: float = 0.0


def drive_from_trace(trace: Trace, mode: str) -> TraceDrive:
    """Motion and commands of a trace for ``mode`` "sdof" (``z_road``) or "rig" (``x``).

    In rig mode a trace with only ``z_road`` (the actuator's LVDT) drives ``x = -z_road``: the
    actuator pushes the strut's lower end up against the fixed frame, compressing it.
    """
    frame = trace.frame
    time = frame["time"].to_numpy()
    source = str(trace.path) if trace.path else "trace"
    if mode == "sdof":
        if "z_road" not in frame:
            raise ValueError(f"{source}: an SDOF run needs a 'z_road' column (actuator displacement)")
        motion = SampledMotion(time, frame["z_road"], frame["v_road"] if "v_road" in frame else None, source)
    elif mode == "rig":
        if "x" in frame:
            motion = SampledMotion(time, frame["x"], frame["v"] if "v" in frame else None, source)
        elif "z_road" in frame:
            motion = SampledMotion(time, -frame["z_road"].to_numpy(),
                                   -frame["v_road"].to_numpy() if "v_road" in frame else None, source)
        else:
            raise ValueError(f"{source}: a rig run needs an 'x' (strut) or 'z_road' (actuator) column")
    else:
        raise ValueError(f"mode = {mode!r} must be 'sdof' or 'rig'")
    commands = {name: CommandSchedule.from_samples(time, frame[name]) for name in VALVES if name in frame}
    return TraceDrive(motion, commands, float(time[0]), float(time[-1]))
