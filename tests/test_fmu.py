"""The built FMUs: compliance, the interface contract, state, life cycle, errors, two masters,
and a run from a virtual environment that has nothing but fmpy and numpy."""

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from cosim.fmu.hosting import QUARTER_CAR, RIG, STRUT, FmuError, FmuInstance, run_sdof
from cosim.inputs.signals import actuator_step
from hosting import EMIT, host_result
from strut_fmi.table import QUARTER_CAR_VARIABLES, RIG_VARIABLES, STRUT_VARIABLES
from strut_physics import RigParameters, SprungMass, Strut, StrutParameters
from strut_physics.sdof import simulate_cosim

SNAPSHOTS = Path(__file__).parent / "snapshots"
DISCARD = 2


def sine_drive(fmu: FmuInstance, n: int, h: float = 1e-3, amplitude: float = 0.02, f: float = 1.5,
               k0: int = 0, spring=lambda k: 0, damper=lambda k: 0, names=("F", "p1", "T1")):
    """Drive a strut FMU with x = A sin(2 pi f t) over steps k0 .. k0 + n - 1 of the grid t_k = k h;
    returns the outputs at each step's end (and spring_state)."""
    w = 2.0 * math.pi * f
    rows = []
    for k in range(k0, k0 + n):
        t = k * h
        fmu.set(x=amplitude * math.sin(w * t), v=amplitude * w * math.cos(w * t),
                spring_cmd=spring(k), damper_cmd=damper(k))
        fmu.do_step(t, h)
        t_end = (k + 1) * h
        fmu.set(x=amplitude * math.sin(w * t_end), v=amplitude * w * math.cos(w * t_end))
        rows.append([fmu.get(name) for name in names] + [fmu.get("spring_state")])
    return np.array(rows)


# -- compliance ------------------------------------------------------------------------------
@pytest.mark.parametrize("name", [STRUT, RIG])
def test_model_description_passes_fmpy_validate_and_declares_units(built_fmus, name):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    path = built_fmus[name]
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path), validate=True)
    units = {u.name: u for u in md.unitDefinitions}
    initial_unknowns = {u.variable.name for u in md.initialUnknowns}
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit in units, v.name
        else:
            assert v.variability != "continuous", v.name
        if v.causality == "output":
            assert v.initial == "calculated" and v.name in initial_unknowns
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.defaultExperiment.stepSize == "0.001"
    # The base units are SI decompositions, spot-checked by hand.
    newton = units["N"].baseUnit
    assert (newton.kg, newton.m, newton.s) == (1, 1, -2)
    if name == STRUT:
        flow_loss = units["Pa.s/m3"].baseUnit
        assert (flow_loss.kg, flow_loss.m, flow_loss.s) == (1, -4, -1)


def test_the_build_checks_catch_a_broken_model_description(built_fmus, tmp_path):
    """Both checkers the build relies on must be able to fail: break one attribute and see."""
    import zipfile

    from cosim.fmu.compliance import fmutool_check, replace_in_zip, validate

    broken = tmp_path / "HydroPneumaticStrut.fmu"
    broken.write_bytes(built_fmus[STRUT].read_bytes())
    with zipfile.ZipFile(broken) as zf:
        xml = zf.read("modelDescription.xml").decode()
    start = xml.index('name="spring_cmd"')
    xml = xml[:start] + xml[start:].replace('variability="discrete"', 'variability="continuous"', 1)
    replace_in_zip(broken, "modelDescription.xml", xml.encode())
    assert any("spring_cmd" in problem for problem in validate(broken))
    errors = fmutool_check(broken)
    if errors is None:
        pytest.skip("fmutool (fmu-manipulation-toolbox) is not installed")
    assert any("spring_cmd" in error for error in errors)
    assert fmutool_check(built_fmus[STRUT]) == []


def test_output_dependencies_say_which_outputs_feed_through(built_fmus):
    from fmpy import read_model_description

    strut = read_model_description(str(built_fmus[STRUT]))
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in strut.outputs}
    assert deps["F"] == ["v", "x"] and deps["F_damper"] == ["v"] and deps["p2"] == []
    rig = read_model_description(str(built_fmus[RIG]))
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in rig.outputs}
    # No rig output that the strut reads depends on the strut force: no algebraic loop.
    assert deps["x"] == ["z_road"] and deps["v"] == ["v_road"] and deps["a_body"] == ["F_strut"]
    assert deps["z_body"] == [] and deps["v_body"] == []


