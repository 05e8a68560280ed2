"""The harness's system master (``cosim.harness.system.run_system``) against the same Jacobi scheme
written plainly: every input set and every output read by name through fmpy, one variable a call,
every input at every step. The master batches its calls, gathers its inputs by index and sets an
Integer input only when it changes; none of that may change a bit of the results."""

import numpy as np
import pytest
from systems import session_system

from cosim.fmu.hosting import FmuError, FmuInstance
from cosim.fmu.ssp import SspError, read_ssp
from cosim.harness.system import Drive, protocol_drive, run_system
from strut_fmi import registry

SYSTEMS = ["rig"] + (["vehicle"] if "Vehicle4x4" in {s.model_identifier for s in registry.FMUS} else [])
KINDS = ("Real", "Integer")


def _outputs(loaded, name: str) -> list[str]:
    return [v for kind in KINDS for v, var in loaded.variables[name].items()
            if var.causality == "output" and var.type == kind]


def _start(loaded, drive, fmus: dict) -> None:
    for name, fmu in fmus.items():
        values = dict(loaded.system.component(name).parameters)
        values.update({k.split(".", 1)[1]: v for k, v in drive.parameters.items() if k.split(".", 1)[0] == name})
        values.update({v: drive.value(v, 0.0) for v in loaded.driven_inputs()[name] if drive.value(v, 0.0) is not None})
        fmu.initialize(0.0, **values)


def plain_run(ssp, drive, t_end: float, folder) -> dict[str, np.ndarray]:
    """Jacobi on ``t_k = k h``: the outputs at t_k recorded, then every input set from them (and from
    the drive at t_k), then every FMU steps from t_k."""
    loaded = read_ssp(ssp, folder / "ssp")
    h = loaded.system.step_size
    fmus = {c.name: FmuInstance(loaded.fmus[c.name], c.name, unzip_dir=folder / "fmu" / c.name)
            for c in loaded.system.components}
    rows = []
    try:
        _start(loaded, drive, fmus)
        for k in range(int(round(t_end / h)) + 1):
            t = k * h
            values = {name: {v: fmu.get(v) for v in _outputs(loaded, name)} for name, fmu in fmus.items()}
            rows.append({f"{name}.{v}": x for name, out in values.items() for v, x in out.items()})
            for name, inputs in loaded.driven_inputs().items():
                fmus[name].set(**{v: drive.value(v, t) for v in inputs if drive.value(v, t) is not None})
            for c in loaded.system.connections:
                fmus[c.end[0]].set(**{c.end[1]: values[c.start[0]][c.start[1]]})
            if k < round(t_end / h):
                for fmu in fmus.values():
                    fmu.do_step(t, h)
    finally:
        for fmu in fmus.values():
            fmu.free()
    return {name: np.array([row[name] for row in rows], dtype=float) for name in rows[0]}


@pytest.fixture(scope="module", params=SYSTEMS)
def system_ssp(request, native_fmus, tmp_path_factory):
    return session_system(request.param, native_fmus, tmp_path_factory.mktemp(f"ssp_{request.param}"))


def test_the_master_equals_the_plain_scheme_bit_for_bit(system_ssp, tmp_path):
    protocol = "belgian-25" if "Vehicle4x4" in system_ssp.name else "step-30"
    drive, _ = protocol_drive(read_ssp(system_ssp, tmp_path / "drive"), protocol)
    ours, plain = run_system(system_ssp, drive, 0.3), plain_run(system_ssp, drive, 0.3, tmp_path)
    assert list(ours.channels) == list(plain)
    assert np.array_equal(ours.time, 1e-3 * np.arange(301))
    moved = [name for name, x in plain.items() if np.ptp(x) > 0]
    assert len(moved) > len(plain) // 3  # the run moved most outputs: the comparison compares something
    for name, expected in plain.items():
        np.testing.assert_array_equal(ours.channels[name], expected, err_msg=name)
    if "controller.damper_cmd_fl" in plain:  # the valve commands switch, so Integer inputs change in the run
        assert np.count_nonzero(np.diff(plain["controller.damper_cmd_fl"])) > 0


