"""Run a system of FMUs from its ``.ssp``: the wiring read from the SSD, not coded.

:func:`run_system` is a generic fixed-step master over the SSD's components and connections, the
scheme libcosim's ``FixedStepAlgorithm`` uses (Jacobi): on the grid ``t_k = t0 + k h`` every FMU
steps from the same inputs, then every connection carries the outputs at ``t_{k+1}`` to the inputs.
Inputs no connection feeds are driven (:class:`Drive`): the road under each wheel, the steer angle.
:func:`run_system_libcosim` runs the same file in libcosim (``CosimExecution.from_ssp_file``), the
drive through its override manipulator, as a second, independent master.
"""

from __future__ import annotations

import re
import tempfile
import time as clock
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim.common.files import atomic_path
from cosim.fmu.hosting import FmuInstance
from cosim.fmu.libcosim import LibcosimError
from cosim.fmu.ports import Port, Stepper
from cosim.fmu.ssp import LoadedSystem, read_ssp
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
    wall_time: float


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


class _Member:
    """One component in the harness's master: its instance, ports and where its inputs come from."""

    def __init__(self, loaded: LoadedSystem, name: str, unzip: Path):
        self.name = name
        self.fmu = FmuInstance(loaded.fmus[name], name, unzip_dir=unzip / name)
        variables = loaded.variables[name]
        self.outputs = {kind: [v for v, var in variables.items() if var.causality == "output" and var.type == kind]
                        for kind in ("Real", "Integer")}
        self.out_ports = {kind: Port(self.fmu, names, kind) for kind, names in self.outputs.items() if names}
        self.sources = {kind: [] for kind in ("Real", "Integer")}  # (input, source member, kind, index)
        self.stepper = None

    def wire(self, connections, members: dict) -> None:
        for c in connections:
            if c.end[0] == self.name:
                source = members[c.start[0]]
                kind = self.fmu.variables[c.end[1]].type
                self.sources[kind].append((c.end[1], source, kind, source.outputs[kind].index(c.start[1])))
        self.in_ports = {kind: Port(self.fmu, [s[0] for s in sources], kind)
                         for kind, sources in self.sources.items() if sources}

    def read(self) -> None:
        self.values = {kind: port.get() for kind, port in self.out_ports.items()}

    def transfer(self) -> None:
        for kind, port in self.in_ports.items():
            port.set(*(source.values[k][i] for _, source, k, i in self.sources[kind]))


def _initialise(members: dict, loaded: LoadedSystem, drive: Drive, t0: float) -> list:
    """Parameters (.ssv, then the drive's), the driven inputs at t0, initialisation. Returns per
    component with driven inputs a port over them and their (signal, element) sources."""
    driven = []
    for name, member in members.items():
        values = dict(loaded.system.component(name).parameters)
        values.update({k.split(".", 1)[1]: v for k, v in drive.parameters.items() if k.split(".", 1)[0] == name})
        inputs = [v for v in loaded.driven_inputs()[name] if drive.source(v) is not None]
        values.update({v: drive.value(v, t0) for v in inputs})
        member.fmu.initialize(t0, **values)
        if inputs:
            driven.append((Port(member.fmu, inputs), [drive.source(v) for v in inputs]))
    return driven


def _drive_at(driven: list, t: float) -> None:
    samples: dict = {}  # each signal evaluated once per step
    for port, sources in driven:
        values = []
        for signal, i in sources:
            if id(signal) not in samples:
                samples[id(signal)] = signal(t)
            values.append(samples[id(signal)][i])
        port.set(*values)


def run_system(path: Path, drive: Drive, t_end: float | None = None, h: float | None = None) -> SystemRun:
    """Run an ``.ssp`` in the harness's master; every output of every component at each t_k."""
    with tempfile.TemporaryDirectory(prefix="ssp_") as tmp:
        loaded = read_ssp(path, Path(tmp) / "ssp")
        h = h or loaded.system.step_size
        n = int(round((t_end if t_end is not None else loaded.system.stop_time) / h))
        members = {c.name: _Member(loaded, c.name, Path(tmp) / "fmu") for c in loaded.system.components}
        try:
            return _loop(loaded, members, drive, n, h)
        finally:
            for member in members.values():
                member.fmu.free()


