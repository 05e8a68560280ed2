"""The StrutController FMU, both flavours: the same decisions as the harness's laws on the same
input sequences (bit for bit), the combined strategy's mode, errors through FMI status and log."""

import math

import pytest
from controller_sequences import H, corner_sequences, harness_decisions

from cosim.fmu.hosting import FmuError, FmuInstance
from strut_physics.controller import CORNERS


@pytest.fixture(scope="module", params=["native", "python"])
def controller_fmu(request):
    """The session's controller FMU of each flavour (tests/conftest.py builds every FMU of the registry)."""
    return request.getfixturevalue("native_fmus" if request.param == "native" else "built_fmus")["StrutController"]


def drive(path, seq, n, **parameters):
    """Set the inputs at t_k, step, read the commands decided at t_k."""
    rows = []
    with FmuInstance(path, "unit") as fmu:
        fmu.initialize(0.0, **parameters)
        names = [f"{v}_cmd_{c}" for c in CORNERS for v in ("spring", "damper")] + ["mode"]
        for k in range(n):
            fmu.set(**{name: float(values[k]) for name, values in seq.items()})
            fmu.do_step(k * H, H)
            rows.append({name: fmu.get(name) for name in names})
    return rows


@pytest.mark.parametrize("damper, spring", [("karnopp", "karnopp"), ("hoelscher-huang", None),
                                            ("rakheja-sankar", "acceleration")])
def test_the_fmu_decides_as_the_harness_laws_bit_for_bit(controller_fmu, damper, spring):
    n = 1500
    seq = corner_sequences(n, seed=11)
    expected = harness_decisions(seq, n, damper, spring, dwell=0.02)
    got = drive(controller_fmu, seq, n, law=damper, spring_law=spring or "passive", dwell=0.02)
    for c in CORNERS:
        assert [row[f"damper_cmd_{c}"] for row in got] == [d for _, d in expected[c]]
        if spring is not None:
            assert [row[f"spring_cmd_{c}"] for row in got] == [s for s, _ in expected[c]]


def test_the_combined_strategy_goes_to_handling_on_lateral_acceleration(controller_fmu):
    n = 1200
    seq = corner_sequences(n, seed=5)
    seq["a_y"] = [3.0 if 300 <= k < 400 else 0.0 for k in range(n)]
    got = drive(controller_fmu, seq, n, law="combined", hold=0.5)
    mode = [row["mode"] for row in got]
    assert mode.index(1) == 300 and len(mode) - mode[::-1].index(1) == 899  # hold 0.5 s after step 399
    assert all(got[k][f"{v}_cmd_{c}"] == 1 for k in range(300, 899) for c in CORNERS for v in ("spring", "damper"))
    assert {got[k]["spring_cmd_fl"] for k in range(300)} == {0}


def test_a_bad_law_and_a_non_finite_input_are_refused_by_name(controller_fmu):
    with FmuInstance(controller_fmu, "bad") as fmu, pytest.raises(FmuError, match="law = 'skyhook' is not one of"):
        fmu.initialize(0.0, law="skyhook")
    with FmuInstance(controller_fmu, "nan") as fmu:
        fmu.initialize(0.0)
        fmu.do_step(0.0, H)
        fmu.set(a_body_rr=math.nan)
        with pytest.raises(FmuError, match="input a_body_rr = nan is not finite"):
            fmu.do_step(H, H)
        assert fmu.get("mode") == 0  # the outputs of the last good step stay readable


def test_value_references_follow_the_committed_snapshot(controller_fmu):
    import json
    from pathlib import Path

    from fmpy import read_model_description

    snapshot = json.loads((Path(__file__).resolve().parents[1] / "snapshots" / "StrutController_variables.json")
                          .read_text())
    built = [[v.valueReference, v.name, v.type, v.causality]
             for v in read_model_description(str(controller_fmu)).modelVariables]
    assert built[: len(snapshot)] == snapshot
    units = {v.name: v.unit for v in read_model_description(str(controller_fmu)).modelVariables}
    assert (units["a_body_fl"], units["steer"], units["f_body"]) == ("m/s2", "rad", "Hz")


def test_a_saved_state_restores_the_decisions(controller_fmu):
    """The switch times start at -inf and the integrators carry on: a state taken mid-run, serialised and
    restored, gives the same commands as the run it was taken from."""
    n = 600
    seq = corner_sequences(n, seed=2)
    names = [f"damper_cmd_{c}" for c in CORNERS]
    with FmuInstance(controller_fmu, "state") as fmu:
        fmu.initialize(0.0, law="hoelscher-huang", dwell=0.01)

        def run(k0, k1):
            rows = []
            for k in range(k0, k1):
                fmu.set(**{name: float(values[k]) for name, values in seq.items()})
                fmu.do_step(k * H, H)
                rows.append([fmu.get(name) for name in names])
            return rows

        run(0, 200)
        saved = fmu.deserialize_state(fmu.serialize_state(fmu.get_state()))
        first = run(200, n)
        fmu.set_state(saved)
        assert run(200, n) == first
        assert any(row != first[0] for row in first)
