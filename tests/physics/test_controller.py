"""The control unit's decisions (strut_physics.controller) against the harness's laws
(cosim/harness/controllers.py) on the same inputs, and its filters and mode against closed forms."""

import math

import numpy as np
import pytest
from controller_sequences import DAMPER_BAND, H, SPRING_BAND, corner_sequences, harness_decisions

from strut_physics import InvalidInputError, InvalidParameterError
from strut_physics.controller import (CORNERS, HANDLING, RIDE, ControllerParameters, StrutController,
                                      leaky_integrate, leaky_integrator_coefficients)

def unit_decisions(seq, n, params: ControllerParameters):
    unit = StrutController(params)
    rows = []
    for k in range(n):
        unit.step(k * H, H, {name: float(values[k]) for name, values in seq.items()})
        rows.append(unit.outputs())
    return rows


@pytest.mark.parametrize("damper, spring", [("karnopp", None), ("hoelscher-huang", None), ("rakheja-sankar", None),
                                            ("karnopp", "karnopp"), ("hoelscher-huang", "acceleration")])
@pytest.mark.parametrize("banded", [False, True])
def test_the_unit_decides_as_the_harness_laws_do_bit_for_bit(damper, spring, banded):
    n = 3000
    seq = corner_sequences(n, seed=7)
    # dead bands of about a tenth of each product's typical size
    dead_band = DAMPER_BAND[damper] if banded else 0.0
    spring_dead_band = SPRING_BAND.get(spring, 0.0) if banded else 0.0
    dwell = 0.05 if banded else 0.0
    expected = harness_decisions(seq, n, damper, spring, dead_band, spring_dead_band, dwell)
    params = ControllerParameters(law=damper, spring_law=spring or "passive", dead_band=dead_band,
                                  spring_dead_band=spring_dead_band, dwell=dwell)
    got = unit_decisions(seq, n, params)
    switches = 0
    for c in CORNERS:
        damper_got = [row[f"damper_cmd_{c}"] for row in got]
        assert damper_got == [d for _, d in expected[c]]
        if spring is not None:
            assert [row[f"spring_cmd_{c}"] for row in got] == [s for s, _ in expected[c]]
        switches += int(np.count_nonzero(np.diff(damper_got)))
    assert switches > 10  # the sequences exercise the law, not one state


def test_the_combined_law_in_ride_mode_is_its_ride_law():
    n = 2000
    seq = corner_sequences(n, seed=3)  # no steering, no lateral acceleration: ride mode throughout
    expected = harness_decisions(seq, n, "hoelscher-huang", None)
    got = unit_decisions(seq, n, ControllerParameters(law="combined", ride_law="hoelscher-huang"))
    assert all(row["mode"] == RIDE for row in got)
    for c in CORNERS:
        assert [row[f"damper_cmd_{c}"] for row in got] == [d for _, d in expected[c]]
        assert {row[f"spring_cmd_{c}"] for row in got} == {0}  # spring soft for ride


def test_handling_mode_hysteresis_and_hold():
    """a_y: 0 -> 2.5 (over a_y_on = 2) at step 200, 1.5 (between the thresholds) at 500, 0.5 (below
    a_y_off = 1) at 800: handling from step 200 until the hold (0.3 s) after step 799 ends at 1099."""
    p = ControllerParameters(law="combined", hold=0.3, steer_rate_on=0.0)
    unit = StrutController(p)
    quiet = {f"{q}_{c}": 0.0 for c in CORNERS for q in ("a_body", "x", "v")}
    modes = []
    for k in range(1500):
        t = k * H
        a_y = 0.0 if k < 200 else 2.5 if k < 500 else 1.5 if k < 800 else 0.5
        unit.step(t, H, {**quiet, "steer": 0.0, "a_y": a_y})
        modes.append(unit.outputs())
    mode = np.array([row["mode"] for row in modes])
    k_on, k_off = np.flatnonzero(mode == HANDLING)[[0, -1]]
    assert k_on == 200
    assert k_off + 1 == 1099  # back to ride once 0.3 s have passed since the last a_y above 1 (k = 799)
    handling = modes[500]
    assert all(handling[f"{v}_cmd_{c}"] == 1 for c in CORNERS for v in ("spring", "damper"))


def test_steering_rate_triggers_handling_and_its_estimate_is_the_rate():
    p = ControllerParameters(law="combined", a_y_on=0.0, f_steer=10.0)
    unit = StrutController(p)
    quiet = {f"{q}_{c}": 0.0 for c in CORNERS for q in ("a_body", "x", "v")}
    rate = 0.04  # below steer_rate_on = 0.05 rad/s: the mode stays ride
    for k in range(1000):
        unit.step(k * H, H, {**quiet, "steer": rate * k * H, "a_y": 0.0})
    assert unit.steer_rate == pytest.approx(rate, rel=1e-9)  # a ramp's rate through a settled low-pass
    assert unit.mode == RIDE
    for k in range(1000, 1100):
        unit.step(k * H, H, {**quiet, "steer": 0.04 + 0.1 * (k - 1000) * H, "a_y": 0.0})
    assert unit.mode == HANDLING


def test_the_leaky_integrator_is_the_exact_first_order_filter():
    # constant a: v -> a / w_c, approached as 1 - exp(-w_c t)
    f_cut, a = 0.2, 1.5
    decay, gain = leaky_integrator_coefficients(f_cut, H)
    w = 2 * math.pi * f_cut
    v = 0.0
    for _ in range(2000):
        v = leaky_integrate(v, a, a, decay, gain)
    assert v == pytest.approx(a / w * (1 - math.exp(-w * 2.0)), rel=1e-12)


def test_bad_parameters_and_inputs_name_the_value():
    with pytest.raises(InvalidParameterError, match="law = 'skyhook' is not one of passive"):
        ControllerParameters(law="skyhook")
    with pytest.raises(InvalidParameterError, match="dwell = -0.1 s must be finite and >= 0"):
        ControllerParameters(dwell=-0.1)
    with pytest.raises(InvalidParameterError, match="a_y_off = 3.0 must not exceed a_y_on = 2.0"):
        ControllerParameters(a_y_off=3.0)
    with pytest.raises(InvalidParameterError, match="f_body = 0.0 Hz must be > 0"):
        ControllerParameters(f_body=0.0)
    unit = StrutController()
    inputs = {f"{q}_{c}": 0.0 for c in CORNERS for q in ("a_body", "x", "v")} | {"steer": 0.0, "a_y": 0.0}
    with pytest.raises(InvalidInputError, match="input x_rl = nan is not finite"):
        unit.step(0.0, H, inputs | {"x_rl": math.nan})
