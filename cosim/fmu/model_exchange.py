"""An FMU hosted through FMI 2.0 or FMI 3.0 Model Exchange and integrated by fmpy's CVode, behind
the same calls the master makes on a co-simulation instance: set inputs, get outputs, switch a
discrete input, advance from one communication point to the next.

One loop serves both versions: the few calls whose names differ (``fmi2NewDiscreteStates`` and
``fmi3UpdateDiscreteStates``, ``fmi2GetDerivatives`` and ``fmi3GetContinuousStateDerivatives``,
the C functions' prefix, fmpy's class) are an :class:`MeCalls` per version;
:class:`Fmi3MeInstance` adds FMI 3.0's instantiation, accessors and initialisation
(:class:`~cosim.fmu.hosting_fmi3.Fmi3Instance`'s) and :func:`open_me_instance` picks the class
by the version the file declares.

Why a loop of our own on fmpy's lower-level API (``FMU2Model`` and ``fmpy.sundials``) rather than
``fmpy.simulate_fmu(fmi_type="ModelExchange")`` with an input table:

- fmpy's root function (fmpy 0.3.32, ``CVodeSolver.g``, read from its code) applies *every*
  input, the discrete ones included, at each time CVode evaluates it, and CVode (``CV_NORMAL``)
  steps past the output point it was asked for and interpolates back. So a valve command whose
  change lies just after that point is set in continuous-time mode, which the FMU refuses (FMI
  2.0: discrete inputs change in event mode). Doubling the table's time stamps at each change
  makes the change an input event, but does not stop the root function from setting the new
  value before it. Here the discrete inputs are set only by :meth:`MeInstance.switch`, inside
  ``fmi2EnterEventMode`` ... ``fmi2EnterContinuousTimeMode``, and CVode never integrates past a
  communication point (``CVodeSetStopTime``).
- fmpy's right-hand side does not set the inputs: they hold whatever the root function set last.
  Here every evaluation of the derivatives and event indicators sets the held inputs at its own
  time first, ``value(t) = value_k + rate_k (t - t_k)``: the same input hold a co-simulation FMU
  applies over a step, so an ME run and a co-simulation run see the same inputs.
- The FMU's time events (a delayed valve switch) end an integration at their time, and
  ``fmi2CompletedIntegratorStep`` is called after each one.
- A held input that jumps at a communication point (its rate did not land on the next value) is
  an event (:meth:`MeInstance.settle`), whose first step, the jump, is taken before the point's
  outputs are read when the master calls it there (the harness's couplings do). The commands of a
  point join the same event; its iteration, with the switches they and the jump make due, runs
  when the next integration starts (:meth:`MeInstance.resume`), as a co-simulation FMU applies
  them inside the step.
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass
from pathlib import Path

import cffi
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model
from fmpy.sundials import CVodeSolver
from fmpy.sundials.cvode import CV_NORMAL, CV_ROOT_RETURN, CVode, CVodeGetRootInfo
from fmpy.sundials.libraries import sundials_cvode
from fmpy.sundials.nvector_serial import NV_DATA_S

from cosim.fmu.hosting import FmuError, FmuInstance, check_version
from cosim.fmu.hosting_fmi3 import Fmi3Instance
from cosim.fmu.ports import Port

# CVode's relative tolerance; the absolute one is rtol times each state's nominal. Each event restarts
# CVode, and each restart's local error is accepted up to rtol |y|: 3e-4 K of a 300 K gas at 1e-6.
# A body's x leaves the held line at nearly every communication point, an event each: at 1e-6 the
# stiff strut's T1 drifted 4 K over the 78 s sweep, at 1e-8 it stays within 0.1 K of co-simulation
# for the same CPU (the restarts, not the tolerance, set the cost; docs/validation.md).
DEFAULT_RTOL = 1e-8
_TIME_TOLERANCE = 1e-12  # s: an event this close to a communication point is at it
_JUMP_TOLERANCE = 1e-12  # of a held input's unit (m for x): a smaller jump at a communication point is round-off
_WARNING = 1  # fmi2Warning, fmi3Warning: the last status that is not a failure
_FFI = cffi.FFI()
_SET_TIME = "int(*)(void *, double)"
_ARRAY = "int(*)(void *, intptr_t, size_t)"  # fmi2SetContinuousStates, fmi3GetContinuousStateDerivatives, ...


@dataclass(frozen=True)
class MeCalls:
    """What the Model Exchange loop calls by another name in each FMI version; the rest (enter event
    and continuous-time mode, completed integrator step, states, nominals, event indicators) is
    named alike in fmpy, and the C functions' arguments are the same."""

    model: type  # fmpy's class of the instance
    update: str  # fmpy's method of the event iteration, returning (needed, terminate, _, _, defined, next time)
    derivatives: str  # fmpy's method that fills the derivatives
    c_derivatives: str  # the C function that does, after the prefix
    prefix: str  # of the C functions: fmi2, fmi3

    def function(self, fmu, name: str, prototype: str):
        """The C function ``<prefix><name>`` of the FMU's library, to be called through cffi."""
        return _function(fmu.dll, self.prefix + name, prototype)


