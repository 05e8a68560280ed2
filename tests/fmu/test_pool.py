"""The per-process instance pool: a borrowed, reset instance runs exactly as a fresh one."""

import numpy as np
import pandas as pd
import pytest

from cosim.fmu import pool as instance_pool
from cosim.harness.master import simulate
from cosim.inputs.motion import SignalMotion
from cosim.inputs.signals import actuator_step


def _step(fmus, **parameters):
    return simulate(fmus, SignalMotion(actuator_step(0.03)), 0.3, 1e-3, mode="sdof", parameters=parameters)


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
@pytest.mark.parametrize("flavour", ["native", "python"])
def test_a_reset_instance_runs_as_a_fresh_one(flavour, request):
    fmus = request.getfixturevalue("native_fmus" if flavour == "native" else "built_fmus")
    fresh = _step(fmus).frame
    with instance_pool.pooling() as pool:
        other = _step(fmus, p_static=8.0e6, F_coulomb=400.0).frame  # other values, then back to the defaults
        again = _step(fmus).frame
        assert pool.created == 2 and pool.reused == 2  # strut and rig, each made once
    assert not np.allclose(other["F"], fresh["F"])
    pd.testing.assert_frame_equal(again, fresh)
    assert instance_pool.active() is None


@pytest.mark.filterwarnings("ignore::cosim.harness.master.EquilibriumWarning")
def test_a_failed_run_leaves_a_usable_pool(native_fmus):
    fresh = _step(native_fmus).frame
    with instance_pool.pooling():
        failed = _step(native_fmus, x_min=-0.001, stop_max_penetration=0.001)  # driven past the stroke
        assert not failed.ok
        pd.testing.assert_frame_equal(_step(native_fmus).frame, fresh)
