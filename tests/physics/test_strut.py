"""The strut assembly: valves, hydraulics, conservation, errors, alternative models, accuracy."""

import math

import numpy as np
import pytest

from cosim.inputs.signals import actuator_step
from drivers import drive, sine
from strut_physics import (BottomingError, DamperTableError, default_tables, GasStateError, InvalidInputError,
                           InvalidParameterError, RigParameters, SprungMass, StrokeLimitError, Strut,
                           StrutParameters)
from strut_physics.sdof import monolithic_derivatives, simulate_cosim


# -- spring valve and hydraulics ---------------------------------------------------------------
def test_closed_spring_valve_holds_accumulator_2():
    strut = Strut()
    out = drive(strut, 1e-3, 3000, sine(0.02, 1.5), spring=lambda t: 1 if t >= 0.5 else 0)
    closed = out["spring_state"] == 1
    assert closed.sum() > 2000
    first = np.argmax(closed)
    assert np.all(out["Q2"][closed] == 0.0)
    assert np.all(out["V2"][closed] == out["V2"][first])
    # ... while its gas still relaxes towards ambient, and accumulator 1 keeps working.
    assert np.ptp(out["T2"][closed]) > 0.0
    assert np.ptp(out["V1"][closed]) > 1e-4


def test_open_valve_shares_flow_and_equalises_pressure():
    strut = Strut()
    out = drive(strut, 1e-3, 2000, sine(0.02, 0.5))
    # Far below the branch mode both gases share one pressure and one temperature history, so
    # each takes oil in proportion to its gas volume: Q2 / Q0 = V2 / (V1 + V2) = 0.6 / 0.95.
    Q0 = -strut.A * out["v"][1000:]
    split = np.sum(out["Q2"][1000:] * Q0) / np.sum(Q0 * Q0)
    assert split == pytest.approx(0.60 / 0.95, rel=0.02)
    # At 0.5 Hz the 38 Hz branch mode is far away: the two gases sit at nearly one pressure.
    assert np.max(np.abs(out["p1"] - out["p2"])) < 0.01 * 9.42e6


def test_accumulator_to_accumulator_mode_matches_its_closed_form():
    # Oil between the accumulators on two adiabatic gas springs: f = sqrt(K / (L1 + L2)) / 2 pi
    # with K = kappa p (1/V1 + 1/V2) and kappa CoolProp's isentropic exponent (docs/model.md, section 4: ~38 Hz).
    CP = pytest.importorskip("CoolProp.CoolProp")
    from strut_physics.gas import CoolPropGas

    kappa = CoolPropGas().isentropic_exponent(293.0, 1.0 / CP.PropsSI("D", "P", 9.42e6, "T", 293.0, "Nitrogen"))
    strut = Strut(StrutParameters(R_flow=0.0, damper_fitted=False, F_coulomb=0.0))
    K = kappa * 9.42e6 * (1 / 0.35e-3 + 1 / 0.60e-3)
    expected = math.sqrt(K / strut.geom.L_sum) / (2 * math.pi)
    T1, T2, V2, Q2, y = strut.state
    strut.state = (T1, T2, V2, 1e-5, y)  # kick the branch flow
    out = drive(strut, 1e-4, 5000, lambda t: (0.0, 0.0))
    q = out["Q2"]
    times = [(k + q[k] / (q[k] - q[k + 1])) * 1e-4 for k in range(len(q) - 1) if q[k] > 0 >= q[k + 1]]
    frequency = (len(times) - 1) / (times[-1] - times[0])
    assert expected == pytest.approx(38.0, abs=1.0)
    assert frequency == pytest.approx(expected, rel=0.01)


