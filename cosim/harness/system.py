"""Run a system of FMUs from its ``.ssp``: the wiring read from the SSD, not coded.

:func:`run_system` is a generic fixed-step master over the SSD's components and connections, the
scheme libcosim's ``FixedStepAlgorithm`` uses (Jacobi): on the grid ``t_k = t0 + k h`` every FMU
steps from the same inputs, then every connection carries the outputs at ``t_{k+1}`` to the inputs.
Inputs no connection feeds are driven (:class:`Drive`): the road under each wheel, the steer angle.
A step is a fixed list of FMI calls on preallocated tables (:class:`_Tables`): per component one
set of its inputs per type, gathered from the outputs' row by index arrays, its doStep, and one get
of its outputs per type straight into the next row (``docs/ssp.md``, "Speed").
:func:`run_system_libcosim` runs the same file in libcosim (``CosimExecution.from_ssp_file``), the
drive through its override manipulator, as a second, independent master. The harness's master runs
a file of FMI 2.0 or of FMI 3.0 components (``build --system NAME --fmi 3``) alike; libcosim only
the FMI 2.0 one.
"""

from __future__ import annotations

import ctypes
import re
import tempfile
import time as clock
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim.common.files import atomic_path
from cosim.fmu.hosting import KINDS as FMI3_KINDS
from cosim.fmu.hosting import extract_fmu, open_instance
from cosim.fmu.libcosim import LibcosimError
from cosim.fmu.ports import Port, Steppers, TableCalls
from cosim.fmu.ssp import LoadedSystem, SspError, read_ssp
from cosim.inputs import protocols
from cosim.inputs.roads import four_wheel_roads
from cosim.inputs.signals import Signal

_ROAD = re.compile(r"^(z_road|v_road)(?:_(fl|fr|rl|rr))?$")


@dataclass
class Drive:
    """The signals of the unconnected inputs: a road per wheel ("" for a single wheel), the steer angle."""

    roads: dict[str, Signal]
    steer: Signal | None = None
    parameters: dict[str, object] = field(default_factory=dict)  # "component.name" -> value, over the .ssv

    def source(self, name: str) -> tuple[Signal, int] | None:
        """The signal and the element of it (0 displacement, 1 rate) that drive an input named ``name``."""
        match = _ROAD.match(name)
        if match:
            road = self.roads.get(match.group(2) or "")
            return None if road is None else (road, 0 if match.group(1) == "z_road" else 1)
        if name == "steer" and self.steer is not None:
            return self.steer, 0
        return None

    def value(self, name: str, t: float) -> float | None:
        """The drive's value of an input named ``name`` at t; None if the drive has none."""
        source = self.source(name)
        return None if source is None else source[0](t)[source[1]]


@dataclass
class SystemRun:
    time: np.ndarray
    channels: dict[str, np.ndarray]  # "component.output" -> values at t_k
    wall_time: float  # s, of the stepping (after initialisation)
    cpu_time: float = float("nan")  # s of this process's CPU, of the same


def _motion_signal(motion) -> Signal:
    signal = getattr(motion, "signal", None)
    if signal is not None:
        return signal
    return lambda t: (motion.at(t), motion.rate(t, t + 1e-3), 0.0)


def protocol_drive(loaded: LoadedSystem, name: str) -> tuple[Drive, float]:
    """The drive of a named protocol for this system, and its duration. A vehicle (inputs per corner)
    gets a left and a right track, the rear wheels ``wheelbase / speed`` later: for a random road
    (``belgian-N``) the protocol's road on the left and another realisation on the right, at the
    vehicle speed set to the road's; for any other protocol its signal on both tracks."""
    made = protocols.protocol(name)
    left = _motion_signal(made.motion)
    corners = [c for c, inputs in loaded.driven_inputs().items() if any(v.endswith("_fl") for v in inputs)]
    if not corners:
        return Drive({"": left}), made.t_end
    vehicle = corners[0]
    parameters = {}
    speed_kmh = re.match(r"^belgian-(\d+)$", name)
    right = left
    if speed_kmh:
        right = protocols.belgian(float(speed_kmh.group(1)), seed=1).motion.signal
        parameters[f"{vehicle}.speed"] = float(speed_kmh.group(1)) / 3.6
    value = lambda p: parameters.get(f"{vehicle}.{p}", loaded.system.component(vehicle).parameters.get(
        p, float(loaded.variables[vehicle][p].start)))
    return Drive(four_wheel_roads(left, right, value("wheelbase"), value("speed")), parameters=parameters), made.t_end


