"""The Python flavour's FMUs. A second master: libcosim against fmpy."""


import numpy as np
import pytest

from cosim.fmu.hosting import run_sdof
from cosim.inputs.signals import actuator_step


def test_fmpy_and_libcosim_agree_on_the_30_mm_step(built_fmus):
    pytest.importorskip("libcosimpy")
    from cosim.fmu.libcosim import run_sdof_libcosim

    road = actuator_step(0.03)
    fmpy_run = run_sdof(built_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1)
    cosim_run = run_sdof_libcosim(built_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1)
    peak = np.max(np.abs(fmpy_run["z_body"]))
    assert peak > 0.03
    assert np.max(np.abs(cosim_run["z_body"] - fmpy_run["z_body"])) < 0.01 * peak
    # libcosim exchanges values after the step (Jacobi), fmpy before (Gauss-Seidel): close, not equal.
    assert not np.array_equal(cosim_run["z_body"], fmpy_run["z_body"])


