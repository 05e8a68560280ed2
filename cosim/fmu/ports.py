"""Batched, preallocated FMI calls for a step loop: one ``fmi2SetReal``/``fmi2GetReal`` per group
of variables, straight into the FMU's functions, reading and writing memory the caller owns.

fmpy's ``setReal(vrs, values)`` builds two ctypes arrays and goes through a Python wrapper on
every call; at 1 ms steps with nine calls per step that costs more than a native FMU's physics.
A port holds its value-reference array and calls the function of the library fmpy loaded through
a cffi pointer that takes the value buffer as a plain address (a cffi call costs about a third
less than a ctypes one), so the master can pass a row of its recording array and the values go
there (and come from there) without a Python object per value. The port checks the status itself
and raises :class:`~cosim.fmu.hosting.FmuError` with the FMU's last log messages, as
:class:`~cosim.fmu.hosting.FmuInstance` does.
"""

from __future__ import annotations

import ctypes

import cffi

from cosim.fmu.hosting import FmuError, FmuInstance
from cosim.fmu.hosting_fmi3 import step_flags

_WARNING = 1  # fmi2Warning: the last status that is not a failure
_C_TYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int}
_FFI = cffi.FFI()
# fmi2Status f(fmi2Component, const fmi2ValueReference*, size_t, value*), the values by address.
_BY_ADDRESS = "int(*)(void *, void *, size_t, intptr_t)"
_DO_STEP = "int(*)(void *, double, double, int)"
# FMI 3.0: fmi3Status f(fmi3Instance, const fmi3ValueReference*, size_t, value*, size_t nValues), and
# fmi3DoStep(instance, t, h, noSetFMUStatePriorToCurrentPoint, *eventHandlingNeeded, *terminateSimulation,
# *earlyReturn, *lastSuccessfulTime).
_BY_ADDRESS_3 = "int(*)(void *, void *, size_t, intptr_t, size_t)"
_DO_STEP_3 = "int(*)(void *, double, double, _Bool, _Bool *, _Bool *, _Bool *, double *)"


def _function(dll, name: str, prototype: str):
    return _FFI.cast(prototype, ctypes.cast(getattr(dll, name), ctypes.c_void_p).value)


def _pointer(address: int):
    return _FFI.cast("void *", address)


def _one_version(ports) -> int:
    """The FMI version of the ports' instances, refused if they mix versions (one call form per loop)."""
    versions = {port.fmi for port in ports}
    if len(versions) > 1:
        raise ValueError(f"ports of FMI versions {sorted(versions)} in one call sequence: host one FMI version")
    return versions.pop() if versions else 2


class Port:
    """A fixed group of variables of one type, read or written with one call."""

    def __init__(self, instance: FmuInstance, names: tuple[str, ...] | list[str], kind: str = "Real"):
        if kind not in _C_TYPES:
            raise ValueError(f"a port carries Real or Integer variables, not {kind!r}")
        self.instance, self.names, self.kind = instance, tuple(names), kind
        for name in self.names:
            declared = instance.kinds.get(name)
            if declared != kind:
                raise ValueError(f"{instance.name}: {name!r} is {declared or 'no variable'}, not {kind}")
        self.fmi, self.type_name = instance.fmi, instance.type_name(kind)
        self.n = len(self.names)
        self._vr = (ctypes.c_uint * self.n)(*(instance.vr(name) for name in self.names))
        self.vr = _pointer(ctypes.addressof(self._vr))
        self.values = (_C_TYPES[kind] * self.n)()  # the port's own buffer, for get() and set()
        self._buffer = ctypes.addressof(self.values)
        self.component = _pointer(instance.fmu.component)
        prototype = _BY_ADDRESS if self.fmi == 2 else _BY_ADDRESS_3
        self._get = _function(instance.fmu.dll, f"fmi{self.fmi}Get{self.type_name}", prototype)
        self._set = _function(instance.fmu.dll, f"fmi{self.fmi}Set{self.type_name}", prototype)

    def get_at(self, address: int) -> None:
        """Write the values to memory at ``address`` (n doubles or ints)."""
        if self.fmi == 2:
            status = self._get(self.component, self.vr, self.n, address)
        else:
            status = self._get(self.component, self.vr, self.n, address, self.n)
        if status > _WARNING:
            self._fail(f"get{self.type_name}", status)

    def set_at(self, address: int) -> None:
        """Set the values from memory at ``address``."""
        if self.fmi == 2:
            status = self._set(self.component, self.vr, self.n, address)
        else:
            status = self._set(self.component, self.vr, self.n, address, self.n)
        if status > _WARNING:
            self._fail(f"set{self.type_name}", status)

    def get(self) -> list:
        self.get_at(self._buffer)
        return self.values[:]

    def set(self, *values) -> None:
        buffer = self.values
        for i, value in enumerate(values):
            buffer[i] = value
        self.set_at(self._buffer)

    def _fail(self, call: str, status: int) -> None:
        raise FmuError(self.instance.name, f"{call}({', '.join(self.names)})", self.instance.t,
                       list(self.instance.messages), status, self.fmi)