# The contract of ../shared/design/INTERFACE.md, written out independently of strut_fmi.table.
INTERFACE = {
    STRUT: {
        "x": ("input", "Real", "m"), "v": ("input", "Real", "m/s"),
        "spring_cmd": ("input", "Integer", None), "damper_cmd": ("input", "Integer", None),
        "F": ("output", "Real", "N"), "F_gas": ("output", "Real", "N"), "F_damper": ("output", "Real", "N"),
        "F_friction": ("output", "Real", "N"), "F_stop": ("output", "Real", "N"),
        "p1": ("output", "Real", "Pa"), "p2": ("output", "Real", "Pa"), "T1": ("output", "Real", "K"),
        "T2": ("output", "Real", "K"), "V1": ("output", "Real", "m3"), "V2": ("output", "Real", "m3"),
        "Q1": ("output", "Real", "m3/s"), "Q2": ("output", "Real", "m3/s"),
        "spring_state": ("output", "Integer", None), "damper_state": ("output", "Integer", None),
        "p_static": ("parameter", "Real", "Pa"), "T_static": ("parameter", "Real", "K"),
        "T_ambient": ("parameter", "Real", "K"), "V1_static": ("parameter", "Real", "m3"),
        "V2_static": ("parameter", "Real", "m3"), "d_piston": ("parameter", "Real", "m"),
        "d_pipe": ("parameter", "Real", "m"), "l_pipe": ("parameter", "Real", "m"),
        "rho_oil": ("parameter", "Real", "kg/m3"), "tau_thermal": ("parameter", "Real", "s"),
        "R_flow": ("parameter", "Real", "Pa.s/m3"), "F_coulomb": ("parameter", "Real", "N"),
        "gas_model": ("parameter", "String", None), "damper_table": ("parameter", "String", None),
        "spring_cmd_start": ("parameter", "Integer", None), "damper_cmd_start": ("parameter", "Integer", None),
    },
    RIG: {
        "F_strut": ("input", "Real", "N"), "z_road": ("input", "Real", "m"), "v_road": ("input", "Real", "m/s"),
        "z_body": ("output", "Real", "m"), "v_body": ("output", "Real", "m/s"),
        "a_body": ("output", "Real", "m/s2"), "x": ("output", "Real", "m"), "v": ("output", "Real", "m/s"),
        "m": ("parameter", "Real", "kg"), "g": ("parameter", "Real", "m/s2"),
        "F_static": ("parameter", "Real", "N"), "F_bearing": ("parameter", "Real", "N"),
    },
    QUARTER_CAR: {
        "F_strut": ("input", "Real", "N"), "z_road": ("input", "Real", "m"), "v_road": ("input", "Real", "m/s"),
        "z_body": ("output", "Real", "m"), "v_body": ("output", "Real", "m/s"),
        "a_body": ("output", "Real", "m/s2"), "z_wheel": ("output", "Real", "m"),
        "v_wheel": ("output", "Real", "m/s"), "x": ("output", "Real", "m"), "v": ("output", "Real", "m/s"),
        "F_tyre": ("output", "Real", "N"),
        "m_body": ("parameter", "Real", "kg"), "m_wheel": ("parameter", "Real", "kg"),
        "k_tyre": ("parameter", "Real", "N/m"), "c_tyre": ("parameter", "Real", "N.s/m"),
        "g": ("parameter", "Real", "m/s2"), "F_static": ("parameter", "Real", "N"),
    },
}


@pytest.mark.parametrize("name", [STRUT, RIG, QUARTER_CAR])
def test_variables_keep_the_interface_contract(built_fmus, name):
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(str(built_fmus[name])).modelVariables}
    for var_name, (causality, kind, unit) in INTERFACE[name].items():
        v = variables[var_name]
        assert (v.causality, v.type, v.unit) == (causality, kind, unit), var_name
    defaults = {v.name: v.start for v in variables.values() if v.causality == "parameter"}
    if name == RIG:
        assert float(defaults["m"]) == 3186.0 and float(defaults["F_static"]) == pytest.approx(3186.0 * 9.81)
    elif name == QUARTER_CAR:
        assert float(defaults["m_body"]) == 3186.0 and float(defaults["F_static"]) == pytest.approx(3186.0 * 9.81)
    else:
        assert defaults["gas_model"] == "bwr" and float(defaults["p_static"]) == 9.42e6


