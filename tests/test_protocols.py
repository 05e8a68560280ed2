"""Every named protocol builds and runs through the FMUs in its mode."""

import numpy as np
import pytest

from cosim.harness.master import simulate
from cosim.inputs.protocols import PROTOCOLS, protocol


@pytest.mark.parametrize("name", list(PROTOCOLS))
def test_protocol_runs_its_first_second(built_fmus, name):
    case = protocol(name)
    assert case.name == name and case.mode in ("sdof", "rig") and case.t_end > 1.0
    result = simulate(built_fmus, case.motion, 1.0, 1e-3, mode=case.mode, commands=case.commands,
                      parameters=case.parameters)
    assert result.ok, result.failure
    assert np.isfinite(result.frame.drop(columns=["time"]).to_numpy()).all()


@pytest.mark.parametrize("name, length", [("step-30", 6.1), ("belgian-25", 14.4), ("belgian-20", 18.0),
                                          ("sweep", 78.0), ("workspace-0.1", 84.0), ("workspace-0.001", 480.0)])
def test_protocol_lengths_follow_the_seed(name, length):
    assert protocol(name).t_end == pytest.approx(length, rel=1e-6)


def test_workspace_protocol_closes_the_spring_valve_while_moving():
    case = protocol("workspace-0.01")
    spring = case.commands["spring_cmd"]
    assert spring.initial == 1 and len(spring.times) == 2 * 16 - 1  # 16 ramps, each closed, 16 rests open


def test_unknown_protocol_is_named():
    with pytest.raises(ValueError, match="protocol 'step-99' is not one of"):
        protocol("step-99")


def test_rig_mode_protocols_use_the_characterisation_rig():
    for name in ("sine-0.01", "workspace-0.01"):
        assert protocol(name).parameters == {"p_static": 6.33e6, "V1_static": 0.33e-3, "V2_static": 0.70e-3,
                                             "damper_fitted": False}
    assert protocol("step-30").parameters == {}


def test_belgian_rad_protocols_read_the_coefficient_per_rad_per_m():
    # The same road with every line sqrt(2 pi) lower: C per rad/m is 2 pi less power per cycle/m.
    times = np.arange(0.0, 14.0, 0.01)
    for speed, length in ((25, 14.4), (20, 18.0)):
        cycles, rad = protocol(f"belgian-{speed}"), protocol(f"belgian-{speed}-rad")
        assert rad.name == f"belgian-{speed}-rad" and rad.mode == "sdof" and "rad/m" in rad.motion.description
        assert rad.t_end == pytest.approx(length, rel=1e-6)
        z_c, _ = cycles.motion.on_grid(times)
        z_r, _ = rad.motion.on_grid(times)
        np.testing.assert_allclose(np.array(z_r) * np.sqrt(2.0 * np.pi), z_c, rtol=0.0, atol=1e-12)
