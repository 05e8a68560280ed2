"""Equations of state of nitrogen behind one interface.

Every gas model answers, per kilogram and in SI units:

- ``pressure(T, v)``              absolute pressure [Pa] at temperature T [K], specific volume v [m^3/kg]
- ``dp_dT(T, v)``                 (dp/dT) at constant v [Pa/K]
- ``cv(T, v)``                    specific heat at constant volume [J/(kg K)]
- ``specific_volume(p, T)``       v [m^3/kg] from (p, T), by a safeguarded Newton iteration
- ``state(T, v)``                 ``(p, T * dp_dT, cv)`` in one call: what the energy equation needs,
                                  computed with shared sub-expressions (the hot path)

Each model refuses states outside its valid range with :class:`GasStateError` naming the state.

The BWR constants printed in the seed are corrupted (c and C0 lost their exponent signs); the
default set is Cooper & Goldfrank (1967) as tabulated by Moran & Shapiro, converted to Pa and
per-kg units (``docs/model.md``, section 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import GasStateError

#: Specific gas constant of nitrogen used with the BWR constants (8314.46 / 28.0134), J/(kg K).
R_N2 = 296.80


@dataclass(frozen=True)
class BWRConstants:
    """Benedict-Webb-Rubin constants, per kilogram, SI (p in Pa, v in m^3/kg, T in K)."""

    a: float
    A0: float
    b: float
    B0: float
    c: float
    C0: float
    alpha: float
    gamma: float
    R: float = R_N2


#: Cooper & Goldfrank (1967), Moran & Shapiro table, converted to SI per kg. The default.
BWR_NITROGEN = BWRConstants(
    a=0.115541, A0=136.043, b=2.96655e-6, B0=1.45431e-3,
    c=3357.51, C0=1.04059e6, alpha=5.78615e-9, gamma=6.75374e-6,
)

#: The set as printed in the seed (section 3.2.1). Kept only to show that it is wrong:
#: it misses CoolProp by up to several per cent in pressure.
BWR_NITROGEN_SEED_PRINTED = BWRConstants(
    a=0.15703387, A0=136.0474619, b=2.96625e-6, B0=0.001454417,
    c=7.3806143e-5, C0=1.0405873e-6, alpha=5.7863972e-9, gamma=6.7539311e-6,
)

# Jacobsen et al. ideal-gas heat capacity of nitrogen (seed eq. 3-3; constants: docs/model.md, section 3.2).
_N1, _N2, _N3 = -837.079888737, 37.9147114487, -0.601737844275
_N4, _N5, _N6 = 3.50418363823, -8.74955653028e-6, 1.48958507239e-8
_N7, _N8, _N9 = -2.56370354277e-12, 1.00773735767, 3353.4061
_N4_MINUS_1 = _N4 - 1.0


def cv_ideal_nitrogen(T: float, R: float = R_N2) -> float:
    """Ideal-gas c_v of nitrogen [J/(kg K)] from the Jacobsen correlation (seed eq. 3-3)."""
    return _cv_ideal(T, 1.0 / T, R)


def _cv_ideal(T: float, iT: float, R: float) -> float:
    """:func:`cv_ideal_nitrogen` given iT = 1/T as well, which the BWR state shares.

    ``N1/T^3 + N2/T^2 + N3/T`` in Horner form on 1/T, ``N8 y^2 e^y / (e^y - 1)^2`` as
    ``N8 r r e^y`` with ``r = y / (e^y - 1)``: one division instead of five and no pow, on the
    hot path (gas.c does the same operations in the same order, so the flavours agree bit for bit).
    """
    y = _N9 * iT
    ey = math.exp(y)
    r = y / (ey - 1.0)
    return R * (
        ((_N1 * iT + _N2) * iT + _N3) * iT + _N4_MINUS_1
        + T * (_N5 + T * (_N6 + T * _N7))
        + _N8 * r * r * ey
    )


class GasModel:
    """Interface of a gas model; subclasses implement :meth:`state` and :meth:`_dp_dw`."""

    name = "gas"
    R = R_N2
    #: Valid range; :meth:`check` refuses states outside it.
    T_min = 100.0
    T_max = 1000.0
    rho_max = 700.0  # kg/m^3

    def check_temperature(self, T: float, context: str = "") -> None:
        if not (self.T_min <= T <= self.T_max):
            raise GasStateError(
                f"{self.name}: gas temperature T = {T!r} K outside the valid range "
                f"[{self.T_min}, {self.T_max}] K{context}"
            )

    def check(self, T: float, v: float) -> None:
        """Raise :class:`GasStateError` if (T, v) is outside this model's valid range."""
        if not (self.T_min <= T <= self.T_max):
            self.check_temperature(T, f" (v = {v!r} m^3/kg)")
        if not (v * self.rho_max >= 1.0):
            raise GasStateError(
                f"{self.name}: gas specific volume v = {v!r} m^3/kg (density "
                f"{(1.0 / v) if v > 0 else float('nan'):.6g} kg/m^3) outside the valid range "
                f"(density up to {self.rho_max} kg/m^3) at T = {T!r} K"
            )

    def state(self, T: float, v: float) -> tuple[float, float, float]:
        """Return ``(p, T * (dp/dT)_v, c_v)`` at (T, v)."""
        raise NotImplementedError

    def pressure(self, T: float, v: float) -> float:
        return self.state(T, v)[0]

    def dp_dT(self, T: float, v: float) -> float:
        return self.state(T, v)[1] / T

    def cv(self, T: float, v: float) -> float:
        return self.state(T, v)[2]

    def _dp_dw(self, T: float, w: float) -> float:
        """(dp/d rho) at constant T, rho = 1/v: used by the inversion."""
        raise NotImplementedError

    def specific_volume(self, p: float, T: float) -> float:
        """Specific volume [m^3/kg] at pressure p [Pa] and temperature T [K].

        Newton's method on density, started from the ideal gas and kept inside a bracket
        that shrinks with every iterate (bisection whenever Newton leaves it), so it converges
        wherever the isotherm is monotonic in the valid range. No scipy: this must port to C.
        """
        if not (math.isfinite(p) and p > 0.0):
            raise GasStateError(f"{self.name}: cannot invert for pressure p = {p!r} Pa (must be > 0)")
        self.check_temperature(T)
        lo, hi = 0.0, self.rho_max
        if self.pressure(T, 1.0 / hi) < p:
            raise GasStateError(
                f"{self.name}: pressure p = {p!r} Pa at T = {T!r} K needs a density above the "
                f"valid limit {self.rho_max} kg/m^3"
            )
        w = min(p / (self.R * T), 0.5 * hi)
        for _ in range(200):
            f = self.pressure(T, 1.0 / w) - p
            if f > 0.0:
                hi = w
            else:
                lo = w
            if abs(f) <= 1e-13 * p:
                return 1.0 / w
            slope = self._dp_dw(T, w)
            w_new = w - f / slope if slope > 0.0 else 0.5 * (lo + hi)
            if not (lo < w_new < hi):
                w_new = 0.5 * (lo + hi)
            if abs(w_new - w) <= 1e-15 * w:
                return 1.0 / w_new
            w = w_new
        raise GasStateError(f"{self.name}: no convergence inverting p = {p!r} Pa at T = {T!r} K")