class CallSequence:
    """Port calls made together at every step, each at its offset from one row's address: the
    exchange of a communication point as one call, without a Python method per FMI call."""

    def __init__(self, calls: list[tuple[Port, str, int]]):
        """``calls``: ``(port, "get" or "set", byte offset in the row)``, in the order to make them."""
        self.fmi = _one_version(port for port, _, _ in calls)
        self.calls = [(port._get if direction == "get" else port._set, port.component, port.vr, port.n, offset,
                       port, f"{direction}{port.type_name}") for port, direction, offset in calls]

    def __call__(self, row: int) -> None:
        if self.fmi == 2:
            for function, component, vr, n, offset, port, call in self.calls:
                status = function(component, vr, n, row + offset)
                if status > _WARNING:
                    port._fail(call, status)
            return
        for function, component, vr, n, offset, port, call in self.calls:
            status = function(component, vr, n, row + offset, n)  # FMI 3.0: nValues after the values
            if status > _WARNING:
                port._fail(call, status)


class TableCalls:
    """Port calls made together at every step ``k``, each on memory at ``base + k * stride`` (a row
    of a table, or with stride 0 a fixed buffer): a master's exchange over preallocated tables."""

    def __init__(self, calls: list[tuple[Port, str, int, int]]):
        """``calls``: ``(port, "get" or "set", base address, stride in bytes)``, in the order to make them."""
        self.fmi = _one_version(port for port, _, _, _ in calls)
        self.calls = [(port._get if direction == "get" else port._set, port.component, port.vr, port.n, base, stride,
                       port, f"{direction}{port.type_name}") for port, direction, base, stride in calls]

    def __call__(self, k: int) -> None:
        if self.fmi == 2:
            for function, component, vr, n, base, stride, port, call in self.calls:
                status = function(component, vr, n, base + k * stride)
                if status > _WARNING:
                    port._fail(call, status)
            return
        for function, component, vr, n, base, stride, port, call in self.calls:
            status = function(component, vr, n, base + k * stride, n)  # FMI 3.0: nValues after the values
            if status > _WARNING:
                port._fail(call, status)


class Steppers:
    """``fmi2DoStep``/``fmi3DoStep`` of several instances from the same time, called directly in order."""

    def __init__(self, instances: list[FmuInstance]):
        self.fmi2 = all(i.fmi == 2 for i in instances)
        self.calls = [(_function(i.fmu.dll, "fmi2DoStep", _DO_STEP), _pointer(i.fmu.component), i)
                      for i in instances] if self.fmi2 else [stepper(i) for i in instances]

    def __call__(self, t: float, h: float) -> None:
        if not self.fmi2:
            for step in self.calls:
                step(t, h)
            return
        for do_step, component, instance in self.calls:
            status = do_step(component, t, h, 1)
            if status > _WARNING:
                instance.t = t
                raise FmuError(instance.name, "doStep", t, list(instance.messages), status)


class Stepper:
    """``fmi2DoStep`` of one instance, called directly."""

    def __init__(self, instance: FmuInstance):
        self.instance = instance
        self._do_step = _function(instance.fmu.dll, "fmi2DoStep", _DO_STEP)
        self._component = _pointer(instance.fmu.component)

    def __call__(self, t: float, h: float) -> None:
        status = self._do_step(self._component, t, h, 1)
        if status > _WARNING:
            self.instance.t = t
            raise FmuError(self.instance.name, "doStep", t, list(self.instance.messages), status)


class Fmi3Stepper:
    """``fmi3DoStep`` of one instance, called directly; its out-arguments checked after every step
    (:func:`cosim.fmu.hosting_fmi3.step_flags`)."""

    def __init__(self, instance: FmuInstance):
        self.instance = instance
        self._do_step = _function(instance.fmu.dll, "fmi3DoStep", _DO_STEP_3)
        self._component = _pointer(instance.fmu.component)
        self._flags = _FFI.new("_Bool[3]")  # eventHandlingNeeded, terminateSimulation, earlyReturn
        self._last = _FFI.new("double *")  # lastSuccessfulTime
        self._event, self._terminate, self._early = self._flags, self._flags + 1, self._flags + 2

    def __call__(self, t: float, h: float) -> None:
        flags = self._flags
        status = self._do_step(self._component, t, h, True, self._event, self._terminate, self._early, self._last)
        if status > _WARNING:
            self.instance.t = t
            raise FmuError(self.instance.name, "doStep", t, list(self.instance.messages), status, 3)
        if flags[0] or flags[1] or flags[2]:
            step_flags(self.instance, t, flags[0], flags[1], flags[2], self._last[0])


def stepper(instance: FmuInstance) -> Stepper | Fmi3Stepper:
    """The direct step call of an instance's FMI version."""
    return Stepper(instance) if instance.fmi == 2 else Fmi3Stepper(instance)
