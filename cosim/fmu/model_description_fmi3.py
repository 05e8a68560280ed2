"""``modelDescription.xml`` (and ``sources/buildDescription.xml``) of the FMI 3.0 native FMUs,
from the same variable table and registry spec as the FMI 2.0 ones (:mod:`cosim.fmu.model_description`).

The types map one to one (docs/interface.md, "FMI 3.0"): Real -> ``Float64``, Integer -> ``Int32``,
Boolean -> ``Boolean``, String -> ``String``; the value references and names are FMI 2's, the
continuous states and their derivatives too. FMI 3 adds two kinds of variables, after those:
the independent variable ``time`` and, where the FMU offers Model Exchange, one ``Float64`` per
event indicator (FMI 3 lists event indicators by value reference). ``fmu_src/strut_native/fmi/fmi3_abi.c``
serves them at the same value references (:func:`extra_references`).
"""

from __future__ import annotations

from xml.dom import minidom
from xml.etree import ElementTree as ET

from cosim.fmu.model_description import (CONTINUOUS_STATES, EVENT_INDICATORS, LOG_CATEGORIES, BuildError,
                                         _fmt, _unit_definitions, build_date, build_epoch, rate_unit)

FMI3_TYPE = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}

# What the event indicators of a binding are (name, unit, description), in its order; an FMU whose
# indicators are not named here gets event_indicator_<i>. Only the names are FMI 3's: the C
# binding computes them for both versions.
EVENT_INDICATOR_NAMES: dict[str, tuple[tuple[str, str, str], ...]] = {
    "HydroPneumaticStrut": (
        ("indicator.x_above_x_min", "m", "x - x_min: the end stop at full compression (its force has a kink)"),
        ("indicator.x_below_x_max", "m", "x_max - x: the end stop at full extension (its force has a kink)"),
        ("indicator.spring_switch_due", "s", "t - delay - t_command of the spring valve's pending switch, the delay "
                                             "from the state now: due where it crosses zero (-1 s while none is "
                                             "pending)"),
        ("indicator.damper_switch_due", "s", "t - delay - t_command of the damper valve's pending switch, the delay "
                                             "from |v| now: due where it crosses zero (-1 s while none is pending)"),
    ),
    "QuarterCar": (
        ("indicator.tyre_force_unclipped", "N", "the tyre's force before its clip at 0: positive while the wheel "
                                                 "is on the road, its sign change the lift-off"),
    ),
}

CAPABILITIES = {
    "needsExecutionTool": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
    "canGetAndSetFMUState": "true", "canSerializeFMUState": "true", "providesDirectionalDerivatives": "false",
    "providesAdjointDerivatives": "false", "providesPerElementDependencies": "false"}


def event_indicators(model_identifier: str) -> tuple[tuple[str, str, str], ...]:
    """The event indicators an FMU declares (none for a co-simulation-only one)."""
    if not CONTINUOUS_STATES.get(model_identifier):
        return ()
    count = EVENT_INDICATORS.get(model_identifier, 0)
    named = EVENT_INDICATOR_NAMES.get(model_identifier, ())
    if len(named) == count:
        return named
    return tuple((f"event_indicator_{i + 1}", "", f"event indicator {i + 1} of the binding") for i in range(count))


def extra_references(model_identifier: str, variables) -> dict[str, int]:
    """The value references of the variables FMI 3 adds: ``time``, then the event indicators."""
    time_vr = len(variables) + 2 * len(CONTINUOUS_STATES.get(model_identifier, ()))
    refs = {"time": time_vr}
    for i, (name, _, _) in enumerate(event_indicators(model_identifier)):
        refs[name] = time_vr + 1 + i
    return refs


def fixed_internal_step(variables) -> float | None:
    """The RK4's step: the start of the ``max_step`` parameter (None if the model has none: its
    step is the communication step)."""
    for var in variables:
        if var.name == "max_step" and var.causality == "parameter":
            return float(var.start)
    return None


def _variable(parent, var, vr: int) -> None:
    attributes = {"name": var.name, "valueReference": str(vr), "description": var.description,
                  "causality": var.causality, "variability": var.variability}
    if var.initial:
        attributes["initial"] = var.initial
    if var.unit:
        attributes["unit"] = var.unit
    if var.min is not None:
        attributes["min"] = _fmt(var.min)
    if var.max is not None:
        attributes["max"] = _fmt(var.max)
    if var.causality != "output" and var.type != "String":
        attributes["start"] = _fmt(var.start)
    node = ET.SubElement(parent, FMI3_TYPE[var.type], attributes)
    if var.causality != "output" and var.type == "String":
        ET.SubElement(node, "Start", value=str(var.start))


def _model_variables(root, model_identifier: str, variables) -> None:
    states = CONTINUOUS_STATES.get(model_identifier, ())
    node = ET.SubElement(root, "ModelVariables")
    for vr, var in enumerate(variables):
        _variable(node, var, vr)
    for i, (name, unit, description) in enumerate(states):
        ET.SubElement(node, "Float64", name=name, valueReference=str(len(variables) + i), description=description,
                      causality="local", variability="continuous", initial="calculated", unit=unit)
    for i, (name, unit, _) in enumerate(states):
        ET.SubElement(node, "Float64", {
            "name": f"der({name})", "valueReference": str(len(variables) + len(states) + i),
            "description": f"rate of {name}", "causality": "local", "variability": "continuous",
            "initial": "calculated", "unit": rate_unit(unit), "derivative": str(len(variables) + i)})
    refs = extra_references(model_identifier, variables)
    ET.SubElement(node, "Float64", name="time", valueReference=str(refs["time"]), causality="independent",
                  variability="continuous", description="simulation time", unit="s")
    for name, unit, description in event_indicators(model_identifier):
        attributes = {"name": name, "valueReference": str(refs[name]), "description": description,
                      "causality": "local", "variability": "continuous", "initial": "calculated"}
        if unit:
            attributes["unit"] = unit
        ET.SubElement(node, "Float64", attributes)