class BWRGas(GasModel):
    """Benedict-Webb-Rubin nitrogen (seed eq. 3-2) with an analytic (dp/dT)_v.

    ``real_gas_cv=True`` (default) adds the BWR departure function to the ideal-gas c_v;
    ``False`` reproduces the seed, which drops it (an error of about +3 % at 9.42 MPa, 293 K).
    """

    T_min = 150.0
    T_max = 600.0
    rho_max = 600.0

    def __init__(self, constants: BWRConstants = BWR_NITROGEN, real_gas_cv: bool = True):
        self.k = constants
        self.R = constants.R
        self.real_gas_cv = real_gas_cv
        self._c_over_gamma = constants.c / constants.gamma  # once, not per call: the same bits
        self._a_alpha = constants.a * constants.alpha  # a alpha w3 w3 and 2 C0 iT2 evaluate left to right:
        self._two_C0 = 2.0 * constants.C0  # the products of constants first, so these are the same bits
        self.name = "bwr" if real_gas_cv else "bwr_seed_cv"

    def state(self, T: float, v: float) -> tuple[float, float, float]:
        k = self.k
        self.check(T, v)
        w = 1.0 / v
        w2 = w * w
        w3 = w2 * w
        gw2 = k.gamma * w2
        e = math.exp(-gw2)
        RT = k.R * T
        iT = 1.0 / T
        iT2 = iT * iT
        exp_term = k.c * w3 * (1.0 + gw2) * e * iT2
        p = (RT * w + (k.B0 * RT - k.A0 - k.C0 * iT2) * w2 + (k.b * RT - k.a) * w3
             + self._a_alpha * w3 * w3 + exp_term)
        T_dpdT = RT * w + (k.B0 * RT + self._two_C0 * iT2) * w2 + k.b * RT * w3 - 2.0 * exp_term
        cv = _cv_ideal(T, iT, k.R)
        if self.real_gas_cv:
            cv += 6.0 * iT2 * iT * (k.C0 * w - self._c_over_gamma * (1.0 - (1.0 + 0.5 * gw2) * e))
        return p, T_dpdT, cv

    def _dp_dw(self, T: float, w: float) -> float:
        k = self.k
        RT = k.R * T
        iT2 = 1.0 / (T * T)
        w2 = w * w
        e = math.exp(-k.gamma * w2)
        return (RT + 2.0 * (k.B0 * RT - k.A0 - k.C0 * iT2) * w + 3.0 * (k.b * RT - k.a) * w2
                + 6.0 * k.a * k.alpha * w2 * w2 * w
                + k.c * iT2 * e * (3.0 * w2 + 3.0 * k.gamma * w2 * w2 - 2.0 * (k.gamma * k.gamma) * (w2 * w2 * w2)))


