"""Argument checks shared by every layer: each refuses a bad value with a ValueError that names
the function (or option), the argument and the value, numbers printed as numbers."""

from __future__ import annotations

import math

import numpy as np


def number(value) -> str:
    """A value as a person reads it: ``3.002``, not ``np.float64(3.002)``."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return repr(value)


def require(where: str, name: str, value, ok: bool, what: str) -> None:
    if not ok:
        raise ValueError(f"{where}: {name} = {number(value)} must be {what}")


def _is_real(value) -> bool:
    return not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, float, np.integer, np.floating))


def finite(where: str, name: str, value) -> float:
    require(where, name, value, _is_real(value) and math.isfinite(value), "a finite number")
    return float(value)


def positive(where: str, name: str, value) -> float:
    require(where, name, value, _is_real(value) and math.isfinite(value) and value > 0.0, "a finite number > 0")
    return float(value)


def finite_array(where: str, name: str, x, min_size: int = 1, ndim: int | None = None) -> np.ndarray:
    """``x`` as a float array, refused when too short, of the wrong dimension or not finite."""
    arr = np.asarray(x, dtype=float)
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{where}: {name} must be {ndim}-D, got shape {arr.shape}")
    if arr.size < min_size:
        raise ValueError(f"{where}: {name} has {arr.size} samples, needs at least {min_size}")
    bad = ~np.isfinite(arr)
    if bad.any():
        first = int(np.flatnonzero(bad.ravel())[0])
        raise ValueError(f"{where}: {name} holds {int(bad.sum())} non-finite values (first at flat index {first}: "
                         f"{float(arr.ravel()[first])!r})")
    return arr
