"""Batched, preallocated FMI calls for a step loop: one ``fmi2SetReal``/``fmi2GetReal`` per group
of variables, straight into the FMU's functions with ctypes arrays made once.

fmpy's ``setReal(vrs, values)`` builds two ctypes arrays and goes through a Python wrapper on
every call; at 1 ms steps with nine calls per step that costs more than a native FMU's physics.
A port holds the value-reference array and a value buffer, and checks the status itself, raising
:class:`~cosim.fmu.hosting.FmuError` with the FMU's last log messages as
:class:`~cosim.fmu.hosting.FmuInstance` does.
"""

from __future__ import annotations

import ctypes

from cosim.fmu.hosting import FmuError, FmuInstance

_WARNING = 1  # fmi2Warning: the last status that is not a failure
_C_TYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int}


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
        n = len(self.names)
        self.vr = (ctypes.c_uint * n)(*(instance.vr(name) for name in self.names))
        self.values = (_C_TYPES[kind] * n)()
        self.n = n
        dll, self._component = instance.fmu.dll, instance.fmu.component
        self._get = getattr(dll, f"fmi2Get{kind}")
        self._set = getattr(dll, f"fmi2Set{kind}")

    def get(self) -> list:
        status = self._get(self._component, self.vr, self.n, self.values)
        if status > _WARNING:
            self._fail(f"get{self.kind}", status)
        return self.values[:]

    def set(self, *values) -> None:
        buffer = self.values
        for i, value in enumerate(values):
            buffer[i] = value
        status = self._set(self._component, self.vr, self.n, buffer)
        if status > _WARNING:
            self._fail(f"set{self.kind}", status)

    def _fail(self, call: str, status: int) -> None:
        raise FmuError(self.instance.name, f"{call}({', '.join(self.names)})", self.instance.t,
                       list(self.instance.messages), status)


class Stepper:
    """``fmi2DoStep`` of one instance, called directly."""

    def __init__(self, instance: FmuInstance):
        self.instance = instance
        self._do_step = instance.fmu.dll.fmi2DoStep
        self._component = instance.fmu.component

    def __call__(self, t: float, h: float) -> None:
        self.instance.t = t
        status = self._do_step(self._component, t, h, 1)
        if status > _WARNING:
            raise FmuError(self.instance.name, "doStep", t, list(self.instance.messages), status)
