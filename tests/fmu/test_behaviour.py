"""The FMUs (the Python flavour; both flavours where a test takes `either_fmus`). Behaviour in fmpy:
the FMUs equal the physics library; parameters, start time, valve starts, the input hold, the README example."""

import math
from pathlib import Path

import numpy as np
import pytest
from strut_physics import RigParameters, SprungMass, Strut
from strut_physics.sdof import simulate_cosim

from cosim.fmu.hosting import RIG, STRUT, FmuInstance, run_sdof
from cosim.inputs.signals import actuator_step


def test_fmus_in_fmpy_reproduce_the_physics_library_exactly(built_fmus):
    road = actuator_step(0.03)
    fmu = run_sdof(built_fmus, road, 1.0, 1e-3, spring_cmd=0, damper_cmd=1)
    lib = simulate_cosim(Strut(), SprungMass(RigParameters()), road, 1.0, 1e-3, 0, 1)
    np.testing.assert_allclose(fmu["z_body"], lib["z_body"], rtol=0, atol=1e-13)
    np.testing.assert_allclose(fmu["F"], lib["F"], rtol=1e-13)
    assert fmu["z_body"].max() > 0.03  # the body followed the step


def test_the_bare_loop_refuses_to_record_what_it_cannot_read_as_real(built_fmus):
    with pytest.raises(ValueError, match=r"not \['spring_state'\]"):
        run_sdof(built_fmus, actuator_step(), 0.01, record=("F", "spring_state"))


def test_parameters_of_every_type_reach_the_model(built_fmus):
    with FmuInstance(built_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, p_static=8.0e6, gas_model="ideal", damper_fitted=False, F_coulomb=0.0)
        area = math.pi / 4 * 0.065**2
        assert fmu.get("F") == pytest.approx(8.0e6 * area, rel=1e-12)
        fmu.set(v=0.3)
        assert fmu.get("F_damper") == 0.0  # no damper pack
        assert fmu.get("gas_model") == "ideal"
    with FmuInstance(built_fmus[RIG]) as rig:
        rig.initialize(0.0, m=1000.0)
        # F_static follows m g, and an unset strut force holds the mass in equilibrium.
        assert rig.get("F_strut") == pytest.approx(9810.0)
        rig.do_step(0.0, 1e-3)
        assert rig.get("a_body") == 0.0 and rig.get("z_body") == 0.0


def test_rig_static_force_follows_m_g_unless_set_to_another_value(either_fmus):
    for parameters, expected in (({"m": 2000.0}, 2000.0 * 9.81),
                                 ({"m": 2000.0, "F_static": 3186.0 * 9.81}, 2000.0 * 9.81),  # its start value
                                 ({"m": 2000.0, "F_static": 25000.0}, 25000.0)):
        with FmuInstance(either_fmus[RIG]) as rig:
            rig.initialize(0.0, **parameters)
            rig.set(F_strut=expected)
            rig.do_step(0.0, 1e-3)
            assert rig.get("a_body") == pytest.approx(0.0, abs=1e-12), parameters


def test_a_damper_table_file_reaches_the_strut(either_fmus, tmp_path):
    # A bare file name found in the FMU's resources/: the native flavour only (tests/native/test_native_fmu.py).
    table = tmp_path / "damper.csv"
    table.write_text("v,D_on,D_off\n-1.0,-8000,-3000\n0.0,0,0\n1.0,6000,2000\n")
    with FmuInstance(either_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, damper_table=str(table), damper_cmd_start=1)
        fmu.set(v=0.5)
        assert fmu.get("F_damper") == pytest.approx(-3000.0)  # hard table at 0.5 m/s, opposing v


def test_the_start_time_is_honoured(built_fmus):
    runs = []
    for t_start in (0.0, 5.0):
        with FmuInstance(built_fmus[STRUT]) as fmu:
            fmu.initialize(t_start)
            rows = []
            for k in range(300):  # a spring switch commanded at step 50 lands at the same step
                fmu.set(x=0.01, v=0.0, spring_cmd=1 if k >= 50 else 0)
                fmu.do_step(t_start + k * 1e-3, 1e-3)
                rows.append(fmu.get("spring_state"))
            runs.append(rows)
    assert runs[0] == runs[1] and 0 in runs[0] and 1 in runs[0]


def test_valve_commands_start_where_the_parameters_put_the_valves(built_fmus):
    with FmuInstance(built_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, spring_cmd_start=1, damper_cmd_start=1)
        for k in range(300):
            fmu.do_step(k * 1e-3, 1e-3)
        assert (fmu.get("spring_state"), fmu.get("damper_state")) == (1, 1)


def test_outputs_after_a_step_follow_the_input_hold_until_new_inputs_arrive(either_fmus):
    """A Jacobi master reads outputs before it sets the next inputs: they must belong to x + v h."""
    h, x0, v0 = 1e-3, 0.01, 0.2
    with FmuInstance(either_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, x=x0)
        fmu.set(v=v0)
        fmu.do_step(0.0, h)
        F_held = fmu.get("F")
        fmu.set(x=x0 + v0 * h)
        assert fmu.get("F") == F_held
        fmu.set(x=x0)
        assert fmu.get("F") != F_held


def test_the_readme_example_runs_in_fmpy_simulate_fmu(either_fmus):
    import re

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    example = next(block for block in re.findall(r"```python\n(.*?)```", readme, re.S) if "simulate_fmu" in block)
    namespace = {}
    assert "build/fmu/native/HydroPneumaticStrut.fmu" in example
    exec(example.replace("build/fmu/native/HydroPneumaticStrut.fmu", str(either_fmus[STRUT])), namespace)
    result = namespace["result"]
    assert len(result) == 2001 and np.all(np.isfinite(result["F"]))
    assert result["spring_state"][0] == 0 and result["spring_state"][-1] == 1  # commanded stiff at 1 s
    assert np.ptp(result["F"]) > 5000.0  # 20 mm of stroke on the gas spring