def test_long_run_returns_to_the_static_charge():
    # A minute of two-tone motion with both valves switching (accumulator 2 held at other
    # volumes and temperatures each time the spring valve closes), then back to x = 0 with the
    # valve open and ten time constants of rest: with gas and oil conserved, both accumulators
    # must be back at the static charge, p_static at T_ambient. Volume drift or lost mass shows.
    strut = Strut()
    h = 1e-3
    w1, w2 = 2 * math.pi * 0.7, 2 * math.pi * 3.1
    for k in range(60000):
        t = k * h
        envelope = 1.0 if t < 50.0 else math.cos(math.pi / 20.0 * (t - 50.0)) ** 2  # fades out by 60 s
        d_envelope = 0.0 if t < 50.0 else -math.pi / 20.0 * math.sin(math.pi / 10.0 * (t - 50.0))
        shape = 0.03 * math.sin(w1 * t) + 0.01 * math.sin(w2 * t)
        d_shape = 0.03 * w1 * math.cos(w1 * t) + 0.01 * w2 * math.cos(w2 * t)
        x, v = envelope * shape, envelope * d_shape + d_envelope * shape
        strut.step(t, h, x, v, (k // 7000) % 2 if t < 49.0 else 0, (k // 3000) % 2)
    assert strut.outputs(x, v).V2 != pytest.approx(strut.params.V2_static, rel=1e-3)  # it did move
    for k in range(6000):
        strut.step(60.0 + k * 0.01, 0.01, 0.0, 0.0, 0, 0)
    o = strut.outputs(0.0, 0.0)
    p = strut.params
    assert o.p1 == pytest.approx(p.p_static, rel=1e-4)
    assert o.p2 == pytest.approx(p.p_static, rel=1e-4)
    assert o.V1 == pytest.approx(p.V1_static, rel=1e-4)
    assert o.T1 == pytest.approx(p.T_ambient, abs=0.01)  # exp(-10) of the excess is left


def test_state_round_trip_repeats_a_step_exactly():
    strut = Strut()
    drive(strut, 1e-3, 300, sine(0.02, 1.5), spring=lambda t: 1 if t > 0.25 else 0, damper=1)
    saved = strut.get_state()
    assert strut.spring_valve.pending  # a switch is still on its way: it must travel with the state
    strut.step(0.3, 1e-3, 0.01, 0.05, 0, 0)
    first = strut.outputs(0.01005, 0.05)
    for _ in range(3):
        strut.step(0.301, 1e-3, 0.01005, 0.05, 0, 0)
    strut.set_state(saved)
    strut.step(0.3, 1e-3, 0.01, 0.05, 0, 0)
    assert strut.outputs(0.01005, 0.05) == first


@pytest.mark.parametrize("preset, masses_g", [("sdof", (38.0, 65.1)), ("characterisation", (24.2, 51.3))])
def test_gas_masses_of_the_static_charge_match_coolprop(preset, masses_g):
    CP = pytest.importorskip("CoolProp.CoolProp")
    from strut_physics import characterisation_rig

    params = characterisation_rig() if preset == "characterisation" else StrutParameters()
    strut = Strut(params)
    rho = CP.PropsSI("D", "P", params.p_static, "T", params.T_static, "Nitrogen")
    for acc, V, grams in ((strut.acc1, params.V1_static, masses_g[0]), (strut.acc2, params.V2_static, masses_g[1])):
        assert acc.mass == pytest.approx(rho * V, rel=3e-3)  # the BWR's density error at the charge
        assert 1000 * acc.mass == pytest.approx(grams, abs=0.15)  # docs/model.md, section 4


# -- valve delays --------------------------------------------------------------------------
def switch_time(out, name):
    states = out[name]
    changes = np.nonzero(np.diff(states))[0]
    return out["time"][changes + 1]


@pytest.mark.parametrize("h", [1e-3, 2e-3])
def test_spring_valve_switches_after_half_its_response_time(h):
    strut = Strut()
    law, close_law = strut.spring_law, strut.spring_close_law
    t_close, t_open = 0.3, 0.75  # opens at full bump, accumulator 1 compressed alone
    cmd = lambda t: 1 if t_close <= t < t_open else 0
    out = drive(strut, h, int(1.6 / h), sine(0.03, 1.0), spring=cmd, record=("spring_state", "p_junction", "p2"))
    closed_at, opened_at = switch_time(out, "spring_state")
    # Closing: valve open, almost no pressure difference -> the closing law's longest, 130 ms.
    assert closed_at == pytest.approx(t_close + 0.5 * close_law.t_max, abs=h)
    assert close_law.t_max == 0.130
    # Opening: accumulator 1 was compressed alone -> a large difference -> a faster valve.
    k = int(round(opened_at / h))
    dF = strut.A * abs(out["p_junction"][k] - out["p2"][k])
    assert dF > 2000.0
    assert opened_at == pytest.approx(t_open + 0.5 * law(dF), abs=h)
    assert opened_at - t_open < 0.5 * law.t_max - 0.005


@pytest.mark.parametrize("speed", [0.0, 0.2, 0.4, 0.8])
def test_damper_valve_switches_after_half_its_response_time(speed):
    strut = Strut()
    strut.reset(x0=-0.09, v0=speed)
    h = 1e-3
    motion = lambda t: (-0.09 + speed * t, speed)
    out = drive(strut, h, 200, motion, damper=lambda t: 1 if t >= 0.1 else 0, record=("damper_state",))
    (switched_at,) = switch_time(out, "damper_state")
    expected = 0.1 + 0.5 * strut.damper_law(speed)
    assert switched_at == pytest.approx(expected, abs=h)


@pytest.mark.parametrize("valve, direction", [("spring", "close"), ("spring", "open"),
                                              ("damper", "close"), ("damper", "open")])
@pytest.mark.parametrize("h", [1e-3, 2.5e-3])
def test_each_valve_direction_switches_after_its_own_law(valve, direction, h):
    # Laws far apart per direction, so a switch timed by the wrong one misses by 100 ms or more;
    # constant conditions (at rest: dF = 0 at the spring valve, v = 0 at the damper) give
    # delay = fraction x the law at zero, and the switch lands within one internal step of it.
    params = {"spring_t_response_0": 0.17, "spring_t_response_max": 0.17,
              "spring_close_t_response_0": 0.40, "spring_close_t_response_max": 0.40,
              "damper_t_response_max": 0.145, "damper_open_t_response_fast": 0.30,
              "damper_open_t_response_curvature": 0.0, "damper_open_t_response_min": 0.30,
              "damper_open_t_response_max": 0.30, "valve_delay_fraction": 0.6}
    start = 0 if direction == "close" else 1
    params[f"{valve}_cmd_start"] = start
    strut = Strut(StrutParameters(**params))
    t_cmd = 0.1
    cmd = lambda t: (1 - start) if t >= t_cmd else start
    kwargs = {valve: cmd}
    out = drive(strut, h, int(0.6 / h), lambda t: (0.0, 0.0), record=(f"{valve}_state",), **kwargs)
    (switched_at,) = switch_time(out, f"{valve}_state")
    law = {("spring", "open"): strut.spring_law, ("spring", "close"): strut.spring_close_law,
           ("damper", "close"): strut.damper_law, ("damper", "open"): strut.damper_open_law}[valve, direction]
    expected = t_cmd + 0.6 * law(0.0)
    assert expected == pytest.approx(t_cmd + 0.6 * {("spring", "open"): 0.17, ("spring", "close"): 0.40,
                                                     ("damper", "close"): 0.145,
                                                     ("damper", "open"): 0.30}[valve, direction])
    assert expected - 1e-12 <= switched_at <= expected + h + 1e-12


def test_the_default_laws_are_the_seeds_measured_direction_and_the_assumed_other():
    p = StrutParameters()
    strut = Strut(p)
    assert strut.spring_law(0.0) == 0.170 and strut.spring_close_law(0.0) == 0.130  # 4.5.2 opening; 3.2.5
    assert strut.spring_close_law(1e6) == strut.spring_law(1e6) == 0.070
    for speed in np.linspace(0.0, 1.0, 21):
        assert strut.damper_open_law(speed) == strut.damper_law(speed)  # assumed: as the measured closing
    with pytest.raises(InvalidParameterError, match="spring_close_t_response_min = 0.2 s exceeds"):
        StrutParameters(spring_close_t_response_min=0.2)


def test_valve_response_laws_reproduce_the_seeds_ranges():
    strut = Strut()
    assert strut.spring_law(0.0) == pytest.approx(0.170)
    assert strut.spring_law(1e6) == pytest.approx(0.070)
    assert strut.damper_law(0.0) == pytest.approx(0.145)
    assert strut.damper_law(1.0) == pytest.approx(0.040)
    speeds = np.linspace(0, 0.5, 11)
    assert np.all(np.diff([strut.damper_law(s) for s in speeds]) < 0)


def test_a_short_command_pulse_still_switches_twice():
    strut = Strut()
    out = drive(strut, 1e-3, 500, lambda t: (0.0, 0.0), damper=lambda t: 1 if 0.1 <= t < 0.12 else 0,
                record=("damper_state",))
    assert len(switch_time(out, "damper_state")) == 2


# -- forces ------------------------------------------------------------------------------------
def at(x, v=0.0, damper=0):
    """Outputs of a strut that starts at extension x (the oil shared as at a slow approach)."""
    strut = Strut(StrutParameters(damper_cmd_start=damper))
    strut.reset(x0=x, v0=v)
    return strut.outputs(x, v)


def test_force_parts_have_their_signs_and_sizes():
    for v in (-0.5, 0.5):
        o = at(0.0, v, damper=1)
        # the damper part is the table's force at that speed, against the motion
        assert o.F_damper == pytest.approx(-default_tables().force(v, True))
        assert math.copysign(1, o.F_damper) == -math.copysign(1, v)
        assert abs(o.F_damper) > abs(at(0.0, v, damper=0).F_damper)
        assert o.F_friction == pytest.approx(-math.copysign(200.0, v))
    assert at(0.12).F_stop < 0 < at(-0.12).F_stop
    assert at(0.099).F_stop == 0.0 == at(-0.099).F_stop


def test_end_stop_is_progressive():
    f = [at(-0.10 - d).F_stop for d in (0.005, 0.01, 0.02)]
    assert f[1] / f[0] > 2.0 and f[2] / f[1] > 2.0


def test_added_mass_matches_piston_and_oil():
    strut = Strut()
    # docs/model.md, section 4: about 16 kg of piston and pipe-0 oil; the branch oil adds 3.2 kg (open)
    # or 6.4 kg (closed).
    A = strut.A
    L = 917 * 0.3 / (math.pi / 4 * 0.0245**2)
    assert strut.outputs(0.0, 0.0).m_added == pytest.approx(10.0 + A * A * 1.5 * L, rel=1e-12)
    assert 10.0 + A * A * L == pytest.approx(16.4, abs=0.1)


# -- alternative models ---------------------------------------------------------------------
def test_polytropic_model_is_the_closed_form_curve():
    strut = Strut(StrutParameters(gas_model="polytropic", polytropic_n=1.5, spring_cmd_start=1,
                                  damper_fitted=False, F_coulomb=0.0, R_flow=0.0))
    out = drive(strut, 1e-3, 1000, sine(0.03, 0.5), spring=1, record=("F_gas", "V1", "T1"))
    # Valve closed: accumulator 1 alone, V1 = V1_static + A x (from the prescribed motion).
    V1 = 0.35e-3 + strut.A * out["x"]
    np.testing.assert_allclose(out["F_gas"], 9.42e6 * (0.35e-3 / V1) ** 1.5 * strut.A, rtol=1e-12)
    np.testing.assert_allclose(out["T1"], 293.0 * (0.35e-3 / V1) ** 0.5, rtol=1e-12)


def test_anelastic_series_element_relaxes_with_time_constant_c_over_k1():
    params = StrutParameters(gas_model="anelastic", spring_cmd_start=1, damper_fitted=False,
                             F_coulomb=0.0, R_flow=0.0)
    strut = Strut(params)
    poly = Strut(params.with_changes(gas_model="polytropic"))
    x = -0.02
    for k in range(2000):  # a hold after a quick (50 ms) move
        xt = x * min(1.0, k / 50)
        vt = x / 0.05 if k < 50 else 0.0
        strut.step(k * 1e-3, 1e-3, xt, vt, 1, 0)
        poly.step(k * 1e-3, 1e-3, xt, vt, 1, 0)
        if k == 50:
            extra0 = strut.outputs(x, 0.0).F_gas - poly.outputs(x, 0.0).F_gas
    extra = strut.outputs(x, 0.0).F_gas - poly.outputs(x, 0.0).F_gas
    tau = params.anelastic_c / params.anelastic_k1
    assert extra0 > 0.8 * params.anelastic_k1 * abs(x)
    assert extra == pytest.approx(extra0 * math.exp(-(2.0 - 0.051) / tau), rel=0.01)


def test_semi_active_anelastic_holds_the_isolated_accumulator():
    strut = Strut(StrutParameters(gas_model="anelastic"))
    out = drive(strut, 1e-3, 2000, sine(0.02, 1.0), spring=lambda t: 1 if t > 0.3 else 0)
    closed = out["spring_state"] == 1
    assert np.ptp(out["V2"][closed]) == 0.0 and np.ptp(out["V1"][closed]) > 1e-5


# -- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize("name, x, v", [("x", math.nan, 0.0), ("x", math.inf, 0.0), ("v", 0.0, math.nan),
                                        ("v", 0.0, -math.inf)])
