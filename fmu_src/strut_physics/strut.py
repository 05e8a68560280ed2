"""The strut: two accumulators, oil flow, damper, valves, friction and end stops.

Inputs: strut extension ``x`` [m] (+ rebound) and its rate ``v`` [m/s], and the two valve
commands (``spring_cmd`` 1 = stiff, accumulator 2 isolated; ``damper_cmd`` 1 = hard).

State (:data:`STATE_NAMES`): gas temperatures ``T1``, ``T2`` [K], gas volume ``V2`` [m^3],
branch flow ``Q2`` [m^3/s] and the anelastic series-damper displacement ``y`` [m]. ``V1`` is not
a state: oil is incompressible, so ``V1 + V2 - A x`` is constant and ``V1`` follows from ``x``
and ``V2`` exactly, whatever the run length (no drift).

Integration (:meth:`Strut.step`): classical fourth-order Runge-Kutta with a fixed internal step
(``max_step``, default 1 ms, a whole number of them per communication step), the input held as
``x(t) = x_k + v_k (t - t_k)`` across the step. Valves are updated between internal steps, so
a switch lands on the internal grid. A change of ``v`` between communication steps splits
between the two branches in inverse proportion to their inertances (the exact integral of the
``L1 dQ0/dt`` term). The stepping path uses only ``math``: a C port can reproduce it to
round-off.

The strut force leaves out the terms in the strut acceleration (piston and oil inertia); they
are reported as :attr:`StrutOutputs.m_added` for the host to add to the mass it drives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import hydraulics
from .accumulator import PolytropicAccumulator, ThermalAccumulator
from .damper import DamperTables, default_tables
from .errors import InvalidInputError, StrokeLimitError, StrutModelError
from .friction import end_stop_force, friction_force
from .gas import THERMAL_GAS_MODELS, make_gas_model
from .parameters import StrutParameters
from .valves import DelayedValve, LinearResponseTime, ParabolicResponseTime

STATE_NAMES = ("T1", "T2", "V2", "Q2", "y")


@dataclass(slots=True)
class StrutOutputs:
    """Everything the strut reports at one instant (SI units; forces + push the ends apart)."""

    F: float
    F_gas: float
    F_damper: float
    F_friction: float
    F_stop: float
    p1: float
    p2: float
    p_junction: float
    T1: float
    T2: float
    V1: float
    V2: float
    Q1: float
    Q2: float
    spring_state: int
    damper_state: int
    m_added: float


class Strut:
    """The strut model: construct with parameters, then :meth:`step` and :meth:`outputs`."""

    def __init__(self, params: StrutParameters | None = None, damper_tables: DamperTables | None = None):
        self.params = p = params or StrutParameters()
        self.geom = hydraulics.HydraulicGeometry.from_dimensions(
            p.d_piston, p.d_pipe, p.l_pipe, p.rho_oil, p.R_flow, p.k_spring_valve)
        self.F_cavitation = p.F_cavitation  # 0: no cavitation limit of the rebound damping
        self.A = self.geom.A_piston
        floors = (p.V_floor_fraction * p.V1_static, p.V_floor_fraction * p.V2_static)
        if p.gas_model in THERMAL_GAS_MODELS:
            gas = make_gas_model(p.gas_model)
            self.acc1 = ThermalAccumulator("1", gas, p.p_static, p.T_static, p.V1_static,
                                           p.T_ambient, p.tau_thermal, floors[0])
            self.acc2 = ThermalAccumulator("2", gas, p.p_static, p.T_static, p.V2_static,
                                           p.T_ambient, p.tau_thermal, floors[1])
        else:
            self.acc1 = PolytropicAccumulator("1", p.p_static, p.T_static, p.V1_static, p.polytropic_n, floors[0])
            self.acc2 = PolytropicAccumulator("2", p.p_static, p.T_static, p.V2_static, p.polytropic_n, floors[1])
        self.anelastic = p.gas_model == "anelastic"
        self.k1 = p.anelastic_k1 if self.anelastic else 0.0
        self.k1_over_c = p.anelastic_k1 / p.anelastic_c if self.anelastic else 0.0
        if p.damper_fitted:
            self.damper = damper_tables or (DamperTables.from_csv(p.damper_table) if p.damper_table
                                            else default_tables())
        else:
            self.damper = None
        self.spring_law = LinearResponseTime(p.spring_t_response_0, p.spring_t_response_slope,
                                             p.spring_t_response_min, p.spring_t_response_max)
        self.damper_law = ParabolicResponseTime(p.damper_t_response_fast, p.damper_t_response_curvature,
                                                p.damper_v_knee, p.damper_t_response_min,
                                                p.damper_t_response_max)
        # The other direction of each valve (the seed measured spring opening, damper closing).
        self.spring_close_law = LinearResponseTime(p.spring_close_t_response_0, p.spring_close_t_response_slope,
                                                   p.spring_close_t_response_min, p.spring_close_t_response_max)
        self.damper_open_law = ParabolicResponseTime(p.damper_open_t_response_fast,
                                                     p.damper_open_t_response_curvature, p.damper_open_v_knee,
                                                     p.damper_open_t_response_min, p.damper_open_t_response_max)
        # Oil conservation: V1 + V2 - A x is this constant.
        self.V_circuit = p.V1_static + p.V2_static
        # The added mass depends only on the spring valve: [open, closed].
        self.m_added = (hydraulics.added_mass(self.geom, p.m_piston, True),
                        hydraulics.added_mass(self.geom, p.m_piston, False))
        self.x_lo = p.x_min - p.stop_max_penetration
        self.x_hi = p.x_max + p.stop_max_penetration
        self.reset()

    # -- life cycle ------------------------------------------------------------------------------
    def reset(self, t0: float = 0.0, x0: float = 0.0, v0: float = 0.0) -> None:
        """Static charge at ``x = 0``; a start at ``x0`` shares the displaced oil so that both
        accumulators start at one pressure (valve open) or moves only accumulator 1 (closed)."""
        p = self.params
        self._check_inputs(x0, v0)
        self.spring_valve = DelayedValve("spring", self.spring_law, p.spring_cmd_start, p.valve_delay_fraction,
                                         closing_time=self.spring_close_law)
        self.damper_valve = DelayedValve("damper", self.damper_open_law, p.damper_cmd_start, p.valve_delay_fraction,
                                         closing_time=self.damper_law)
        V2 = p.V2_static
        if p.spring_cmd_start == 0:
            V2 = p.V2_static * (self.V_circuit + self.A * x0) / self.V_circuit
        self.t = float(t0)
        self.state = (p.T_static, p.T_static, V2, 0.0, x0)
        self.v_prev = float(v0)
        self.x_end: float | None = None  # where the last step left x (None: no step yet)

    def get_state(self) -> tuple:
        """Everything that evolves, as a tuple of plain Python values (for FMU state handling)."""
        return (self.t, self.state, self.v_prev, self.x_end, self.spring_valve.get_state(),
                self.damper_valve.get_state())

    def set_state(self, saved: tuple) -> None:
        self.t, state, self.v_prev, self.x_end, spring, damper = saved
        self.state = tuple(state)  # a tuple again after a round trip through JSON
        self.spring_valve.set_state(spring)
        self.damper_valve.set_state(damper)

    # -- equations -------------------------------------------------------------------------------
    def derivatives(self, state: tuple, x: float, v: float, a: float = 0.0,
                    spring_open: bool | None = None) -> tuple:
        """d(state)/dt at inputs x, v and strut acceleration a (the ``L1 dQ0/dt`` term; the
        stepper passes 0 and integrates the term exactly at input changes instead)."""
        if spring_open is None:
            spring_open = self.spring_valve.state == 0
        T1, T2, V2, Q2, y = state
        Q1, Q2, V1, p1, dT1, p2, dT2 = self._circuit(T1, T2, V2, Q2, x, v, spring_open)
        if spring_open:
            dQ2 = hydraulics.flow_derivative(self.geom, p1, p2, Q1, Q2, -self.A * a)
            dV2 = -Q2
        else:
            dQ2 = 0.0
            dV2 = 0.0
        return dT1, dT2, dV2, dQ2, self.k1_over_c * (x - y)

    def _circuit(self, T1: float, T2: float, V2: float, Q2: float, x: float, v: float,
                 spring_open: bool) -> tuple:
        """Flows, volume V1, pressures and temperature rates of the circuit at one instant:
        ``(Q1, Q2, V1, p1, dT1/dt, p2, dT2/dt)``, with Q2 = 0 behind a closed spring valve."""
        A = self.A
        if not spring_open:
            Q2 = 0.0
        Q1 = -A * v - Q2
        V1 = self.V_circuit + A * x - V2
        p1, dT1 = self.acc1.evaluate(T1, V1, -Q1)
        p2, dT2 = self.acc2.evaluate(T2, V2, -Q2)
        return Q1, Q2, V1, p1, dT1, p2, dT2

    def outputs(self, x: float, v: float, state: tuple | None = None) -> StrutOutputs:
        """Force and its parts, pressures, temperatures, volumes and flows at the current state
        (or at ``state``, with the current valve positions)."""
        self._check_inputs(x, v)
        if state is None:
            T1, T2, V2, Q2, y = self.state
            T1 = self._T1_at(x, T1, V2)
        else:
            T1, T2, V2, Q2, y = state
        spring_open = self.spring_valve.state == 0
        Q1, Q2, V1, p1, _, p2, _ = self._circuit(T1, T2, V2, Q2, x, v, spring_open)
        pJ = hydraulics.junction_pressure(self.geom, p1, p2, Q1, Q2, spring_open)
        F_gas = self.A * pJ - self.k1 * (x - y)
        hard = self.damper_valve.state == 1
        F_damper = -self._damper_force(v, hard) if self.damper is not None else 0.0
        prm = self.params
        F_friction = friction_force(v, prm.F_coulomb, prm.v_friction)
        F_stop = end_stop_force(x, prm.x_min, prm.x_max, prm.k_stop, prm.stop_progression)
        return StrutOutputs(
            F=F_gas + F_damper + F_friction + F_stop, F_gas=F_gas, F_damper=F_damper,
            F_friction=F_friction, F_stop=F_stop, p1=p1, p2=p2, p_junction=pJ,
            T1=self.acc1.temperature(T1, V1), T2=self.acc2.temperature(T2, V2),
            V1=V1, V2=V2, Q1=Q1, Q2=Q2,
            spring_state=self.spring_valve.state, damper_state=self.damper_valve.state,
            m_added=self.m_added[0 if spring_open else 1],
        )

    def _damper_force(self, v: float, hard: bool) -> float:
        """The table's resisting force, capped in rebound where the oil would cavitate (seed 4.4.2):
        the accumulator's pressure drives the rebound flow, so the pack cannot pull the rebound
        chamber below the oil's vapour pressure."""
        D = self.damper.force(v, hard) * self._damper_scale(v, hard)
        if v > 0.0 and self.F_cavitation > 0.0 and D > self.F_cavitation:
            return self.F_cavitation
        return D

    def _damper_scale(self, v: float, hard: bool) -> float:
        """The calibration factor on the table picked by the valve state and the direction."""
        p = self.params
        if hard:
            return p.damper_scale_hard_rebound if v > 0.0 else p.damper_scale_hard_compression
        return p.damper_scale_soft_rebound if v > 0.0 else p.damper_scale_soft_compression

    # -- stepping --------------------------------------------------------------------------------
    def step(self, t: float, h: float, x: float, v: float, spring_cmd: int, damper_cmd: int) -> None:
        """Advance from t to t + h with inputs held (x linear in time at rate v).

        On any error the state is left as it was at t, so nothing computed before is lost.
        """
        if not (math.isfinite(h) and h > 0.0):
            raise InvalidInputError(f"communication step h = {h!r} s must be finite and > 0")
        self._check_inputs(x, v)
        self._check_inputs(x + v * h, v, when="at the end of the step")
        for name, cmd in (("spring_cmd", spring_cmd), ("damper_cmd", damper_cmd)):
            if cmd not in (0, 1):
                raise InvalidInputError(f"{name} = {cmd!r} must be 0 or 1")
        saved = self.get_state()
        try:
            self._advance(t, h, x, v, int(spring_cmd), int(damper_cmd))
        except StrutModelError:
            self.set_state(saved)
            raise

    def _advance(self, t: float, h: float, x: float, v: float, spring_cmd: int, damper_cmd: int) -> None:
        self.spring_valve.command(t, spring_cmd)
        self.damper_valve.command(t, damper_cmd)
        T1, T2, V2, Q2, y = self.state
        T1 = self._T1_at(x, T1, V2)
        if self.spring_valve.state == 0 and v != self.v_prev:
            Q2 += hydraulics.flow_split_of_jump(self.geom, -self.A * (v - self.v_prev))
        state = (T1, T2, V2, Q2, y)
        n = max(1, math.ceil(h / self.params.max_step - 1e-9))
        hs = h / n
        f = self.derivatives
        for i in range(n):
            dt0 = i * hs
            state = self._update_valves(t + dt0, state, x + v * dt0, v)
            spring_open = self.spring_valve.state == 0
            # Classical RK4 on the five states, written out: it is the hot path.
            xa = x + v * dt0
            xm = xa + v * 0.5 * hs
            xb = xa + v * hs
            k1 = f(state, xa, v, 0.0, spring_open)
            s = tuple(si + 0.5 * hs * ki for si, ki in zip(state, k1))
            k2 = f(s, xm, v, 0.0, spring_open)
            s = tuple(si + 0.5 * hs * ki for si, ki in zip(state, k2))
            k3 = f(s, xm, v, 0.0, spring_open)
            s = tuple(si + hs * ki for si, ki in zip(state, k3))
            k4 = f(s, xb, v, 0.0, spring_open)
            h6 = hs / 6.0
            state = tuple(si + h6 * (a + 2.0 * b + 2.0 * c + d)
                          for si, a, b, c, d in zip(state, k1, k2, k3, k4))
        self.state = self._update_valves(t + h, state, x + v * h, v)
        self.t = t + h
        self.v_prev = v
        self.x_end = x + v * h

    def _T1_at(self, x: float, T1: float, V2: float) -> float:
        """Gas temperature of accumulator 1 once the input x has replaced the extrapolated one.

        A new x that differs from where the last step extrapolated to (``x_end``) moved the gas
        in accumulator 1 too, adiabatically. Without this the held rate v_k lags the true
        compression by half a step and biases the temperature (0.1 % of force on the 30 mm step).
        """
        if self.x_end is None or x == self.x_end or not self.acc1.thermal:
            return T1
        V1 = self.V_circuit + self.A * self.x_end - V2
        return T1 + self.acc1.adiabatic_temperature_change(T1, V1, self.A * (x - self.x_end))

    def _update_valves(self, t: float, state: tuple, x: float, v: float) -> tuple:
        """Apply the valve switches due at t; closing the spring valve stops branch 2."""
        spring = self.spring_valve
        if spring.pending:
            T1, T2, V2, Q2, y = state
            spring_open = spring.state == 0
            Q1, Q2, _, p1, _, p2, _ = self._circuit(T1, T2, V2, Q2, x, v, spring_open)
            pJ = hydraulics.junction_pressure(self.geom, p1, p2, Q1, Q2, spring_open)
            if spring.update(t, self.A * abs(pJ - p2)) and spring.state == 1:
                state = (T1, T2, V2, 0.0, y)
        if self.damper_valve.pending:
            self.damper_valve.update(t, abs(v))
        return state

    def _check_inputs(self, x: float, v: float, when: str = "") -> None:
        for name, value in (("x", x), ("v", v)):
            if not math.isfinite(value):
                raise InvalidInputError(f"input {name} = {value!r} is not finite {when}".rstrip())
        if not (self.x_lo <= x <= self.x_hi):
            raise StrokeLimitError(
                f"strut extension x = {x!r} m {when} is past the stroke: the end stops at "
                f"[{self.params.x_min}, {self.params.x_max}] m allow "
                f"{self.params.stop_max_penetration} m of penetration".replace("  ", " ")
            )

