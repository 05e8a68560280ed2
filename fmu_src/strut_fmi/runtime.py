"""The table-driven pythonfmu slave that both FMUs share: values, modes, state and errors.

A model adapter (:class:`ModelAdapter`) supplies the physics; this class owns the value
references, the FMI modes, FMU state and logging.

Errors. pythonfmu 0.7 turns a Python exception that escapes a slave method into ``fmi2Fatal``
and then releases the Python instance while the host still holds it, so no exception may leave
this class. Instead:

- ``fmi2DoStep`` returns ``fmi2Discard`` (``do_step`` returns False) with an error message in
  the log that names the variable and its value: a non-finite input, a strut driven past its
  stroke, a gas state out of range. The model stays at the last good communication point, so
  its outputs stay readable and the master can retry, shorten the step or stop.
- Invalid parameters are found when the model is built in ``fmi2ExitInitializationMode``; the
  message is logged at error status there, and every later ``fmi2DoStep`` is refused with it.
  (pythonfmu gives a slave no way to return ``fmi2Error`` from that call without a crash.)
- Outputs are never NaN: if the current inputs cannot be evaluated, getters return the last
  values that could, and the log says why.
"""

from __future__ import annotations

import json
import math
from typing import Any

from pythonfmu import Boolean, Fmi2Slave, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability

from .registry import INITIALISATION_FAILED
from .table import Variable

_PYTHONFMU_TYPE = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
_CAST = {"Real": float, "Integer": int, "Boolean": bool, "String": str}


class ModelAdapter:
    """What a slave needs from the physics. Methods may raise; the slave catches."""

    def __init__(self, values: dict[str, Any], start_time: float, explicitly_set: frozenset[str]):
        """Build the model from the parameter and input values at ``start_time``;
        ``explicitly_set`` names the values the master set (the others are start values)."""
        raise NotImplementedError

    def initial_inputs(self) -> dict[str, Any]:
        """Values for the inputs the master has not set by the end of initialisation."""
        return {}

    def outputs(self, values: dict[str, Any], fresh: set[str]) -> dict[str, Any]:
        """Outputs at the current model state and the inputs in ``values``.

        ``fresh`` names the inputs set since the last step. An input not set since then is
        taken where the model's own input hold carried it to the end of that step (x + v h for
        a displacement): a master that reads outputs before it sets the new inputs (libcosim,
        and any Jacobi scheme) then sees outputs consistent with the step just taken.
        """
        raise NotImplementedError

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        """Advance from t to t + h; on error leave the state as it was at t."""
        raise NotImplementedError

    def get_state(self) -> Any:
        """The full internal state as JSON-compatible values."""
        raise NotImplementedError

    def set_state(self, state: Any) -> None:
        raise NotImplementedError


