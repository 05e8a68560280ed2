"""Systems as SSP: the SSD against the SSP 1.0 schema, the same file in the harness's master and in
libcosim, the roads of four wheels, and the errors a broken file gets."""

import zipfile

import numpy as np
import pytest
from systems import session_system

from cosim.fmu.ssp import SSD_NAME, SspError, build_system, read_ssp, schema_problems, ssd_xml, system
from cosim.harness.system import protocol_drive, run_system
from cosim.inputs.roads import four_wheel_roads, two_tracks
from strut_fmi import registry

SYSTEMS = ["rig", "quarter-car"] + (["vehicle"] if "Vehicle4x4" in {s.model_identifier for s in registry.FMUS}
                                    else [])


@pytest.mark.parametrize("name", SYSTEMS)
def test_the_ssd_is_valid_ssp_1_0_and_carries_the_osp_algorithm(name):
    ssd = ssd_xml(system(name))
    assert schema_problems(ssd) == []
    assert b'<osp:FixedStepAlgorithm baseStepSize="0.001"/>' in ssd
    assert schema_problems(ssd.replace(b'kind="input"', b'kind="sideways"', 1))  # the check can fail


@pytest.fixture(scope="module")
def rig_ssp(tmp_path_factory):
    return build_system("rig", tmp_path_factory.mktemp("ssp_build"), "native")


def test_the_harness_and_libcosim_run_the_file_alike(rig_ssp, tmp_path):
    pytest.importorskip("libcosimpy")
    from cosim.harness.system import run_system_libcosim

    drive, _ = protocol_drive(read_ssp(rig_ssp, tmp_path), "step-30")
    ours, theirs = run_system(rig_ssp, drive, 1.5), run_system_libcosim(rig_ssp, drive, 1.5)
    assert ours.channels["rig.z_body"].max() > 0.02  # the body rose with the 30 mm step
    for channel, scale in (("rig.z_body", 0.03), ("rig.x", 0.03), ("strut.F", 4e4), ("strut.p1", 1e7)):
        # Both are the same Jacobi scheme on the same grid: equal to round-off, far inside the coupling's
        # step difference (h times the rates: 1e-3 s * 0.3 m/s = 3e-4 m).
        np.testing.assert_allclose(ours.channels[channel][1:], theirs.channels[channel][1:], rtol=0,
                                   atol=1e-9 * scale)


def test_the_wiring_is_read_from_the_file_not_coded(rig_ssp, tmp_path):
    """Cut the force connection in the file: the body no longer feels the strut and falls."""
    cut = _edited(rig_ssp, tmp_path, lambda ssd: ssd.replace(
        b'<ssd:Connection startElement="strut" startConnector="F" endElement="rig" endConnector="F_strut"/>', b""))
    drive, _ = protocol_drive(read_ssp(cut, tmp_path / "x"), "step-30")
    run = run_system(cut, drive, 0.2)
    assert run.channels["rig.a_body"][-1] == pytest.approx(0.0, abs=1e-9)  # F_strut held at its static start


