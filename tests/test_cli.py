"""The command line as a user runs it."""

import math
import subprocess
import sys
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.signals import actuator_step


def test_demo_writes_results_and_reproduces_the_seeds_qualitative_step_results(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    for name in ("step_response.csv", "step_summary.md", "step_response.png"):
        assert (tmp_path / name).stat().st_size > 400
    printed = capsys.readouterr().out
    assert "spring on, damper on" in printed
    from cosim.step_demo import run_step_programme

    rows = {s.configuration: s for s in run_step_programme(tmp_path / "again", plot=False)}
    # damper off is underdamped, damper on settles within about one cycle
    assert rows["spring off, damper off"].extrema_after_step >= 2
    assert rows["spring on, damper off"].extrema_after_step > rows["spring on, damper on"].extrema_after_step
    assert rows["spring off, damper on"].extrema_after_step <= 2
    assert rows["spring on, damper on"].extrema_after_step <= 2
    # the stiff spring rings faster than the soft one
    assert rows["spring on, damper off"].damped_frequency_Hz > 1.4 * rows["spring off, damper off"].damped_frequency_Hz


def test_console_script_help_lists_only_working_subcommands():
    result = subprocess.run([sys.executable, "-m", "cosim.cli", "--help"], capture_output=True, text=True)
    assert result.returncode == 0
    assert "demo" in result.stdout and "build" in result.stdout


def test_build_subcommand_and_build_script_write_both_fmus(tmp_path, capsys):
    assert main(["build", "--out", str(tmp_path / "cli")]) == 0
    assert "fmpy validate, fmutool -check: no problems" in capsys.readouterr().out
    script = subprocess.run([sys.executable, "build_fmu.py", "--out", str(tmp_path / "script")],
                            capture_output=True, text=True, cwd=Path(__file__).parents[1])
    assert script.returncode == 0, script.stderr
    for folder in ("cli", "script"):
        for name in ("HydroPneumaticStrut", "SprungMassRig"):
            assert (tmp_path / folder / f"{name}.fmu").stat().st_size > 100_000


def test_unknown_subcommand_fails():
    with pytest.raises(SystemExit) as exc:
        main(["frobnicate"])
    assert exc.value.code == 2


def test_actuator_step_overshoots_and_settles():
    road = actuator_step(0.03, t0=0.1, f_n=6.0, zeta=0.5)
    assert road(0.05) == (0.0, 0.0, 0.0)
    peak = max(road(0.1 + k * 1e-3)[0] for k in range(500))
    assert peak == pytest.approx(0.03 * (1 + math.exp(-math.pi * 0.5 / math.sqrt(0.75))), rel=1e-4)
    assert road(3.0)[0] == pytest.approx(0.03, rel=1e-9)
    # velocity is the derivative of displacement
    t, h = 0.2, 1e-6
    assert road(t)[1] == pytest.approx((road(t + h)[0] - road(t - h)[0]) / (2 * h), rel=1e-6)
    assert road(t)[2] == pytest.approx((road(t + h)[1] - road(t - h)[1]) / (2 * h), rel=1e-5)
    with pytest.raises(ValueError, match="zeta"):
        actuator_step(zeta=1.5)
