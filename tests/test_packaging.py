"""An installed package is whole: a wheel built from the clone, installed in a fresh virtual
environment, runs ``strut-cosim demo`` and ``strut-cosim validate`` (the reference cases it ships)
from an empty folder. And every package folder of the clone is one the wheel lists."""

import os
import subprocess
import sys
import sysconfig
import time
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_package_folder_is_listed_for_the_wheel():
    """pyproject.toml lists the packages (the reference data is mapped, not found): a new
    subpackage must be added there, or an installed copy lacks it."""
    folders = {"cosim": ROOT / "cosim", **{name: ROOT / path for name, path in PYPROJECT["package-dir"].items()}}
    found = set()
    for top, folder in folders.items():
        found |= {".".join((top, *init.parent.relative_to(folder).parts)) for init in folder.rglob("__init__.py")}
    assert found - set(PYPROJECT["packages"]) == set()
    # the others are data packages (no __init__.py): each an existing folder whose files package-data names
    data_only = set(PYPROJECT["packages"]) - found
    assert data_only == {"strut_native.fmi", "strut_native.physics", "strut_reference_data",
                         "strut_reference_data.cases"}
    assert data_only <= set(PYPROJECT["package-data"])


def _run(command, cwd, timeout=1200, **kwargs):
    run = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=timeout, **kwargs)
    assert run.returncode == 0, f"{command} exited {run.returncode}:\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}"
    return run


def _fresh_venv(folder: Path) -> Path:
    """A venv that sees this environment's installed packages (the wheel's dependencies, no
    network needed) behind its own: a .pth naming this environment's site-packages."""
    _run([sys.executable, "-m", "venv", str(folder)], cwd=folder.parent)
    python = folder / "bin" / "python"
    own = _run([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"], cwd=folder).stdout
    (Path(own.strip()) / "parent_environment.pth").write_text(
        "\n".join(sorted({sysconfig.get_path("purelib"), sysconfig.get_path("platlib")})) + "\n")
    return python


@pytest.mark.slow
def test_a_wheel_in_a_fresh_venv_runs_demo_and_validates_the_packaged_cases_from_an_empty_folder(tmp_path):
    started = time.perf_counter()
    wheels = tmp_path / "wheels"
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(wheels), str(ROOT)], cwd=tmp_path)
    wheel = next(wheels.glob("hydropneumatic_strut_fmu-*.whl"))
    python = _fresh_venv(tmp_path / "venv")
    # --no-deps: the dependencies are this environment's; --force-reinstall: its own copy of this
    # package (an editable one in a developer's venv) is outside the new venv and stays untouched.
    _run([str(python), "-m", "pip", "install", "--quiet", "--no-index", "--find-links", str(wheels), "--no-deps",
          "--force-reinstall", str(wheel)], cwd=tmp_path)
    _run([str(python), "-m", "pip", "check"], cwd=tmp_path)  # the wheel's dependencies are all met
    empty = tmp_path / "empty"
    empty.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    where = _run([str(python), "-c", "import cosim, strut_reference_data; print(cosim.__file__)"], cwd=empty, env=env)
    assert Path(where.stdout.strip()).is_relative_to(tmp_path / "venv")  # the wheel's copy, not the clone's
    strut_cosim = str(tmp_path / "venv" / "bin" / "strut-cosim")
    demo = _run([strut_cosim, "demo"], cwd=empty, env=env)
    assert (empty / "out" / "report.md").is_file(), demo.stdout[-2000:]
    validated = _run([strut_cosim, "validate", "--jobs", "2", "--quiet"], cwd=empty, env=env)
    cases = len(list((ROOT / "reference_data" / "cases").glob("*.json")))
    assert f"{cases} cases: {cases} pass, 0 fail" in validated.stdout, validated.stdout[-2000:]
    assert "strut_reference_data" in (empty / "out" / "validate" / "validation.md").read_text()
    print(f"wheel, venv, demo and validate: {time.perf_counter() - started:.0f} s")