def _edited(ssp, folder, edit_ssd=None, extra: dict | None = None):
    target = folder / "edited.ssp"
    with zipfile.ZipFile(ssp) as zin, zipfile.ZipFile(target, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == SSD_NAME and edit_ssd is not None:
                data = edit_ssd(data)
            zout.writestr(item, data)
        for name, data in (extra or {}).items():
            zout.writestr(name, data)
    return target


def test_bad_files_get_errors_naming_the_file_and_the_element(rig_ssp, tmp_path):
    cases = [
        (lambda s: s.replace(b"resources/SprungMassRig.fmu", b"resources/Missing.fmu"),
         r"<ssd:Component name='rig'>: source 'resources/Missing.fmu': no such FMU"),
        (lambda s: s.replace(b'startConnector="F" endElement="rig"', b'startConnector="F_total" endElement="rig"'),
         r"<ssd:Connection strut.F_total -> rig.F_strut>: strut has no output 'F_total'"),
        (lambda s: s.replace(b'<ssd:Connector name="x" kind="input">\n            <ssc:Real unit="m"/>',
                             b'<ssd:Connector name="x" kind="input">\n            <ssc:Real unit="mm"/>', 1),
         r"<ssd:Component name='strut'> <ssd:Connector name='x'>: unit 'mm' does not match the FMU's 'm'"),
        (lambda s: s.replace(b'startConnector="x" endElement="strut" endConnector="x"',
                             b'startConnector="v" endElement="strut" endConnector="x"'),
         r"<ssd:Connection rig.v -> strut.x>: unit mismatch: 'm/s' into 'm'"),
    ]
    for k, (edit, message) in enumerate(cases):
        (tmp_path / str(k)).mkdir()
        broken = _edited(rig_ssp, tmp_path / str(k), edit)
        with pytest.raises(SspError, match=message.replace("(", r"\(")) as caught:
            read_ssp(broken, tmp_path / f"x{k}")
        assert str(broken) in str(caught.value)


def test_a_parameter_outside_its_range_names_the_parameter_set(rig_ssp, tmp_path):
    ssv = (b'<?xml version="1.0" encoding="UTF-8"?>\n<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/'
           b'SystemStructureParameterValues" version="1.0" name="strut"><ssv:Parameters>'
           b'<ssv:Parameter name="p_static"><ssv:Real value="-5.0"/></ssv:Parameter></ssv:Parameters>'
           b'</ssv:ParameterSet>')
    bound = lambda s: s.replace(b'</ssd:Connectors>', b'</ssd:Connectors><ssd:ParameterBindings><ssd:ParameterBinding '
                                b'source="resources/strut.ssv"/></ssd:ParameterBindings>', 1)
    broken = _edited(rig_ssp, tmp_path, bound, {"resources/strut.ssv": ssv})
    with pytest.raises(SspError, match=r"edited.ssp!/resources/strut.ssv: <ssv:Parameter name='p_static'>: value "
                                       r"-5.0 Pa is outside the FMU's range \[0, 100000000\]"):
        read_ssp(broken, tmp_path / "x")


def test_rear_wheels_follow_the_front_tracks_by_wheelbase_over_speed():
    left, right = two_tracks(speed_kmh=36.0, length=50.0, seed=0)
    roads = four_wheel_roads(left, right, wheelbase=3.6, speed=10.0)
    t = np.arange(400, 4000) * 1e-3
    assert [roads["rl"](x)[0] for x in t] == [left(x - 0.36)[0] for x in t]
    assert [roads["rr"](x)[1] for x in t] == [right(x - 0.36)[1] for x in t]
    assert roads["rl"](0.1) == (left(0.0)[0], 0.0, 0.0)  # the rear wheel on the road's start until it gets there
    zl, zr = np.array([left(x)[0] for x in t]), np.array([right(x)[0] for x in t])
    assert abs(np.corrcoef(zl, zr)[0, 1]) < 0.5  # two realisations, not one track twice


@pytest.fixture(scope="module")
def vehicle_ssp(native_fmus, tmp_path_factory):
    if "vehicle" not in SYSTEMS:
        pytest.skip("this build has no Vehicle4x4 FMU")
    return session_system("vehicle", native_fmus, tmp_path_factory.mktemp("ssp_vehicle"))


def test_the_vehicle_file_holds_six_instances_their_wiring_and_a_parameter_set(vehicle_ssp, tmp_path):
    loaded = read_ssp(vehicle_ssp, tmp_path)
    assert sorted(c.name for c in loaded.system.components) == ["controller", "strut_fl", "strut_fr", "strut_rl",
                                                                "strut_rr", "vehicle"]
    assert len(loaded.system.connections) == 4 * 8 + 1
    assert loaded.system.component("controller").parameters == {"law": "combined"}  # from resources/controller.ssv
    driven = loaded.driven_inputs()
    assert sorted(driven["vehicle"]) == sorted([f"{q}_{c}" for q in ("z_road", "v_road") for c in
                                                ("fl", "fr", "rl", "rr")] + ["steer"])
    assert driven["controller"] == ["steer"] and all(not driven[f"strut_{c}"] for c in ("fl", "fr", "rl", "rr"))


def test_the_vehicle_runs_alike_in_the_harness_and_in_libcosim(vehicle_ssp, tmp_path):
    pytest.importorskip("libcosimpy")
    from cosim.harness.system import run_system_libcosim

    drive, _ = protocol_drive(read_ssp(vehicle_ssp, tmp_path), "belgian-25")
    assert drive.parameters == {"vehicle.speed": pytest.approx(25 / 3.6)}
    ours, theirs = run_system(vehicle_ssp, drive, 1.0), run_system_libcosim(vehicle_ssp, drive, 1.0)
    assert np.ptp(ours.channels["vehicle.phi"]) > 1e-4  # the two tracks roll the body
    assert np.count_nonzero(np.diff(ours.channels["controller.damper_cmd_fl"])) > 2  # the law switches
    for channel, scale in (("vehicle.z_cg", 0.03), ("vehicle.phi", 0.02), ("vehicle.a_seat", 3.0),
                           ("strut_fl.F", 4e4), ("vehicle.x_rr", 0.03)):
        np.testing.assert_allclose(ours.channels[channel][1:], theirs.channels[channel][1:], rtol=0,
                                   atol=1e-9 * scale)


def test_fmpy_simulate_ssp_runs_the_rig_file_with_its_own_start(rig_ssp):
    """fmpy starts every connector at 0.0 (the strut force into the rig too) and cannot drive a component's
    input: the body, at rest otherwise, drops in the first step and rings (docs/ssp.md)."""
    from fmpy.ssp.simulation import simulate_ssp

    result = simulate_ssp(str(rig_ssp), stop_time=0.5, step_size=1e-3)
    z = result["rig.z_body"]
    assert z[0] == pytest.approx(-9.81 * 1e-3**2 / 2, rel=1e-6)  # one step in free fall: F_strut = 0
    assert 0 < -z.min() < 1e-3
