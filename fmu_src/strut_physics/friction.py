"""Smoothed dry friction (seed section 3.3) and progressive end stops."""

from __future__ import annotations

import math


def friction_force(v: float, F_coulomb: float, v_smooth: float) -> float:
    """Strut force [N] of lumped dry friction: ``-F_coulomb tanh(v / v_smooth)``.

    The tanh replaces the sign function so that an integrator does not chatter at v = 0.
    """
    return -F_coulomb * math.tanh(v / v_smooth)


def end_stop_force(x: float, x_min: float, x_max: float, k_stop: float, progression: float) -> float:
    """Strut force [N] of the end stops: zero inside ``[x_min, x_max]``, beyond it
    ``k_stop d (1 + d / progression)`` against the penetration d [m] (a rubber buffer that
    stiffens as it is squeezed)."""
    if x > x_max:
        d = x - x_max
        return -k_stop * d * (1.0 + d / progression)
    if x < x_min:
        d = x_min - x
        return k_stop * d * (1.0 + d / progression)
    return 0.0