def test_non_finite_inputs_are_refused_by_name(name, x, v):
    strut = Strut()
    with pytest.raises(InvalidInputError, match=f"input {name} ="):
        strut.step(0.0, 1e-3, x, v, 0, 0)
    with pytest.raises(InvalidInputError, match=f"input {name} ="):
        strut.outputs(x, v)


@pytest.mark.parametrize("name, value", [
    ("V1_static", 0.0), ("V2_static", -1e-4), ("p_static", 0.0), ("p_static", -9e6), ("tau_thermal", 0.0),
    ("tau_thermal", -6.0), ("T_static", math.nan), ("d_piston", 0.0), ("max_step", 0.05),
])
def test_non_physical_parameters_are_refused_by_name(name, value):
    with pytest.raises(InvalidParameterError, match=name):
        StrutParameters(**{name: value})


def test_unknown_and_badly_typed_parameters_are_refused():
    with pytest.raises(InvalidParameterError, match="p_statik"):
        StrutParameters.from_mapping({"p_statik": 9e6})
    with pytest.raises(InvalidParameterError, match="gas_model"):
        StrutParameters(gas_model="vdw")
    with pytest.raises(InvalidParameterError, match="spring_cmd_start"):
        StrutParameters(spring_cmd_start=2)


def test_bad_commands_and_steps_are_refused():
    strut = Strut()
    with pytest.raises(InvalidInputError, match="spring_cmd"):
        strut.step(0.0, 1e-3, 0.0, 0.0, 2, 0)
    with pytest.raises(InvalidInputError, match="step h"):
        strut.step(0.0, 0.0, 0.0, 0.0, 0, 0)


