"""The FMUs (the Python flavour; both flavours where a test takes `either_fmus`).
Errors: refused by name through FMI status and log, never a crash or
a NaN output; the seeded fuzz."""

import math
import sys
import textwrap

import numpy as np
import pytest
from drivers import sine_drive
from hosting import EMIT, FUZZ_SCRIPT, host_result

from cosim.fmu.hosting import RIG, STRUT, FmuError, FmuInstance

DISCARD, ERROR = 2, 3  # fmi2Discard, fmi2Error


def test_a_nan_input_is_refused_by_name_and_loses_nothing(either_fmus):
    with FmuInstance(either_fmus[STRUT]) as reference:
        reference.initialize(0.0)
        expected = sine_drive(reference, 100)
    with FmuInstance(either_fmus[STRUT]) as fmu:
        fmu.initialize(0.0)
        before = sine_drive(fmu, 50)
        F_before = fmu.get("F")
        fmu.set(x=float("nan"))
        assert fmu.get("F") == F_before  # never NaN: the last valid output is held
        with pytest.raises(FmuError, match=r"input x = nan is not finite") as failure:
            fmu.do_step(0.05, 1e-3)
        assert failure.value.status == DISCARD
        assert any("outputs held at their last valid values" in m for m in fmu.messages)
        after = sine_drive(fmu, 50, k0=50)  # the master retries with a good input
        np.testing.assert_array_equal(np.vstack([before, after]), expected)


def test_a_non_finite_rig_input_is_refused_by_the_step(either_fmus):
    with FmuInstance(either_fmus[RIG]) as rig:
        rig.initialize(0.0)
        rig.set(z_road=float("inf"))
        with pytest.raises(FmuError, match=r"input z_road = inf m is not finite") as failure:
            rig.do_step(0.0, 1e-3)
        assert failure.value.status == DISCARD and math.isfinite(rig.get("x"))


def test_driving_the_strut_past_its_stroke_is_refused_by_name(either_fmus):
    with FmuInstance(either_fmus[STRUT]) as fmu:
        fmu.initialize(0.0)
        sine_drive(fmu, 20)
        fmu.set(x=-0.2, v=0.0)
        with pytest.raises(FmuError, match=r"x = -0.2 m .*past the stroke") as failure:
            fmu.do_step(0.02, 1e-3)
        assert failure.value.status == DISCARD
        assert all(math.isfinite(fmu.get(name)) for name in ("F", "p1", "p2", "T1", "V1", "Q1"))


def test_a_failed_step_states_its_times_as_a_person_writes_them(either_fmus):
    """A master's grid carries round-off (0.3 - 0.2 = 0.09999999999999998): the message says 0.1."""
    with FmuInstance(either_fmus[STRUT]) as fmu:
        fmu.initialize(0.0)
        fmu.set(x=-0.2, v=0.0)
        with pytest.raises(FmuError):
            fmu.do_step(0.1 + 0.2, 0.3 - 0.2)
        assert any("doStep from t = 0.3 s over h = 0.1 s failed, state kept at t = 0.3 s" in m for m in fmu.messages)


def test_bottoming_is_refused_with_the_accumulator_named(either_fmus):
    with FmuInstance(either_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, spring_cmd_start=1, V_floor_fraction=0.6)
        F_static = fmu.get("F")
        fmu.set(x=-0.05)
        with pytest.raises(FmuError, match="accumulator 1") as failure:
            fmu.do_step(0.0, 1e-3)
        assert failure.value.status == DISCARD
        assert fmu.get("F") == F_static


