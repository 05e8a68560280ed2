"""Under STRUT_REQUIRE_TEST_DEPS=1 (CI, tests/dependencies.py) a test whose dependency is missing
fails; without it, it is skipped. Seen from outside: pytest in a child process, the dependency
hidden from it (its ``sys.modules`` entry set to None, so importing it raises ImportError)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from dependencies import SWITCH

TESTS = Path(__file__).resolve().parent

# pytest in a child that cannot import `hidden`, on a test file of the suite that needs it.
CHILD = "import sys; sys.modules[sys.argv[1]] = None; import pytest; sys.exit(pytest.main(sys.argv[2:]))"


def _pytest_without(hidden: str, test_file: Path, switch: str) -> subprocess.CompletedProcess:
    env = {**os.environ, SWITCH: switch}
    # -n 0: in the child's own process, where the hidden module is hidden (an xdist worker would not inherit it)
    return subprocess.run([sys.executable, "-c", CHILD, hidden, str(test_file), "-q", "-p", "no:cacheprovider",
                           "-rfEs", "-n", "0"], capture_output=True, text=True, env=env, cwd=TESTS.parent, timeout=300)


@pytest.mark.parametrize("hidden, test_file", [("CoolProp", "physics/test_gas.py"),
                                               ("distributed", "studies/test_cluster.py")])
def test_a_missing_test_dependency_fails_the_run_under_the_switch_and_is_skipped_without(hidden, test_file):
    required = _pytest_without(hidden, TESTS / test_file, "1")
    assert required.returncode == 2, required.stdout[-2000:]  # pytest: errors during collection
    assert f"could not import '{hidden}" in required.stdout and SWITCH in required.stdout
    relaxed = _pytest_without(hidden, TESTS / test_file, "0")
    assert relaxed.returncode == 5, relaxed.stdout[-2000:]  # all skipped: no test ran
    assert "SKIPPED" in relaxed.stdout and f"could not import '{hidden}" in relaxed.stdout


def test_a_skip_for_a_missing_program_fails_under_the_switch(tmp_path):
    (tmp_path / "conftest.py").write_text((TESTS / "conftest.py").read_text())
    (tmp_path / "test_needs_a_program.py").write_text(
        "from dependencies import skip_missing\n\n\ndef test_it():\n    skip_missing('fmutool')\n")
    env = {**os.environ, SWITCH: "1", "PYTHONPATH": os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tmp_path)],
                         capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert run.returncode == 1 and "1 failed" in run.stdout, run.stdout[-2000:]
    assert "missing test dependency: fmutool" in run.stdout