def test_driving_past_the_stroke_is_refused_and_loses_nothing():
    strut = Strut()
    out = drive(strut, 1e-3, 100, sine(0.02, 1.0))
    before = strut.get_state()
    with pytest.raises(StrokeLimitError, match="x = -0.2"):
        strut.step(0.1, 1e-3, -0.2, 0.0, 0, 0)
    assert strut.get_state() == before
    assert strut.outputs(out["x"][-1], out["v"][-1]).F == pytest.approx(out["F"][-1])


def test_bottoming_is_refused_with_the_accumulator_named_and_loses_nothing():
    # Stiff spring: accumulator 1 alone takes the whole stroke; with a 60 % floor it bottoms early.
    strut = Strut(StrutParameters(spring_cmd_start=1, V_floor_fraction=0.6))
    before = strut.get_state()
    with pytest.raises(BottomingError, match="accumulator 1"):
        strut.step(0.0, 1e-3, -0.05, 0.0, 1, 0)
    assert strut.get_state() == before


def test_gas_outside_its_range_is_refused():
    # Stiff spring at full bump: far beyond the BWR's validated density.
    strut = Strut(StrutParameters(spring_cmd_start=1, V_floor_fraction=0.01))
    with pytest.raises(GasStateError, match="bwr"):
        strut.outputs(-0.1, 0.0)


