"""The native FMUs in other hosts: a C host without Python, libcosim, and the reliability of many
instances and processes (instantiate/free cycles, the seeded fuzz, 200 hosting processes)."""

import concurrent.futures
import os
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim.fmu.hosting import RIG, STRUT, run_sdof
from cosim.inputs.signals import actuator_step, sine

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from c_host_runner import compile_host, run_host  # noqa: E402
from hosting import EMIT, FUZZ_SCRIPT, host_result  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("cc") is None,
                                reason="no C compiler 'cc': the native FMUs cannot be built")

CHILDREN = 200


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    return compile_host(tmp_path_factory.mktemp("c_host"))


@pytest.fixture(scope="module")
def unzipped(native_fmus, tmp_path_factory):
    """The native FMUs extracted once: {model: (folder, guid)}."""
    from fmpy import read_model_description

    root = tmp_path_factory.mktemp("unzipped")
    out = {}
    for name, path in native_fmus.items():
        with zipfile.ZipFile(path) as zf:
            zf.extractall(root / name)
        out[name] = (str(root / name), read_model_description(str(path)).guid)
    return out


# -- a host without Python ---------------------------------------------------------------------------
@pytest.mark.parametrize("road, spring, damper", [(actuator_step(0.03), 0, 1), (sine(0.02, 1.5, 15), 1, 0)],
                         ids=["30mm-step", "sine-1.5Hz"])
def test_a_c_host_without_python_gets_what_fmpy_gets(native_fmus, c_host, tmp_path, road, spring, damper):
    """The C host (dlopen, function pointers, no Python in its process) runs the strut on the rig
    for 10 s; fmpy runs the same loop on the same FMUs."""
    result, host = run_host(c_host, native_fmus, road, 10.0, 1e-3, spring, damper, tmp_path)
    assert result["steps"] == 10000
    ldd = subprocess.run(["ldd", str(c_host)], capture_output=True, text=True).stdout
    assert "python" not in ldd.lower()
    fmpy_run = run_sdof(native_fmus, road, 10.0, 1e-3, spring_cmd=spring, damper_cmd=damper)
    F_max = np.max(np.abs(fmpy_run["F"]))
    assert np.max(np.abs(host["F"] - fmpy_run["F"])) <= 1e-9 * F_max
    for name in ("z_body", "a_body", "x", "v"):
        np.testing.assert_allclose(host[name], fmpy_run[name], rtol=0, atol=1e-9 * np.max(np.abs(fmpy_run[name])))
    assert np.ptp(host["z_body"]) > 0.02


# -- libcosim -----------------------------------------------------------------------------------------
def test_libcosim_runs_the_native_fmus_as_it_runs_the_python_ones(native_fmus, built_fmus):
    pytest.importorskip("libcosimpy")
    from cosim.fmu.libcosim import run_sdof_libcosim

    road = actuator_step(0.03)
    fmpy_run = run_sdof(native_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1)
    native = run_sdof_libcosim(native_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1)
    peak = np.max(np.abs(fmpy_run["z_body"]))
    assert peak > 0.03
    assert np.max(np.abs(native["z_body"] - fmpy_run["z_body"])) < 0.01 * peak
    python = run_sdof_libcosim(built_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1)
    # The same master on the two flavours: the same Jacobi exchange, so equal to round-off.
    assert np.max(np.abs(native["z_body"] - python["z_body"])) <= 1e-9 * peak
    assert np.nanmax(np.abs(native["F"] - python["F"])) <= 1e-9 * np.nanmax(np.abs(python["F"]))


# -- reliability --------------------------------------------------------------------------------------
RSS_SCRIPT = textwrap.dedent("""
    import sys
    from fmpy.fmi2 import FMU2Slave
    folder, guid, model, cycles = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])

    def rss_kb():
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))

    fmu = FMU2Slave(guid=guid, unzipDirectory=folder, modelIdentifier=model, instanceName="cycle")

    def cycle():
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        for k in range(3):
            fmu.doStep(k * 1e-3, 1e-3)
        state = fmu.getFMUstate()
        fmu.setFMUstate(state)
        fmu.freeFMUstate(state)
        value = fmu.getReal([4])[0]
        fmu.terminate()
        fmu.fmi2FreeInstance(fmu.component)
        return value

    for _ in range(50):  # warm-up: allocator pools, fmpy's objects
        cycle()
    before = rss_kb()
    values = {cycle() for _ in range(cycles)}
    after = rss_kb()
    emit({"growth_kb": after - before, "rss_kb": after, "distinct": len(values)})
""")


@pytest.mark.parametrize("name", [STRUT, RIG])
def test_a_thousand_instantiate_free_cycles_keep_the_memory_flat(unzipped, tmp_path, name):
    script = tmp_path / "rss.py"
    script.write_text(EMIT + RSS_SCRIPT)
    folder, guid = unzipped[name]
    result = host_result([sys.executable, str(script), folder, guid, name, "1000"], timeout=120)
    print(f"{name}: RSS growth over 1000 instantiate/free cycles: {result['growth_kb']} kB")
    assert result["growth_kb"] < 1024
    assert result["distinct"] == 1  # every cycle the same result