def test_a_failing_fmu_stops_the_run_with_its_name_the_call_and_the_time(system_ssp):
    """A road that rises at 20 m/s from t = 0.05 s drives the struts past their stroke: the run stops at
    the first failed step with the instance's name, the call and the time, and the FMU's reason."""
    def lifting(t):
        return (0.0, 0.0, 0.0) if t < 0.05 else ((t - 0.05) * 20.0, 20.0, 0.0)

    drive = Drive({corner: lifting for corner in ("", "fl", "fr", "rl", "rr")})
    with pytest.raises(FmuError, match=r"^strut\w*: doStep failed with fmi2\w+ at t = 0\.\d+ s: .*stroke") as caught:
        run_system(system_ssp, drive, 0.5)
    assert 0.05 < caught.value.t < 0.5


@pytest.fixture(scope="module")
def system_ssp_fmi3(system_ssp, native_fmi3_fmus, tmp_path_factory):
    """The same system with the FMI 3.0 FMUs (as ``build --system NAME --fmi 3`` writes it)."""
    name = {"StrutRig": "rig", "Vehicle4x4": "vehicle"}[system_ssp.stem]
    return session_system(name, native_fmi3_fmus, tmp_path_factory.mktemp(f"ssp_{name}_fmi3"), fmi=3)


def test_the_fmi3_file_runs_in_the_master_with_the_fmi2_files_numbers_to_the_bit(system_ssp, system_ssp_fmi3,
                                                                                 tmp_path):
    """The same SSD, FMI 3.0 components: every output, Integer ones (the vehicle's valve commands)
    included, equal to the FMI 2.0 file's run."""
    assert system_ssp_fmi3.name == f"{system_ssp.stem}-fmi3.ssp"
    loaded = read_ssp(system_ssp_fmi3, tmp_path / "fmi3")
    assert {md.fmiVersion for md in loaded.descriptions.values()} == {"3.0"}
    assert read_ssp(system_ssp, tmp_path / "fmi2").system == loaded.system  # the same components, wiring, .ssv
    protocol = "belgian-25" if "Vehicle4x4" in system_ssp.name else "step-30"
    drive, _ = protocol_drive(loaded, protocol)
    fmi2, fmi3 = run_system(system_ssp, drive, 0.3), run_system(system_ssp_fmi3, drive, 0.3)
    assert list(fmi3.channels) == list(fmi2.channels)
    assert sum(np.ptp(x) > 0 for x in fmi2.channels.values()) > len(fmi2.channels) // 3
    for name, expected in fmi2.channels.items():
        np.testing.assert_array_equal(fmi3.channels[name], expected, err_msg=name)


def test_libcosim_is_not_given_an_fmi3_file_and_the_refusal_says_why(system_ssp_fmi3):
    from cosim.fmu.libcosim import LibcosimError
    from cosim.harness.system import run_system_libcosim

    drive = Drive({corner: lambda t: (0.0, 0.0, 0.0) for corner in ("", "fl", "fr", "rl", "rr")})
    with pytest.raises(LibcosimError, match=r"components strut\w*(, \w+)* are FMI 3\.0 FMUs, and libcosim loads FMI "
                                            r"1\.0 and 2\.0 only: run the file in the harness's master"):
        run_system_libcosim(system_ssp_fmi3, drive, 0.01)


def test_a_file_that_mixes_fmi_versions_is_refused_by_the_master(native_fmus, native_fmi3_fmus, tmp_path):
    from cosim.fmu.ssp import system, write_ssp

    fmus = {"HydroPneumaticStrut": native_fmi3_fmus["HydroPneumaticStrut"],
            "SprungMassRig": native_fmus["SprungMassRig"]}
    mixed = write_ssp(system("rig"), fmus, tmp_path / "Mixed.ssp")
    drive, _ = protocol_drive(read_ssp(mixed, tmp_path / "drive"), "step-30")
    with pytest.raises(SspError, match=r"components of more than one FMI version \(FMI 2\.0: rig; FMI 3\.0: strut\)"):
        run_system(mixed, drive, 0.01)


def test_the_command_line_runs_an_fmi3_file_beside_the_fmi2_one(native_fmus, native_fmi3_fmus, tmp_path):
    from cosim.cli import main

    files = (session_system("rig", native_fmus, tmp_path / "fmi2"),
             session_system("rig", native_fmi3_fmus, tmp_path / "fmi3", fmi=3))
    for ssp in files:
        assert main(["run", "--system", str(ssp), "--protocol", "step-30", "--t-end", "0.05", "--out",
                     str(tmp_path)]) == 0
    fmi2, fmi3 = (tmp_path / "StrutRig_step-30.csv").read_text(), (tmp_path / "StrutRig-fmi3_step-30.csv").read_text()
    assert fmi3 == fmi2 and len(fmi2.splitlines()) == 52