@pytest.mark.parametrize("name, table", [(STRUT, STRUT_VARIABLES), (RIG, RIG_VARIABLES),
                                         (QUARTER_CAR, QUARTER_CAR_VARIABLES)])
def test_value_references_are_append_only(built_fmus, name, table):
    """Users wire value references into their tools: existing ones never move or change."""
    from fmpy import read_model_description

    snapshot = json.loads((SNAPSHOTS / f"{name}_variables.json").read_text())
    built = [[v.valueReference, v.name, v.type, v.causality]
             for v in read_model_description(str(built_fmus[name])).modelVariables]
    assert built[: len(snapshot)] == snapshot, (
        "a variable moved or changed: append new ones at the end of the table "
        "(and of the parameter dataclass), then run tests/snapshots/update.py")
    assert [[vr, v.name, v.type, v.causality] for vr, v in enumerate(table)] == built


def test_variable_documentation_is_in_step_with_the_table():
    from strut_fmi.table import variables_markdown

    assert (Path(__file__).resolve().parents[1] / "docs" / "fmu_variables.md").read_text() == variables_markdown()


# -- behaviour ---------------------------------------------------------------------------------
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


def test_rig_static_force_follows_m_g_unless_set_to_another_value(built_fmus):
    for parameters, expected in (({"m": 2000.0}, 2000.0 * 9.81),
                                 ({"m": 2000.0, "F_static": 3186.0 * 9.81}, 2000.0 * 9.81),  # its start value
                                 ({"m": 2000.0, "F_static": 25000.0}, 25000.0)):
        with FmuInstance(built_fmus[RIG]) as rig:
            rig.initialize(0.0, **parameters)
            rig.set(F_strut=expected)
            rig.do_step(0.0, 1e-3)
            assert rig.get("a_body") == pytest.approx(0.0, abs=1e-12), parameters


def test_a_damper_table_file_reaches_the_strut(built_fmus, tmp_path):
    table = tmp_path / "damper.csv"
    table.write_text("v,D_on,D_off\n-1.0,-8000,-3000\n0.0,0,0\n1.0,6000,2000\n")
    with FmuInstance(built_fmus[STRUT]) as fmu:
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


def test_outputs_after_a_step_follow_the_input_hold_until_new_inputs_arrive(built_fmus):
    """A Jacobi master reads outputs before it sets the next inputs: they must belong to x + v h."""
    h, x0, v0 = 1e-3, 0.01, 0.2
    with FmuInstance(built_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, x=x0)
        fmu.set(v=v0)
        fmu.do_step(0.0, h)
        F_held = fmu.get("F")
        fmu.set(x=x0 + v0 * h)
        assert fmu.get("F") == F_held
        fmu.set(x=x0)
        assert fmu.get("F") != F_held


def test_the_readme_example_runs_in_fmpy_simulate_fmu(built_fmus):
    import re

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    example = next(block for block in re.findall(r"```python\n(.*?)```", readme, re.S) if "simulate_fmu" in block)
    namespace = {}
    exec(example.replace("build/fmu/HydroPneumaticStrut.fmu", str(built_fmus[STRUT])), namespace)
    result = namespace["result"]
    assert len(result) == 2001 and np.all(np.isfinite(result["F"]))
    assert result["spring_state"][0] == 0 and result["spring_state"][-1] == 1  # commanded stiff at 1 s
    assert np.ptp(result["F"]) > 5000.0  # 20 mm of stroke on the gas spring


# -- FMU state -------------------------------------------------------------------------------
def test_state_round_trip_covers_pending_valve_switches(built_fmus):
    spring = lambda k: 1 if k >= 200 else 0  # noqa: E731 - commanded at 0.2 s, lands ~0.085 s later
    with FmuInstance(built_fmus[STRUT]) as fmu, FmuInstance(built_fmus[STRUT], "other") as other:
        fmu.initialize(0.0)
        sine_drive(fmu, 210, spring=spring)
        assert fmu.get("spring_state") == 0  # the switch is still pending
        state = fmu.get_state()
        first = sine_drive(fmu, 150, k0=210, spring=lambda k: 1)
        assert first[-1, -1] == 1  # ... and it landed during the run
        fmu.set_state(state)
        again = sine_drive(fmu, 150, k0=210, spring=lambda k: 1)
        np.testing.assert_array_equal(again, first)
        # Serialised, then restored into another instance.
        data = fmu.serialize_state(state)
        other.initialize(0.0)
        other.set_state(other.deserialize_state(data))
        np.testing.assert_array_equal(sine_drive(other, 150, k0=210, spring=lambda k: 1), first)
        fmu.free_state(state)