@pytest.mark.parametrize("fmu_name, parameters, message", [
    (STRUT, {"p_static": -1.0}, r"p_static = -1.0 Pa outside its range"),
    (STRUT, {"gas_model": "helium"}, r"gas_model = 'helium' must be one of"),
    (STRUT, {"damper_table": "/no/such/%s%n.csv"}, r"/no/such/%s%n.csv"),
    (STRUT, {"x_min": 0.2}, r"x_min = 0.2 m outside its range"),
    (RIG, {"m": 0.0}, r"m = 0.0 must be finite and > 0"),
    (RIG, {"z_body_start": float("nan")}, r"z_body_start = nan is not finite"),
])
def test_an_invalid_parameter_is_reported_at_initialisation_and_refuses_steps(either_fmus, either_flavour, fmu_name,
                                                                               parameters, message):
    """The native flavour fails exitInitializationMode with fmi2Error and refuses steps with it; the
    Python one (pythonfmu cannot return fmi2Error there) logs the error and discards every step."""
    refusal = ERROR if either_flavour == "native" else DISCARD
    with FmuInstance(either_fmus[fmu_name]) as fmu:
        with pytest.raises(FmuError, match=message) as failure:
            fmu.initialize(0.0, **parameters)
        assert failure.value.call == "exitInitializationMode"
        with pytest.raises(FmuError, match="refused: initialisation failed") as refused:
            fmu.do_step(0.0, 1e-3)
        assert refused.value.status == refusal
        assert any(message.split(" ")[0] in m for m in fmu.messages)


def test_the_native_flavour_refuses_the_coolprop_gas_model_by_name(native_fmus):
    with FmuInstance(native_fmus[STRUT]) as fmu:
        with pytest.raises(FmuError, match=r"gas_model coolprop needs the Python flavour") as failure:
            fmu.initialize(0.0, gas_model="coolprop")
        assert failure.value.status == ERROR


def test_the_actuator_force_limit_discards_the_step_naming_force_and_limit(either_fmus):
    with FmuInstance(either_fmus[RIG]) as rig:
        rig.initialize(0.0)
        rig.set(F_strut=1.5e5)
        rig.do_step(0.0, 1e-3)
        z = rig.get("z_body")
        rig.set(F_strut=1.7e5)
        with pytest.raises(FmuError) as refused:
            rig.do_step(1e-3, 1e-3)
        assert refused.value.status == DISCARD
        assert "|F_strut| = 170000.0 N exceeds the actuator's limit F_actuator_max = 160000.0 N" in rig.messages[-1]
        assert rig.get("z_body") == z


def test_a_percent_sign_in_a_message_cannot_upset_a_formatting_logger(built_fmus, tmp_path):
    """FMI log messages are printf formats: a file name with %s in it must arrive as text."""
    with FmuInstance(built_fmus[STRUT]) as fmu:
        with pytest.raises(FmuError, match=r"/no/such/%s%n%d.csv"):
            fmu.initialize(0.0, damper_table="/no/such/%s%n%d.csv")
    script = tmp_path / "formatting_host.py"
    script.write_text(EMIT + textwrap.dedent(f"""
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        path = {str(built_fmus[STRUT])!r}
        md = read_model_description(path)
        vr = {{v.name: v.valueReference for v in md.modelVariables}}
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="HydroPneumaticStrut",
                        instanceName="p")
        fmu.instantiate(loggingOn=True)  # fmpy's own logger, which formats the message
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setString([vr["damper_table"]], ["/no/such/%s%n%d.csv"])
        fmu.exitInitializationMode()
        fmu.terminate()
        fmu.freeInstance()
        emit({{"done": True}})
    """))
    result = host_result([sys.executable, str(script)], timeout=120)
    assert "/no/such/%s%n%d.csv" in result["_stdout"]




@pytest.mark.parametrize("name, seed", [(STRUT, 1), (STRUT, 2), (RIG, 3)])
def test_random_call_sequences_never_crash_the_host_nor_output_nan(built_fmus, tmp_path, name, seed):
    """Random sets (NaN, inf, huge, out of range), steps (bad sizes), state restores and resets,
    in a child process so that a crash shows as a failure: every output read stays finite."""
    script = tmp_path / "fuzz.py"
    script.write_text(EMIT + FUZZ_SCRIPT)
    result = host_result([sys.executable, str(script), str(built_fmus[name]), str(seed)], timeout=600)
    assert "non_finite" not in result, result["non_finite"]
    assert result["refused"] > 50  # the bad calls were refused, not ignored