def _model_structure(root, model_identifier: str, variables) -> None:
    """Outputs with their dependencies as value references (the direct feedthrough of the table, and,
    with Model Exchange, every continuous state), the derivatives, the initial unknowns, the indicators."""
    states = CONTINUOUS_STATES.get(model_identifier, ())
    vr_of = {v.name: i for i, v in enumerate(variables)}
    state_vrs = [str(len(variables) + i) for i in range(len(states))]
    structure = ET.SubElement(root, "ModelStructure")
    outputs = [var for var in variables if var.causality == "output"]
    for var in outputs:
        depends = [str(vr_of[name]) for name in var.depends_on] + state_vrs
        ET.SubElement(structure, "Output", valueReference=str(vr_of[var.name]), dependencies=" ".join(depends))
    for i in range(len(states)):
        ET.SubElement(structure, "ContinuousStateDerivative", valueReference=str(len(variables) + len(states) + i))
    unknowns = [vr_of[var.name] for var in outputs] + [len(variables) + i for i in range(2 * len(states))]
    for vr in unknowns:
        ET.SubElement(structure, "InitialUnknown", valueReference=str(vr))
    refs = extra_references(model_identifier, variables)
    for name, _, _ in event_indicators(model_identifier):
        ET.SubElement(structure, "EventIndicator", valueReference=str(refs[name]))


def _interfaces(root, model_identifier: str, variables) -> None:
    if CONTINUOUS_STATES.get(model_identifier):
        ET.SubElement(root, "ModelExchange", {"modelIdentifier": model_identifier,
                                              "needsCompletedIntegratorStep": "true",
                                              "providesEvaluateDiscreteStates": "false", **CAPABILITIES})
    cosimulation = {"modelIdentifier": model_identifier, "canHandleVariableCommunicationStepSize": "true",
                    "maxOutputDerivativeOrder": "0", "providesIntermediateUpdate": "false",
                    "mightReturnEarlyFromDoStep": "false", "canReturnEarlyAfterIntermediateUpdate": "false",
                    "hasEventMode": "false", "providesEvaluateDiscreteStates": "false", **CAPABILITIES}
    step = fixed_internal_step(variables)
    if step is not None:
        cosimulation["fixedInternalStepSize"] = _fmt(step)
    ET.SubElement(root, "CoSimulation", cosimulation)


def model_description_fmi3(model_identifier: str, token: str, variables, metadata: dict,
                           generation_tool: str) -> bytes:
    """The FMI 3.0 ``modelDescription.xml`` of a native FMU (``token``: its instantiationToken,
    the GUID of its sources)."""
    if len({v.name for v in variables}) != len(variables):
        raise BuildError(f"{model_identifier}: the table names a variable twice")
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": model_identifier, "instantiationToken": token,
        "description": metadata["description"], "author": metadata["author"], "license": metadata["license"],
        "version": metadata["version"], "generationTool": generation_tool,
        "generationDateAndTime": build_date(build_epoch()), "variableNamingConvention": "structured"})
    _interfaces(root, model_identifier, variables)
    units = _unit_definitions(variables, CONTINUOUS_STATES.get(model_identifier, ()))
    defined = {unit.get("name") for unit in units}
    if "s" not in defined:  # the unit of time, which the table may not use
        ET.SubElement(ET.SubElement(units, "Unit", name="s"), "BaseUnit", s="1")
        units[:] = sorted(units, key=lambda unit: unit.get("name"))
    if any(unit and unit not in defined for _, unit, _ in event_indicators(model_identifier)):
        raise BuildError(f"{model_identifier}: an event indicator's unit is not among the table's units")
    root.append(units)
    categories = ET.SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES:
        ET.SubElement(categories, "Category", name=name, description=description.replace("fmi2", "fmi3"))
    experiment = metadata["default_experiment"]
    ET.SubElement(root, "DefaultExperiment", {
        "startTime": repr(float(experiment.get("start_time", 0.0))),
        "stopTime": repr(float(experiment["stop_time"])), "stepSize": repr(float(experiment["step_size"]))})
    _model_variables(root, model_identifier, variables)
    _model_structure(root, model_identifier, variables)
    return _pretty(root)


def build_description_fmi3(model_identifier: str, source_files: list[str]) -> bytes:
    """``sources/buildDescription.xml``: FMI 3 lists the sources there, not in the model description."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    configuration = ET.SubElement(root, "BuildConfiguration", modelIdentifier=model_identifier)
    files = ET.SubElement(configuration, "SourceFileSet", language="C99")
    for name in source_files:
        ET.SubElement(files, "SourceFile", name=name)
    return _pretty(root)


def _pretty(root) -> bytes:
    pretty = minidom.parseString(ET.tostring(root, encoding="utf-8")).toprettyxml(indent="  ", encoding="UTF-8")
    return b"\n".join(line for line in pretty.splitlines() if line.strip())