KINDS = ("Real", "Integer")
_DTYPE = {"Real": np.float64, "Integer": np.intc}  # fmi2Real/fmi3Float64, fmi2Integer/fmi3Int32 (a C int)


class _Member:
    """One component in the harness's master: its instance, its outputs and where its inputs come from."""

    def __init__(self, loaded: LoadedSystem, name: str, extracted: Path):
        self.name = name
        # FMI 2.0 or 3.0, as the file says; a step's calls take one version (cosim.fmu.ports).
        self.fmu = open_instance(loaded.fmus[name], name, extracted=extracted,
                                 model_description=loaded.descriptions.get(name))
        variables = loaded.variables[name]
        self.outputs = {kind: [v for v, var in variables.items()
                               if var.causality == "output" and FMI3_KINDS.get(var.type, var.type) == kind]
                        for kind in KINDS}
        self.sources: dict[str, list] = {kind: [] for kind in KINDS}  # (input, (component, output))
        self.driven: list = []  # (input, (signal, element)) from the drive

    def wire(self, connections) -> None:
        for c in connections:
            if c.end[0] == self.name:
                self.sources[self.fmu.kinds[c.end[1]]].append((c.end[1], c.start))


def _initialise(members: dict, loaded: LoadedSystem, drive: Drive, t0: float) -> None:
    """Parameters (.ssv, then the drive's), the driven inputs at t0, initialisation; each member's
    driven inputs and their (signal, element) sources."""
    for name, member in members.items():
        values = dict(loaded.system.component(name).parameters)
        values.update({k.split(".", 1)[1]: v for k, v in drive.parameters.items() if k.split(".", 1)[0] == name})
        inputs = [v for v in loaded.driven_inputs()[name] if drive.source(v) is not None]
        values.update({v: drive.value(v, t0) for v in inputs})
        member.fmu.initialize(t0, **values)
        member.driven = [(v, drive.source(v)) for v in inputs]


def _samples(signal: Signal, n: int, h: float) -> np.ndarray:
    """A signal at t_k = k h, k = 0 .. n: at all at once if it can be (``at_times``, bit for bit the
    numbers of a call at each), else called at each."""
    at_times = getattr(signal, "at_times", None)
    if at_times is not None:
        return np.asarray(at_times(h * np.arange(n + 1)), dtype=float)
    return np.array([signal(k * h) for k in range(n + 1)], dtype=float)


def _drive_samples(members: list[_Member], n: int, h: float) -> np.ndarray:
    """Every driven input at each t_k (a row per t_k, the members' columns side by side), each
    signal evaluated once per t_k."""
    signals = {id(signal): signal for m in members for _, (signal, _) in m.driven}
    samples = {key: _samples(signal, n, h) for key, signal in signals.items()}
    columns = [samples[id(signal)][:, i] for m in members for _, (signal, i) in m.driven]
    return np.column_stack(columns) if columns else np.zeros((n + 1, 0))