def test_an_unreadable_or_foreign_state_is_refused_and_the_instance_keeps_its_own(built_fmus):
    with FmuInstance(built_fmus[STRUT]) as reference:
        reference.initialize(0.0)
        expected = sine_drive(reference, 60)
    with FmuInstance(built_fmus[STRUT]) as fmu, FmuInstance(built_fmus[RIG]) as rig:
        fmu.initialize(0.0)
        rig.initialize(0.0)
        before = sine_drive(fmu, 30)
        fmu.set_state(fmu.deserialize_state(b"not a state"))
        fmu.set_state(fmu.deserialize_state(rig.serialize_state(rig.get_state())))
        assert sum("setFMUstate" in m and "keeps the state it had" in m for m in fmu.messages) == 2, fmu.messages
        assert any("cannot read the serialised FMU state" in m for m in fmu.messages)
        after = sine_drive(fmu, 30, k0=30)
        np.testing.assert_array_equal(np.vstack([before, after]), expected)


def test_rig_state_round_trip_includes_its_force_extrapolation(built_fmus):
    def run(rig, k0, n):
        out = []
        for k in range(k0, k0 + n):
            rig.set(F_strut=31254.66 + 500.0 * math.sin(0.01 * k**1.5), z_road=1e-4 * k, v_road=0.1)
            rig.do_step(k * 1e-3, 1e-3)
            out.append((rig.get("z_body"), rig.get("a_body"), rig.get("x")))
        return np.array(out)

    with FmuInstance(built_fmus[RIG]) as rig:
        rig.initialize(0.0)
        run(rig, 0, 50)
        state = rig.get_state()
        first = run(rig, 50, 50)
        rig.set_state(state)
        np.testing.assert_array_equal(run(rig, 50, 50), first)


# -- life cycle ------------------------------------------------------------------------------
def test_reset_gives_a_fresh_instance(built_fmus):
    with FmuInstance(built_fmus[STRUT]) as fresh:
        fresh.initialize(0.0)
        expected = sine_drive(fresh, 100)
    with FmuInstance(built_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, p_static=7e6, spring_cmd_start=1)
        sine_drive(fmu, 100)
        fmu.reset()
        fmu.initialize(0.0)
        np.testing.assert_array_equal(sine_drive(fmu, 100), expected)


def test_two_instances_in_one_process_are_independent(built_fmus):
    solo = {}
    for amplitude in (0.01, 0.03):
        with FmuInstance(built_fmus[STRUT]) as fmu:
            fmu.initialize(0.0)
            solo[amplitude] = sine_drive(fmu, 200, amplitude=amplitude)
    with FmuInstance(built_fmus[STRUT], "a") as a, FmuInstance(built_fmus[STRUT], "b") as b:
        a.initialize(0.0)
        b.initialize(0.0)
        rows_a, rows_b = [], []
        for k in range(200):  # interleaved, one step each
            rows_a.append(sine_drive(a, 1, amplitude=0.01, k0=k)[0])
            rows_b.append(sine_drive(b, 1, amplitude=0.03, k0=k)[0])
        np.testing.assert_array_equal(np.array(rows_a), solo[0.01])
        np.testing.assert_array_equal(np.array(rows_b), solo[0.03])


def test_a_hundred_instantiate_free_cycles_run_clean(built_fmus):
    forces = []
    for cycle in range(100):
        with FmuInstance(built_fmus[STRUT], f"cycle{cycle}") as fmu:
            fmu.initialize(0.0)
            forces.append(sine_drive(fmu, 3)[-1, 0])
            assert fmu.messages == []
    assert len(set(forces)) == 1 and math.isfinite(forces[0])


