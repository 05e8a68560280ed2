"""The registry of FMUs (strut_fmi/registry.py): pure data that the builds, the hosting, the
couplings and the slave scripts read, importable without pythonfmu."""

import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from fmpy import read_model_description
from strut_fmi import registry, table

ROOT = Path(__file__).resolve().parents[2]
SLAVES = ROOT / "fmu_src" / "strut_fmi" / "slaves"
NATIVE_FMI = ROOT / "fmu_src" / "strut_native" / "fmi"

# A finder that refuses pythonfmu, so that an import of it anywhere below fails loudly.
BLOCKED = textwrap.dedent("""
    import importlib.abc, sys

    class Refuse(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] == "pythonfmu":
                raise ImportError(f"blocked: {name}")
            return None

    sys.meta_path.insert(0, Refuse())
    import strut_fmi.registry, strut_fmi.table, strut_fmi.units
    assert "pythonfmu" not in sys.modules, sorted(m for m in sys.modules if m.startswith("pythonfmu"))
    print(len(strut_fmi.registry.FMUS), len(strut_fmi.table.STRUT_VARIABLES))
    try:
        import strut_fmi.runtime  # the pythonfmu slave base: the one module that needs it
    except ImportError as exc:
        print(exc)
""")


def test_registry_and_tables_import_without_pythonfmu():
    run = subprocess.run([sys.executable, "-c", BLOCKED], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    counts, blocked = run.stdout.splitlines()
    count, strut_rows = counts.split()
    assert int(count) == len(registry.FMUS) and int(strut_rows) == len(table.STRUT_VARIABLES)
    assert blocked == "blocked: pythonfmu"  # the finder works: the check above could have failed


@pytest.mark.parametrize("spec", registry.FMUS, ids=lambda s: s.model_identifier)
def test_each_spec_names_files_that_exist_and_a_slave_that_reads_it(spec):
    source = (SLAVES / spec.slave_script).read_text()
    assert f"class {spec.model_identifier}(Fmi2Slave):" in source  # what pythonfmu's loader looks for
    name = next(key for key, value in vars(registry).items() if value is spec)
    assert re.search(rf"^    spec = _fmi\.registry\.{name}\b", source, re.M)
    assert 'description = "' not in source  # the registry's, not a copy
    assert (NATIVE_FMI / spec.binding).exists() and (NATIVE_FMI / spec.header).exists()
    assert spec.values_type in (NATIVE_FMI / spec.header).read_text()
    assert spec.version == __import__("strut_physics").__version__


def test_model_identifiers_are_unique_and_found_by_name():
    names = [s.model_identifier for s in registry.FMUS]
    assert len(set(names)) == len(names)
    assert all(registry.spec(name).model_identifier == name for name in names)
    with pytest.raises(KeyError, match="the FMUs are HydroPneumaticStrut"):
        registry.spec("Strut")


def test_both_flavours_declare_what_the_registry_says(either_fmus):
    for spec in registry.FMUS:
        md = read_model_description(str(either_fmus[spec.model_identifier]))
        assert (md.coSimulation.modelIdentifier, md.description, md.author, md.license, md.version) == (
            spec.model_identifier, spec.description, spec.author, spec.license, spec.version)
        experiment = spec.default_experiment
        assert (float(md.defaultExperiment.startTime), float(md.defaultExperiment.stopTime),
                float(md.defaultExperiment.stepSize)) == (experiment.start_time, experiment.stop_time,
                                                          experiment.step_size)
        assert [v.name for v in md.modelVariables] == [v.name for v in spec.variables]
