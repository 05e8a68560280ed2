"""Load and drive the built FMUs with fmpy: a named-variable wrapper and the bare coupled loop.

:class:`FmuInstance` wraps ``fmpy.fmi2.FMU2Slave`` with access by variable name, the FMU's log
kept in a list, and FMI failures turned into :class:`FmuError` with the FMU's own message.
:func:`run_sdof` is the plain strut-rig loop on the exact grid ``t_k = t0 + k h``: the reference
the harness's master is measured against, and what the FMU benchmark times.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path
from typing import Callable

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)

from strut_fmi import registry
from strut_fmi.registry import INITIALISATION_FAILED

from cosim.fmu.build import DEFAULT_OUT, FLAVOURS, build_all
from cosim.fmu.native_build import build_native_all, c_compiler
from cosim.inputs.signals import Signal

# The model identifiers of the FMUs (strut_fmi/registry.py): the keys of fmu_paths.
STRUT = registry.STRUT.model_identifier
RIG = registry.RIG.model_identifier
QUARTER_CAR = registry.QUARTER_CAR.model_identifier


class FmuError(RuntimeError):
    """An FMI call failed; ``messages`` holds what the FMU logged."""

    STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")

    def __init__(self, instance: str, call: str, t: float | None, messages: list[str], status: int | None = None,
                 fmi: int = 2):
        """``fmi``: the FMI version of the call, which names the status (``fmi2Discard``, ``fmi3Error``)."""
        self.instance, self.call, self.t, self.messages, self.status = instance, call, t, messages, status
        when = f" at t = {t:.6g} s" if t is not None else ""
        label = f" with fmi{fmi}{self.STATUS[status].capitalize()}" if status is not None and 0 <= status < 6 else ""
        detail = messages[-1] if messages else "no message logged"
        super().__init__(f"{instance}: {call} failed{label}{when}: {detail}")


def fmu_folder(folder: Path = DEFAULT_OUT, flavour: str = "native", fmi: int = 2) -> Path:
    """The one place that names where a flavour's FMUs of an FMI version are: ``<folder>/<flavour>/``
    for FMI 2.0, ``<folder>/<flavour>-fmi3/`` for FMI 3.0 (native only: pythonfmu writes FMI 2.0)."""
    if flavour not in FLAVOURS:
        raise ValueError(f"flavour {flavour!r} not in {FLAVOURS}")
    if fmi not in (2, 3) or isinstance(fmi, bool):
        raise ValueError(f"fmi = {fmi!r}: choose FMI version 2 or 3")
    if fmi == 3 and flavour != "native":
        raise ValueError(f"the {flavour} flavour is FMI 2.0 only (pythonfmu writes no FMI 3.0): use the native one")
    return Path(folder) / (flavour if fmi == 2 else f"{flavour}-fmi3")


def fmu_paths(folder: Path = DEFAULT_OUT, flavour: str = "native", fmi: int = 2) -> dict[str, Path]:
    """Where the FMUs of a flavour and FMI version are (:func:`fmu_folder`), for each FMU of the registry."""
    where = fmu_folder(folder, flavour, fmi)
    return {spec.model_identifier: where / f"{spec.model_identifier}.fmu" for spec in registry.FMUS}


def resolve_flavour(option: str | None = None) -> str:
    """The flavour a ``--flavour`` option asks for (None: the default, native). The native
    flavour without a C compiler to build it falls back to the Python one, saying so on stderr;
    :func:`ensure_built` does the same for FMUs that are already built, which need no compiler."""
    flavour = option or "native"
    if flavour not in FLAVOURS:
        raise ValueError(f"--flavour {flavour!r}: choose one of {', '.join(FLAVOURS)}")
    if flavour == "native" and c_compiler() is None:
        print("note: no C compiler found (cc or $CC): using the python flavour of the FMUs instead of the native one",
              file=sys.stderr)
        return "python"
    return flavour


def ensure_built(folder: Path = DEFAULT_OUT, flavour: str = "native", fmi: int = 2) -> dict[str, Path]:
    """The FMU paths of a flavour, building them first if any is missing (native without a C
    compiler: the Python flavour, with a note on stderr). FMI 3.0 FMUs are not built here: a
    missing strut is an error that says how to build it (as is any other FMU a run opens)."""
    if flavour not in FLAVOURS:
        raise ValueError(f"flavour {flavour!r} not in {FLAVOURS}")
    if fmi != 2:
        paths = fmu_paths(folder, flavour, fmi)
        if not paths[STRUT].exists():
            raise FileNotFoundError(f"FMI {fmi} FMU {paths[STRUT]} not found: build it with `strut-cosim build`")
        return paths
    paths = fmu_paths(folder, flavour)
    if all(p.exists() for p in paths.values()):
        return paths
    if flavour == "native":
        flavour = resolve_flavour("native")
        paths = fmu_paths(folder, flavour)
        if all(p.exists() for p in paths.values()):
            return paths
    if flavour == "native":
        build_native_all(Path(folder) / "native")
    else:
        build_all(Path(folder) / "python")
    return paths


def extract_fmu(fmu_path: Path, folder: Path) -> Path:
    """Extract an FMU into ``folder`` (for :class:`FmuInstance`'s ``extracted``: several instances of
    one FMU can share it)."""
    return Path(extract(str(fmu_path), unzipdir=str(folder)))


class FmuInstance:
    """One instance of a co-simulation FMU, addressed by variable name (Model Exchange:
    :class:`cosim.fmu.model_exchange.MeInstance`)."""

    interface = "cs"
    fmi = 2  # the FMI version it hosts (FMI 3.0: cosim.fmu.hosting_fmi3.Fmi3Instance)

    def __init__(self, fmu_path: Path, instance_name: str | None = None, unzip_dir: Path | None = None,
                 extracted: Path | None = None, model_description=None):
        """``extracted``: a folder the FMU is already extracted to (kept on :meth:`free`), so that
        a pool of instances (:mod:`cosim.fmu.pool`) extracts each FMU once per process;
        ``model_description``: its fmpy model description if already read (with ``extracted``)."""
        self.path = Path(fmu_path)
        if not self.path.exists():
            raise FileNotFoundError(f"FMU {self.path} not found: build it with `strut-cosim build`")
        if extracted is not None:
            self.md = (read_model_description(str(Path(extracted) / "modelDescription.xml"))
                       if model_description is None else model_description)
            self._own_dir = False
            self.unzip_dir = Path(extracted)
        else:
            self.md = read_model_description(str(self.path))
            self._own_dir = unzip_dir is None
            self.unzip_dir = Path(extract(str(self.path), unzipdir=None if unzip_dir is None else str(unzip_dir)))
        self.name = instance_name or self._model_identifier()
        self.variables = {v.name: v for v in self.md.modelVariables}
        # Each variable's kind in the harness's words (Real, Integer, Boolean, String), whatever the FMI version.
        self.kinds = {v.name: KINDS.get(v.type, v.type) for v in self.md.modelVariables}
        self.messages: list[str] = []
        self.fmu = self._slave()
        self._setters, self._getters = self._accessors()
        try:
            # pythonfmu 0.7 drops every message, errors included, unless logging is on.
            self._instantiate()
        except Exception as exc:  # fmpy raises a bare Exception here
            self.fmu.freeLibrary()
            raise FmuError(self.name, "instantiate", None, list(self.messages), fmi=self.fmi) from exc
        self.t: float | None = None

    def _instantiate(self) -> None:
        def log(_env, _name, status, _category, message):
            # An FMI 2.0 log message is a printf format; the slaves send no arguments, only "%%".
            self.messages.append(message.decode("utf-8", "replace").replace("%%", "%"))

        # The callbacks must live as long as the instance. No fmpy.logging.addLoggerProxy: it keeps
        # one logger for the whole process, so every instance's messages would reach the last one.
        self._callbacks = callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(log)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.fmu.instantiate(loggingOn=True, callbacks=callbacks)

    def _accessors(self) -> tuple[dict, dict]:
        """fmpy's setters and getters by kind."""
        fmu = self.fmu
        return ({"Real": fmu.setReal, "Integer": fmu.setInteger, "Boolean": fmu.setBoolean, "String": fmu.setString},
                {"Real": fmu.getReal, "Integer": fmu.getInteger, "Boolean": fmu.getBoolean, "String": fmu.getString})

    def type_name(self, kind: str) -> str:
        """The FMI type of a kind in this version's function names (FMI 2.0: the kind itself)."""
        return kind

    def _model_identifier(self) -> str:
        if self.md.coSimulation is None:
            raise ValueError(f"FMU {self.path} offers no co-simulation interface")
        return self.md.coSimulation.modelIdentifier

    def _slave(self):
        """The fmpy object of the interface this class hosts (here FMI 2.0 co-simulation)."""
        check_version(self.path, self.md.fmiVersion, self.fmi)
        return FMU2Slave(guid=self.md.guid, unzipDirectory=str(self.unzip_dir),
                         modelIdentifier=self._model_identifier(), instanceName=self.name)

    def vr(self, name: str) -> int:
        try:
            return self.variables[name].valueReference
        except KeyError:
            raise KeyError(f"{self.name} has no variable {name!r}") from None

    def _call(self, call: str, fn: Callable, *args):
        try:
            return fn(*args)
        except FMICallException as exc:
            raise FmuError(self.name, call, self.t, list(self.messages), exc.status, self.fmi) from exc

    def set(self, **values) -> None:
        """Set variables by name; the FMI type follows the model description."""
        for name, value in values.items():
            kind = self.kinds.get(name)
            if kind is None:
                raise KeyError(f"{self.name} has no variable {name!r}")
            self._call(f"set{self.type_name(kind)}({name})", self._setters[kind], [self.vr(name)],
                       [_as_fmi(kind, name, value)])

    def get(self, name: str):
        kind = self.kinds.get(name)
        if kind is None:
            raise KeyError(f"{self.name} has no variable {name!r}")
        value = self._call(f"get{self.type_name(kind)}({name})", self._getters[kind], [self.vr(name)])[0]
        return value.decode("utf-8") if isinstance(value, bytes) else value

    def initialize(self, start_time: float = 0.0, **values) -> None:
        logged = len(self.messages)
        self._call("setupExperiment", self.fmu.setupExperiment, None, start_time)
        self._call("enterInitializationMode", self.fmu.enterInitializationMode)
        self.set(**values)
        self._call("exitInitializationMode", self.fmu.exitInitializationMode)
        self.t = start_time
        # The Python flavour cannot fail this call (pythonfmu): it logs the failure instead.
        failures = [m for m in self.messages[logged:] if INITIALISATION_FAILED in m]
        if failures:
            raise FmuError(self.name, "exitInitializationMode", start_time, failures)

    def do_step(self, t: float, h: float) -> None:
        self.t = t
        self._call("doStep", self.fmu.doStep, t, h)

    # -- FMU state (canGetAndSetFMUstate, canSerializeFMUstate) ------------------------------------
    def get_state(self):
        return self._call("getFMUstate", self.fmu.getFMUstate)

    def set_state(self, state) -> None:
        self._call("setFMUstate", self.fmu.setFMUstate, state)

    def free_state(self, state) -> None:
        self._call("freeFMUstate", self.fmu.freeFMUstate, state)

    def serialize_state(self, state) -> bytes:
        return bytes(self._call("serializeFMUstate", self.fmu.serializeFMUstate, state))

    def deserialize_state(self, data: bytes):
        return self._call("deSerializeFMUstate", self.fmu.deSerializeFMUstate, data)

    def reset(self) -> None:
        """fmi2Reset: back to the state after instantiation (pythonfmu builds a new slave)."""
        self._call("reset", self.fmu.reset)
        self.t = None

    def free(self) -> None:
        if self.fmu is not None:
            try:
                self.fmu.terminate()
            finally:
                self.fmu.freeInstance()
                self.fmu = None
                if self._own_dir:
                    shutil.rmtree(self.unzip_dir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()


def check_version(path: Path, version: str, fmi: int) -> None:
    """An FMU of another FMI version than the class that opens it is refused by name
    (:func:`open_instance` picks the class from the file)."""
    if not version.startswith(f"{fmi}."):
        raise ValueError(f"FMU {path} is FMI {version}, not FMI {fmi}.0: open it with "
                         f"cosim.fmu.hosting.open_instance, which picks the class by the FMU's version")


def open_instance(fmu_path: Path, instance_name: str | None = None, extracted: Path | None = None,
                  model_description=None) -> FmuInstance:
    """A co-simulation instance of the FMU at ``fmu_path`` through the FMI version the file declares:
    :class:`FmuInstance` for FMI 2.0, :class:`~cosim.fmu.hosting_fmi3.Fmi3Instance` for FMI 3.0
    (``extracted``, ``model_description``: as :class:`FmuInstance` takes them)."""
    path = Path(fmu_path)
    if not path.exists():
        raise FileNotFoundError(f"FMU {path} not found: build it with `strut-cosim build`")
    md = model_description
    if md is None:
        md = read_model_description(str(Path(extracted) / "modelDescription.xml") if extracted is not None
                                    else str(path))
    if md.fmiVersion.startswith("3."):
        from cosim.fmu.hosting_fmi3 import Fmi3Instance  # noqa: PLC0415 - it builds on this module

        cls = Fmi3Instance
    else:
        cls = FmuInstance
    if extracted is None:
        return cls(path, instance_name)
    return cls(path, instance_name, extracted=extracted, model_description=md)


# The FMI 3.0 types of the tables' variables (docs/interface.md, "FMI 3.0") as the harness's kinds.
KINDS = {"Float64": "Real", "Int32": "Integer"}


def _as_fmi(kind: str, name: str, value):
    """A Python value as the FMI type of its variable; a value of another kind is refused by name."""
    ok = {"Real": isinstance(value, (int, float)) and not isinstance(value, bool),
          "Integer": isinstance(value, int) and not isinstance(value, bool),
          "Boolean": isinstance(value, bool) or value in (0, 1),
          "String": isinstance(value, str)}[kind]
    if not ok:
        raise ValueError(f"{name} = {value!r}: the FMU declares it {kind}")
    return bool(value) if kind == "Boolean" else value


def _check_recorded(strut: FmuInstance, record: tuple[str, ...]) -> None:
    real_outputs = {name for name, v in strut.variables.items()
                    if strut.kinds[name] == "Real" and v.causality == "output"}
    if not set(record) <= real_outputs:
        raise ValueError(f"run_sdof records Real strut outputs only, not {sorted(set(record) - real_outputs)}")


def run_sdof(paths: dict[str, Path], road: Signal, t_end: float, h: float = 1e-3,
             spring_cmd: Callable[[float], int] | int = 0, damper_cmd: Callable[[float], int] | int = 0,
             strut_parameters: dict | None = None, record: tuple[str, ...] = ("F",)) -> dict[str, np.ndarray]:
    """The strut FMU on the rig FMU, driven by ``road`` on the grid ``t_k = k h``: the bare loop.

    At each t_k: road into the rig, rig x and v into the strut, strut F into the rig, then both
    step. Returns time, z_road, z_body, a_body, x, v and the strut outputs named in ``record``.
    """
    n = int(round(t_end / h))
    spring = spring_cmd if callable(spring_cmd) else (lambda t, c=spring_cmd: c)
    damper = damper_cmd if callable(damper_cmd) else (lambda t, c=damper_cmd: c)
    names = ("z_road", "z_body", "a_body", "x", "v") + tuple(record)
    out = {name: np.empty(n + 1) for name in names}
    out["time"] = h * np.arange(n + 1)
    with FmuInstance(paths[STRUT]) as strut, FmuInstance(paths[RIG]) as rig:
        _check_recorded(strut, record)
        strut.initialize(0.0, **(strut_parameters or {}))
        rig.initialize(0.0)
        sf, rf = strut.fmu, rig.fmu
        vr_road = [rig.vr("z_road"), rig.vr("v_road")]
        vr_xv = [rig.vr("x"), rig.vr("v")]
        vr_body = [rig.vr("z_body"), rig.vr("a_body")]
        vr_F_strut = [rig.vr("F_strut")]
        vr_strut_xv = [strut.vr("x"), strut.vr("v")]
        vr_cmd = [strut.vr("spring_cmd"), strut.vr("damper_cmd")]
        vr_record = [strut.vr(name) for name in record]
        i_F = list(record).index("F") if "F" in record else None
        vr_F = [strut.vr("F")]
        last_cmd = None
        for k in range(n + 1):
            t = k * h
            z_road, v_road, _ = road(t)
            rf.setReal(vr_road, [z_road, v_road])
            x, v = rf.getReal(vr_xv)
            sf.setReal(vr_strut_xv, [x, v])
            cmd = [spring(t), damper(t)]
            if cmd != last_cmd:  # valve commands are discrete: set them when they change
                sf.setInteger(vr_cmd, cmd)
                last_cmd = cmd
            recorded = sf.getReal(vr_record) if vr_record else []
            F = recorded[i_F] if i_F is not None else sf.getReal(vr_F)[0]
            rf.setReal(vr_F_strut, [F])
            z_body, a_body = rf.getReal(vr_body)
            for name, value in zip(names, (z_road, z_body, a_body, x, v, *recorded)):
                out[name][k] = value
            if k == n:
                break
            strut.do_step(t, h)
            rig.do_step(t, h)
    return out
