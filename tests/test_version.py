"""One version, written once (strut_physics.__version__): the package metadata, cosim, the FMUs'
specs and the CHANGELOG's top section agree with it."""

import re
import tomllib
from importlib import metadata
from pathlib import Path

import strut_physics
from strut_fmi import registry

import cosim

ROOT = Path(__file__).resolve().parents[1]


def test_pyproject_takes_its_version_from_strut_physics():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "strut_physics.__version__"}


def test_everything_reads_the_one_version():
    version = strut_physics.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", version)
    assert cosim.__version__ == version  # the report and the programme's sidecars print this
    assert {spec.version for spec in registry.FMUS} == {version}  # the FMUs' modelDescription version
    # The installed metadata (the results sidecars' "hydropneumatic-strut-fmu" entry) is built from it:
    # a difference means an install older than the source (pip install -e . again).
    assert metadata.version("hydropneumatic-strut-fmu") == version


def test_the_changelog_opens_with_this_version():
    headings = re.findall(r"^## (.+)$", (ROOT / "CHANGELOG.md").read_text(), re.M)
    assert headings[0].split()[0] == strut_physics.__version__
    assert sum("unreleased" in h.lower() for h in headings) <= 1
