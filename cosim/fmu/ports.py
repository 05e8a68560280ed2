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

_WARNING = 1  # fmi2Warning: the last status that is not a failure
_C_TYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int}
_FFI = cffi.FFI()
# fmi2Status f(fmi2Component, const fmi2ValueReference*, size_t, value*), the values by address.
_BY_ADDRESS = "int(*)(void *, void *, size_t, intptr_t)"
_DO_STEP = "int(*)(void *, double, double, int)"


def _function(dll, name: str, prototype: str):
    return _FFI.cast(prototype, ctypes.cast(getattr(dll, name), ctypes.c_void_p).value)


def _pointer(address: int):
    return _FFI.cast("void *", address)


class Port:
    """A fixed group of variables of one type, read or written with one call."""

    def __init__(self, instance: FmuInstance, names: tuple[str, ...] | list[str], kind: str = "Real"):
        if kind not in _C_TYPES:
            raise ValueError(f"a port carries Real or Integer variables, not {kind!r}")
        self.instance, self.names, self.kind = instance, tuple(names), kind
        for name in self.names:
            declared = instance.variables[name].type if name in instance.variables else None
            if declared != kind:
                raise ValueError(f"{instance.name}: {name!r} is {declared or 'no variable'}, not {kind}")
        self.n = len(self.names)
        self._vr = (ctypes.c_uint * self.n)(*(instance.vr(name) for name in self.names))
        self.vr = _pointer(ctypes.addressof(self._vr))
        self.values = (_C_TYPES[kind] * self.n)()  # the port's own buffer, for get() and set()
        self._buffer = ctypes.addressof(self.values)
        self.component = _pointer(instance.fmu.component)
        self._get = _function(instance.fmu.dll, f"fmi2Get{kind}", _BY_ADDRESS)
        self._set = _function(instance.fmu.dll, f"fmi2Set{kind}", _BY_ADDRESS)

    def get_at(self, address: int) -> None:
        """Write the values to memory at ``address`` (n doubles or ints)."""
        status = self._get(self.component, self.vr, self.n, address)
        if status > _WARNING:
            self._fail(f"get{self.kind}", status)

    def set_at(self, address: int) -> None:
        """Set the values from memory at ``address``."""
        status = self._set(self.component, self.vr, self.n, address)
        if status > _WARNING:
            self._fail(f"set{self.kind}", status)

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
                       list(self.instance.messages), status)


class CallSequence:
    """Port calls made together at every step, each at its offset from one row's address: the
    exchange of a communication point as one call, without a Python method per FMI call."""

    def __init__(self, calls: list[tuple[Port, str, int]]):
        """``calls``: ``(port, "get" or "set", byte offset in the row)``, in the order to make them."""
        self.calls = [(port._get if direction == "get" else port._set, port.component, port.vr, port.n, offset,
                       port, f"{direction}{port.kind}") for port, direction, offset in calls]

    def __call__(self, row: int) -> None:
        for function, component, vr, n, offset, port, call in self.calls:
            status = function(component, vr, n, row + offset)
            if status > _WARNING:
                port._fail(call, status)


class TableCalls:
    """Port calls made together at every step ``k``, each on memory at ``base + k * stride`` (a row
    of a table, or with stride 0 a fixed buffer): a master's exchange over preallocated tables."""

    def __init__(self, calls: list[tuple[Port, str, int, int]]):
        """``calls``: ``(port, "get" or "set", base address, stride in bytes)``, in the order to make them."""
        self.calls = [(port._get if direction == "get" else port._set, port.component, port.vr, port.n, base, stride,
                       port, f"{direction}{port.kind}") for port, direction, base, stride in calls]

    def __call__(self, k: int) -> None:
        for function, component, vr, n, base, stride, port, call in self.calls:
            status = function(component, vr, n, base + k * stride)
            if status > _WARNING:
                port._fail(call, status)


class Steppers:
    """``fmi2DoStep`` of several instances from the same time, called directly in order."""

    def __init__(self, instances: list[FmuInstance]):
        self.calls = [(_function(i.fmu.dll, "fmi2DoStep", _DO_STEP), _pointer(i.fmu.component), i) for i in instances]

    def __call__(self, t: float, h: float) -> None:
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