def test_slave_namespace_reference_count_stays_true_through_instantiations_and_teardown(built_fmus):
    """pythonfmu 0.7 releases a reference to the slave script's namespace at every instantiation
    that it never took; the scripts give it one back. The count must neither drift with the number
    of instantiations nor collapse when interpreter teardown replaces the namespace's values with
    None (the first fix held the references in a list, whose release at exit freed the namespace
    while in use: a heap-corruption abort at exit). Run in a child: the teardown destroys the module."""
    script = textwrap.dedent(f"""
        import sys
        sys.path[:0] = {[str(p) for p in (Path(__file__).parents[1], Path(__file__).parents[1] / "fmu_src")]!r}
        from cosim.fmu.hosting import FmuInstance
        counts = []
        for cycle in range(15):
            with FmuInstance({str(built_fmus[RIG])!r}) as rig, FmuInstance({str(built_fmus[STRUT])!r}) as strut:
                rig.initialize(0.0)
                strut.initialize(0.0)
                strut.fmu.reset()
            names = sorted(k for k in sys.modules
                           if k.startswith(("hydropneumatic_strut_slave", "sprung_mass_rig_slave")))
            counts.append([sys.getrefcount(sys.modules[k].__dict__) for k in names])
        assert len(names) == 2 and all(c == counts[0] for c in counts), counts
        for name in names:
            namespace = sys.modules[name].__dict__
            before = sys.getrefcount(namespace)
            for key in list(namespace):  # what the interpreter's teardown does to a module
                namespace[key] = None
            assert sys.getrefcount(namespace) == before, (name, before, sys.getrefcount(namespace))
        emit({{"balanced": counts[-1]}})
    """)
    result = host_result([sys.executable, "-c", EMIT + script], env={**os.environ, "PYTHONMALLOC": "debug"})
    assert len(result["balanced"]) == 2


# -- errors ------------------------------------------------------------------------------------
def test_a_nan_input_is_refused_by_name_and_loses_nothing(built_fmus):
    with FmuInstance(built_fmus[STRUT]) as reference:
        reference.initialize(0.0)
        expected = sine_drive(reference, 100)
    with FmuInstance(built_fmus[STRUT]) as fmu:
        fmu.initialize(0.0)
        before = sine_drive(fmu, 50)
        F_before = fmu.get("F")
        fmu.set(x=float("nan"))
        assert fmu.get("F") == F_before  # never NaN: the last valid output is held
        with pytest.raises(FmuError, match=r"input x = nan is not finite") as failure:
            fmu.do_step(0.05, 1e-3)
        assert failure.value.status == DISCARD
        assert any("outputs held at their last valid values" in m for m in fmu.messages)
        after = sine_drive(fmu, 50, k0=50)  # the master retries with a good input
        np.testing.assert_array_equal(np.vstack([before, after]), expected)


def test_driving_the_strut_past_its_stroke_is_refused_by_name(built_fmus):
    with FmuInstance(built_fmus[STRUT]) as fmu:
        fmu.initialize(0.0)
        sine_drive(fmu, 20)
        fmu.set(x=-0.2, v=0.0)
        with pytest.raises(FmuError, match=r"x = -0.2 m .*past the stroke") as failure:
            fmu.do_step(0.02, 1e-3)
        assert failure.value.status == DISCARD
        assert all(math.isfinite(fmu.get(name)) for name in ("F", "p1", "p2", "T1", "V1"))


def test_bottoming_is_refused_with_the_accumulator_named(built_fmus):
    with FmuInstance(built_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, spring_cmd_start=1, V_floor_fraction=0.6)
        F_static = fmu.get("F")
        fmu.set(x=-0.05)
        with pytest.raises(FmuError, match="accumulator 1") as failure:
            fmu.do_step(0.0, 1e-3)
        assert failure.value.status == DISCARD
        assert fmu.get("F") == F_static


@pytest.mark.parametrize("fmu_name, parameters, message", [
    (STRUT, {"p_static": -1.0}, r"p_static = -1.0 Pa outside its range"),
    (STRUT, {"gas_model": "helium"}, r"gas_model = 'helium' must be one of"),
    (STRUT, {"damper_table": "/no/such/table.csv"}, r"/no/such/table.csv"),
    (STRUT, {"x_min": 0.2}, r"x_min = 0.2 m outside its range"),
    (RIG, {"m": 0.0}, r"m = 0.0 must be finite and > 0"),
])
def test_an_invalid_parameter_is_reported_at_initialisation_and_refuses_steps(built_fmus, fmu_name, parameters,
                                                                               message):
    with FmuInstance(built_fmus[fmu_name]) as fmu:
        with pytest.raises(FmuError, match=message):
            fmu.initialize(0.0, **parameters)
        with pytest.raises(FmuError, match="refused: initialisation failed") as failure:
            fmu.do_step(0.0, 1e-3)
        assert failure.value.status == DISCARD
        assert any(message.split(" ")[0] in m for m in fmu.messages)