@pytest.mark.parametrize("name, seed", [(STRUT, 1), (STRUT, 2), (RIG, 3)])
def test_random_call_sequences_never_crash_the_host_nor_output_nan(native_fmus, tmp_path, name, seed):

    script = tmp_path / "fuzz.py"
    script.write_text(EMIT + FUZZ_SCRIPT)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(TESTS.parent), str(TESTS.parent / "fmu_src")])}
    result = host_result([sys.executable, str(script), str(native_fmus[name]), str(seed)], timeout=300, env=env)
    assert "non_finite" not in result, result["non_finite"]
    assert result["refused"] > 50


CHILD_SCRIPT = textwrap.dedent("""
    import math, sys
    from fmpy.fmi2 import FMU2Slave
    strut_dir, strut_guid, rig_dir, rig_guid = sys.argv[1:5]
    strut = FMU2Slave(guid=strut_guid, unzipDirectory=strut_dir, modelIdentifier="HydroPneumaticStrut",
                      instanceName="strut")
    rig = FMU2Slave(guid=rig_guid, unzipDirectory=rig_dir, modelIdentifier="SprungMassRig", instanceName="rig")
    for fmu in (strut, rig):
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
    h = 1e-3
    for k in range(300):
        t = k * h
        rig.setReal([1, 2], [0.01 * math.sin(10 * t), 0.1 * math.cos(10 * t)])
        strut.setReal([0, 1], rig.getReal([6, 7]))
        rig.setReal([0], strut.getReal([4]))
        strut.doStep(t, h)
        rig.doStep(t, h)
    z = rig.getReal([3])[0]
    for fmu in (strut, rig):
        fmu.terminate()
        fmu.freeInstance()
    print("RESULT", z, flush=True)
""")


@pytest.mark.slow
def test_two_hundred_processes_hosting_the_native_fmus_all_exit_normally(unzipped, tmp_path):
    script = tmp_path / "child.py"
    script.write_text(CHILD_SCRIPT)
    (strut_dir, strut_guid), (rig_dir, rig_guid) = unzipped[STRUT], unzipped[RIG]
    command = [sys.executable, str(script), strut_dir, strut_guid, rig_dir, rig_guid]

    def child(_):
        run = subprocess.run(command, capture_output=True, text=True, timeout=120)
        printed = [line for line in run.stdout.splitlines() if line.startswith("RESULT ")]
        return run.returncode, printed[-1] if printed else None, run.stderr[-300:]

    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(child, range(CHILDREN)))
    aborted = [(code, err) for code, _, err in runs if code != 0]
    print(f"{CHILDREN} hosting processes: {len(aborted)} exited abnormally")
    assert aborted == []
    assert all(result is not None for _, result, _ in runs)
    assert len({result for _, result, _ in runs}) == 1  # the same result in every process


# -- choosing a flavour --------------------------------------------------------------------------------
def test_the_layout_and_the_flavour_choice(tmp_path, monkeypatch, capsys):
    from cosim.fmu import hosting

    assert hosting.FLAVOURS == ("native", "python")
    assert hosting.fmu_paths(tmp_path, "python")[STRUT] == tmp_path / "python" / f"{STRUT}.fmu"
    assert hosting.fmu_paths(tmp_path)[RIG] == tmp_path / "native" / f"{RIG}.fmu"
    with pytest.raises(ValueError, match="flavour 'java'"):
        hosting.fmu_paths(tmp_path, "java")
    assert hosting.resolve_flavour(None) == "native" and hosting.resolve_flavour("python") == "python"
    with pytest.raises(ValueError, match="--flavour 'c'"):
        hosting.resolve_flavour("c")
    monkeypatch.setattr(hosting, "c_compiler", lambda: None)
    capsys.readouterr()
    assert hosting.resolve_flavour("native") == "python"
    assert "no C compiler found" in capsys.readouterr().err
    for path in hosting.fmu_paths(tmp_path, "python").values():  # the fallback finds them built
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"")
    assert hosting.ensure_built(tmp_path) == hosting.fmu_paths(tmp_path, "python")
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "python flavour" in err


@pytest.mark.slow
def test_strut_cosim_build_builds_the_native_flavour_with_its_checks(tmp_path, capsys):
    """--flavour native --fmi 2: that flavour and version only (the default builds all three sets,
    tests/cli/test_cli.py)."""
    from cosim import cli
    from cosim.fmu.native_build import NATIVE_FMUS

    assert cli.main(["build", "--flavour", "native", "--fmi", "2", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert (tmp_path / "native" / f"{STRUT}.fmu").exists() and (tmp_path / "native" / f"{RIG}.fmu").exists()
    assert not (tmp_path / "python").exists() and not (tmp_path / "native-fmi3").exists()
    assert (tmp_path / "native" / "QuarterCar.fmu").exists()
    exports = "linux64: exports the 44 fmi2 functions and nothing else; needs libm.so.6, libc.so.6"
    assert out.count(exports) == len(NATIVE_FMUS)
    assert cli.main(["build", "--flavour", "native", "--platforms", "vax", "--out", str(tmp_path)]) == 1