def test_non_monotonic_damper_table_is_refused(tmp_path):
    path = tmp_path / "damper.csv"
    path.write_text("v,D_on,D_off\n-1,-5000,-2000\n0.5,3000,1000\n0.2,2000,800\n")
    with pytest.raises(DamperTableError, match="increase strictly"):
        Strut(StrutParameters(damper_table=str(path)))


# -- accuracy of the stepping against a stiff solver ------------------------------------------
@pytest.mark.parametrize("spring", [0, 1])
def test_sdof_step_matches_radau_to_a_tenth_of_a_percent(spring):
    """The seed's 30 mm step on the SDOF rig, 1 ms communication steps, strut and rig coupled
    as two co-simulation slaves, against scipy's Radau (rtol 1e-10) on the monolithic equations."""
    from scipy.integrate import solve_ivp

    params = StrutParameters(spring_cmd_start=spring, damper_cmd_start=1)
    road = actuator_step(0.03)
    t_end, h = 4.0, 1e-3
    cosim = simulate_cosim(Strut(params), SprungMass(RigParameters()), road, t_end, h, spring, 1)

    strut, rig = Strut(params), SprungMass(RigParameters())
    f = monolithic_derivatives(strut, rig, road)
    y0 = (0.0, 0.0) + strut.state
    sol = solve_ivp(f, (0.0, t_end), y0, method="Radau", rtol=1e-10, dense_output=True, max_step=0.01,
                    atol=[1e-12, 1e-12, 1e-9, 1e-9, 1e-15, 1e-14, 1e-12])
    assert sol.success
    times = cosim["time"]
    Y = sol.sol(times)
    F_ref = np.array([strut.outputs(Y[0, k] - road(t)[0], Y[1, k] - road(t)[1], tuple(Y[2:, k])).F
                      for k, t in enumerate(times)])
    rms_error = np.sqrt(np.mean((cosim["F"] - F_ref) ** 2))
    rms_force = np.sqrt(np.mean(F_ref**2))
    assert rms_error <= 1e-3 * rms_force
    # The comparison is not trivial: the step moves the force by kilonewtons.
    assert np.ptp(F_ref) > 5000.0


