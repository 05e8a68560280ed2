"""The Python flavour's FMUs. Self-contained: the FMU runs in a fresh environment with only fmpy and numpy."""

import json
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hosting import EMIT, host_result
from strut_physics import Strut, StrutParameters

from cosim.fmu.hosting import STRUT

HOST_SCRIPT = textwrap.dedent("""
    import json, math, sys
    sys.path.insert(0, sys.argv[2])
    import strut_physics  # a decoy that has none of the physics: the FMU must not use it
    assert strut_physics.__version__ == "decoy"
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    path = sys.argv[1]
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="HydroPneumaticStrut",
                    instanceName="s")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    forces = []
    for k in range(100):
        t = k * 1e-3
        fmu.setReal([vr["x"], vr["v"]], [0.02 * math.sin(3 * t), 0.06 * math.cos(3 * t)])
        fmu.doStep(t, 1e-3)
        forces.append(fmu.getReal([vr["F"]])[0])
    fmu.terminate()
    fmu.freeInstance()
    # A gas model this host cannot run is refused with a message that says what is missing.
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="HydroPneumaticStrut",
                    instanceName="c")
    fmu.instantiate(loggingOn=True)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setString([vr["gas_model"]], ["coolprop"])
    fmu.exitInitializationMode()
    try:
        fmu.doStep(0.0, 1e-3)
        refused = False
    except Exception:
        refused = True
    fmu.terminate()
    fmu.freeInstance()
    assert sys.modules["strut_physics"].__version__ == "decoy"  # the host is left as it was
    emit({"forces": forces, "coolprop_refused": refused})
""")


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("STRUT_SKIP_VENV_TEST") == "1", reason="STRUT_SKIP_VENV_TEST=1")
def test_fmu_runs_in_a_fresh_environment_with_only_fmpy_and_numpy(built_fmus, tmp_path):
    import fmpy

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                    f"fmpy=={fmpy.__version__}", f"numpy=={np.__version__}"], check=True, timeout=600)
    listed = subprocess.run([str(python), "-m", "pip", "list", "--format=json"], check=True,
                            capture_output=True, text=True).stdout
    installed = {p["name"].lower() for p in json.loads(listed)}
    assert not installed & {"hydropneumatic-strut-fmu", "pythonfmu", "scipy"}
    decoy = tmp_path / "decoy" / "strut_physics"
    decoy.mkdir(parents=True)
    (decoy / "__init__.py").write_text('__version__ = "decoy"\n')
    script = tmp_path / "host.py"
    script.write_text(EMIT + HOST_SCRIPT)
    result = host_result([str(python), str(script), str(built_fmus[STRUT]), str(decoy.parent)], cwd=tmp_path)
    forces = result["forces"]
    assert result["coolprop_refused"]
    assert "gas_model 'coolprop' needs the CoolProp package: pip install coolprop" in result["_stdout"]

    strut = Strut(StrutParameters())
    expected = []
    for k in range(100):
        t = k * 1e-3
        strut.step(t, 1e-3, 0.02 * math.sin(3 * t), 0.06 * math.cos(3 * t), 0, 0)
        expected.append(strut.outputs(strut.x_end, 0.06 * math.cos(3 * t)).F)
    np.testing.assert_allclose(forces, expected, rtol=1e-13)