def _loop(loaded: LoadedSystem, members: dict, drive: Drive, n: int, h: float) -> SystemRun:
    for member in members.values():
        member.wire(loaded.system.connections, members)
    driven = _initialise(members, loaded, drive, 0.0)
    steppers = [Stepper(m.fmu) for m in members.values()]
    rows = []
    started = clock.perf_counter()
    for member in members.values():
        member.read()
    for k in range(n + 1):
        t = k * h
        _drive_at(driven, t)
        for member in members.values():
            member.transfer()
        rows.append([v for member in members.values() for kind in ("Real", "Integer")
                     for v in member.values.get(kind, ())])
        if k == n:
            break
        for step in steppers:
            step(t, h)
        for member in members.values():
            member.read()
    names = [f"{m.name}.{v}" for m in members.values() for kind in ("Real", "Integer") for v in m.outputs[kind]]
    table = np.array(rows, dtype=float)
    return SystemRun(h * np.arange(n + 1), dict(zip(names, table.T)), clock.perf_counter() - started)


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


def run_system_libcosim(path: Path, drive: Drive, t_end: float | None = None) -> SystemRun:
    """The ``.ssp`` in libcosim: the Real outputs of every component at each t_k (NaN at t0, before
    libcosim has initialised the FMUs in its first step)."""
    from libcosimpy.CosimManipulator import CosimManipulator  # noqa: PLC0415 - optional libcosimpy
    from libcosimpy.CosimObserver import CosimObserver  # noqa: PLC0415 - optional libcosimpy

    with tempfile.TemporaryDirectory(prefix="ssp_") as tmp:
        loaded = read_ssp(path, Path(tmp))
    h = loaded.system.step_size
    n = int(round((t_end if t_end is not None else loaded.system.stop_time) / h))
    execution, slaves, refs = _libcosim_execution(path, loaded, drive)
    manipulator, observer = CosimManipulator.create_override(), CosimObserver.create_last_value()
    execution.add_manipulator(manipulator)
    execution.add_observer(observer)
    driven = [(slaves[c], refs[c][v], v) for c, inputs in loaded.driven_inputs().items() for v in inputs
              if drive.value(v, 0.0) is not None]
    outputs = {c: [v for v, var in variables.items() if var.causality == "output" and var.type == "Real"]
               for c, variables in loaded.variables.items()}
    table = np.full((n + 1, sum(len(v) for v in outputs.values())), np.nan)
    started = clock.perf_counter()
    for k in range(n + 1):
        t = k * h
        for slave, ref, name in driven:
            manipulator.slave_real_values(slave, [ref], [drive.value(name, t)])
        if k > 0:
            table[k] = [x for c, names in outputs.items()
                        for x in observer.last_real_values(slaves[c], [refs[c][v] for v in names])]
        if k == n:
            break
        if not execution.step():
            raise LibcosimError(f"{path}: libcosim step from t = {t:.6g} s failed")
    names = [f"{c}.{v}" for c, vs in outputs.items() for v in vs]
    return SystemRun(h * np.arange(n + 1), dict(zip(names, table.T)), clock.perf_counter() - started)


def run_system_case(path: Path, protocol: str, out: Path, t_end: float | None = None, libcosim: bool = False) -> Path:
    """``strut-cosim run --system FILE.ssp --protocol NAME``: the run's channels as ``<out>/<system>_<protocol>.csv``
    (written under a temporary name and renamed)."""
    with tempfile.TemporaryDirectory(prefix="ssp_") as tmp:
        loaded = read_ssp(path, Path(tmp))
        drive, duration = protocol_drive(loaded, protocol)
    t_end = duration if t_end is None else t_end
    run = (run_system_libcosim if libcosim else run_system)(path, drive, t_end)
    target = Path(out) / f"{loaded.system.name}_{protocol}{'_libcosim' if libcosim else ''}.csv"
    names = ["time", *run.channels]
    with atomic_path(target) as partial:
        np.savetxt(partial, np.column_stack([run.time, *run.channels.values()]), delimiter=",",
                   header=",".join(names), comments="", fmt="%.17g")
    return target