class _Tables:
    """The run's memory. Per type a table with a row per t_k: every output of every member (the
    members' columns side by side), the Real one followed by the drive's values. Per type the
    inputs of one step (:func:`_sources`), the members' side by side, gathered from a row of its
    table by ``index`` into ``into``."""

    def __init__(self, members: list[_Member], n: int, h: float):
        self.columns = {}  # (component, output or driven input) -> its column in the table of its type
        width = dict.fromkeys(KINDS, 0)
        for m in members:
            for kind in KINDS:
                for v in m.outputs[kind]:
                    self.columns[m.name, v], width[kind] = width[kind], width[kind] + 1
        outputs = width["Real"]
        for m in members:  # the drive's columns, after the outputs, in the order of _drive_samples
            for v, _ in m.driven:
                self.columns[m.name, v], width["Real"] = width["Real"], width["Real"] + 1
        self.out = {kind: np.zeros((n + 1, width[kind]), _DTYPE[kind]) for kind in KINDS}
        self.out["Real"][:, outputs:] = _drive_samples(members, n, h)
        sources = {kind: [self.columns[s] for m in members for _, s in _sources(m, kind)] for kind in KINDS}
        self.index = {kind: np.array(sources[kind], dtype=np.intp) for kind in KINDS}
        self.into = {kind: np.zeros(len(sources[kind]), _DTYPE[kind]) for kind in KINDS}

    def channels(self, members: list[_Member]) -> dict[str, np.ndarray]:
        """Every output as floats, by ``component.output``, members in order and Real before Integer."""
        tables = {kind: table.astype(float, copy=False) for kind, table in self.out.items()}
        return {f"{m.name}.{v}": tables[kind][:, self.columns[m.name, v]]
                for m in members for kind in KINDS for v in m.outputs[kind]}


def _sources(m: _Member, kind: str) -> list[tuple[str, tuple[str, str]]]:
    """A member's inputs of a type and the columns they come from: the connected ones (from the
    source's output), then for Real the driven ones (from the drive's column, ``(member, input)``)."""
    driven = [(v, (m.name, v)) for v, _ in m.driven] if kind == "Real" else []
    return m.sources[kind] + driven


def _at(array: np.ndarray, element: int) -> int:
    """The address of an element of a C-contiguous array (a row's first element for 2-D)."""
    return array.ctypes.data + element * array.itemsize


def _calls(members: list[_Member], tables: _Tables) -> tuple[TableCalls, TableCalls, TableCalls]:
    """The calls of a step: per member one set of its Real inputs, one of its Integer inputs (made
    when they change) from the gathered inputs, and after the step one get per type of its outputs,
    into row k + 1 for step k."""
    sets = {kind: [] for kind in KINDS}
    gets = []
    at = dict.fromkeys(KINDS, 0)
    for m in members:
        for kind in KINDS:
            inputs = [v for v, _ in _sources(m, kind)]
            if inputs:
                sets[kind].append((Port(m.fmu, inputs, kind), "set", _at(tables.into[kind], at[kind]), 0))
                at[kind] += len(inputs)
            if m.outputs[kind]:
                table = tables.out[kind]
                first = tables.columns[m.name, m.outputs[kind][0]]
                gets.append((Port(m.fmu, m.outputs[kind], kind), "get", _at(table, first), table.strides[0]))
    return TableCalls(sets["Real"]), TableCalls(sets["Integer"]), TableCalls(gets)


def _steps(tables: _Tables, calls: tuple, steppers: Steppers, n: int, h: float) -> None:
    """The outputs at t0 into row 0, then per step k: the inputs from row k, every FMU from t_k, the
    outputs at t_k+1 into row k + 1. The Integer inputs (valve commands) are gathered and set when
    a column they come from changed (``changed``), and at the first step."""
    real_sets, integer_sets, gets = calls
    real, integer = tables.out["Real"], tables.out["Integer"]
    real_index, integer_index = tables.index["Real"], tables.index["Integer"]
    real_in, integer_in = tables.into["Real"], tables.into["Integer"]
    changed = _Changes(integer, integer_index)
    gets(0)
    for k in range(n):
        real[k].take(real_index, out=real_in)
        real_sets(0)
        if changed(k):
            integer[k].take(integer_index, out=integer_in)
            integer_sets(0)
        steppers(k * h, h)
        gets(k + 1)


class _Changes:
    """Whether the columns of ``index`` in row k of a table differ from the row they were last set
    from (true at the first call). The bytes of the span from the first to the last of them are
    compared: a superset of the columns, so a change is never missed."""

    def __init__(self, table: np.ndarray, index: np.ndarray):
        self.any = index.size > 0
        first, last = (int(index.min()), int(index.max())) if self.any else (0, -1)
        self.base, self.stride = _at(table, first), table.strides[0]
        self.size = (last - first + 1) * table.itemsize
        self.held = b""

    def __call__(self, k: int) -> bool:
        if not self.any:
            return False
        now = ctypes.string_at(self.base + k * self.stride, self.size)
        if now == self.held:
            return False
        self.held = now
        return True