class IdealGas(GasModel):
    """Ideal-gas nitrogen, p = R T / v, with the Jacobsen ideal-gas c_v."""

    name = "ideal"
    T_min = 100.0
    T_max = 1500.0
    rho_max = 1000.0

    def __init__(self, R: float = R_N2):
        self.R = R

    def state(self, T: float, v: float) -> tuple[float, float, float]:
        self.check(T, v)
        p = self.R * T / v
        return p, p, cv_ideal_nitrogen(T, self.R)

    def _dp_dw(self, T: float, w: float) -> float:
        return self.R * T


class CoolPropGas(GasModel):
    """Reference nitrogen from CoolProp's Span et al. (2000) equation of state (the oracle).

    Needs the optional dependency ``coolprop`` (``pip install .[coolprop]``).
    """

    name = "coolprop"
    T_min = 64.0
    T_max = 1500.0
    rho_max = 900.0

    def __init__(self):
        try:
            import CoolProp  # noqa: PLC0415 - heavy optional dependency, imported on demand
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError(
                "gas_model 'coolprop' needs the CoolProp package: pip install coolprop"
            ) from exc
        self._cp = CoolProp
        self._state = CoolProp.AbstractState("HEOS", "Nitrogen")
        self.R = self._state.gas_constant() / self._state.molar_mass()

    def _update(self, T: float, v: float) -> None:
        self.check(T, v)
        try:
            self._state.update(self._cp.DmassT_INPUTS, 1.0 / v, T)
        except ValueError as exc:
            raise GasStateError(f"coolprop: cannot evaluate T = {T!r} K, v = {v!r} m^3/kg: {exc}") from exc

    def state(self, T: float, v: float) -> tuple[float, float, float]:
        self._update(T, v)
        s = self._state
        cp = self._cp
        return s.p(), T * s.first_partial_deriv(cp.iP, cp.iT, cp.iDmass), s.cvmass()

    def _dp_dw(self, T: float, w: float) -> float:
        self._update(T, 1.0 / w)
        cp = self._cp
        return self._state.first_partial_deriv(cp.iP, cp.iDmass, cp.iT)

    def specific_volume(self, p: float, T: float) -> float:
        if not (math.isfinite(p) and p > 0.0):
            raise GasStateError(f"coolprop: cannot invert for pressure p = {p!r} Pa (must be > 0)")
        try:
            self._state.update(self._cp.PT_INPUTS, p, T)
        except ValueError as exc:
            raise GasStateError(f"coolprop: cannot evaluate p = {p!r} Pa, T = {T!r} K: {exc}") from exc
        return 1.0 / self._state.rhomass()

    def isentropic_exponent(self, T: float, v: float) -> float:
        """-(v/p) (dp/dv)_s: the exponent of the local isentrope."""
        self._update(T, v)
        s = self._state
        cp = self._cp
        return s.rhomass() / s.p() * s.first_partial_deriv(cp.iP, cp.iDmass, cp.iSmass)


#: Names accepted by :func:`make_gas_model` (the thermal models; polytropic models live in accumulator.py).
THERMAL_GAS_MODELS = ("bwr", "bwr_seed_cv", "ideal", "coolprop")


def make_gas_model(name: str) -> GasModel:
    """Build the gas model called ``name`` (one of :data:`THERMAL_GAS_MODELS`)."""
    if name == "bwr":
        return BWRGas()
    if name == "bwr_seed_cv":
        return BWRGas(real_gas_cv=False)
    if name == "ideal":
        return IdealGas()
    if name == "coolprop":
        return CoolPropGas()
    raise ValueError(f"gas_model = {name!r} is not a thermal gas model; choose one of {THERMAL_GAS_MODELS}")
