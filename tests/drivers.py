"""Small drivers shared by the tests: prescribed motions for the physics, a sine drive for an FMU."""

from __future__ import annotations

import contextlib
import math
import sys

import numpy as np
from strut_physics import Strut

RECORDED = ("F", "F_gas", "p1", "p2", "p_junction", "T1", "T2", "V1", "V2", "Q1", "Q2", "spring_state",
            "damper_state")


def drive(strut: Strut, h: float, n: int, motion, spring=0, damper=0, record=RECORDED):
    """Step the strut over t_k = k h, k = 0..n, with x, v = motion(t); spring/damper constant
    or callables of t. Returns a dict of arrays of the outputs at each t_k plus time, x, v."""
    out = {name: np.empty(n + 1) for name in record}
    out["time"] = h * np.arange(n + 1)
    out["x"] = np.empty(n + 1)
    out["v"] = np.empty(n + 1)
    for k in range(n + 1):
        t = k * h
        x, v = motion(t)
        o = strut.outputs(x, v)
        out["x"][k], out["v"][k] = x, v
        for name in record:
            out[name][k] = getattr(o, name)
        if k < n:
            s = spring(t) if callable(spring) else spring
            d = damper(t) if callable(damper) else damper
            strut.step(t, h, x, v, s, d)
    return out


def sine(amplitude: float, frequency: float, phase: float = 0.0):
    w = 2.0 * math.pi * frequency
    return lambda t: (amplitude * math.sin(w * t + phase), amplitude * w * math.cos(w * t + phase))


def ramp(x_end: float, duration: float):
    """Constant-speed move from 0 to x_end over duration, then hold."""
    rate = x_end / duration
    return lambda t: (rate * t, rate) if t < duration else (x_end, 0.0)


def sine_drive(fmu, n: int, h: float = 1e-3, amplitude: float = 0.02, f: float = 1.5,
               k0: int = 0, spring=lambda k: 0, damper=lambda k: 0, names=("F", "p1", "T1")):
    """Drive a strut FMU with x = A sin(2 pi f t) over steps k0 .. k0 + n - 1 of the grid t_k = k h;
    returns the outputs at each step's end (and spring_state)."""
    w = 2.0 * math.pi * f
    rows = []
    for k in range(k0, k0 + n):
        t = k * h
        fmu.set(x=amplitude * math.sin(w * t), v=amplitude * w * math.cos(w * t),
                spring_cmd=spring(k), damper_cmd=damper(k))
        fmu.do_step(t, h)
        t_end = (k + 1) * h
        fmu.set(x=amplitude * math.sin(w * t_end), v=amplitude * w * math.cos(w * t_end))
        rows.append([fmu.get(name) for name in names] + [fmu.get("spring_state")])
    return np.array(rows)


def input_signal(t, **columns):
    """fmpy's ``simulate_fmu`` input table: ``time`` and the columns named, Integer where the name
    ends in ``_cmd`` (the valve commands), Real otherwise."""
    dtype = [("time", float)] + [(name, np.int32 if name.endswith("_cmd") else float) for name in columns]
    sig = np.zeros(len(t), dtype=dtype)
    sig["time"] = t
    for name, values in columns.items():
        sig[name] = values
    return sig


@contextlib.contextmanager
def refused_command_sets(call: str):
    """Around ``fmpy.simulate_fmu(fmi_type="ModelExchange")`` with valve commands in its input
    table: fmpy's root function sets every input, in continuous-time mode, so a changed command
    set there is refused by the FMU (FMI: discrete inputs change in event mode), and fmpy's ctypes
    callback raises, which Python reports as unraisable (docs/native.md, "Driving an ME FMU from
    fmpy"). Yields the list of those refusals of ``call`` (``fmi2SetInteger``, ``fmi3SetInt32``);
    any other unraisable exception in the block fails the test."""
    from fmpy.fmi1 import FMICallException

    caught: list = []
    previous = sys.unraisablehook
    sys.unraisablehook = caught.append
    try:
        yield caught
    finally:
        sys.unraisablehook = previous
    others = [u.exc_value for u in caught
              if not (isinstance(u.exc_value, FMICallException) and str(u.exc_value).startswith(f"{call} failed"))]
    assert not others, f"unexpected errors in fmpy's callbacks: {others!r}"
