"""The FMUs this project builds, as data: one :class:`FmuSpec` per FMU.

Everything that needs the list of FMUs or a fact about one (the Python and native builds, the
hosting, the couplings, the slave scripts, the docs) reads it here. A new FMU is one spec in
:data:`FMUS` plus its physics, its variable table and its native binding.

Pure data: this module imports no pythonfmu and no fmpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import strut_physics

from . import table as tables

AUTHOR = "hydropneumatic-strut-fmu developers"
# How every FMU's log marks a model that could not be built (both flavours; the hosts look for it).
INITIALISATION_FAILED = "initialisation failed"
LICENSE = "MIT"


@dataclass(frozen=True)
class DefaultExperiment:
    start_time: float = 0.0
    stop_time: float = 2.0
    step_size: float = 1e-3


@dataclass(frozen=True)
class FmuSpec:
    """One FMU, in both flavours.

    ``variables`` is its table (value reference = position). ``slave_script`` is the Python
    flavour's script in ``strut_fmi/slaves``; ``binding``, ``header`` and ``values_type`` name the
    native flavour's C binding in ``strut_native/fmi`` and the struct its values live in.
    """

    model_identifier: str
    variables: tuple
    description: str
    slave_script: str
    binding: str
    header: str
    values_type: str
    default_experiment: DefaultExperiment = DefaultExperiment()
    author: str = AUTHOR
    license: str = LICENSE

    @property
    def version(self) -> str:
        """The FMU's version: the project's one version, ``strut_physics.__version__``."""
        return strut_physics.__version__


STRUT = FmuSpec(
    "HydroPneumaticStrut", tables.STRUT_VARIABLES,
    "Semi-active hydro-pneumatic strut (Giliomee 2005): BWR gas springs, pipe flow, damper, valves",
    "hydropneumatic_strut_slave.py", "strut_fmu.c", "strut_fmu.h", "StrutValues")
RIG = FmuSpec(
    "SprungMassRig", tables.RIG_VARIABLES,
    "Single-degree-of-freedom rig of Giliomee (2005): sprung mass over an actuator",
    "sprung_mass_rig_slave.py", "rig_fmu.c", "rig_fmu.h", "RigValues")
QUARTER_CAR = FmuSpec(
    "QuarterCar", tables.QUARTER_CAR_VARIABLES,
    "Quarter car for the strut of Giliomee (2005): body, wheel and a tyre that can lift off",
    "quarter_car_slave.py", "quarter_car_fmu.c", "quarter_car_fmu.h", "QuarterCarValues")

VEHICLE = FmuSpec(
    "Vehicle4x4", tables.VEHICLE_VARIABLES,
    "Four-corner vehicle for the strut of Giliomee (2005): body in heave, roll, pitch, lateral and yaw, four wheels "
    "on tyres that lift off and saturate laterally",
    "vehicle4x4_slave.py", "vehicle_fmu.c", "vehicle_fmu.h", "VehicleValues",
    DefaultExperiment(stop_time=10.0))

CONTROLLER = FmuSpec(
    "StrutController", tables.CONTROLLER_VARIABLES,
    "Semi-active control unit for four struts: switching laws per corner and the combined ride/handling strategy",
    "strut_controller_slave.py", "controller_fmu.c", "controller_fmu.h", "ControllerValues")

FMUS: tuple[FmuSpec, ...] = (STRUT, RIG, QUARTER_CAR, VEHICLE, CONTROLLER)


def spec(model_identifier: str) -> FmuSpec:
    """The spec of the FMU with this model identifier."""
    for candidate in FMUS:
        if candidate.model_identifier == model_identifier:
            return candidate
    raise KeyError(f"no FMU {model_identifier!r}; the FMUs are {', '.join(s.model_identifier for s in FMUS)}")


def variables_markdown() -> str:
    """Every FMU's variables as Markdown tables (docs/fmu_variables.md)."""
    lines = ["# FMU variables", "",
             "Generated from `fmu_src/strut_fmi/table.py` (the tables) and `registry.py` (the FMUs) by",
             "`strut_fmi.registry.variables_markdown()`; a test keeps this page in step with the code.",
             "Value references are append-only: they never change between versions.", ""]
    for fmu in FMUS:
        lines += [f"## {fmu.model_identifier}", "", "| vr | name | causality | type | unit | start | meaning |",
                  "|---|---|---|---|---|---|---|"]
        for vr, var in enumerate(fmu.variables):
            start = "" if var.start is None else f"`{var.start!r}`" if isinstance(var.start, str) else repr(var.start)
            lines.append(f"| {vr} | `{var.name}` | {var.causality} | {var.type} | {var.unit} | {start} "
                         f"| {var.description} |")
        lines.append("")
    return "\n".join(lines)
