"""The variable tables of the FMUs: one declaration per variable drives registration with
pythonfmu, the value lookups of the slave, and every attribute the build writes into
``modelDescription.xml`` (units, descriptions, ranges, variability, initial, dependencies).

Value references are the position in the table (pythonfmu numbers variables in registration
order), so the tables are append-only: a new variable goes at the end, and
``tests/snapshots/*_variables.json`` pins the references users have wired into their tools.
The parameter rows come from the metadata of :class:`strut_physics.StrutParameters` and
:class:`strut_physics.RigParameters`; new parameter fields go at the end of those classes.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, fields

from strut_physics.controller import ControllerParameters
from strut_physics.parameters import StrutParameters
from strut_physics.quarter_car import QuarterCarParameters
from strut_physics.rig import RigParameters
from strut_physics.vehicle import CORNERS, VehicleParameters

TYPES = ("Real", "Integer", "Boolean", "String")


@dataclass(frozen=True)
class Variable:
    name: str
    type: str             # Real, Integer, Boolean or String
    causality: str        # input, output or parameter
    description: str
    unit: str = ""        # SI, as understood by strut_fmi.units; "" for Integer/Boolean/String
    start: object = None  # inputs and parameters; outputs are calculated at initialisation
    min: float | None = None
    max: float | None = None
    depends_on: tuple[str, ...] = ()  # outputs: the inputs with direct feedthrough

    def __post_init__(self):
        if self.type not in TYPES:
            raise ValueError(f"variable {self.name}: type {self.type!r} not in {TYPES}")
        if self.causality not in ("input", "output", "parameter"):
            raise ValueError(f"variable {self.name}: causality {self.causality!r}")
        if self.causality != "output" and self.start is None:
            raise ValueError(f"variable {self.name}: inputs and parameters need a start value")

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "fixed"  # set before initialisation; the model is built from them once
        return "continuous" if self.type == "Real" else "discrete"

    @property
    def initial(self) -> str | None:
        # FMI 2.0 allows no initial attribute on inputs (their start value is used).
        return {"output": "calculated", "parameter": "exact"}.get(self.causality)


def _real(name, causality, unit, description, start=None, depends_on=(), low=None, high=None):
    return Variable(name, "Real", causality, description, unit, start, low, high, depends_on)


def _valve(name, causality, description, start=None):
    return Variable(name, "Integer", causality, description, start=start, min=0, max=1)


def _parameter_rows(cls, overrides: dict[str, object] | None = None, first: int = 0,
                    last: int | None = None) -> list[Variable]:
    """One parameter row per dataclass field (fields ``first`` to ``last``), typed from its default."""
    rows = []
    for f in fields(cls)[first:last]:
        meta = f.metadata
        start = (overrides or {}).get(f.name, f.default)
        if start is MISSING or start is None:
            raise ValueError(f"{cls.__name__}.{f.name} needs a default or an override for the FMU")
        description = meta["description"]
        if isinstance(start, bool):
            rows.append(Variable(f.name, "Boolean", "parameter", description, start=start))
        elif isinstance(start, str):  # gas_model (its choices are in the description), damper_table
            rows.append(Variable(f.name, "String", "parameter", description, start=start))
        elif isinstance(start, int):
            rows.append(Variable(f.name, "Integer", "parameter", description, start=start,
                                 min=meta.get("min"), max=meta.get("max")))
        else:
            low, high = meta.get("min"), meta.get("max")
            rows.append(_real(f.name, "parameter", meta["unit"], description, float(start),
                              low=low if low is not None and math.isfinite(low) else None,
                              high=high if high is not None and math.isfinite(high) else None))
    return rows


STRUT_OUTPUTS = (
    _real("F", "output", "N", "total strut force, + pushes the ends apart (F_gas + F_damper + F_friction + F_stop)",
          depends_on=("x", "v")),
    _real("F_gas", "output", "N", "gas spring force: junction pressure times piston area", depends_on=("x", "v")),
    _real("F_damper", "output", "N", "damper force from the active table", depends_on=("v",)),
    _real("F_friction", "output", "N", "dry friction of bearings and seals", depends_on=("v",)),
    _real("F_stop", "output", "N", "end-stop force", depends_on=("x",)),
    _real("p1", "output", "Pa", "gas pressure, accumulator 1 (absolute)", depends_on=("x",)),
    _real("p2", "output", "Pa", "gas pressure, accumulator 2 (absolute)"),
    _real("T1", "output", "K", "gas temperature, accumulator 1", depends_on=("x",)),
    _real("T2", "output", "K", "gas temperature, accumulator 2"),
    _real("V1", "output", "m3", "gas volume, accumulator 1", depends_on=("x",)),
    _real("V2", "output", "m3", "gas volume, accumulator 2"),
    _real("Q1", "output", "m3/s", "oil flow into accumulator 1", depends_on=("v",)),
    _real("Q2", "output", "m3/s", "oil flow into accumulator 2"),
    _valve("spring_state", "output", "spring valve position after its delay (1 = stiff)"),
    _valve("damper_state", "output", "damper valve position after its delay (1 = hard)"),
    _real("p_junction", "output", "Pa", "oil pressure at the strut side of the pipes", depends_on=("x", "v")),
    _real("m_added", "output", "kg",
          "piston and oil inertia left out of F: add it to the mass driven by the strut"),
)

STRUT_VARIABLES: tuple[Variable, ...] = (
    _real("x", "input", "m", "strut extension from static length, + = rebound", 0.0),
    _real("v", "input", "m/s", "extension rate", 0.0),
    _valve("spring_cmd", "input", "spring valve command: 0 = soft (both accumulators), 1 = stiff "
           "(accumulator 2 isolated); until first set, spring_cmd_start", 0),
    _valve("damper_cmd", "input", "damper valve command: 0 = soft (bypass open), 1 = hard; "
           "until first set, damper_cmd_start", 0),
    *STRUT_OUTPUTS,
    *_parameter_rows(StrutParameters),
)

_RIG_DEFAULTS = RigParameters()
_RIG_FIRST_FIELDS = 5  # m, g, F_static, F_bearing, v_bearing: the rows before z_body_start

RIG_VARIABLES: tuple[Variable, ...] = (
    _real("F_strut", "input", "N", "strut force on the mass, + pushes the mass up",
          _RIG_DEFAULTS.static_force),
    _real("z_road", "input", "m", "actuator (road) displacement", 0.0),
    _real("v_road", "input", "m/s", "actuator (road) velocity", 0.0),
    _real("z_body", "output", "m", "sprung-mass displacement from static equilibrium"),
    _real("v_body", "output", "m/s", "sprung-mass velocity"),
    _real("a_body", "output", "m/s2", "sprung-mass acceleration", depends_on=("F_strut",)),
    _real("x", "output", "m", "strut extension z_body - z_road", depends_on=("z_road",)),
    _real("v", "output", "m/s", "strut extension rate v_body - v_road", depends_on=("v_road",)),
    *_parameter_rows(RigParameters, overrides={"F_static": _RIG_DEFAULTS.static_force}, last=_RIG_FIRST_FIELDS),
    _real("z_body_start", "parameter", "m", "sprung-mass displacement at the start time", 0.0),
    _real("v_body_start", "parameter", "m/s", "sprung-mass velocity at the start time", 0.0),
    # appended: the rig's limits (RigParameters' fields after the first five)
    *_parameter_rows(RigParameters, first=_RIG_FIRST_FIELDS),
    _real("z_actuator", "output", "m", "where the actuator holds the strut's lower end: z_road through the "
          "actuator's lag (z_road itself with tau_actuator = 0)", depends_on=("z_road",)),
)


_QC_DEFAULTS = QuarterCarParameters()

QUARTER_CAR_VARIABLES: tuple[Variable, ...] = (
    _real("F_strut", "input", "N", "strut force between body and wheel, + pushes them apart",
          _QC_DEFAULTS.static_force),
    _real("z_road", "input", "m", "road height under the tyre", 0.0),
    _real("v_road", "input", "m/s", "rate of the road height under the tyre", 0.0),
    _real("z_body", "output", "m", "sprung-mass displacement from static equilibrium"),
    _real("v_body", "output", "m/s", "sprung-mass velocity"),
    _real("a_body", "output", "m/s2", "sprung-mass acceleration", depends_on=("F_strut",)),
    _real("z_wheel", "output", "m", "unsprung-mass displacement from static equilibrium"),
    _real("v_wheel", "output", "m/s", "unsprung-mass velocity"),
    _real("x", "output", "m", "strut extension z_body - z_wheel"),
    _real("v", "output", "m/s", "strut extension rate v_body - v_wheel"),
    _real("F_tyre", "output", "N", "tyre force on the wheel, + up; never tensile (0 when the wheel lifts off)",
          depends_on=("z_road", "v_road")),
    *_parameter_rows(QuarterCarParameters, overrides={"F_static": _QC_DEFAULTS.static_force}),
)


_VEHICLE_DEFAULTS = VehicleParameters()
_CORNER_WORDS = {"fl": "front left", "fr": "front right", "rl": "rear left", "rr": "rear right"}
_VEHICLE_STRUT_FORCES = tuple(f"F_strut_{c}" for c in CORNERS)
_VEHICLE_ROADS = tuple(f"{kind}_{c}" for kind in ("z_road", "v_road") for c in CORNERS)
# the body's accelerations see the strut forces, and the lateral tyre forces (steer, tyre loads) through roll
_VEHICLE_ALL_INPUTS = (*_VEHICLE_STRUT_FORCES, *_VEHICLE_ROADS, "steer")


def _per_corner(name: str, causality: str, unit: str, description: str, start=None, depends_on=None) -> list:
    return [_real(f"{name}_{c}", causality, unit, f"{description}, {_CORNER_WORDS[c]}", start,
                  depends_on(c) if depends_on else ()) for c in CORNERS]


VEHICLE_VARIABLES: tuple[Variable, ...] = (
    *_per_corner("F_strut", "input", "N", "strut force between body and wheel, + pushes them apart",
                 _VEHICLE_DEFAULTS.static_force),
    *_per_corner("z_road", "input", "m", "road height under the wheel", 0.0),
    *_per_corner("v_road", "input", "m/s", "rate of the road height under the wheel", 0.0),
    _real("steer", "input", "rad", "front road-wheel steer angle, + = left", 0.0),
    *_per_corner("x", "output", "m", "strut extension from its static length, + = rebound"),
    *_per_corner("v", "output", "m/s", "strut extension rate"),
    *_per_corner("a_body", "output", "m/s2", "vertical body acceleration at the strut mount",
                 depends_on=lambda c: _VEHICLE_ALL_INPUTS),
    _real("a_seat", "output", "m/s2", "vertical body acceleration at the driver seat (seat_x, seat_y)",
          depends_on=_VEHICLE_ALL_INPUTS),
    _real("z_cg", "output", "m", "heave of the centre of gravity from rest, + up"),
    _real("phi", "output", "rad", "roll angle from rest, + = right side down"),
    _real("theta", "output", "rad", "pitch angle from rest, + = nose down"),
    _real("phi_rate", "output", "rad/s", "roll rate"),
    _real("theta_rate", "output", "rad/s", "pitch rate"),
    _real("yaw_rate", "output", "rad/s", "yaw rate, + = turning left"),
    _real("a_y", "output", "m/s2", "lateral acceleration at the centre of gravity, + = left",
          depends_on=(*_VEHICLE_ROADS, "steer")),
    *_per_corner("F_tyre", "output", "N", "vertical tyre force, + up; never tensile (0 when the wheel lifts off)",
                 depends_on=lambda c: (f"z_road_{c}", f"v_road_{c}")),
    _real("ltr", "output", "1", "lateral load transfer ratio, (left - right) / total tyre load, -1..1",
          depends_on=_VEHICLE_ROADS),
    *_parameter_rows(VehicleParameters, overrides={"F_static": _VEHICLE_DEFAULTS.static_force}),
)


def _controller_corner_inputs(c: str) -> tuple[Variable, ...]:
    return (_real(f"a_body_{c}", "input", "m/s2", f"vertical body acceleration at the strut mount {c} (accelerometer)",
                  0.0),
            _real(f"x_{c}", "input", "m", f"strut extension at {c} from its static length, + = rebound", 0.0),
            _real(f"v_{c}", "input", "m/s", f"strut extension rate at {c}", 0.0))


def _controller_corner_outputs(c: str) -> tuple[Variable, ...]:
    return (_valve(f"spring_cmd_{c}", "output", f"spring valve command for corner {c}: 0 soft, 1 stiff"),
            _valve(f"damper_cmd_{c}", "output", f"damper valve command for corner {c}: 0 soft, 1 hard"))


CONTROLLER_VARIABLES: tuple[Variable, ...] = (
    *(row for c in CORNERS for row in _controller_corner_inputs(c)),
    _real("steer", "input", "rad", "front road-wheel steer angle, + = left", 0.0),
    _real("a_y", "input", "m/s2", "lateral acceleration of the body", 0.0),
    *(row for c in CORNERS for row in _controller_corner_outputs(c)),
    Variable("mode", "Integer", "output", "0 = ride, 1 = handling (law combined)", min=0, max=1),
    *_parameter_rows(ControllerParameters),
)