FMI2_ME = MeCalls(FMU2Model, "newDiscreteStates", "getDerivatives", "GetDerivatives", "fmi2")
FMI3_ME = MeCalls(FMU3Model, "updateDiscreteStates", "getContinuousStateDerivatives", "GetContinuousStateDerivatives",
                  "fmi3")

_set_stop_time = sundials_cvode.CVodeSetStopTime
_set_stop_time.argtypes = [ctypes.c_void_p, ctypes.c_double]
_set_stop_time.restype = ctypes.c_int


class NoModelExchange(ValueError):
    """The FMU offers no Model Exchange interface (the python flavour, or a co-simulation-only body)."""


class MeInstance(FmuInstance):
    """One instance of an FMU through FMI 2.0 Model Exchange, stepped by CVode between the master's
    communication points. ``hold``: ``(value, rate)`` pairs of Real inputs, the value held as
    ``value + rate (t - t_k)`` over a step (the strut's ``("x", "v")``). FMI 3.0:
    :class:`Fmi3MeInstance`; :func:`open_me_instance` picks by the file."""

    interface = "me"
    calls = FMI2_ME

    def __init__(self, fmu_path, instance_name: str | None = None, hold: tuple[tuple[str, str], ...] = (),
                 rtol: float = DEFAULT_RTOL):
        if not (isinstance(rtol, (int, float)) and math.isfinite(rtol) and 0.0 < rtol < 1.0):
            raise ValueError(f"rtol = {rtol!r} must be a number in (0, 1)")
        self.hold_names, self.rtol = tuple(hold), float(rtol)
        super().__init__(fmu_path, instance_name)
        self.solver: _Solver | None = None
        self.next_event = math.inf
        self.events = 0  # event modes after the start: commands and jumps at a point, time and state events
        self.hold_end: list[float] | None = None  # the held inputs where the last integration ended, until compared
        self.in_event = False  # an event is open at this point (switch, settle); resume closes it

    def _model_identifier(self) -> str:
        if self.md.modelExchange is None:
            raise NoModelExchange(f"FMU {self.path} offers no Model Exchange interface (FMI {self.md.fmiVersion} "
                                  f"co-simulation only)")
        return self.md.modelExchange.modelIdentifier

    def _slave(self):
        check_version(self.path, self.md.fmiVersion, self.fmi)
        return self.calls.model(guid=self.md.guid, unzipDirectory=str(self.unzip_dir),
                                modelIdentifier=self._model_identifier(), instanceName=self.name)

    def initialize(self, start_time: float = 0.0, **values) -> None:
        super().initialize(start_time, **values)
        self._event_iteration()
        self._call("enterContinuousTimeMode", self.fmu.enterContinuousTimeMode)
        self.hold = [(Port(self, (value,)), Port(self, (rate,))) for value, rate in self.hold_names]
        self.solver = _Solver(self, self.rtol, start_time)

    def do_step(self, t: float, h: float) -> None:
        self.advance(t, h)

    def switch(self, port: Port | None = None, *values) -> None:
        """Discrete inputs (``port``'s) set in event mode at the current time. The event stays open
        for the rest of the point and is iterated when the next integration starts
        (:meth:`resume`): as in co-simulation, where a command takes effect inside the step, the
        point's outputs (the valve states) read after it are the FMU's before it."""
        self._open_event()
        if port is not None:
            port.set(*values)

    def settle(self) -> None:
        """If a held input jumped from where the last integration left it (a rate that did not land
        on the next value), an event, so the FMU takes the jump as a co-simulation FMU takes a new
        input (the strut: the gas of accumulator 1 follows a jump of x adiabatically).

        A master calls it after setting a point's inputs and before reading its outputs. It makes
        the first step of the event iteration, in which the strut takes the jump and asks for
        another; the rest, in which the switches the jump made due apply, waits for
        :meth:`resume`. Outputs read in between are a co-simulation FMU's at the point: the jump
        taken (it corrects its outputs as the new x arrives), a switch due there not yet (it
        applies inside the step). :meth:`advance` calls it too, for a master that does not; once
        the inputs are compared, the next call compares nothing until an integration has ended
        (the harness's couplings call it at every point, so the inputs are read once a step)."""
        if self.hold_end is None:
            return
        jumped = any(abs(value.get()[0] - end) > _JUMP_TOLERANCE for (value, _), end in zip(self.hold, self.hold_end))
        self.hold_end = None
        if jumped:
            self._open_event()
            self._event_step()

    def resume(self) -> None:
        """Ends the event left open at this point, if any: the iteration until the FMU needs no
        more, continuous-time mode, CVode restarted."""
        if self.in_event:
            self._event_iteration()
            self._call("enterContinuousTimeMode", self.fmu.enterContinuousTimeMode)
            self.in_event = False
            self.solver.reset(self.t)

    def _open_event(self) -> None:
        if not self.in_event:
            self.events += 1
            self._call("enterEventMode", self.fmu.enterEventMode)
            self.in_event = True

    def _event_iteration(self) -> None:
        """fmi2NewDiscreteStates (fmi3UpdateDiscreteStates) until the FMU needs no more."""
        while self._event_step():
            pass

    def _event_step(self) -> bool:
        """One step of the event iteration: whether the FMU needs another; its next time event kept."""
        update = self.calls.update
        needed, terminate, _, _, defined, next_time = self._call(update, getattr(self.fmu, update))
        if terminate:
            raise FmuError(self.name, update, self.t, list(self.messages) + ["terminateSimulation"], fmi=self.fmi)
        self.next_event = next_time if defined else math.inf
        return bool(needed)

    def advance(self, t: float, dt: float) -> None:
        """Integrate from ``t`` (the current time) to ``t + dt``, the held inputs' values and rates
        read at ``t``; the time, state and step events on the way handled in event mode."""
        t_end = t + dt
        self.settle()
        self.resume()
        self.hold_start = [(value.get()[0], rate.get()[0], value) for value, rate in self.hold]
        self.hold_t = t
        while self.t < t_end - _TIME_TOLERANCE:
            target = self.next_event if self.next_event < t_end - _TIME_TOLERANCE else t_end
            root = self.solver.step(self.t, target)
            self.t = target if abs(self.solver.t - target) <= _TIME_TOLERANCE else self.solver.t
            self.solver.inputs_at(self.t)
            step_event, terminate = self._call("completedIntegratorStep", self.fmu.completedIntegratorStep)
            if terminate:
                raise FmuError(self.name, "completedIntegratorStep", self.t, list(self.messages) + ["terminate"],
                               fmi=self.fmi)
            if root or step_event or abs(self.t - self.next_event) <= _TIME_TOLERANCE:
                self._open_event()
                self.resume()
        self.hold_end = [value0 + rate0 * (t_end - t) for value0, rate0, _ in self.hold_start]


