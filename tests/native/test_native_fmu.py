"""The native (C) FMUs where they are their own: one table with the Python flavour, the shipped
sources and binaries, the same results as the Python flavour on the same inputs, errors the Python
flavour words alike or has not, FMU state, the log. A behaviour both flavours show alike is tested
once over both, in tests/fmu/ (the `either_fmus` fixture)."""

import math
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from drivers import sine_drive

from cosim.fmu.hosting import QUARTER_CAR, RIG, STRUT, FmuError, FmuInstance, run_sdof
from cosim.inputs.signals import actuator_step

pytestmark = pytest.mark.skipif(shutil.which("cc") is None,
                                reason="no C compiler 'cc': the native FMUs cannot be built")

DISCARD, ERROR = 2, 3
RECORD = ("F", "F_gas", "F_damper", "p1", "p2", "T1", "T2", "V1", "V2", "Q1", "Q2", "p_junction")


# -- compliance ------------------------------------------------------------------------------------
def _description(path: Path):
    from fmpy import read_model_description

    return read_model_description(str(path))


@pytest.mark.parametrize("name", [STRUT, RIG, QUARTER_CAR])
def test_both_flavours_declare_the_same_variables(native_fmus, built_fmus, name):
    """Names, value references, types, units, starts, ranges, causality, variability, initial,
    descriptions, dependencies, initial unknowns, units and the default experiment."""
    def variables(md):
        return [(v.name, v.valueReference, v.type, v.unit, v.start, v.min, v.max, v.causality, v.variability,
                 v.initial, v.description) for v in md.modelVariables]

    def structure(md):
        used = {v.unit for v in md.modelVariables if v.unit and not v.name.startswith(("state.", "der("))}
        return ([(u.variable.name, sorted(d.name for d in u.dependencies if not d.name.startswith("state.")))
                 for u in md.outputs],  # not the Model Exchange states, knowns the native outputs depend on
                [u.variable.name for u in md.initialUnknowns  # not the native strut's Model Exchange states
                 if not u.variable.name.startswith(("state.", "der("))],
                [(u.name, u.baseUnit.kg, u.baseUnit.m, u.baseUnit.s, u.baseUnit.K) for u in md.unitDefinitions
                 if u.name in used])  # not the units only the Model Exchange states and rates use

    native, python = _description(native_fmus[name]), _description(built_fmus[name])
    # the native strut's continuous states and derivatives (Model Exchange) follow the table's variables
    assert variables(native)[:len(python.modelVariables)] == variables(python)
    assert structure(native) == structure(python)
    experiment = lambda md: (md.defaultExperiment.startTime, md.defaultExperiment.stopTime,  # noqa: E731
                             md.defaultExperiment.stepSize)
    assert experiment(native) == experiment(python)
    assert (native.description, native.version, native.author) == (python.description, python.version, python.author)


@pytest.mark.parametrize("name", [STRUT, RIG, QUARTER_CAR])
def test_native_sources_are_listed_and_shipped(native_fmus, name):
    md = _description(native_fmus[name])
    files = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    with zipfile.ZipFile(native_fmus[name]) as zf:
        shipped = {n[len("sources/"):] for n in zf.namelist() if n.startswith("sources/")}
        assert f"binaries/linux64/{name}.so" in zf.namelist()
    assert f"{name}_variables.c" in files and "fmu_instance.c" in files
    assert set(files) <= shipped and "BUILD.txt" in shipped
    assert {f for f in shipped if f.endswith(".c")} == set(files)


def _compile_table(tmp_path: Path, variables, spec) -> subprocess.CompletedProcess:
    from cosim.fmu.native_build import FMI_DIR, PHYSICS_DIR, fmi_include_dir
    from cosim.fmu.native_codegen import variables_c

    source = tmp_path / "table.c"
    source.write_text(variables_c(spec.model_identifier, "{guid}", variables, spec.header, spec.values_type))
    return subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", f"-I{PHYSICS_DIR}",
                           f"-I{FMI_DIR}", f"-I{fmi_include_dir()}", str(source)], capture_output=True, text=True)


