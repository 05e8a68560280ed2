"""The command line of the studies: --params on run and validate, calibrate's refusals, Ctrl-C in a sweep."""

import json
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.common import interrupt

ROOT = Path(__file__).parents[2]
CASE = ROOT / "reference_data" / "cases" / "step-30_spring-off_damper-on.csv.gz"


def _sidecar(folder: Path, name: str) -> dict:
    return json.loads((folder / f"{name}.json").read_text())


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_run_params_file_sits_below_param(native_fmus, fmu_root, tmp_path):
    params = tmp_path / "p.toml"
    params.write_text("p_static = 9.0e6\nF_coulomb = 250.0\n")
    base = ["run", "--protocol", "step-30", "--t-end", "0.02", "--no-plot", "--quiet", "--fmu-dir", str(fmu_root),
            "--flavour", "native", "--out", str(tmp_path)]
    assert main([*base, "--params", str(params), "--name", "a"]) == 0
    used = _sidecar(tmp_path, "a")["parameters"]
    assert used["p_static"] == 9.0e6 and used["F_coulomb"] == 250.0
    assert main([*base, "--params", str(params), "--param", "strut.p_static=9.2e6", "--name", "b"]) == 0
    assert _sidecar(tmp_path, "b")["parameters"]["p_static"] == 9.2e6


def test_a_bad_params_file_is_refused_naming_it(tmp_path, capsys):
    params = tmp_path / "p.json"
    params.write_text('{"p_statik": 9e6}')
    assert main(["run", "--protocol", "step-30", "--params", str(params), "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert str(params) in err and "p_statik" in err


def test_validate_takes_a_params_file(native_fmus, fmu_root, tmp_path):
    folder = tmp_path / "cases"
    folder.mkdir()
    for source in CASE.parent.glob("step-30_spring-off_damper-on.*"):
        (folder / source.name).write_bytes(source.read_bytes())
    args = ["validate", str(folder), "--fmu-dir", str(fmu_root), "--flavour", "native", "--quiet"]
    assert main([*args, "--out", str(tmp_path / "v0")]) == 0
    params = tmp_path / "p.json"
    params.write_text('{"F_coulomb": 600.0}')  # three times the friction: the reference tubes fail
    assert main([*args, "--out", str(tmp_path / "v1"), "--params", str(params)]) == 1


@pytest.mark.parametrize("options, says", [
    (["--fit", "p_statik"], "p_statik"),
    (["--fit", "p_static=11e6:8e6"], "empty range"),
    (["--fit", "p_static", "--signals", "F,q9"], "q9"),
])
def test_calibrate_refuses_bad_requests_before_any_run(tmp_path, capsys, options, says):
    code = main(["calibrate", str(CASE), *options, "--out", str(tmp_path / "cal"), "--fmu-dir",
                 str(tmp_path / "no-fmus")])
    assert code == 1
    assert says in capsys.readouterr().err
    assert not (tmp_path / "no-fmus").exists()


def test_calibrate_refuses_an_unreadable_trace_naming_it(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,x,F\n0,0,1\n0.1,oops,2\n")
    assert main(["calibrate", str(bad), "--fit", "p_static", "--out", str(tmp_path / "cal"), "--fmu-dir",
                 str(tmp_path / "no-fmus")]) == 1
    assert str(bad) in capsys.readouterr().err


SPEC = """
[study]
name = "stop"
[run]
protocol = "step-30"
t_end = 0.2
[vary.F_coulomb]
values = [100.0, 150.0, 200.0, 250.0, 300.0]
"""


def test_ctrl_c_keeps_the_finished_cases_and_exits_130(native_fmus, fmu_root, tmp_path, monkeypatch, capsys):
    from cosim.studies import sweep as sweep_module

    spec = tmp_path / "stop.toml"
    spec.write_text(SPEC)
    real = sweep_module.run_tasks

    def press_ctrl_c_after_two(*args, **kwargs):
        for n, item in enumerate(real(*args, **kwargs)):
            yield item
            if n == 1:
                interrupt.FLAG.requested = True  # what SIGINT does while a command runs

    monkeypatch.setattr(sweep_module, "run_tasks", press_ctrl_c_after_two)
    args = ["sweep", str(spec), "--out", str(tmp_path / "out"), "--fmu-dir", str(fmu_root), "--flavour", "native",
            "--quiet", "--no-plot"]
    assert main(args) == interrupt.EXIT_CODE
    assert len(list((tmp_path / "out" / "stop" / "parts").glob("*.parquet"))) == 2
    monkeypatch.setattr(sweep_module, "run_tasks", real)
    capsys.readouterr()
    assert main(args) == 0
    assert "3 run now, 2 from earlier runs" in capsys.readouterr().out
    interrupt.clear()
