"""Typed, checked parameters of the strut (defaults: the seed's SDOF rig, ``SDOFsim.m``).

Each field carries its unit, its range and a one-line description in its metadata; the ranges
are checked at construction, and :meth:`StrutParameters.from_mapping` refuses unknown keys.
The FMU's variable table is generated from the same metadata.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Mapping

from .errors import InvalidParameterError

GAS_MODELS = ("bwr", "bwr_seed_cv", "ideal", "coolprop", "polytropic", "anelastic")

_INF = math.inf


def _p(default, unit: str, low: float, high: float, description: str, low_open: bool = False):
    """A real parameter with its unit, closed range [low, high] (or (low, high] if low_open)."""
    return field(default=default, metadata=dict(unit=unit, min=low, max=high, low_open=low_open,
                                                description=description))


@dataclass(frozen=True)
class StrutParameters:
    # --- gas charge and heat transfer -------------------------------------------------------
    p_static: float = _p(9.42e6, "Pa", 0.0, 1.0e8, "static gas pressure (absolute)", True)
    T_static: float = _p(293.0, "K", 0.0, 1000.0, "gas temperature at the static charge", True)
    T_ambient: float = _p(293.0, "K", 0.0, 1000.0, "ambient temperature of the heat transfer", True)
    V1_static: float = _p(0.35e-3, "m3", 0.0, 1.0, "static gas volume, accumulator 1 (always connected)", True)
    V2_static: float = _p(0.60e-3, "m3", 0.0, 1.0, "static gas volume, accumulator 2 (behind the spring valve)", True)
    tau_thermal: float = _p(6.0, "s", 0.0, 1.0e6, "thermal time constant of the accumulators", True)
    gas_model: str = field(default="bwr", metadata=dict(
        unit="", choices=GAS_MODELS, description="gas model: " + ", ".join(GAS_MODELS)))
    polytropic_n: float = _p(1.6, "1", 1.0, 2.0, "polytropic exponent (gas_model polytropic/anelastic)")
    anelastic_k1: float = _p(3.0e3, "N/m", 0.0, 1.0e9, "anelastic series spring, at the strut", True)
    anelastic_c: float = _p(2.5e3, "N.s/m", 0.0, 1.0e9, "anelastic series damper, at the strut", True)
    V_floor_fraction: float = _p(0.1, "1", 0.0, 1.0,
                                 "gas volume floor as a fraction of the static volume (bottoming)", True)
    # --- strut and oil ----------------------------------------------------------------------
    d_piston: float = _p(0.065, "m", 0.0, 1.0, "strut piston diameter", True)
    d_pipe: float = _p(0.0245, "m", 0.0, 1.0, "pipe bore (all three pipes)", True)
    l_pipe: float = _p(0.3, "m", 0.0, 100.0, "pipe length (each pipe)", True)
    rho_oil: float = _p(917.0, "kg/m3", 0.0, 2.0e4, "oil density", True)
    R_flow: float = _p(6.769e7, "Pa.s/m3", 0.0, 1.0e12,
                       "linear flow loss per branch (seed SDOFsim.m: 745.3 N s/m at the piston)")
    m_piston: float = _p(10.0, "kg", 0.0, 1.0e4, "strut piston mass (reported in the added mass)")
    # --- friction and end stops -------------------------------------------------------------
    F_coulomb: float = _p(200.0, "N", 0.0, 1.0e6, "peak dry friction, bearings and seals lumped")
    v_friction: float = _p(1.0e-3, "m/s", 0.0, 10.0, "speed scale of the tanh-smoothed friction", True)
    x_min: float = _p(-0.10, "m", -10.0, 0.0, "compression end stop (extension coordinate)")
    x_max: float = _p(0.10, "m", 0.0, 10.0, "rebound end stop")
    k_stop: float = _p(1.0e6, "N/m", 0.0, 1.0e12, "end-stop stiffness at contact", True)
    stop_progression: float = _p(0.01, "m", 0.0, 10.0, "penetration that doubles the end-stop stiffness", True)
    stop_max_penetration: float = _p(0.03, "m", 0.0, 10.0,
                                     "penetration of an end stop that is refused as driven past the stroke", True)
    # --- damper ---------------------------------------------------------------------------------
    damper_fitted: bool = field(default=True, metadata=dict(
        unit="", description="damper pack present (False: the characterisation rig)"))
    damper_table: str = field(default="", metadata=dict(
        unit="", description="CSV file of the damper tables (v, D_on, D_off); empty = built-in"))
    # --- valves ---------------------------------------------------------------------------------
    valve_delay_fraction: float = _p(0.5, "1", 0.0, 1.0, "delay as a fraction of the 5-95 % response time")
    spring_t_response_0: float = _p(0.170, "s", -_INF, _INF,
                                    "spring valve opening (stiff to soft, measured: seed 4.5.2): response time "
                                    "at zero force difference")
    spring_t_response_slope: float = _p(1.0e-5, "s/N", -_INF, _INF,
                                        "spring valve opening: decrease of the response time per N of force "
                                        "difference")
    spring_t_response_min: float = _p(0.070, "s", 0.0, 10.0, "spring valve opening: shortest response time")
    spring_t_response_max: float = _p(0.170, "s", 0.0, 10.0, "spring valve opening: longest response time")
    damper_t_response_fast: float = _p(0.040, "s", -_INF, _INF,
                                       "damper valve closing (soft to hard, measured: seed 4.5.2): response time "
                                       "at and above the knee speed")
    damper_t_response_curvature: float = _p(0.42, "s.s2/m2", -_INF, _INF,
                                            "damper valve closing: curvature of the response parabola")
    damper_v_knee: float = _p(0.5, "m/s", 0.0, 100.0, "damper valve closing: speed where the parabola ends", True)
    damper_t_response_min: float = _p(0.040, "s", 0.0, 10.0, "damper valve closing: shortest response time")
    damper_t_response_max: float = _p(0.145, "s", 0.0, 10.0, "damper valve closing: longest response time")
    spring_cmd_start: int = field(default=0, metadata=dict(
        unit="", min=0, max=1, description="spring valve state at t = 0 (1 = stiff)"))
    damper_cmd_start: int = field(default=0, metadata=dict(
        unit="", min=0, max=1, description="damper valve state at t = 0 (1 = hard)"))
    # --- numerics ---------------------------------------------------------------------------
    max_step: float = _p(1.0e-3, "s", 0.0, 0.01,
                         "longest internal integration step (RK4); the flow mode needs < 0.01 s", True)
    # --- valves, the unmeasured direction of each (assumptions: docs/parameters.md) -------------
    spring_close_t_response_0: float = _p(0.130, "s", -_INF, _INF,
                                          "spring valve closing (soft to stiff; assumed: seed 3.2.5's 'approximately "
                                          "130 ms' with the valve open): response time at zero force difference")
    spring_close_t_response_slope: float = _p(1.0e-5, "s/N", -_INF, _INF,
                                              "spring valve closing (assumed: the opening slope): decrease of the "
                                              "response time per N of force difference")
    spring_close_t_response_min: float = _p(0.070, "s", 0.0, 10.0,
                                            "spring valve closing (assumed: as opening): shortest response time")
    spring_close_t_response_max: float = _p(0.130, "s", 0.0, 10.0,
                                            "spring valve closing (assumed: seed 3.2.5): longest response time")
    damper_open_t_response_fast: float = _p(0.040, "s", -_INF, _INF,
                                            "damper valve opening (hard to soft; assumed: as closing): response "
                                            "time at and above the knee speed")
    damper_open_t_response_curvature: float = _p(0.42, "s.s2/m2", -_INF, _INF,
                                                 "damper valve opening (assumed: as closing): curvature of the "
                                                 "response parabola")
    damper_open_v_knee: float = _p(0.5, "m/s", 0.0, 100.0,
                                   "damper valve opening (assumed: as closing): speed where the parabola ends", True)
    damper_open_t_response_min: float = _p(0.040, "s", 0.0, 10.0,
                                           "damper valve opening (assumed: as closing): shortest response time")
    damper_open_t_response_max: float = _p(0.145, "s", 0.0, 10.0,
                                           "damper valve opening (assumed: as closing): longest response time")
    # --- spring valve pressure drop and rebound cavitation (assumptions: docs/parameters.md) ----
    spring_valve_Q_rated: float = _p(1000.0 / 60000.0, "m3/s", 0.0, 1.0,
                                     "rated flow of the spring valve (seed 4.5.1: 1000 l/min)", True)
    spring_valve_dp_rated: float = _p(5.0e5, "Pa", 0.0, 1.0e8,
                                      "pressure drop of the open spring valve at its rated flow: dp = k Q|Q|, "
                                      "k = dp_rated / Q_rated^2 (assumed 5 bar; the seed gives none); 0: no drop")
    damper_annulus_area: float = _p(1.47e-3, "m2", 0.0, 1.0,
                                    "effective annulus area of the damper pack in rebound: rebound damping is at "
                                    "most (p_static - p_vapour) times it, where the oil would cavitate (seed 4.4.2; "
                                    "assumed: a 50 mm piston on a 25 mm rod); 0: no limit")
    p_vapour: float = _p(1.0e3, "Pa", 0.0, 1.0e6, "oil vapour (air-release) pressure, absolute, of the rebound "
                                                  "cavitation limit")
    # --- damper table scales (calibration: the measured tables are lost; 1 = the tables as given) --
    damper_scale_hard_compression: float = _p(1.0, "1", 0.0, 100.0,
                                              "factor on the hard (on) table's force in compression (v < 0)", True)
    damper_scale_hard_rebound: float = _p(1.0, "1", 0.0, 100.0,
                                          "factor on the hard (on) table's force in rebound (v > 0)", True)
    damper_scale_soft_compression: float = _p(1.0, "1", 0.0, 100.0,
                                              "factor on the soft (off) table's force in compression (v < 0)", True)
    damper_scale_soft_rebound: float = _p(1.0, "1", 0.0, 100.0,
                                          "factor on the soft (off) table's force in rebound (v > 0)", True)

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            meta = f.metadata
            if "choices" in meta:
                if value not in meta["choices"]:
                    raise InvalidParameterError(f"{f.name} = {value!r} must be one of {meta['choices']}")
                continue
            if f.type in ("bool", bool):
                if not isinstance(value, bool):
                    raise InvalidParameterError(f"{f.name} = {value!r} must be True or False")
                continue
            if f.type in ("str", str):
                if not isinstance(value, str):
                    raise InvalidParameterError(f"{f.name} = {value!r} must be a string")
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InvalidParameterError(f"{f.name} = {value!r} must be a number")
            if f.type in ("int", int) and value != int(value):
                raise InvalidParameterError(f"{f.name} = {value!r} must be an integer")
            low, high = meta["min"], meta["max"]
            ok = math.isfinite(value) and value <= high and (value > low if meta.get("low_open") else value >= low)
            if not ok:
                bracket = "(" if meta.get("low_open") else "["
                raise InvalidParameterError(
                    f"{f.name} = {value!r} {meta['unit']} outside its range {bracket}{low}, {high}]".replace("  ", " ")
                )
        if self.x_min >= self.x_max:
            raise InvalidParameterError(f"x_min = {self.x_min!r} m must be below x_max = {self.x_max!r} m")
        if self.spring_t_response_min > self.spring_t_response_max:
            raise InvalidParameterError(
                f"spring_t_response_min = {self.spring_t_response_min!r} s exceeds "
                f"spring_t_response_max = {self.spring_t_response_max!r} s")
        if self.p_vapour >= self.p_static:
            raise InvalidParameterError(
                f"p_vapour = {self.p_vapour!r} Pa must be below p_static = {self.p_static!r} Pa")
        for prefix in ("damper_t_response", "spring_close_t_response", "damper_open_t_response"):
            low, high = getattr(self, f"{prefix}_min"), getattr(self, f"{prefix}_max")
            if low > high:
                raise InvalidParameterError(f"{prefix}_min = {low!r} s exceeds {prefix}_max = {high!r} s")

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], base: "StrutParameters | None" = None) -> "StrutParameters":
        """Parameters from a mapping (a parsed parameter file); unknown keys are an error."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise InvalidParameterError(f"unknown strut parameter(s) {unknown}; known: {sorted(known)}")
        return replace(base or cls(), **dict(values))

    def with_changes(self, **changes: Any) -> "StrutParameters":
        return self.from_mapping(changes, base=self)

    @property
    def A_piston(self) -> float:
        return math.pi / 4.0 * self.d_piston**2

    @property
    def k_spring_valve(self) -> float:
        """Quadratic drop coefficient of the open spring valve, ``dp_rated / Q_rated^2`` [Pa s^2/m^6]."""
        return self.spring_valve_dp_rated / self.spring_valve_Q_rated**2

    @property
    def F_cavitation(self) -> float:
        """Largest rebound damping force before the oil cavitates, ``(p_static - p_vapour) A_annulus``."""
        return (self.p_static - self.p_vapour) * self.damper_annulus_area

    @property
    def F_static(self) -> float:
        """Strut force at the static charge, ``p_static A``."""
        return self.p_static * self.A_piston


def sdof_rig() -> StrutParameters:
    """The seed's single-degree-of-freedom rig (``SDOFsim.m``): the defaults."""
    return StrutParameters()


def characterisation_rig() -> StrutParameters:
    """The seed's characterisation rig (``hidropsim.m``): 6.33 MPa, 0.33 l + 0.70 l, no damper."""
    return StrutParameters(p_static=6.33e6, V1_static=0.33e-3, V2_static=0.70e-3, damper_fitted=False)


def parameter_table_markdown() -> str:
    """The parameters as a Markdown table (name, default, unit, range, meaning): docs/parameters.md."""
    lines = ["| name | default | unit | range | meaning |", "|---|---|---|---|---|"]
    for f in fields(StrutParameters):
        meta = f.metadata
        if "choices" in meta:
            span = ", ".join(meta["choices"])
        elif "min" in meta:
            span = f"{'(' if meta.get('low_open') else '['}{meta['min']:g}, {meta['max']:g}]"
        else:
            span = ""
        default = f"`{f.default!r}`" if isinstance(f.default, str) else f"{f.default!r}"
        lines.append(f"| `{f.name}` | {default} | {meta['unit']} | {span} | {meta['description']} |")
    return "\n".join(lines) + "\n"
