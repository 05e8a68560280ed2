"""``modelDescription.xml`` from the variable table, for both flavours of the FMUs.

:func:`rewrite_model_description` adds every attribute the table knows (units and
``UnitDefinitions``, descriptions, min/max, variability, ``initial``, output dependencies,
``InitialUnknowns``) to a description that lists the variables: pythonfmu's for the Python
flavour, :func:`native_skeleton`'s for the native one. :func:`spec_metadata` reads the model's
description, author, licence and default experiment from its spec in ``strut_fmi/registry.py``,
which the Python slave script reads too, so both flavours declare them once, there.
"""

from __future__ import annotations

import datetime
import os
import subprocess
from pathlib import Path
from xml.dom import minidom
from xml.etree import ElementTree as ET

from strut_fmi import registry
from strut_fmi.units import BASE_UNITS, base_exponents


# The one list of log categories: modelDescription.xml's LogCategories and, generated from it, the
# C core's (cosim/fmu/native_codegen.py); the C core needs the status categories first, logAll last.
LOG_CATEGORIES = (
    ("logStatusWarning", "Log messages with fmi2Warning status."),
    ("logStatusDiscard", "Log messages with fmi2Discard status."),
    ("logStatusError", "Log messages with fmi2Error status."),
    ("logStatusFatal", "Log messages with fmi2Fatal status."),
    ("logAll", "Log all messages."),
)


# Model Exchange: each native FMU's continuous states (name, unit, description), in the order of its
# C binding (fmu_src/strut_native/fmi/*_fmu.c), and its number of event indicators. In
# modelDescription.xml they follow the table's variables: state i has value reference
# len(table) + i, its derivative der(<name>) len(table) + len(states) + i. The python flavour
# (pythonfmu: co-simulation only) has neither.
CONTINUOUS_STATES: dict[str, tuple[tuple[str, str, str], ...]] = {
    "HydroPneumaticStrut": (
        ("state.T1", "K", "state: gas temperature, accumulator 1"),
        ("state.T2", "K", "state: gas temperature, accumulator 2"),
        ("state.V2", "m3", "state: gas volume, accumulator 2"),
        ("state.Q2_shifted", "m3/s", "state: branch flow Q2 plus the share L1/(L1+L2) of the piston flow A v "
                                      "(Q2 itself while the spring valve is closed)"),
        ("state.y", "m", "state: displacement of the anelastic series damper"),
    ),
    "SprungMassRig": (
        ("state.z_body", "m", "state: body position"),
        ("state.v_body", "m/s", "state: body velocity"),
        ("state.z_actuator", "m", "state: the lagged actuator's position (constant, and not read, with "
                                  "tau_actuator = 0: the actuator is the road)"),
    ),
    "QuarterCar": (
        ("state.z_body", "m", "state: body position"),
        ("state.v_body", "m/s", "state: body velocity"),
        ("state.z_wheel", "m", "state: wheel position"),
        ("state.v_wheel", "m/s", "state: wheel velocity"),
    ),
}
EVENT_INDICATORS = {"HydroPneumaticStrut": 4, "QuarterCar": 1}


class BuildError(RuntimeError):
    """The FMU could not be built or failed its checks."""


def _fmt(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.16g}"
    return str(value)


def rate_unit(unit: str) -> str:
    """The unit of the time derivative of a quantity in ``unit`` (m3/s -> m3/s2, K -> K/s)."""
    if unit.endswith("/s"):
        return unit + "2"
    return f"{unit}/s"


def _unit_definitions(variables, states=()) -> ET.Element:
    node = ET.Element("UnitDefinitions")
    units = {v.unit for v in variables if v.unit}
    units |= {unit for _, unit, _ in states} | {rate_unit(unit) for _, unit, _ in states}
    for unit in sorted(units):
        unit_node = ET.SubElement(node, "Unit", name=unit)
        exponents = base_exponents(unit)
        ET.SubElement(unit_node, "BaseUnit", {b: str(exponents[b]) for b in BASE_UNITS if b in exponents})
    return node