class Fmi3MeInstance(MeInstance, Fmi3Instance):
    """One instance of an FMU through FMI 3.0 Model Exchange: :class:`MeInstance`'s loop on
    :data:`FMI3_ME`'s calls, with :class:`~cosim.fmu.hosting_fmi3.Fmi3Instance`'s instantiation
    (without the co-simulation options), accessors, initialisation and FMU state."""

    calls = FMI3_ME
    instantiate_options = {}  # fmi3InstantiateModelExchange has no event mode or early return to choose


def open_me_instance(fmu_path: Path, instance_name: str | None = None, **options) -> MeInstance:
    """A Model Exchange instance of the FMU at ``fmu_path`` through the FMI version the file declares
    (``options``: :class:`MeInstance`'s ``hold`` and ``rtol``)."""
    path = Path(fmu_path)
    if not path.exists():
        raise FileNotFoundError(f"FMU {path} not found: build it with `strut-cosim build`")
    version = read_model_description(str(path)).fmiVersion
    cls = Fmi3MeInstance if version.startswith("3.") else MeInstance
    return cls(path, instance_name, **options)


def _function(dll, name: str, prototype: str):
    return _FFI.cast(prototype, ctypes.cast(getattr(dll, name), ctypes.c_void_p).value)


def _address(vector) -> int:
    return ctypes.cast(NV_DATA_S(vector), ctypes.c_void_p).value