def test_a_variable_the_c_side_lacks_or_types_otherwise_fails_the_build(tmp_path):
    from dataclasses import replace

    from cosim.fmu.native_build import NATIVE_FMUS
    from strut_fmi.table import Variable

    spec = NATIVE_FMUS[0]
    assert _compile_table(tmp_path, spec.variables, spec).returncode == 0
    extra = spec.variables + (Variable("p_precharge", "Real", "parameter", "not in the C struct", "Pa", 1.0),)
    lacking = _compile_table(tmp_path, extra, spec)
    assert lacking.returncode != 0 and "p_precharge" in lacking.stderr
    retyped = tuple(replace(v, type="Integer", unit="", start=1) if v.name == "p_static" else v
                    for v in spec.variables)
    wrong_type = _compile_table(tmp_path, retyped, spec)
    assert wrong_type.returncode != 0 and "p_static" in wrong_type.stderr


def test_binaries_export_only_fmi2_and_need_only_libc_and_libm(native_fmus, tmp_path):
    from cosim.fmu.native_build import FMI2_FUNCTIONS, PLATFORMS, check_binary

    for name, fmu in native_fmus.items():
        with zipfile.ZipFile(fmu) as zf:
            zf.extract(f"binaries/linux64/{name}.so", tmp_path)
        report = check_binary(PLATFORMS["linux64"], tmp_path / "binaries" / "linux64" / f"{name}.so", name)
        assert report.exported == sorted(FMI2_FUNCTIONS) and len(report.exported) == 44
        assert set(report.needed) <= {"libc.so.6", "libm.so.6"}
        # docs/native.md promises glibc 2.29 (exp and pow carry that version); nothing newer may creep in.
        assert report.glibc is not None and tuple(map(int, report.glibc.split("."))) <= (2, 29)


# -- the same results as the Python flavour ------------------------------------------------------------
def _max_difference(a, b, names):
    return {name: float(np.max(np.abs(a[name] - b[name]))) for name in names}


def test_the_sdof_30_mm_step_agrees_with_the_python_flavour(native_fmus, built_fmus):
    road = actuator_step(0.03)
    native = run_sdof(native_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1, record=RECORD)
    python = run_sdof(built_fmus, road, 3.0, 1e-3, spring_cmd=0, damper_cmd=1, record=RECORD)
    F_max = np.max(np.abs(python["F"]))
    assert np.max(np.abs(native["F"] - python["F"])) <= 1e-9 * F_max
    for name in ("z_body", "a_body", "x") + RECORD:
        assert np.max(np.abs(native[name] - python[name])) <= 1e-9 * np.max(np.abs(python[name])), name
    assert native["z_body"].max() > 0.03