def _state_variables(scalars, variables, states) -> None:
    """The attributes of the continuous states and their derivatives (after the table's rows)."""
    names = [name for name, _, _ in states] + [f"der({name})" for name, _, _ in states]
    if [s.get("name") for s in scalars[len(variables):]] != names:
        raise BuildError("the model description's continuous states are not the binding's")
    for i, (name, unit, description) in enumerate(states):
        for node, text in ((scalars[len(variables) + i], description),
                           (scalars[len(variables) + len(states) + i], f"rate of {name}")):
            node.set("description", text)
            node.set("causality", "local")
            node.set("variability", "continuous")
            node.set("initial", "calculated")
        scalars[len(variables) + i].find("Real").attrib = {"unit": unit}
        scalars[len(variables) + len(states) + i].find("Real").attrib = {
            "unit": rate_unit(unit), "derivative": str(len(variables) + i + 1)}


def _model_structure(structure, variables, states) -> None:
    index = {v.name: i + 1 for i, v in enumerate(variables)}  # ModelStructure counts from 1
    # The continuous states are knowns too (FMI 2.0, ModelStructure): an output may depend on any of
    # them, the table's inputs as it says. Without the states, "" would tell an ME importer an
    # output such as z_body depended on nothing.
    state_indices = [len(variables) + i + 1 for i in range(len(states))]
    outputs = ET.SubElement(structure, "Outputs")
    initial_unknowns = []
    for var in variables:
        if var.causality == "output":
            ET.SubElement(outputs, "Unknown", index=str(index[var.name]), dependencies=" ".join(
                str(position) for position in [index[name] for name in var.depends_on] + state_indices))
            initial_unknowns.append(index[var.name])
    if states:
        derivatives = ET.SubElement(structure, "Derivatives")
        for i in range(len(states)):  # no dependencies attribute: may depend on every known
            ET.SubElement(derivatives, "Unknown", index=str(len(variables) + len(states) + i + 1))
        initial_unknowns += [len(variables) + i + 1 for i in range(2 * len(states))]
    if initial_unknowns:
        node = ET.SubElement(structure, "InitialUnknowns")
        for position in initial_unknowns:  # no dependencies attribute: may depend on every known
            ET.SubElement(node, "Unknown", index=str(position))


def rewrite_model_description(xml_text: bytes, variables, states=()) -> bytes:
    """A model description with every attribute the table knows added (and, for Model Exchange,
    the continuous states and their derivatives after the table's variables)."""
    root = ET.fromstring(xml_text)
    model_variables = root.find("ModelVariables")
    scalars = model_variables.findall("ScalarVariable")
    if [s.get("name") for s in scalars[:len(variables)]] != [v.name for v in variables]:
        raise BuildError("the model description lists the variables in another order than the table")
    _state_variables(scalars, variables, states)
    for vr, (node, var) in enumerate(zip(scalars[:len(variables)], variables)):
        if int(node.get("valueReference")) != vr:
            raise BuildError(f"{var.name}: value reference {node.get('valueReference')} is not its table row {vr}")
        node.set("description", var.description)
        node.set("causality", var.causality)
        node.set("variability", var.variability)
        if var.initial:
            node.set("initial", var.initial)
        elif "initial" in node.attrib:
            del node.attrib["initial"]
        type_node = node.find(var.type)
        if type_node is None:
            raise BuildError(f"{var.name}: the model description has no <{var.type}> element")
        type_node.attrib.clear()
        if var.unit:
            type_node.set("unit", var.unit)
        if var.causality != "output":
            type_node.set("start", _fmt(var.start))
        if var.min is not None:
            type_node.set("min", _fmt(var.min))
        if var.max is not None:
            type_node.set("max", _fmt(var.max))
    # UnitDefinitions come right after the CoSimulation element (FMI 2.0 schema order).
    children = list(root)
    position = next(i for i, child in enumerate(children) if child.tag == "CoSimulation") + 1
    root.insert(position, _unit_definitions(variables, states))
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    _model_structure(structure, variables, states)
    pretty = minidom.parseString(ET.tostring(root, encoding="utf-8")).toprettyxml(indent="  ", encoding="UTF-8")
    return b"\n".join(line for line in pretty.splitlines() if line.strip())


