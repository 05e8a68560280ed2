"""Study specs: refused before any run, naming the file and the key; cases reproducible and resumable."""

from pathlib import Path

import pandas as pd
import pytest

from cosim.cli import main
from cosim.studies.spec import SpecError, load_study

GOOD = """
[study]
name = "ok"
seed = 5
design = "lhs"
samples = 4
realisations = 2

[run]
protocol = "belgian"
t_end = 0.3

[[configurations]]
damper = "on"

[vary.speed_kmh]
low = 15.0
high = 30.0

[vary.p_static]
low = 9.0e6
high = 9.8e6
"""


def _write(tmp_path, text, name="spec.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("change, key", [
    (("[vary.p_static]", "[vary.p_statik]"), "vary.p_statik"),
    (("low = 9.0e6", "low = 9.9e6"), "vary.p_static"),  # an empty range
    (('protocol = "belgian"', 'protocol = "cobbles"'), "run.protocol"),
    (('protocol = "belgian"', 'traces = ["missing.csv"]'), "run.traces"),
    (('damper = "on"', 'damper = "skyhook"'), "configurations[0].damper"),
    (("samples = 4", "samples = 4\nreplicates = 3"), "study: unknown key"),
])
def test_bad_specs_are_refused_naming_the_key_and_the_file(tmp_path, change, key):
    path = _write(tmp_path, GOOD.replace(*change))
    with pytest.raises(SpecError) as caught:
        load_study(path)
    assert key in str(caught.value) and str(path) in str(caught.value)


def test_an_empty_values_list_and_an_unreadable_trace_are_refused(tmp_path):
    path = _write(tmp_path, GOOD.replace("low = 15.0\nhigh = 30.0", "values = []"))
    with pytest.raises(SpecError, match=r"vary\.speed_kmh\.values"):
        load_study(path)
    (tmp_path / "bad.csv").write_text("time,x\n0,0\n0.1,zero\n")
    path = _write(tmp_path, GOOD.replace('protocol = "belgian"', 'traces = ["bad.csv"]').replace(
        "[vary.speed_kmh]\nlow = 15.0\nhigh = 30.0\n", ""))
    with pytest.raises(SpecError, match=r"run\.traces: 'bad\.csv' cannot be read"):
        load_study(path)


def test_the_command_line_refuses_a_bad_spec_before_any_run(tmp_path, capsys):
    path = _write(tmp_path, GOOD.replace("[vary.p_static]", "[vary.p_statik]"))
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--fmu-dir", str(tmp_path / "no-fmus")]) == 1
    assert "vary.p_statik" in capsys.readouterr().err
    assert not (tmp_path / "no-fmus").exists()  # nothing was built, nothing ran


def test_cases_are_reproducible_from_the_spec_seed(tmp_path):
    study = load_study(_write(tmp_path, GOOD))
    cases, again = study.cases(), load_study(_write(tmp_path, GOOD, "copy.toml")).cases()
    assert [c.key for c in cases] == [c.key for c in again] and len(cases) == 8
    assert {c.road_seed for c in cases if c.realisation == 0} == {cases[0].road_seed}  # the same road at every point
    assert len({c.road_seed for c in cases}) == 2
    speeds = sorted(c.values["speed_kmh"] for c in cases if c.realisation == 0)
    assert 15.0 <= speeds[0] < 18.75 <= speeds[1] < 22.5 <= speeds[2] < 26.25 <= speeds[3] < 30.0  # one per stratum
    other = load_study(_write(tmp_path, GOOD.replace("seed = 5", "seed = 6"), "other.toml")).cases()
    assert cases[0].values != other[0].values


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_a_rerun_skips_finished_cases_and_redoes_missing_ones(native_fmus, fmu_root, tmp_path, capsys):
    path = _write(tmp_path, GOOD)
    args = ["sweep", str(path), "--out", str(tmp_path / "out"), "--fmu-dir", str(fmu_root), "--flavour", "native",
            "--quiet"]
    assert main(args) == 0
    folder = tmp_path / "out" / "ok"
    first = pd.read_parquet(folder / "results.parquet")
    assert len(first) == 8 and (first["status"] == "ok").all()
    assert {"speed_kmh", "p_static", "road_seed", "rms_a_body", "flavour", "sha256_HydroPneumaticStrut",
            "version"} <= set(first.columns)
    assert (folder / "sensitivity.csv").exists() and (folder / "rms_a_body_vs_speed_kmh.png").exists()
    parts = sorted((folder / "parts").glob("*.parquet"))
    parts[2].unlink()  # as if a worker had died before writing it
    capsys.readouterr()
    assert main([*args, "--jobs", "2"]) == 0
    assert "1 run now, 7 from earlier runs" in capsys.readouterr().out
    pd.testing.assert_frame_equal(pd.read_parquet(folder / "results.parquet").drop(columns=["wall_s",
                                  "speed_sim_s_per_s"]), first.drop(columns=["wall_s", "speed_sim_s_per_s"]))


@pytest.mark.parametrize("spec", sorted((Path(__file__).parents[2] / "studies").glob("*.toml")), ids=lambda p: p.stem)
def test_the_example_studies_load(spec):
    study = load_study(spec)
    assert study.cases() and study.metrics