def test_valve_switching_agrees_with_the_python_flavour(native_fmus, built_fmus):
    road = actuator_step(0.03)
    spring = lambda t: 1 if 0.4 <= t < 1.2 or t >= 1.7 else 0  # noqa: E731
    damper = lambda t: int(t * 4) % 2  # noqa: E731 - toggles every 0.25 s
    record = RECORD + ("m_added",)
    native = run_sdof(native_fmus, road, 2.5, 1e-3, spring_cmd=spring, damper_cmd=damper, record=record)
    python = run_sdof(built_fmus, road, 2.5, 1e-3, spring_cmd=spring, damper_cmd=damper, record=record)
    assert np.max(np.abs(native["F"] - python["F"])) <= 1e-9 * np.max(np.abs(python["F"]))
    assert np.array_equal(native["m_added"], python["m_added"])  # the spring valve switched at the same steps
    assert len(np.unique(native["m_added"])) == 2
    with FmuInstance(native_fmus[STRUT]) as n, FmuInstance(built_fmus[STRUT]) as p:
        n.initialize(0.0)
        p.initialize(0.0)
        switching = dict(spring=lambda k: (k // 150) % 2, damper=lambda k: (k // 90) % 2)
        names = ("F", "p1", "p2", "Q2", "F_damper")
        a = sine_drive(n, 800, names=names, **switching)
        b = sine_drive(p, 800, names=names, **switching)
        assert np.max(np.abs(a[:, 0] - b[:, 0])) <= 1e-9 * np.max(np.abs(b[:, 0]))
        np.testing.assert_array_equal(a[:, -1], b[:, -1])
        assert n.get("damper_state") == p.get("damper_state")


@pytest.mark.parametrize("parameters", [
    {"gas_model": "ideal"}, {"gas_model": "bwr_seed_cv"}, {"gas_model": "polytropic"},
    {"gas_model": "anelastic", "anelastic_k1": 2e6, "anelastic_c": 5e4},
    {"p_static": 7.5e6, "F_coulomb": 0.0, "damper_fitted": False}, {"spring_cmd_start": 1, "damper_cmd_start": 1},
])
def test_other_gas_models_and_parameters_agree_with_the_python_flavour(native_fmus, built_fmus, parameters):
    names = ("F", "p1", "T1", "V1")
    rows = []
    for paths in (native_fmus, built_fmus):
        with FmuInstance(paths[STRUT]) as fmu:
            fmu.initialize(0.0, **parameters)
            rows.append(sine_drive(fmu, 300, names=names, amplitude=0.03, f=2.0))
    scale = np.max(np.abs(rows[1]), axis=0)
    assert np.all(np.abs(rows[0] - rows[1]) <= 1e-9 * scale)


@pytest.mark.parametrize("parameters", [{"m": 2000.0}, {"m": 2000.0, "F_static": 3186.0 * 9.81},
                                        {"m": 2000.0, "F_static": 25000.0}, {"F_bearing": 150.0},
                                        {"z_body_start": 0.01, "v_body_start": -0.1}, {"tau_actuator": 0.02}])
def test_the_rig_agrees_with_the_python_flavour_including_its_input_hold(native_fmus, built_fmus, parameters):
    runs = []
    for paths in (native_fmus, built_fmus):
        with FmuInstance(paths[RIG]) as rig:
            rig.initialize(0.5, **parameters)
            rows = [[rig.get(name) for name in ("z_body", "a_body", "x", "v", "F_strut")]]
            for k in range(200):
                t = 0.5 + k * 1e-3
                rig.set(F_strut=26000.0 + 3000.0 * math.sin(7.0 * t), z_road=0.01 * math.sin(5.0 * t),
                        v_road=0.05 * math.cos(5.0 * t))
                rig.do_step(t, 1e-3)
                rows.append([rig.get(name) for name in ("z_body", "a_body", "x", "v", "F_strut")])  # held inputs
            runs.append(np.array(rows))
    np.testing.assert_allclose(runs[0], runs[1], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("parameters", [{}, {"m_wheel": 200.0, "F_static": 30000.0}, {"max_step": 4e-4}])
def test_the_quarter_car_agrees_with_the_python_flavour_through_lift_off(native_fmus, built_fmus, parameters):
    """A bump that throws the wheel off the road: tyre force 0 while it flies, both flavours bit-equal."""
    names = ("z_body", "a_body", "z_wheel", "v_wheel", "x", "v", "F_tyre", "F_strut")
    runs = []
    for paths in (native_fmus, built_fmus):
        with FmuInstance(paths[QUARTER_CAR]) as car:
            car.initialize(0.0, **parameters)
            rows = [[car.get(name) for name in names]]
            for k in range(400):
                t = k * 1e-3
                bump = 0.08 * math.sin(math.pi * t / 0.05) if t < 0.05 else 0.0
                rate = 0.08 * math.pi / 0.05 * math.cos(math.pi * t / 0.05) if t < 0.05 else 0.0
                x = car.get("x")
                car.set(F_strut=31255.0 - 3.0e5 * x - 5.0e3 * car.get("v"), z_road=bump, v_road=rate)
                car.do_step(t, 1e-3)
                rows.append([car.get(name) for name in names])  # held inputs
            runs.append(np.array(rows))
    assert np.min(runs[0][:, 6]) == 0.0 and np.max(runs[0][:, 6]) > 5e4  # it lifted off, never pulled
    np.testing.assert_array_equal(runs[0], runs[1])


def test_before_initialisation_the_outputs_follow_the_parameters(native_fmus, built_fmus):
    values = []
    for paths in (native_fmus, built_fmus):
        with FmuInstance(paths[STRUT]) as fmu:
            first = fmu.get("F")
            fmu.set(p_static=8.0e6)
            values.append((first, fmu.get("F"), fmu.get("p1")))
    assert values[0] == values[1] and values[0][0] != values[0][1]


def test_a_damper_table_in_the_fmu_resources_is_found_by_its_name(native_fmus, tmp_path):
    from fmpy import extract

    # A table by its path: both flavours, tests/fmu/test_behaviour.py.
    unzipped = Path(extract(str(native_fmus[STRUT]), unzipdir=str(tmp_path / "unzipped")))
    (unzipped / "resources" / "my_damper.csv").write_text("v,D_on,D_off\n-1.0,-8000,-3000\n0.0,0,0\n1.0,6000,2000\n")
    with FmuInstance(native_fmus[STRUT], unzip_dir=unzipped) as fmu:
        fmu.initialize(0.0, damper_table="my_damper.csv", damper_cmd_start=1)
        fmu.set(v=0.5)
        assert fmu.get("F_damper") == pytest.approx(-3000.0)
        assert fmu.get("damper_table") == "my_damper.csv"


# -- errors --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name, parameters, inputs", [
    (STRUT, {}, {"x": -0.2, "v": 0.0}), (STRUT, {}, {"x": float("nan")}), (STRUT, {}, {"spring_cmd": 2}),
    (STRUT, {"spring_cmd_start": 1, "V_floor_fraction": 0.6}, {"x": -0.05}),
    (STRUT, {"p_static": -1.0}, None), (STRUT, {"tau_thermal": float("inf")}, None),
    (RIG, {}, {"v_road": float("nan")}), (RIG, {"v_bearing": -1.0}, None),
    (RIG, {}, {"F_strut": 2.0e5}), (RIG, {"F_actuator_max": -1.0}, None),
    (QUARTER_CAR, {}, {"z_road": float("nan")}), (QUARTER_CAR, {"k_tyre": 0.0}, None),
])
def test_both_flavours_word_their_errors_alike(native_fmus, built_fmus, name, parameters, inputs):
    """A refused step (fmi2Discard in both) or initialisation (fmi2Error in the native flavour,
    a logged error in the Python one): the same message, word for word."""
    messages = []
    for paths in (native_fmus, built_fmus):
        with FmuInstance(paths[name]) as fmu:
            try:
                fmu.initialize(0.0, **parameters)
                fmu.set(**inputs)
                fmu.do_step(0.02, 1e-3)
            except FmuError:
                pass
            messages.append(fmu.messages[-1])
    assert "failed" in messages[0]
    assert messages[0] == messages[1]


def test_calls_in_the_wrong_state_or_on_the_wrong_variable_are_errors(native_fmus):
    with FmuInstance(native_fmus[STRUT]) as fmu:
        with pytest.raises(FmuError, match="not allowed in instantiated") as failure:
            fmu.do_step(0.0, 1e-3)
        assert failure.value.status == ERROR
        fmu.initialize(0.0)
        for call, match in ((lambda: fmu.set(p_static=8e6), "parameter p_static is fixed after initialisation"),
                            (lambda: fmu.set(F=1.0), "F is an output and cannot be set"),
                            (lambda: fmu.fmu.getReal([fmu.vr("spring_state")]), "is a Integer, not a Real"),
                            (lambda: fmu.fmu.getReal([999]), "value reference 999 is not a variable")):
            with pytest.raises(Exception):  # noqa: B017 - FmuError or fmpy's FMICallException
                call()
            assert match in fmu.messages[-1], (match, fmu.messages[-1:])
        fmu.do_step(0.0, 1e-3)  # the instance is unharmed
        assert math.isfinite(fmu.get("F"))


# -- the status functions, the binaries, the log, a forged state -------------------------------------
def test_the_status_functions_answer(native_fmus):
    import ctypes

    from fmpy.fmi2 import fmi2Real

    with FmuInstance(native_fmus[STRUT]) as fmu:
        fmu.initialize(0.0)
        fmu.do_step(0.0, 1e-3)
        fmu.do_step(1e-3, 2e-3)  # a variable communication step
        value = fmi2Real()
        status = fmu.fmu.dll.fmi2GetRealStatus(fmu.fmu.component, 2, ctypes.byref(value))  # fmi2LastSuccessfulTime
        assert status == 0 and value.value == pytest.approx(3e-3)


def test_the_export_check_catches_an_extra_symbol(tmp_path):
    from cosim.fmu.model_description import BuildError
    from cosim.fmu.native_build import PLATFORMS, check_binary

    source = tmp_path / "leaky.c"
    source.write_text("int helper_left_public(void) { return 1; }\n")
    library = tmp_path / "leaky.so"
    subprocess.run(["cc", "-shared", "-fPIC", str(source), "-o", str(library)], check=True)
    with pytest.raises(BuildError, match=r"missing \['fmi2CancelStep'.*extra \['helper_left_public'\]"):
        check_binary(PLATFORMS["linux64"], library, "Leaky")


def test_fmpy_compile_rebuilds_the_fmu_from_its_sources(native_fmus, tmp_path):
    """sources/ and <SourceFiles> are enough for a tool to build the binary again (FMPy: CMake)."""
    if shutil.which("cmake") is None:
        pytest.skip("fmpy compile needs cmake")
    from fmpy import simulate_fmu

    rebuilt = tmp_path / f"{RIG}.fmu"
    rebuilt.write_bytes(native_fmus[RIG].read_bytes())
    with zipfile.ZipFile(rebuilt) as zf:
        original = zf.read(f"binaries/linux64/{RIG}.so")
    subprocess.run([sys.executable, "-m", "fmpy.cli", "compile", str(rebuilt)], check=True,
                   capture_output=True, text=True, timeout=300)
    with zipfile.ZipFile(rebuilt) as zf:
        assert zf.read(f"binaries/linux64/{RIG}.so") != original
    runs = [simulate_fmu(str(path), stop_time=0.5, output_interval=1e-3, start_values={"F_strut": 32000.0},
                         output=["z_body", "a_body"]) for path in (rebuilt, native_fmus[RIG])]
    np.testing.assert_array_equal(runs[0]["z_body"], runs[1]["z_body"])
    assert runs[0]["z_body"][-1] > 0.0


def test_log_categories_choose_what_reaches_the_logger(native_fmus):
    with FmuInstance(native_fmus[STRUT]) as fmu:
        fmu.initialize(0.0)
        fmu.fmu.setDebugLogging(True, ["logStatusError"])
        fmu.set(x=float("nan"))
        fmu.get("F")  # a warning: not chosen
        with pytest.raises(FmuError):
            fmu.do_step(0.0, 1e-3)  # a discard: not chosen either
        assert fmu.messages == []
        with pytest.raises(Exception):  # noqa: B017 - fmpy's FMICallException
            fmu.fmu.setDebugLogging(True, ["logEverything"])
        assert "unknown log category logEverything" in fmu.messages[-1]
        fmu.fmu.setDebugLogging(True, [])
        with pytest.raises(FmuError, match="input x = nan"):
            fmu.do_step(0.0, 1e-3)


def _fnv1a(data: bytes) -> int:
    value = 1469598103934665603
    for byte in data:
        value = ((value ^ byte) * 1099511628211) % 2**64
    return value


def test_a_forged_state_with_a_good_checksum_is_still_refused_whole(native_fmus):
    """A serialised state whose model part is garbage but whose checksum was recomputed: the
    physics refuses it at fmi2SetFMUstate, and the instance keeps its own state."""
    import struct

    with FmuInstance(native_fmus[STRUT]) as reference:
        reference.initialize(0.0)
        expected = sine_drive(reference, 60)
    with FmuInstance(native_fmus[STRUT]) as fmu:
        fmu.initialize(0.0)
        before = sine_drive(fmu, 30)
        data = bytearray(fmu.serialize_state(fmu.get_state()))
        guid_length = struct.unpack_from("<I", data, 8)[0]
        values_size, count, model_size = struct.unpack_from("<QQQ", data, 12 + guid_length)
        model_at = 12 + guid_length + 24 + 24 + values_size + 2 * count
        data[model_at:model_at + 64] = b"\xff" * 64  # the physics' magic, version and size, and more
        data[-8:] = struct.pack("<Q", _fnv1a(bytes(data[:-8])))
        forged = fmu.deserialize_state(bytes(data))
        with pytest.raises(FmuError, match="keeps the state it had"):
            fmu.set_state(forged)
        after = sine_drive(fmu, 30, k0=30)
        np.testing.assert_array_equal(np.vstack([before, after]), expected)


def test_a_c_warning_fails_the_build(tmp_path):
    """The build compiles with -Wall -Wextra -Werror (native_build.CFLAGS): a warning stops it, in CI too."""
    from cosim.fmu.model_description import BuildError
    from cosim.fmu.native_build import PLATFORMS, compile_binary

    sources = tmp_path / "sources"
    sources.mkdir()
    (sources / "warns.c").write_text("int warns(int unused_argument) { return 1; }\n")
    with pytest.raises(BuildError, match=r"-Werror=unused-parameter"):
        compile_binary(sources, tmp_path, PLATFORMS["linux64"], tmp_path / "warns.so", "Warns")
    (sources / "warns.c").write_text("int warns(int argument) { return argument; }\n")
    compile_binary(sources, tmp_path, PLATFORMS["linux64"], tmp_path / "warns.so", "Warns")
    assert (tmp_path / "warns.so").is_file()
