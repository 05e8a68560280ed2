"""CI (``.ci/run``) checks what the README promises: its test step is the README's test command,
word for word; it lints the whole tree; it turns skips for missing dependencies into failures;
and nothing in pytest's configuration deselects a test from the plain ``python -m pytest``."""

import re
import tomllib
from pathlib import Path

from dependencies import SWITCH

ROOT = Path(__file__).resolve().parents[1]
CI = (ROOT / ".ci" / "run").read_text()


def _steps() -> list[str]:
    return [line.strip() for line in CI.splitlines() if line.strip() and not line.lstrip().startswith("#")]


def test_the_test_step_is_the_readmes_test_command():
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"Run the tests:\s*```sh\n(.*?)\n```", readme, re.S).group(1)
    command = block.split(" && ", 2)[2]  # after the venv and its activation, which .ci/run does itself
    assert command == 'pip install ".[test]" && python -m pytest -n auto'
    assert command in _steps()


def test_ci_lints_the_whole_tree_and_requires_the_test_dependencies():
    steps = _steps()
    assert f"export {SWITCH}=1" in steps
    assert any(step.endswith("ruff check .") for step in steps)
    assert steps.index(f"export {SWITCH}=1") < next(i for i, s in enumerate(steps) if "python -m pytest" in s)
    assert "set -euo pipefail" in steps


def test_pytest_deselects_nothing_by_default():
    """A marked test (sanitize, slow) runs in the plain command; no -m, -k or --ignore hides any."""
    options = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    assert not re.search(r"(^|\s)(-m|-k|--ignore|--deselect)\b", options.get("addopts", ""))
    assert {m.split(":")[0] for m in options["markers"]} >= {"sanitize", "slow"}
