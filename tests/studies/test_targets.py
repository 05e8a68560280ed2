"""strut-cosim calibrate --targets: known parameters recovered from reported numbers that a run
with them produced, and target files with an unknown metric, protocol or parameter refused at
their line."""

import json

import pytest

from cosim.common.executors import ExecutorSpec
from cosim.fmu.hosting import ensure_built
from cosim.studies import targets as T

# The gas volumes set the step's natural frequencies: accumulator 1 alone with the spring stiff,
# both with it soft; so two frequencies fix both volumes. Defaults 0.35 l and 0.60 l.
TRUE = {"V1_static": 0.42e-3, "V2_static": 0.50e-3}

HEAD = """
[fit]
V1_static = { low = 0.2e-3, high = 0.8e-3 }
V2_static = [0.2e-3, 1.2e-3]

[case.soft]
protocol = "step-43"
spring = "off"
damper = "off"

[case.stiff]
protocol = "step-43"
spring = "on"
"""


def target_file(folder, fn_soft, fn_stiff):
    text = HEAD + f"""
[target.fn_soft]
case = "soft"
metric = "f_n"
value = {fn_soft!r}
tolerance = 0.01

[target.fn_stiff]
case = "stiff"
metric = "f_n"
value = {fn_stiff!r}
tolerance = 0.01
"""
    path = folder / "targets.toml"
    path.write_text(text)
    return path


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_targets_from_a_known_run_give_its_parameters_back(native_fmus, fmu_root, tmp_path):
    fmus = {k: str(p.resolve()) for k, p in ensure_built(fmu_root, "native").items()}  # the session's build
    probe = T.load_targets(target_file(tmp_path, 1.0, 1.5))
    made = T.model_values(probe, [[TRUE]], fmus, ExecutorSpec("local", 2))[0]
    path = target_file(tmp_path, made["fn_soft"], made["fn_stiff"])
    result = T.calibrate_targets(path, tmp_path / "cal", executor=ExecutorSpec("local", 2), fmu_dir=fmu_root)
    for name, true in TRUE.items():
        assert result.identifiable[name], result.reason[name]
        assert result.fitted[name] == pytest.approx(true, rel=0.05)
        assert result.standard_error[name] < 0.05 * true
    assert result.start == {"V1_static": 0.35e-3, "V2_static": 0.60e-3}
    report = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    after = {t["name"]: t["model_after"] for t in report["targets"]}
    assert after["fn_soft"] == pytest.approx(made["fn_soft"], abs=0.01)
    assert abs(report["targets"][0]["model_before"] - made["fn_soft"]) > 0.02  # the defaults were off
    params = json.loads((tmp_path / "cal" / "calibrated_parameters.json").read_text())
    assert set(params) == set(TRUE)


def test_more_parameters_than_targets_are_reported_as_unseparable():
    result = T.Calibration([T.Fit("a"), T.Fit("b"), T.Fit("c")], ["t1", "t2"], {"a": 1.0, "b": 1.0, "c": 2.0})
    result.estimate = {"a": 1.0, "b": 1.0, "c": 2.0}
    J = T.np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 2.0]])  # a and b move the targets together
    T.uncertainty(result, J, T.np.ones(3))
    assert result.identifiable["c"] and result.standard_error["c"] == pytest.approx(0.5)
    assert [result.identifiable[n] for n in "ab"].count(False) >= 1
    assert any("cannot separate" in result.reason[n] for n in "ab")


def _cases_and_results():
    tf = T.TargetFile("x.toml", {"law": T.Case("law", "belgian-20", "ride-height", "off", {}, 8),
                                 "hard": T.Case("hard", "belgian-25", "off", "on", {}, 8),
                                 "karnopp": T.Case("karnopp", "belgian-25", "off", "karnopp", {}, 8)},
                      [T.Target("rise", "law", "ride_height_rise", 0.025, tolerance=0.005),
                       T.Target("gain", "karnopp", "rms_a_body", 0.56, tolerance=0.05, over="hard")], [])
    results = {}
    for seed in range(8):
        results[("law", seed)] = {"mean_x_end": 0.01 * seed + 0.02}
        results[("law (passive reference)", seed)] = {"mean_x_end": 0.01 * seed}
        results[("hard", seed)] = {"rms_a_body": 1.0 + seed}
        results[("karnopp", seed)] = {"rms_a_body": 0.5 * (1.0 + seed)}
    return tf, results


def test_belgian_targets_are_medians_road_by_road():
    tf, results = _cases_and_results()
    assert [c.name for c in T.needed_cases(tf)] == ["law", "law (passive reference)", "karnopp", "hard"]
    assert T.target_value(tf, tf.targets[0], results) == pytest.approx(0.02)  # the rise on the same road
    assert T.target_value(tf, tf.targets[1], results) == pytest.approx(0.5)   # paired, though the RMS vary 8-fold
    results[("hard", 3)]["rms_a_body"] = float("nan")  # a lost road is no median
    assert T.np.isnan(T.target_value(tf, tf.targets[1], results))


GOOD_TARGET = """
[target.fn_soft]
case = "soft"
metric = "f_n"
value = 1.0
tolerance = 0.05
"""


@pytest.mark.parametrize("change, line, words", [
    (("metric = \"f_n\"", "metric = \"f_natural\""), 17, "metric = 'f_natural' is not one of"),
    (("protocol = \"step-43\"\nspring = \"on\"", "protocol = \"step-99\"\nspring = \"on\""), 12,
     "protocol = 'step-99' is not one of"),
    (("V2_static = [", "V3_static = ["), 4, "'V3_static' is not a Real parameter"),
    (("damper = \"off\"", "damper = \"off\"\nparameters = { tau_thermals = 2.0 }"), 10,
     "'tau_thermals' is not a parameter of either FMU"),
    (("metric = \"f_n\"", "metric = \"ride_height_rise\""), 17, "needs Belgian paving"),
    (("tolerance = 0.05", "weight = 1.0\ntolerance = 0.05"), 19, "not both or neither"),
])
def test_a_bad_target_file_is_refused_naming_its_line(tmp_path, change, line, words):
    path = tmp_path / "bad.toml"
    path.write_text((HEAD + GOOD_TARGET).replace(*change))
    with pytest.raises(T.TargetFileError) as caught:
        T.load_targets(path)
    message = str(caught.value)
    assert message.startswith(f"{path}:{line}: "), message
    assert words in message


def test_a_good_target_file_reads():
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "reference_data" / "seed_targets.toml"
    tf = T.load_targets(path)
    assert {t.metric for t in tf.targets} >= {"rms_a_body", "f_n"}
    assert all(c.realisations >= 8 for c in tf.cases.values() if c.belgian)


def test_the_seed_targets_carry_the_seeds_numbers():
    """Each target of reference_data/seed_targets.toml is named by the seed result it answers, and
    its value is that result's number in the target's unit (a percentage as a ratio, mm as m)."""
    import csv
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "reference_data"
    seed = {row["id"]: row for row in csv.DictReader((root / "seed_results.csv").open())}
    tf = T.load_targets(root / "seed_targets.toml")
    for target in tf.targets:
        ids = [i for i in seed if target.name.startswith(i)]
        assert ids, f"{target.name} names no seed result"
        row = seed[max(ids, key=len)]
        if not row["value"]:
            continue  # a finding, not a number: the target is the report's criterion for it
        number = float(row["value"])
        expected = {"%": 1.0 - number / 100.0, "mm": number / 1000.0}.get(row["unit"], number)
        assert target.value == pytest.approx(expected), target.name
