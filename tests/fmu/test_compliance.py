"""The FMUs of both flavours. Compliance: fmpy validate, fmutool -check, units, dependencies, the
interface's names, append-only value references."""

import json
from pathlib import Path

import pytest
from dependencies import skip_missing
from strut_fmi.table import QUARTER_CAR_VARIABLES, RIG_VARIABLES, STRUT_VARIABLES

from cosim.fmu.hosting import QUARTER_CAR, RIG, STRUT

SNAPSHOTS = Path(__file__).resolve().parents[1] / "snapshots"


@pytest.mark.parametrize("name", [STRUT, RIG, QUARTER_CAR])
def test_model_description_passes_fmpy_validate_and_fmutool_and_declares_units(either_fmus, either_flavour, name):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    from cosim.fmu.compliance import fmutool_check

    path = either_fmus[name]
    assert validate_fmu(str(path)) == []
    errors = fmutool_check(path)
    if errors is None:
        skip_missing("fmutool (fmu-manipulation-toolbox)")
    assert errors == []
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
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.canBeInstantiatedOnlyOncePerProcess
    assert cs.needsExecutionTool == (either_flavour == "python")  # a Python; the native flavour needs nothing
    assert md.defaultExperiment.stepSize == "0.001"
    # The base units are SI decompositions, spot-checked by hand.
    newton = units["N"].baseUnit
    assert (newton.kg, newton.m, newton.s) == (1, 1, -2)
    if name == STRUT:
        flow_loss = units["Pa.s/m3"].baseUnit
        assert (flow_loss.kg, flow_loss.m, flow_loss.s) == (1, -4, -1)


def test_the_build_checks_catch_a_broken_model_description(either_fmus, tmp_path):
    """Both checkers the build relies on must be able to fail: break one attribute and see."""
    import zipfile

    from cosim.fmu.compliance import fmutool_check, replace_in_zip, validate

    broken = tmp_path / "HydroPneumaticStrut.fmu"
    broken.write_bytes(either_fmus[STRUT].read_bytes())
    with zipfile.ZipFile(broken) as zf:
        xml = zf.read("modelDescription.xml").decode()
    start = xml.index('name="spring_cmd"')
    xml = xml[:start] + xml[start:].replace('variability="discrete"', 'variability="continuous"', 1)
    replace_in_zip(broken, "modelDescription.xml", xml.encode())
    assert any("spring_cmd" in problem for problem in validate(broken))
    errors = fmutool_check(broken)
    if errors is None:
        skip_missing("fmutool (fmu-manipulation-toolbox)")
    assert any("spring_cmd" in error for error in errors)


def test_output_dependencies_say_which_outputs_feed_through(either_fmus):
    from fmpy import read_model_description

    def inputs(md):
        return {u.variable.name: sorted(d.name for d in u.dependencies if d.causality == "input") for u in md.outputs}

    strut = read_model_description(str(either_fmus[STRUT]))
    deps = inputs(strut)
    assert deps["F"] == ["v", "x"] and deps["F_damper"] == ["v"] and deps["p2"] == []
    rig = read_model_description(str(either_fmus[RIG]))
    deps = inputs(rig)
    # No rig output that the strut reads depends on the strut force: no algebraic loop.
    assert deps["x"] == ["z_road"] and deps["v"] == ["v_road"] and deps["a_body"] == ["F_strut"]
    assert deps["z_body"] == [] and deps["v_body"] == []
    # With Model Exchange (native) the continuous states are knowns too: every output may depend on them.
    for md in (strut, rig):
        states = sorted(v.name for v in md.modelVariables if v.name.startswith("state."))
        assert all(sorted(d.name for d in u.dependencies if d.causality != "input") == states for u in md.outputs)


# The contract of docs/interface.md, section 2, written out independently of strut_fmi.table.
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
def test_variables_keep_the_interface_contract(either_fmus, name):
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(str(either_fmus[name])).modelVariables}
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
def test_value_references_are_append_only(either_fmus, name, table):
    """Users wire value references into their tools: existing ones never move or change."""
    from fmpy import read_model_description

    snapshot = json.loads((SNAPSHOTS / f"{name}_variables.json").read_text())
    built = [[v.valueReference, v.name, v.type, v.causality]
             for v in read_model_description(str(either_fmus[name])).modelVariables]
    assert built[: len(snapshot)] == snapshot, (
        "a variable moved or changed: append new ones at the end of the table "
        "(and of the parameter dataclass), then run tests/snapshots/update.py")
    assert [[vr, v.name, v.type, v.causality] for vr, v in enumerate(table)] == built[: len(table)]
    # After the table: a native Model Exchange FMU's continuous states and their derivatives, locals only.
    assert all(causality == "local" and (name.startswith("state.") or name.startswith("der(state."))
               for _, name, _, causality in built[len(table):])


def test_variable_documentation_is_in_step_with_the_table():
    from strut_fmi.registry import variables_markdown

    assert (Path(__file__).resolve().parents[2] / "docs" / "fmu_variables.md").read_text() == variables_markdown()