def test_a_percent_sign_in_a_message_cannot_upset_a_formatting_logger(built_fmus, tmp_path):
    """FMI log messages are printf formats: a file name with %s in it must arrive as text."""
    with FmuInstance(built_fmus[STRUT]) as fmu:
        with pytest.raises(FmuError, match=r"/no/such/%s%n%d.csv"):
            fmu.initialize(0.0, damper_table="/no/such/%s%n%d.csv")
    script = tmp_path / "formatting_host.py"
    script.write_text(EMIT + textwrap.dedent(f"""
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        path = {str(built_fmus[STRUT])!r}
        md = read_model_description(path)
        vr = {{v.name: v.valueReference for v in md.modelVariables}}
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="HydroPneumaticStrut",
                        instanceName="p")
        fmu.instantiate(loggingOn=True)  # fmpy's own logger, which formats the message
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setString([vr["damper_table"]], ["/no/such/%s%n%d.csv"])
        fmu.exitInitializationMode()
        fmu.terminate()
        fmu.freeInstance()
        emit({{"done": True}})
    """))
    result = host_result([sys.executable, str(script)], timeout=120)
    assert "/no/such/%s%n%d.csv" in result["_stdout"]


FUZZ_SCRIPT = textwrap.dedent("""
    import math, random, sys
    from cosim.fmu.hosting import FmuError, FmuInstance
    path, seed = sys.argv[1], int(sys.argv[2])
    rng = random.Random(seed)
    values = [0.0, 0.01, -0.05, 0.2, -0.2, 1e300, -1e300, float("nan"), float("inf"), 5.0, -3.0, 3e4]
    fmu = FmuInstance(path, "fuzz")
    variables = fmu.md.modelVariables
    reals = [v.name for v in variables if v.type == "Real" and v.causality in ("input", "parameter")]
    integers = [v.name for v in variables if v.type == "Integer" and v.causality in ("input", "parameter")]
    strings = [v.name for v in variables if v.type == "String"]
    outputs = [v.name for v in variables if v.causality == "output"]
    fmu.initialize(0.0)
    t, h, states, failures = 0.0, 1e-3, [], 0
    for op in range(1500):
        kind = rng.random()
        try:
            if kind < 0.35:
                fmu.set(**{rng.choice(reals): rng.choice(values)})
            elif kind < 0.45 and integers:
                fmu.set(**{rng.choice(integers): rng.choice([0, 1, 2, -1])})
            elif kind < 0.47 and strings:
                fmu.set(**{rng.choice(strings): rng.choice(["bwr", "ideal", "nonsense", ""])})
            elif kind < 0.75:
                fmu.do_step(t, rng.choice([h, h, 2 * h, 0.0, -h, float("nan")]))
                t += h
            elif kind < 0.82:
                states.append(fmu.get_state())
            elif kind < 0.86 and states:
                fmu.set_state(rng.choice(states))
            elif kind < 0.88:
                fmu.set_state(fmu.deserialize_state(fmu.serialize_state(fmu.get_state())))
            elif kind < 0.90:
                fmu.reset()
                states = []
                fmu.initialize(0.0, **({reals[-1]: float("nan")} if rng.random() < 0.3 else {}))
        except FmuError:
            failures += 1
        for name in outputs:
            value = fmu.get(name)
            if not math.isfinite(value):
                emit({"non_finite": f"{name} = {value} after operation {op}"}, skip_teardown=True)
    fmu.free()
    emit({"refused": failures})
""")