class TableDrivenSlave(Fmi2Slave):
    """Base class of the FMU slaves; subclasses set ``spec`` (their entry in ``registry.py``) and ``adapter``."""

    variables: tuple[Variable, ...] = ()
    adapter: type[ModelAdapter] = ModelAdapter

    def __init_subclass__(cls, **kwargs):
        # What pythonfmu writes into modelDescription.xml comes from the FMU's spec, declared once there.
        super().__init_subclass__(**kwargs)
        spec = getattr(cls, "spec", None)
        if spec is None:
            return
        cls.description, cls.author, cls.license, cls.version = spec.description, spec.author, spec.license, \
            spec.version
        experiment = spec.default_experiment
        cls.default_experiment = DefaultExperiment(start_time=experiment.start_time, stop_time=experiment.stop_time,
                                                   step_size=experiment.step_size)
        cls.variables = spec.variables

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.values: dict[str, Any] = {}
        self.explicitly_set: set[str] = set()
        self.start_time = 0.0
        self.initialised = False
        self.failure: str | None = None
        self.model: ModelAdapter | None = None
        self._model_values: dict[str, Any] | None = None  # parameters the model was built from
        self._outputs: dict[str, Any] = {}
        self._outputs_stale = True
        self._reported: str | None = None  # last output-evaluation problem logged
        self._fresh: set[str] = set()  # inputs set since the last step
        self._lookup: list[tuple[str, Variable]] = []  # by value reference
        for var in self.variables:
            self.values[var.name] = var.start
            self._lookup.append((var.name, var))
            self.register_variable(self._pythonfmu_variable(var))
        self._parameters = [v.name for v in self.variables if v.causality == "parameter"]
        self._rebuild_if_needed()

    def _pythonfmu_variable(self, var: Variable):
        kind = _PYTHONFMU_TYPE[var.type]
        causality = getattr(Fmi2Causality, var.causality)
        variability = getattr(Fmi2Variability, var.variability)
        initial = getattr(Fmi2Initial, var.initial) if var.initial else None
        name = var.name
        # get_*/set_* below answer pythonfmu's calls from the table; the getter serves pythonfmu's
        # own helpers. No setter: nothing calls one, and pythonfmu would not invent one (no
        # attribute of this class bears a variable's name).
        return kind(name, causality=causality, variability=variability, initial=initial,
                    description=var.description, getter=lambda: self._value(name))

    # -- logging ---------------------------------------------------------------------------------
    def log(self, msg: str, status: Fmi2Status = Fmi2Status.ok, category: str | None = None, debug=None):
        # pythonfmu hands the message to the FMI logger as its printf format string, so a "%" in a
        # value (a file name, say) would make a formatting master read arguments that are not
        # there: every message of the slave is escaped here, on its one way out.
        super().log(msg.replace("%", "%%"), status, category)

    def _error(self, message: str) -> None:
        self.log(f"{self.modelName} '{self.instance_name}': {message}", Fmi2Status.error)

    def _warning(self, message: str) -> None:
        self.log(f"{self.modelName} '{self.instance_name}': {message}", Fmi2Status.warning)

    # -- modes -----------------------------------------------------------------------------------
    def setup_experiment(self, start_time: float = 0.0, stop_time=None, tolerance=None):
        try:
            self.start_time = float(start_time)
        except Exception as exc:  # noqa: BLE001 - nothing may reach pythonfmu's C++ layer
            self._error(f"setupExperiment: start time {start_time!r}: {exc}")

    def exit_initialization_mode(self):
        try:
            self.model = self._build_model()
            for name, value in self.model.initial_inputs().items():
                if name not in self.explicitly_set:
                    self.values[name] = value
            self._model_values = self._parameter_values()
            self._outputs_stale = True
            self.failure = None
        except Exception as exc:  # noqa: BLE001
            self.model = None
            self.failure = f"{INITIALISATION_FAILED}: {exc}"
            self._error(self.failure + "; every doStep will be refused")
        self.initialised = True

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self.failure is not None:
            self._error(f"doStep at t = {current_time!r} s refused: {self.failure}")
            return False
        try:
            self.model.step(current_time, step_size, self.values)
            self._fresh = set()
        except Exception as exc:  # noqa: BLE001
            # times as a person writes them (15 digits: 0.001, not 0.0010000000000000009), as the C flavour does
            self._error(f"doStep from t = {current_time:.15g} s over h = {step_size:.15g} s failed, state kept "
                        f"at t = {current_time:.15g} s: {type(exc).__name__}: {exc}")
            return False
        self._outputs_stale = True
        return True

    def terminate(self):
        pass

    # -- values ----------------------------------------------------------------------------------
    def _parameter_values(self) -> dict[str, Any]:
        return {name: self.values[name] for name in self._parameters}

    def _build_model(self) -> ModelAdapter:
        return self.adapter(dict(self.values), self.start_time, frozenset(self.explicitly_set))

    def _rebuild_if_needed(self) -> None:
        """Before initialisation the outputs follow the parameters as they are set."""
        if self.initialised or self._model_values == self._parameter_values():
            return
        try:
            self.model = self._build_model()
        except Exception as exc:  # noqa: BLE001 - reported at exitInitializationMode
            self._note_output_problem(f"model not built from the parameters set so far: {exc}")
        self._model_values = self._parameter_values()
        self._outputs_stale = True

    def _note_output_problem(self, message: str) -> None:
        if message != self._reported:
            self._warning(message)
            self._reported = message

    def _current_outputs(self) -> dict[str, Any]:
        self._rebuild_if_needed()
        if self._outputs_stale and self.model is not None:
            try:
                outputs = self.model.outputs(self.values, self._fresh)
                if not math.isfinite(sum(outputs.values())):  # any NaN or inf makes the sum one
                    bad = [name for name, value in outputs.items() if not math.isfinite(value)]
                    raise ValueError(f"non-finite output(s) {bad}")
                self._outputs = outputs
                self._outputs_stale = False
                self._reported = None
            except Exception as exc:  # noqa: BLE001
                self._note_output_problem(f"outputs held at their last valid values: {exc}")
        return self._outputs

    def _value(self, name: str) -> Any:
        if name in self.values:
            return self.values[name]
        return self._current_outputs().get(name, 0)

    def _set(self, name: str, var: Variable, value: Any) -> None:
        if var.causality == "output":
            self._error(f"{name} is an output and cannot be set; ignored")
            return
        if var.causality == "parameter" and self.initialised:
            self._error(f"parameter {name} is fixed after initialisation; {name} = {value!r} ignored")
            return
        self.values[name] = _CAST[var.type](value)
        self.explicitly_set.add(name)
        if var.causality == "input":
            self._fresh.add(name)
        self._outputs_stale = True

    def _get(self, vrs, kind: str, fallback):
        try:
            values = []
            for vr in vrs:
                name, var = self._lookup[vr]
                if var.type != kind:
                    raise TypeError(f"value reference {vr} ({name}) is a {var.type}, not a {kind}")
                if var.causality == "output":
                    values.append(_CAST[kind](self._current_outputs().get(name, fallback)))
                else:
                    values.append(_CAST[kind](self.values[name]))
            return values
        except Exception as exc:  # noqa: BLE001
            self._error(f"get{kind}: {exc}")
            return [fallback] * len(vrs)

    def _put(self, vrs, values, kind: str) -> None:
        try:
            for vr, value in zip(vrs, values):
                name, var = self._lookup[vr]
                if var.type != kind:
                    raise TypeError(f"value reference {vr} ({name}) is a {var.type}, not a {kind}")
                self._set(name, var, value)
        except Exception as exc:  # noqa: BLE001
            self._error(f"set{kind}: {exc}")

    def get_real(self, vrs):
        return self._get(vrs, "Real", 0.0)

    def get_integer(self, vrs):
        return self._get(vrs, "Integer", 0)

    def get_boolean(self, vrs):
        return self._get(vrs, "Boolean", False)

    def get_string(self, vrs):
        return self._get(vrs, "String", "")

    def set_real(self, vrs, values):
        self._put(vrs, values, "Real")

    def set_integer(self, vrs, values):
        self._put(vrs, values, "Integer")

    def set_boolean(self, vrs, values):
        self._put(vrs, values, "Boolean")

    def set_string(self, vrs, values):
        self._put(vrs, values, "String")

    # -- FMU state -------------------------------------------------------------------------------
    def _get_fmu_state(self) -> dict[str, Any]:
        """Everything that evolves: values, mode, failure and the model's own state. JSON-safe,
        so pythonfmu's serialisation round-trips it exactly (floats are written with repr)."""
        try:
            return {
                "values": dict(self.values),
                "explicitly_set": sorted(self.explicitly_set),
                "fresh": sorted(self._fresh),
                "start_time": self.start_time,
                "initialised": self.initialised,
                "failure": self.failure,
                "model": self.model.get_state() if self.model is not None else None,
            }
        except Exception as exc:  # noqa: BLE001
            self._error(f"getFMUstate: {exc}")
            return {}

    @staticmethod
    def _fmu_state_from_bytes(state: bytes) -> dict[str, Any]:
        # Called by pythonfmu on the class, so there is no instance to log to: a state that
        # cannot be read becomes a marker that fmi2SetFMUstate reports and refuses.
        try:
            return json.loads(state.decode("utf-8"))
        except Exception as exc:  # noqa: BLE001
            return {"unreadable": f"cannot read the serialised FMU state: {exc}"}

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        previous = self._get_fmu_state()
        try:
            if not state:
                raise ValueError("empty FMU state (its getFMUstate had failed)")
            if "unreadable" in state:
                raise ValueError(state["unreadable"])
            self.values = dict(state["values"])
            self.explicitly_set = set(state["explicitly_set"])
            self._fresh = set(state["fresh"])
            self.start_time = state["start_time"]
            self.failure = state["failure"]
            if state["model"] is None:
                self.model = None
            else:
                if self.model is None or self._model_values != self._parameter_values():
                    self.model = self._build_model()
                self.model.set_state(state["model"])
            self._model_values = self._parameter_values()
            self.initialised = state["initialised"]
            self._outputs_stale = True
        except Exception as exc:  # noqa: BLE001
            self._error(f"setFMUstate: {exc}; the instance keeps the state it had")
            if previous and state is not previous:
                self._set_fmu_state(previous)
