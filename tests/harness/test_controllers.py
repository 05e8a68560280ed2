"""Control laws switch where their docstrings say, on synthetic signals; the estimator tracks."""

import math

import numpy as np
import pytest

from cosim.harness.controllers import (Combined, Command, Estimator, HoelscherHuang, Karnopp, Measurement, Passive,
                               RakhejaSankar, RideHeight, RideHeightPressure, SpringAcceleration, SpringSkyhook,
                               make_controller, pressure_after_raise)


def m(t=0.0, a_body=0.0, x=0.0, p1=9.4e6, p2=9.4e6, v_body=0.0, v_rel=0.0):
    return Measurement(t, a_body, x, p1, p2, v_body, v_rel, 0, 0)


@pytest.mark.parametrize("law, hard, soft", [
    (Karnopp, dict(v_body=0.1, v_rel=0.2), dict(v_body=0.1, v_rel=-0.2)),
    (Karnopp, dict(v_body=-0.1, v_rel=-0.2), dict(v_body=-0.1, v_rel=0.2)),
    (HoelscherHuang, dict(a_body=1.0, v_rel=0.2), dict(a_body=-1.0, v_rel=0.2)),
    (HoelscherHuang, dict(a_body=-1.0, v_rel=-0.2), dict(a_body=1.0, v_rel=-0.2)),
    (RakhejaSankar, dict(x=0.01, v_rel=-0.2), dict(x=0.01, v_rel=0.2)),
    (RakhejaSankar, dict(x=-0.01, v_rel=0.2), dict(x=-0.01, v_rel=-0.2)),
])
def test_damper_laws_switch_on_the_sign_of_their_product(law, hard, soft):
    controller = law(min_dwell=0.0)
    assert controller.update(m(t=0.0, **hard)) == Command(damper_cmd=1)
    assert controller.update(m(t=0.001, **soft)) == Command(damper_cmd=0)
    assert controller.update(m(t=0.002, **hard)) == Command(damper_cmd=1)


@pytest.mark.parametrize("law, stiff, soft", [
    (SpringSkyhook, dict(x=0.01, v_body=0.1), dict(x=0.01, v_body=-0.1)),
    (SpringAcceleration, dict(x=-0.01, a_body=-1.0), dict(x=-0.01, a_body=1.0)),
])
def test_spring_laws_command_the_spring_valve_only(law, stiff, soft):
    controller = law(min_dwell=0.0)
    assert controller.update(m(t=0.0, **stiff)) == Command(spring_cmd=1)
    assert controller.update(m(t=0.1, **soft)) == Command(spring_cmd=0)


def test_dead_band_holds_the_last_state():
    law = Karnopp(dead_band=0.01, min_dwell=0.0)
    assert law.update(m(t=0.0, v_body=0.2, v_rel=0.2)).damper_cmd == 1  # product 0.04
    assert law.update(m(t=0.1, v_body=0.2, v_rel=-0.04)).damper_cmd == 1  # -0.008: inside the band
    assert law.update(m(t=0.2, v_body=0.2, v_rel=-0.06)).damper_cmd == 0  # -0.012: out of it


def test_minimum_dwell_delays_a_second_switch():
    law = HoelscherHuang(min_dwell=0.05)
    hard, soft = dict(a_body=1.0, v_rel=1.0), dict(a_body=-1.0, v_rel=1.0)
    assert law.update(m(t=1.000, **hard)).damper_cmd == 1
    assert law.update(m(t=1.030, **soft)).damper_cmd == 1  # 30 ms after the switch: held
    assert law.update(m(t=1.049, **soft)).damper_cmd == 1
    assert law.update(m(t=1.050, **soft)).damper_cmd == 0  # dwell over
    law.reset(0.0, 1e-3)
    assert law.update(m(t=0.0, **soft)).damper_cmd == 0