def _one_fmi_version(path: Path, loaded: LoadedSystem) -> None:
    """The master binds one FMI version's calls per step (cosim.fmu.ports): a file whose components
    mix FMI 2.0 and 3.0 is refused, the components of each named."""
    by_version: dict[str, list[str]] = {}
    for name, md in loaded.descriptions.items():
        by_version.setdefault(md.fmiVersion, []).append(name)
    if len(by_version) > 1:
        said = "; ".join(f"FMI {version}: {', '.join(names)}" for version, names in sorted(by_version.items()))
        raise SspError(path, "<ssd:Elements>", f"components of more than one FMI version ({said}): the harness's "
                       f"master steps the components of a file through one version; build the system with one "
                       f"(strut-cosim build --system NAME --fmi 2|3)")


def run_system(path: Path, drive: Drive, t_end: float | None = None, h: float | None = None) -> SystemRun:
    """Run an ``.ssp`` in the harness's master; every output of every component at each t_k."""
    with tempfile.TemporaryDirectory(prefix="ssp_") as tmp:
        loaded = read_ssp(path, Path(tmp) / "ssp")
        _one_fmi_version(path, loaded)
        h = h or loaded.system.step_size
        n = int(round((t_end if t_end is not None else loaded.system.stop_time) / h))
        # Each FMU file extracted once: the four struts of a vehicle share one folder (and library).
        folders = {fmu: extract_fmu(fmu, Path(tmp) / "fmu" / fmu.stem) for fmu in dict.fromkeys(loaded.fmus.values())}
        members = {c.name: _Member(loaded, c.name, folders[loaded.fmus[c.name]]) for c in loaded.system.components}
        try:
            return _loop(loaded, members, drive, n, h)
        finally:
            for member in members.values():
                member.fmu.free()


def _loop(loaded: LoadedSystem, members: dict, drive: Drive, n: int, h: float) -> SystemRun:
    for member in members.values():
        member.wire(loaded.system.connections)
    _initialise(members, loaded, drive, 0.0)
    order = list(members.values())
    started, cpu = clock.perf_counter(), clock.process_time()
    tables = _Tables(order, n, h)
    _steps(tables, _calls(order, tables), Steppers([m.fmu for m in order]), n, h)
    return SystemRun(h * np.arange(n + 1), tables.channels(order), clock.perf_counter() - started,
                     clock.process_time() - cpu)


# -- the same file in libcosim --------------------------------------------------------------------------
def _libcosim_execution(path: Path, loaded: LoadedSystem, drive: Drive):
    """libcosim's execution of the file as it is, the drive's parameters as initial values."""
    # libcosimpy is optional (the test extra): imported only when a libcosim run is asked for.
    from libcosimpy.CosimExecution import CosimExecution  # noqa: PLC0415
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: PLC0415

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(Path(path).resolve()))
    if execution is None:
        raise LibcosimError(f"libcosim could not load {path}")
    slaves = {info.name.decode(): info.index for info in execution.slave_infos()}
    refs = {name: {v.name.decode(): v.reference for v in execution.slave_variables(index)}
            for name, index in slaves.items()}
    for key, value in drive.parameters.items():
        component, name = key.split(".", 1)
        kind = loaded.variables[component][name].type
        setter = execution.real_initial_value if kind == "Real" else execution.integer_initial_value
        setter(slaves[component], refs[component][name], value)
    return execution, slaves, refs


def _libcosim_drive(loaded: LoadedSystem, drive: Drive, slaves: dict, refs: dict, n: int, h: float) -> list:
    """Per slave with driven inputs: its index, their references and their values at each t_k (a row
    per t_k), for one override call per slave and step."""
    driven = []
    for c, inputs in loaded.driven_inputs().items():
        sources = [(v, drive.source(v)) for v in inputs if drive.source(v) is not None]
        if sources:
            samples = {id(signal): _samples(signal, n, h) for _, (signal, _) in sources}
            values = np.column_stack([samples[id(signal)][:, i] for _, (signal, i) in sources])
            driven.append((slaves[c], [refs[c][v] for v, _ in sources], values))
    return driven