class _Solver(CVodeSolver):
    """fmpy's CVode (BDF, dense Newton, tolerances from the FMU's nominals) with a right-hand side
    and a root function that set the held inputs at their own time, called straight into the FMU."""

    def __init__(self, instance: MeInstance, rtol: float, t0: float):
        fmu, md = instance.fmu, instance.md
        self.instance, self.t, self.failure = instance, t0, None
        self.component = _FFI.cast("void *", fmu.component)
        calls = instance.calls
        self._set_time = calls.function(fmu, "SetTime", _SET_TIME)
        self._set_x = calls.function(fmu, "SetContinuousStates", _ARRAY)
        self._get_dx = calls.function(fmu, calls.c_derivatives, _ARRAY)
        self._get_z = calls.function(fmu, "GetEventIndicators", _ARRAY)
        self.n_z = md.numberOfEventIndicators
        super().__init__(nx=md.numberOfContinuousStates, nz=md.numberOfEventIndicators,
                         get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates,
                         get_dx=getattr(fmu, calls.derivatives),
                         get_z=fmu.getEventIndicators, get_nominals=fmu.getNominalsOfContinuousStates,
                         set_time=fmu.setTime, input=None, startTime=t0, relativeTolerance=rtol, maxNumSteps=5000)
        self.evaluations = 0

    def inputs_at(self, t: float) -> None:
        instance = self.instance
        for value0, rate0, port in getattr(instance, "hold_start", ()):
            port.set(value0 + rate0 * (t - instance.hold_t))

    def _at(self, t: float, y, function, out, n: int) -> int:
        self.evaluations += 1
        try:
            self._check(self._set_time(self.component, t), "setTime", t)
            self.inputs_at(t)
            self._check(self._set_x(self.component, _address(y), self.nx), "setContinuousStates", t)
            self._check(function(self.component, out, n), "getDerivatives/getEventIndicators", t)
        except FmuError as exc:  # CVode retries with a shorter step; if it gives up, step() says why
            self.failure = exc
            return 1
        return 0

    def _check(self, status: int, call: str, t: float) -> None:
        if status > _WARNING:
            instance = self.instance
            raise FmuError(instance.name, call, t, list(instance.messages), status, instance.fmi)

    def f(self, t, y, ydot, user_data):
        return self._at(t, y, self._get_dx, _address(ydot), self.nx)

    def g(self, t, y, gout, user_data):
        return self._at(t, y, self._get_z, ctypes.cast(gout, ctypes.c_void_p).value, self.n_z)

    def step(self, t: float, t_next: float) -> bool:
        """Integrate from ``t`` to at most ``t_next`` (never past it); True if an event indicator
        crossed zero on the way (``self.t`` is then the crossing)."""
        self.get_x(self.px, self.nx)
        _set_stop_time(self.cvode_mem, t_next)
        reached = ctypes.c_double(t)
        self.failure = None
        flag = CVode(self.cvode_mem, t_next, self.x, ctypes.byref(reached), CV_NORMAL)
        if flag < 0:
            cause = self.failure
            if cause is not None:
                raise cause
            detail = self.error_info[3] if self.error_info else f"flag {flag}"
            raise FmuError(self.instance.name, "CVode", t, list(self.instance.messages) + [f"CVode: {detail}"],
                           fmi=self.instance.fmi)
        self.t = reached.value
        self.set_time(self.t)
        self.set_x(self.px, self.nx)
        if flag == CV_ROOT_RETURN:
            found = (ctypes.c_int * max(self.nz, 1))()
            CVodeGetRootInfo(self.cvode_mem, found)
            return any(found[: self.nz])
        return False