def test_combined_and_passive_commands():
    both = Combined(SpringSkyhook(min_dwell=0.0), Karnopp(min_dwell=0.0))
    assert both.update(m(x=0.01, v_body=0.1, v_rel=0.2)) == Command(1, 1)
    assert both.update(m(t=1.0, x=-0.01, v_body=0.1, v_rel=-0.2)) == Command(0, 0)
    assert Passive(1, 0).update(m()) == Command(1, 0)
    assert make_controller("karnopp", "karnopp").needs == {"a_body", "x"}
    assert isinstance(make_controller("on", "off"), Passive)
    assert isinstance(make_controller(None, "rakheja-sankar"), RakhejaSankar)  # the spring left alone
    assert make_controller(None, None) is None
    assert make_controller("on", "karnopp").update(m(v_body=0.1, v_rel=0.2)) == Command(1, 1)
    with pytest.raises(ValueError, match="damper = 'skyhook' is not one of"):
        make_controller("off", "skyhook")
    with pytest.raises(ValueError, match="min_dwell = -1"):
        Karnopp(min_dwell=-1)


def test_ride_height_opens_only_on_the_pressure_that_moves_oil_the_right_way():
    law = RideHeight(target=0.025, tolerance=0.002, dead_band=2e5, f_height=0.1)
    law.reset(0.0, 1e-3)
    low = dict(x=0.0)
    assert law.update(m(t=0.0, p1=9.0e6, p2=9.1e6, **low)).spring_cmd == 1  # dp = 1 bar < dead band: closed
    assert law.update(m(t=0.001, p1=9.0e6, p2=9.3e6, **low)).spring_cmd == 0  # 3 bar from acc 2: open
    assert law.update(m(t=0.002, p1=9.0e6, p2=9.1e6, **low)).spring_cmd == 0  # still flowing out: stays open
    assert law.update(m(t=0.003, p1=9.1e6, p2=9.0e6, **low)).spring_cmd == 1  # reversed: closed
    assert law.update(m(t=0.004, p1=9.5e6, p2=9.0e6, **low)).spring_cmd == 1  # would fill acc 2: never
    lower = RideHeight(target=-0.025)
    lower.reset(0.0, 1e-3)
    assert lower.update(m(x=0.0, p1=9.5e6, p2=9.0e6)).spring_cmd == 0  # too high: fill acc 2
    assert lower.update(m(t=0.001, x=0.0, p1=9.0e6, p2=9.5e6)).spring_cmd == 1


def test_ride_height_holds_closed_at_the_target():
    law = RideHeight(target=0.025, tolerance=0.002)
    law.reset(0.0, 1e-3)
    for k in range(20000):  # 20 s at the target: the low-passed height settles there
        command = law.update(m(t=k * 1e-3, x=0.025, p1=9.0e6, p2=9.5e6))
    assert law.height == pytest.approx(0.025)
    assert command.spring_cmd == 1


@pytest.mark.parametrize("f", [1.0, 1.5, 4.0])
def test_body_velocity_estimate_is_the_integral_high_passed_at_f_body(f):
    h, f_body, A = 1e-3, 0.2, 0.02
    est = Estimator(h, f_body=f_body)
    w, wc = 2 * math.pi * f, 2 * math.pi * f_body
    t = np.arange(int(30 / h)) * h  # 30 s: the 0.8 s filter transient has gone
    a = -A * w**2 * np.sin(w * t)
    v_est = np.array([est.update(ai, 0.0)[0] for ai in a])
    # Expected: v = A w cos(w t) through s / (s + wc): gain w / |jw + wc|, phase lead atan(wc / w).
    gain, lead = w / math.hypot(w, wc), math.atan2(wc, w)
    expected = gain * A * w * np.cos(w * t + lead)
    tail = t > 20
    np.testing.assert_allclose(v_est[tail], expected[tail], atol=0.01 * A * w)


def test_strut_rate_estimate_lags_by_the_low_pass_only():
    h, f, A = 1e-3, 1.5, 0.03
    est = Estimator(h, f_strut=20.0)
    w, wc = 2 * math.pi * f, 2 * math.pi * 20.0
    t = np.arange(5000) * h
    v_est = np.array([est.update(0.0, A * math.sin(w * ti))[1] for ti in t])
    gain, lag = wc / math.hypot(w, wc), math.atan2(w, wc) + w * h / 2  # + half a step of the backward difference
    expected = gain * A * w * np.cos(w * t - lag)
    np.testing.assert_allclose(v_est[2000:], expected[2000:], atol=0.01 * A * w)


def test_estimator_refuses_bad_settings():
    with pytest.raises(ValueError, match="f_body = 0.0"):
        Estimator(1e-3, f_body=0.0)