@pytest.mark.parametrize("name, seed", [(STRUT, 1), (STRUT, 2), (RIG, 3)])
def test_random_call_sequences_never_crash_the_host_nor_output_nan(built_fmus, tmp_path, name, seed):
    """Random sets (NaN, inf, huge, out of range), steps (bad sizes), state restores and resets,
    in a child process so that a crash shows as a failure: every output read stays finite."""
    script = tmp_path / "fuzz.py"
    script.write_text(EMIT + FUZZ_SCRIPT)
    result = host_result([sys.executable, str(script), str(built_fmus[name]), str(seed)], timeout=600)
    assert "non_finite" not in result, result["non_finite"]
    assert result["refused"] > 50  # the bad calls were refused, not ignored


# -- a second master -------------------------------------------------------------------------
def test_fmpy_and_libcosim_agree_on_the_30_mm_step(built_fmus):
    pytest.importorskip("libcosimpy")
    from cosim.fmu.libcosim import run_sdof_libcosim

    road = actuator_step(0.03)
    fmpy_run = run_sdof(built_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1)
    cosim_run = run_sdof_libcosim(built_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1)
    peak = np.max(np.abs(fmpy_run["z_body"]))
    assert peak > 0.03
    assert np.max(np.abs(cosim_run["z_body"] - fmpy_run["z_body"])) < 0.01 * peak
    # libcosim exchanges values after the step (Jacobi), fmpy before (Gauss-Seidel): close, not equal.
    assert not np.array_equal(cosim_run["z_body"], fmpy_run["z_body"])


# -- self-contained ----------------------------------------------------------------------------
HOST_SCRIPT = textwrap.dedent("""
    import json, math, sys
    sys.path.insert(0, sys.argv[2])
    import strut_physics  # a decoy that has none of the physics: the FMU must not use it
    assert strut_physics.__version__ == "decoy"
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    path = sys.argv[1]
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="HydroPneumaticStrut",
                    instanceName="s")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    forces = []
    for k in range(100):
        t = k * 1e-3
        fmu.setReal([vr["x"], vr["v"]], [0.02 * math.sin(3 * t), 0.06 * math.cos(3 * t)])
        fmu.doStep(t, 1e-3)
        forces.append(fmu.getReal([vr["F"]])[0])
    fmu.terminate()
    fmu.freeInstance()
    # A gas model this host cannot run is refused with a message that says what is missing.
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="HydroPneumaticStrut",
                    instanceName="c")
    fmu.instantiate(loggingOn=True)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setString([vr["gas_model"]], ["coolprop"])
    fmu.exitInitializationMode()
    try:
        fmu.doStep(0.0, 1e-3)
        refused = False
    except Exception:
        refused = True
    fmu.terminate()
    fmu.freeInstance()
    assert sys.modules["strut_physics"].__version__ == "decoy"  # the host is left as it was
    emit({"forces": forces, "coolprop_refused": refused})
""")


@pytest.mark.skipif(os.environ.get("STRUT_SKIP_VENV_TEST") == "1", reason="STRUT_SKIP_VENV_TEST=1")
def test_fmu_runs_in_a_fresh_environment_with_only_fmpy_and_numpy(built_fmus, tmp_path):
    import fmpy

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                    f"fmpy=={fmpy.__version__}", f"numpy=={np.__version__}"], check=True, timeout=600)
    listed = subprocess.run([str(python), "-m", "pip", "list", "--format=json"], check=True,
                            capture_output=True, text=True).stdout
    installed = {p["name"].lower() for p in json.loads(listed)}
    assert not installed & {"hydropneumatic-strut-fmu", "pythonfmu", "scipy"}
    decoy = tmp_path / "decoy" / "strut_physics"
    decoy.mkdir(parents=True)
    (decoy / "__init__.py").write_text('__version__ = "decoy"\n')
    script = tmp_path / "host.py"
    script.write_text(EMIT + HOST_SCRIPT)
    result = host_result([str(python), str(script), str(built_fmus[STRUT]), str(decoy.parent)], cwd=tmp_path)
    forces = result["forces"]
    assert result["coolprop_refused"]
    assert "gas_model 'coolprop' needs the CoolProp package: pip install coolprop" in result["_stdout"]

    strut = Strut(StrutParameters())
    expected = []
    for k in range(100):
        t = k * 1e-3
        strut.step(t, 1e-3, 0.02 * math.sin(3 * t), 0.06 * math.cos(3 * t), 0, 0)
        expected.append(strut.outputs(strut.x_end, 0.06 * math.cos(3 * t)).F)
    np.testing.assert_allclose(forces, expected, rtol=1e-13)