def spec_metadata(spec: registry.FmuSpec) -> dict[str, object]:
    """description, author, license, version and the default experiment of an FMU, from its spec."""
    experiment = spec.default_experiment
    return {"description": spec.description, "author": spec.author, "license": spec.license,
            "version": spec.version, "default_experiment": {
                "start_time": experiment.start_time, "stop_time": experiment.stop_time,
                "step_size": experiment.step_size}}


def build_epoch(repository: Path | None = None) -> int:
    """The time a build states, in seconds since 1970: ``SOURCE_DATE_EPOCH`` if set, else the
    commit time of the checkout the sources come from, else 1980-01-01 (the earliest a zip entry
    can carry). Never the wall clock, so the same sources give the same bytes."""
    if os.environ.get("SOURCE_DATE_EPOCH", "").strip():
        return int(os.environ["SOURCE_DATE_EPOCH"])
    repository = repository or Path(__file__).resolve().parents[2]
    try:
        run = subprocess.run(["git", "-C", str(repository), "log", "-1", "--format=%ct"], capture_output=True,
                             text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        run = None
    if run is not None and run.returncode == 0 and run.stdout.strip().isdigit():
        return int(run.stdout.strip())
    return 315532800


def build_date(epoch: int) -> str:
    """generationDateAndTime for a build epoch (UTC, ISO 8601)."""
    return datetime.datetime.fromtimestamp(epoch, datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


COMMON_CAPABILITIES = {
    "needsExecutionTool": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
    "canNotUseMemoryManagementFunctions": "true", "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true",
    "providesDirectionalDerivative": "false"}


def native_skeleton(model_identifier: str, guid: str, variables, metadata: dict, source_files: list[str],
                    generation_tool: str, states=(), event_indicators: int = 0) -> bytes:
    """The native flavour's model description before :func:`rewrite_model_description`: the
    model's attributes, its capabilities (Model Exchange too if it has continuous states), the
    source files and the variables by name and type."""
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model_identifier, "guid": guid,
        "description": metadata["description"], "author": metadata["author"], "license": metadata["license"],
        "version": metadata["version"], "generationTool": generation_tool,
        "generationDateAndTime": build_date(build_epoch()),
        "variableNamingConvention": "structured", "numberOfEventIndicators": str(event_indicators if states else 0)})
    interfaces = []
    if states:
        interfaces.append(ET.SubElement(root, "ModelExchange", {
            "modelIdentifier": model_identifier, "completedIntegratorStepNotNeeded": "false",
            **COMMON_CAPABILITIES}))
    interfaces.append(ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": model_identifier, "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        **COMMON_CAPABILITIES}))
    for interface in interfaces:
        files = ET.SubElement(interface, "SourceFiles")
        for name in source_files:
            ET.SubElement(files, "File", name=name)
    categories = ET.SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES:
        ET.SubElement(categories, "Category", name=name, description=description)
    experiment = metadata["default_experiment"]
    ET.SubElement(root, "DefaultExperiment", {
        "startTime": repr(float(experiment.get("start_time", 0.0))),
        "stopTime": repr(float(experiment["stop_time"])), "stepSize": repr(float(experiment["step_size"]))})
    model_variables = ET.SubElement(root, "ModelVariables")
    for vr, var in enumerate(variables):
        node = ET.SubElement(model_variables, "ScalarVariable", name=var.name, valueReference=str(vr))
        ET.SubElement(node, var.type)
    names = [name for name, _, _ in states] + [f"der({name})" for name, _, _ in states]
    for vr, name in enumerate(names, start=len(variables)):
        ET.SubElement(ET.SubElement(model_variables, "ScalarVariable", name=name, valueReference=str(vr)), "Real")
    ET.SubElement(root, "ModelStructure")
    return ET.tostring(root, encoding="utf-8")