def _libcosim_versions(path: Path, loaded: LoadedSystem) -> None:
    """A file with FMI 3.0 components is refused by name before libcosim sees it: libcosim (as
    libcosimpy 0.0.6 ships it) loads FMI 1.0 and 2.0 FMUs only, and says no more than that it
    could not create the execution. The harness's master (:func:`run_system`) runs such a file."""
    fmi3 = [name for name, md in loaded.descriptions.items() if md.fmiVersion.startswith("3.")]
    if fmi3:
        raise LibcosimError(f"{path}: components {', '.join(fmi3)} are FMI 3.0 FMUs, and libcosim loads FMI 1.0 and "
                            f"2.0 only: run the file in the harness's master (strut-cosim run --system), or build "
                            f"the system with FMI 2.0 FMUs (strut-cosim build --system NAME --fmi 2)")


def run_system_libcosim(path: Path, drive: Drive, t_end: float | None = None) -> SystemRun:
    """The ``.ssp`` in libcosim: the Real outputs of every component at each t_k (NaN at t0, before
    libcosim has initialised the FMUs in its first step)."""
    from libcosimpy.CosimManipulator import CosimManipulator  # noqa: PLC0415 - optional libcosimpy
    from libcosimpy.CosimObserver import CosimObserver  # noqa: PLC0415 - optional libcosimpy

    with tempfile.TemporaryDirectory(prefix="ssp_") as tmp:
        loaded = read_ssp(path, Path(tmp))
    _libcosim_versions(path, loaded)
    h = loaded.system.step_size
    n = int(round((t_end if t_end is not None else loaded.system.stop_time) / h))
    execution, slaves, refs = _libcosim_execution(path, loaded, drive)
    manipulator, observer = CosimManipulator.create_override(), CosimObserver.create_last_value()
    execution.add_manipulator(manipulator)
    execution.add_observer(observer)
    driven = _libcosim_drive(loaded, drive, slaves, refs, n, h)
    outputs = {c: [v for v, var in variables.items() if var.causality == "output" and var.type == "Real"]
               for c, variables in loaded.variables.items()}
    table = np.full((n + 1, sum(len(v) for v in outputs.values())), np.nan)
    started, cpu = clock.perf_counter(), clock.process_time()
    for k in range(n + 1):
        t = k * h
        for slave, references, values in driven:
            manipulator.slave_real_values(slave, references, values[k].tolist())
        if k > 0:
            table[k] = [x for c, names in outputs.items()
                        for x in observer.last_real_values(slaves[c], [refs[c][v] for v in names])]
        if k == n:
            break
        if not execution.step():
            raise LibcosimError(f"{path}: libcosim step from t = {t:.6g} s failed")
    names = [f"{c}.{v}" for c, vs in outputs.items() for v in vs]
    return SystemRun(h * np.arange(n + 1), dict(zip(names, table.T)), clock.perf_counter() - started,
                     clock.process_time() - cpu)


def run_system_case(path: Path, protocol: str, out: Path, t_end: float | None = None, libcosim: bool = False) -> Path:
    """``strut-cosim run --system FILE.ssp --protocol NAME``: the run's channels as ``<out>/<system>_<protocol>.csv``
    (``<system>-fmi3_<protocol>.csv`` for a file of FMI 3.0 components, so that it does not overwrite
    the FMI 2.0 file's run; written under a temporary name and renamed)."""
    with tempfile.TemporaryDirectory(prefix="ssp_") as tmp:
        loaded = read_ssp(path, Path(tmp))
        drive, duration = protocol_drive(loaded, protocol)
    t_end = duration if t_end is None else t_end
    run = (run_system_libcosim if libcosim else run_system)(path, drive, t_end)
    fmi3 = "-fmi3" if any(md.fmiVersion.startswith("3.") for md in loaded.descriptions.values()) else ""
    target = Path(out) / f"{loaded.system.name}{fmi3}_{protocol}{'_libcosim' if libcosim else ''}.csv"
    names = ["time", *run.channels]
    with atomic_path(target) as partial:
        np.savetxt(partial, np.column_stack([run.time, *run.channels.values()]), delimiter=",",
                   header=",".join(names), comments="", fmt="%.17g")
    return target