def test_pressure_after_raise_is_boyle_at_the_sdof_charge():
    from strut_physics.parameters import StrutParameters

    p = StrutParameters()
    expected = p.p_static * p.V2_static / (p.V2_static + p.A_piston * 0.025)
    assert pressure_after_raise(0.025) == pytest.approx(expected, rel=1e-12)
    assert pressure_after_raise(0.025, p.p_static, p.V2_static, p.A_piston) == pytest.approx(8.2758e6, rel=1e-4)
    assert pressure_after_raise(0.0) == pytest.approx(p.p_static)
    with pytest.raises(ValueError, match="leaves no gas"):
        pressure_after_raise(-1.0)


def test_ride_height_on_pressure_moves_oil_only_out_of_accumulator_2_until_the_set_value():
    law = RideHeightPressure(target=0.025, dead_band=2e5)
    law.reset(0.0, 1e-3)
    assert law.p_set == pytest.approx(pressure_after_raise(0.025))
    assert law.update(m(t=0.0, p1=9.0e6, p2=9.1e6)).spring_cmd == 1  # dp = 1 bar < dead band: closed
    assert law.update(m(t=0.001, p1=9.0e6, p2=9.3e6)).spring_cmd == 0  # 3 bar from acc 2: open
    assert law.update(m(t=0.002, p1=9.0e6, p2=9.05e6)).spring_cmd == 0  # still flowing out: stays open
    assert law.update(m(t=0.003, p1=9.1e6, p2=9.0e6)).spring_cmd == 1  # reversed: closed, oil never flows back
    assert law.update(m(t=0.004, p1=7.0e6, p2=law.p_set)).spring_cmd == 1  # at the set value: closed for good
    assert law.update(m(t=0.005, p1=7.0e6, p2=law.p_set - 1.0)).spring_cmd == 1
    assert make_controller("ride-height-pressure", None).name == "ride height on pressure"
    with pytest.raises(ValueError, match="target = -0.01"):
        RideHeightPressure(target=-0.01)


def test_ride_height_on_trapped_oil_switches_a_delay_ahead_and_stops_on_the_trapped_oil():
    from cosim.harness.controllers import RideHeightTrappedOil

    def at(t, dp, spring_cmd, p2=9.0e6):
        return Measurement(t, 0.0, 0.0, p2 - dp, p2, 0.0, 0.0, spring_cmd, 0)

    law = RideHeightTrappedOil(dead_band=2e5, open_delay=0.05, close_delay=0.05, f_rate=1e6)
    law.reset(0.0, 1e-2)
    # dp steady at 1 bar, below the dead band and not rising: closed
    assert law.update(at(0.00, 1.0e5, 1)).spring_cmd == 1
    assert law.update(at(0.01, 1.0e5, 1)).spring_cmd == 1
    law.reset(0.0, 1e-2)
    law.update(at(0.00, 0.6e5, 1))
    assert law.update(at(0.01, 1.0e5, 1)).spring_cmd == 0  # 1 bar + 4 MPa/s x 50 ms = 3 bar > 2 bar: open
    # open, dp falling at 10 MPa/s: at 0.4 bar now, it will have reversed when the valve shuts: close now
    assert law.update(at(0.02, 0.4e5, 0)).spring_cmd == 1
    # The trapped-oil height is read from p2 only once the valve has been closed for the closing delay.
    target_p2 = pressure_after_raise(0.025)
    assert law.update(at(0.03, 0.0, 1, p2=target_p2 - 1e3)).spring_cmd in (0, 1)
    assert law.trapped == 0.0
    law.update(at(0.09, 0.0, 1, p2=target_p2 - 1e3))
    assert law.trapped == pytest.approx(0.025, rel=1e-3)
    assert law.update(at(0.10, 5e6, 1, p2=target_p2 - 1e3)).spring_cmd == 1  # reached: closed whatever dp
    with pytest.raises(ValueError, match="close_delay = -1"):
        RideHeightTrappedOil(close_delay=-1)
    from cosim.harness.controllers import RideHeightPressureAsWritten

    assert RideHeightPressureAsWritten().dead_band == 0.0
    assert make_controller("ride-height-oil", None).name == "ride height on trapped oil"
