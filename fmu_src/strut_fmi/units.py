"""SI unit strings of the variable tables, and their decomposition into FMI base units.

A unit string is ``num[/den]`` where each side is a ``.``-separated list of symbols with an
optional integer exponent: ``m3/s``, ``Pa.s/m3``, ``s.s2/m2``. ``1`` is dimensionless.
"""

from __future__ import annotations

import re

BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

# Derived symbols in base units (exponents of BASE_UNITS by name).
_SYMBOLS = {
    "kg": {"kg": 1},
    "m": {"m": 1},
    "s": {"s": 1},
    "K": {"K": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "rad": {"rad": 1},
    "Hz": {"s": -1},
}

_TOKEN = re.compile(r"^([A-Za-z]+)(-?\d+)?$")


def base_exponents(unit: str) -> dict[str, int]:
    """Exponents of the base units in ``unit``; zero exponents are left out."""
    if unit == "1":
        return {}
    numerator, _, denominator = unit.partition("/")
    exponents: dict[str, int] = {}
    for side, sign in ((numerator, 1), (denominator, -1)):
        if not side:
            continue
        for token in side.split("."):
            match = _TOKEN.match(token)
            if not match or match.group(1) not in _SYMBOLS:
                raise ValueError(f"unit {unit!r}: cannot read {token!r} (known symbols: {sorted(_SYMBOLS)})")
            power = int(match.group(2) or 1) * sign
            for base, k in _SYMBOLS[match.group(1)].items():
                exponents[base] = exponents.get(base, 0) + k * power
    return {base: k for base, k in exponents.items() if k != 0}