def test_parameter_documentation_is_in_step_with_the_code():
    from pathlib import Path

    from strut_physics.parameters import parameter_table_markdown

    page = (Path(__file__).resolve().parents[2] / "docs" / "parameters.md").read_text()
    assert page.endswith(parameter_table_markdown())


# -- spring valve pressure drop and the rebound cavitation limit ----------------------------------
def test_steady_flow_through_the_open_spring_valve_drops_k_q_squared():
    from strut_physics import hydraulics

    p = StrutParameters()
    k = p.k_spring_valve
    assert k == pytest.approx(5.0e5 / (1000.0 / 60000.0) ** 2, rel=1e-15)  # 5 bar at the rated 1000 l/min
    geom = hydraulics.HydraulicGeometry.from_dimensions(p.d_piston, p.d_pipe, p.l_pipe, p.rho_oil, 0.0, k)
    Q = p.spring_valve_Q_rated
    p2 = 9.0e6
    p1 = p2 + k * Q * Q  # steady: accumulator 1 holds what the valve drops, so Q2 does not change
    assert hydraulics.flow_derivative(geom, p1, p2, 0.0, Q) == pytest.approx(0.0, abs=1e-9)
    assert hydraulics.junction_pressure(geom, p1, p2, 0.0, Q, True) - p2 == pytest.approx(5.0e5, rel=1e-9)
    # with the linear loss too: R (Q1 - Q2) = k Q2 |Q2| is steady, and p_J - p2 = R Q2 + k Q2 |Q2|
    geom = hydraulics.HydraulicGeometry.from_dimensions(p.d_piston, p.d_pipe, p.l_pipe, p.rho_oil, p.R_flow, k)
    Q2 = -4.0e-3  # out of accumulator 2: the drop changes sign with the flow
    Q1 = Q2 + k * Q2 * abs(Q2) / p.R_flow
    assert hydraulics.flow_derivative(geom, p2, p2, Q1, Q2) == pytest.approx(0.0, abs=1e-6)
    expected = p.R_flow * Q2 + k * Q2 * abs(Q2)
    assert hydraulics.junction_pressure(geom, p2, p2, Q1, Q2, True) - p2 == pytest.approx(expected, rel=1e-9)
    assert StrutParameters(spring_valve_dp_rated=0.0).k_spring_valve == 0.0  # off


@pytest.mark.parametrize("area, capped", [(5.0e-4, True), (0.0, False), (1.47e-3, False)])
def test_rebound_damping_stops_where_the_oil_would_cavitate(area, capped):
    p = StrutParameters(damper_annulus_area=area, damper_cmd_start=1)
    speed, h = 1.5, 1e-3
    strut = Strut(p)
    strut.reset(x0=-0.05, v0=speed)
    out = drive(strut, h, 20, lambda t: (-0.05 + speed * t, speed), damper=1, record=("F_damper",))
    D = strut.damper.force(speed, True)
    cap = (p.p_static - p.p_vapour) * area  # 4.7 kN with 5 cm2 of annulus at 9.42 MPa
    expected = -cap if capped else -D
    assert capped == (0.0 < cap < D)
    np.testing.assert_array_equal(out["F_damper"], np.full(21, expected))
    # compression is driven by the strut, not the accumulator: never capped
    strut = Strut(p)
    strut.reset(x0=0.05, v0=-speed)
    assert strut.outputs(0.05, -speed).F_damper == -strut.damper.force(-speed, True)
    with pytest.raises(InvalidParameterError, match="p_vapour = 900000.0 Pa must be below p_static"):
        StrutParameters(p_vapour=9e5, p_static=8e5)
