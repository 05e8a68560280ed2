"""Floating-piston nitrogen accumulators.

Two kinds share one call, ``evaluate(T, V, dV_dt) -> (p, dT_dt)``:

- :class:`ThermalAccumulator`: fixed gas mass and the thermal-time-constant energy equation of
  Els (1993) after Pourmovahed & Otis (seed eq. 3-1), on any :class:`~strut_physics.gas.GasModel`:
  ``dT/dt = (T_ambient - T)/tau - (T/c_v) (dp/dT)_v dv/dt``;
- :class:`PolytropicAccumulator`: ``p V^n = const`` (seed section 3.4); the temperature is the
  ideal-gas polytropic one, reported but not integrated.

Both refuse a gas volume below their floor with :class:`BottomingError`.
"""

from __future__ import annotations

import math

from .errors import BottomingError, InvalidParameterError
from .gas import GasModel


def _check_charge(p_static: float, T_static: float, V_static: float) -> None:
    for name, value in (("p_static", p_static), ("T_static", T_static), ("V_static", V_static)):
        if not (math.isfinite(value) and value > 0.0):
            raise InvalidParameterError(f"{name} = {value!r} must be finite and > 0")


def _raise_bottoming(name: str, V: float, V_floor: float) -> None:
    raise BottomingError(
        f"accumulator {name}: gas volume {V!r} m^3 below its floor {V_floor!r} m^3 "
        "(the floating piston would bottom out)"
    )


def gas_mass_from_charge(gas: GasModel, p_static: float, T_static: float, V_static: float) -> float:
    """Gas mass [kg] of an accumulator charged to V_static [m^3] at p_static [Pa], T_static [K]."""
    _check_charge(p_static, T_static, V_static)
    return V_static / gas.specific_volume(p_static, T_static)


# No (T, v) equals NaN: the memo of a new accumulator matches nothing.
_EMPTY_MEMO = (math.nan, math.nan, None, math.nan, math.nan, None)


class ThermalAccumulator:
    """Fixed gas mass with the thermal-time-constant energy equation."""

    thermal = True

    def __init__(self, name: str, gas: GasModel, p_static: float, T_static: float,
                 V_static: float, T_ambient: float, tau: float, V_floor: float):
        if not (math.isfinite(tau) and tau > 0.0):
            raise InvalidParameterError(f"tau_thermal = {tau!r} s must be finite and > 0")
        if not (math.isfinite(T_ambient) and T_ambient > 0.0):
            raise InvalidParameterError(f"T_ambient = {T_ambient!r} K must be finite and > 0")
        self.name = name
        self.gas = gas
        self.mass = gas_mass_from_charge(gas, p_static, T_static, V_static)
        self.inv_mass = 1.0 / self.mass
        self.T_ambient = T_ambient
        self.inv_tau = 1.0 / tau
        self.V_floor = V_floor
        self._memo = _EMPTY_MEMO

    def _gas_state(self, T: float, v: float) -> tuple[float, float, float]:
        """``gas.state(T, v)``, remembering the last two states evaluated (newest first).

        A host reads the outputs before each step, at the state the step then starts from, so the
        step's correction of T1 and its first Runge-Kutta stage find their gas states here: 3 of
        the 12 evaluations of a step. A cache of a pure function: the same bits, no state.
        """
        memo = self._memo
        if T == memo[0] and v == memo[1]:
            return memo[2]
        if T == memo[3] and v == memo[4]:
            return memo[5]
        state = self.gas.state(T, v)
        self._memo = (T, v, state, memo[0], memo[1], memo[2])
        return state

    def evaluate(self, T: float, V: float, dV_dt: float) -> tuple[float, float]:
        """Pressure [Pa] and dT/dt [K/s] at gas temperature T, volume V and its rate dV_dt."""
        if not V >= self.V_floor:
            _raise_bottoming(self.name, V, self.V_floor)
        p, T_dpdT, cv = self._gas_state(T, V * self.inv_mass)
        dT_dt = (self.T_ambient - T) * self.inv_tau - T_dpdT / cv * dV_dt * self.inv_mass
        return p, dT_dt

    def temperature(self, T_state: float, V: float) -> float:
        return T_state

    def adiabatic_temperature_change(self, T: float, V: float, dV: float) -> float:
        """Temperature change [K] of a small, fast volume change dV [m^3] from (T, V)."""
        _, T_dpdT, cv = self._gas_state(T, V * self.inv_mass)
        return -T_dpdT / cv * dV * self.inv_mass


class PolytropicAccumulator:
    """``p V^n = p_static V_static^n``: no heat transfer, no temperature state."""

    thermal = False

    def __init__(self, name: str, p_static: float, T_static: float, V_static: float,
                 n: float, V_floor: float):
        _check_charge(p_static, T_static, V_static)
        if not (math.isfinite(n) and 1.0 <= n <= 2.0):
            raise InvalidParameterError(f"polytropic_n = {n!r} must lie in [1, 2]")
        self.name = name
        self.p_static = p_static
        self.T_static = T_static
        self.V_static = V_static
        self.n = n
        self.V_floor = V_floor

    def evaluate(self, T: float, V: float, dV_dt: float) -> tuple[float, float]:
        if not V >= self.V_floor:
            _raise_bottoming(self.name, V, self.V_floor)
        return self.p_static * (self.V_static / V) ** self.n, 0.0

    def temperature(self, T_state: float, V: float) -> float:
        """Ideal-gas polytropic temperature, T V^(n-1) = const."""
        return self.T_static * (self.V_static / V) ** (self.n - 1.0)
