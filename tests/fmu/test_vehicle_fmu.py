"""The Vehicle4x4 FMU: on four strut FMUs at rest and in a steady turn, the two flavours alike,
and its errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cosim.fmu.hosting import STRUT, FmuError, FmuInstance
from cosim.seed.reproduce import linearised_frequency
from strut_physics import RigParameters, StrutParameters
from strut_physics.vehicle import CORNERS, VehicleParameters, constants

VEHICLE = "Vehicle4x4"
H = 1e-3


def on_four_struts(fmus: dict, vehicle_fmu, t_end: float, steer=lambda t: 0.0, **parameters) -> list[dict]:
    """Vehicle and four native struts coupled as the harness couples body and strut: the
    vehicle's x_c, v_c to strut c at t_k, the strut's F back, then both step. One row per step."""
    rows = []
    struts = [FmuInstance(fmus[STRUT], instance_name=f"strut_{c}") for c in CORNERS]
    with FmuInstance(vehicle_fmu, instance_name="vehicle") as car:
        try:
            car.initialize(0.0, **parameters)
            for strut in struts:
                strut.initialize(0.0)
            for k in range(round(t_end / H)):
                t = k * H
                car.set(steer=steer(t))
                for c, strut in zip(CORNERS, struts):
                    strut.set(x=car.get(f"x_{c}"), v=car.get(f"v_{c}"))
                    car.set(**{f"F_strut_{c}": strut.get("F")})
                rows.append({name: car.get(name) for name in ("z_cg", "phi", "theta", "a_y", "ltr", "yaw_rate",
                                                              *(f"F_tyre_{c}" for c in CORNERS),
                                                              *(f"F_strut_{c}" for c in CORNERS))})
                car.do_step(t, H)
                for strut in struts:
                    strut.do_step(t, H)
        finally:
            for strut in struts:
                strut.free()
    return rows


def test_at_rest_on_four_struts_nothing_drifts_and_the_tyres_carry_the_weight(either_fmus, native_fmus):
    rows = on_four_struts(native_fmus, either_fmus[VEHICLE], 1.0)
    p, F_charge = VehicleParameters(), StrutParameters().F_static
    last = rows[-1]
    for c in CORNERS:
        assert last[f"F_strut_{c}"] == pytest.approx(F_charge, rel=2e-4)  # each strut at its static force
    total = sum(last[f"F_tyre_{c}"] for c in CORNERS)
    assert total == pytest.approx((p.m_body + 4 * p.m_wheel) * p.g, rel=2e-4)
    # the charge carries 0.012 % more than m g / 4: the body settles by microns, and rolls and pitches not at all
    assert max(abs(r["z_cg"]) for r in rows) < 1e-4
    assert max(abs(r["phi"]) + abs(r["theta"]) for r in rows) < 1e-12


def test_steady_turn_on_four_struts_rolls_within_the_strut_s_linearised_band(native_fmus):
    """The roll gradient on the real struts lies between the closed forms with the strut's
    isentropic and isothermal linearised stiffnesses (soft spring)."""
    steer = 0.01
    rows = on_four_struts(native_fmus, native_fmus[VEHICLE], 8.0, steer=lambda t: steer * min(1.0, t / 0.5))
    p, c = VehicleParameters(), constants(VehicleParameters())
    gradient = rows[-1]["phi"] / rows[-1]["a_y"]
    band = []
    for process in ("isentropic", "isothermal"):
        k = RigParameters().m * (2.0 * math.pi * linearised_frequency("off", process)) ** 2
        k_corner = k * p.k_tyre / (k + p.k_tyre)
        band.append(p.m_body * p.h_cg / (k_corner * p.track ** 2 - c.W * p.h_cg))
    print(f"roll gradient on the struts: {math.degrees(gradient) * p.g:.1f} deg/g; linearised band "
          f"{math.degrees(band[0]) * p.g:.1f}-{math.degrees(band[1]) * p.g:.1f} deg/g")
    assert band[0] * 0.9 < gradient < band[1]
    assert rows[-1]["yaw_rate"] == pytest.approx(p.speed * steer / p.wheelbase, rel=0.01)


def drive(fmu_path, steps: int = 400) -> list[tuple]:
    """A fixed script of inputs: strut forces from a linear stand-in, a rough left track, a steer."""
    names = ("a_seat", "phi", "theta", "a_y", "ltr", *(f"x_{c}" for c in CORNERS), *(f"F_tyre_{c}" for c in CORNERS))
    rows = []
    with FmuInstance(fmu_path) as car:
        car.initialize(0.0, speed=20.0)
        F0 = car.get("F_strut_fl")
        for k in range(steps):
            t = k * H
            bump = 0.02 * math.sin(2 * math.pi * 3.0 * t)
            car.set(z_road_fl=bump, z_road_rl=bump, v_road_fl=0.02 * 6 * math.pi * math.cos(6 * math.pi * t),
                    steer=0.05 * math.sin(2 * math.pi * t))
            for c in CORNERS:
                car.set(**{f"F_strut_{c}": F0 - 2.0e5 * car.get(f"x_{c}") - 1.5e4 * car.get(f"v_{c}")})
            rows.append(tuple(car.get(name) for name in names))
            car.do_step(t, H)
    return rows


def test_the_two_flavours_give_the_same_numbers_to_the_last_bit(built_fmus, native_fmus):
    python, native = drive(built_fmus[VEHICLE]), drive(native_fmus[VEHICLE])
    assert python == native


@pytest.mark.parametrize("flavour", ["python", "native"])
def test_bad_parameters_and_inputs_are_refused_by_name(flavour, built_fmus, native_fmus):
    fmus = built_fmus if flavour == "python" else native_fmus
    with FmuInstance(fmus[VEHICLE]) as car:
        with pytest.raises(FmuError, match=r"speed = -1.0 m/s"):
            car.initialize(0.0, speed=-1.0)
    with FmuInstance(fmus[VEHICLE]) as car:
        car.initialize(0.0)
        car.do_step(0.0, H)
        before = car.get("z_cg"), car.get("x_fl")
        car.set(z_road_rl=math.nan)
        with pytest.raises(FmuError, match=r"z_road_rl = nan m"):
            car.do_step(H, H)
        assert (car.get("z_cg"), car.get("x_fl")) == before  # nothing computed is lost


# ---- the model description ---------------------------------------------------------------------

def _description(path):
    return read_model_description(str(path))


@pytest.mark.parametrize("flavour", ["python", "native"])
def test_the_fmu_validates_and_keeps_its_value_references(flavour, built_fmus, native_fmus):
    path = (built_fmus if flavour == "python" else native_fmus)[VEHICLE]
    assert validate_fmu(str(path)) == []
    snapshot = json.loads((Path(__file__).resolve().parents[1] / "snapshots" / f"{VEHICLE}_variables.json").read_text())
    assert [[v.valueReference, v.name, v.type, v.causality] for v in _description(path).modelVariables] == snapshot


def test_both_flavours_declare_the_same_variables_with_the_interface_units(built_fmus, native_fmus):
    def declared(md):
        return ([(v.name, v.valueReference, v.type, v.unit, v.start, v.min, v.max, v.causality, v.variability,
                  v.initial, v.description) for v in md.modelVariables],
                [(u.variable.name, sorted(d.name for d in u.dependencies)) for u in md.outputs],
                (md.defaultExperiment.stopTime, md.defaultExperiment.stepSize, md.description))

    native, python = _description(native_fmus[VEHICLE]), _description(built_fmus[VEHICLE])
    assert declared(native) == declared(python)
    units = {v.name: (v.causality, v.unit) for v in native.modelVariables}
    for c in CORNERS:
        assert units[f"F_strut_{c}"] == ("input", "N") and units[f"z_road_{c}"] == ("input", "m")
        assert units[f"x_{c}"] == ("output", "m") and units[f"a_body_{c}"] == ("output", "m/s2")
        assert units[f"F_tyre_{c}"] == ("output", "N")
    assert units["steer"] == ("input", "rad") and units["phi_rate"] == ("output", "rad/s")
    assert units["speed"] == ("parameter", "m/s") and units["ltr"][0] == "output"


@pytest.mark.parametrize("flavour", ["python", "native"])
def test_a_serialised_state_repeats_the_step_exactly(flavour, built_fmus, native_fmus):
    with FmuInstance((built_fmus if flavour == "python" else native_fmus)[VEHICLE]) as car:
        car.initialize(0.0)
        car.set(F_strut_fl=32000.0, steer=0.02)
        car.do_step(0.0, H)
        blob = car.serialize_state(car.get_state())
        car.do_step(H, H)
        first = (car.get("phi"), car.get("x_fl"), car.get("a_y"), car.get("yaw_rate"))
        car.set_state(car.deserialize_state(blob))
        car.do_step(H, H)
        assert (car.get("phi"), car.get("x_fl"), car.get("a_y"), car.get("yaw_rate")) == first
        assert first[0] != 0.0 and first[2] != 0.0
