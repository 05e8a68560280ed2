"""``modelDescription.xml`` from the variable table, for both flavours of the FMUs.

:func:`rewrite_model_description` adds every attribute the table knows (units and
``UnitDefinitions``, descriptions, min/max, variability, ``initial``, output dependencies,
``InitialUnknowns``) to a description that lists the variables: pythonfmu's for the Python
flavour, :func:`native_skeleton`'s for the native one. :func:`slave_metadata` reads the model's
description, author, licence and default experiment from its spec in ``strut_fmi/registry.py``,
which the Python slave script reads too, so both flavours declare them once, there.
"""

from __future__ import annotations

import datetime
from xml.dom import minidom
from xml.etree import ElementTree as ET

from strut_fmi import registry
from strut_fmi.units import BASE_UNITS, base_exponents

LOG_CATEGORIES = (
    ("logStatusWarning", "Log messages with fmi2Warning status."),
    ("logStatusDiscard", "Log messages with fmi2Discard status."),
    ("logStatusError", "Log messages with fmi2Error status."),
    ("logStatusFatal", "Log messages with fmi2Fatal status."),
    ("logAll", "Log all messages."),
)


class BuildError(RuntimeError):
    """The FMU could not be built or failed its checks."""


def _fmt(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.16g}"
    return str(value)


def _unit_definitions(variables) -> ET.Element:
    node = ET.Element("UnitDefinitions")
    for unit in sorted({v.unit for v in variables if v.unit}):
        unit_node = ET.SubElement(node, "Unit", name=unit)
        exponents = base_exponents(unit)
        ET.SubElement(unit_node, "BaseUnit", {b: str(exponents[b]) for b in BASE_UNITS if b in exponents})
    return node


def rewrite_model_description(xml_text: bytes, variables) -> bytes:
    """A model description with every attribute the table knows added."""
    root = ET.fromstring(xml_text)
    model_variables = root.find("ModelVariables")
    scalars = model_variables.findall("ScalarVariable")
    if [s.get("name") for s in scalars] != [v.name for v in variables]:
        raise BuildError("the model description lists the variables in another order than the table")
    for vr, (node, var) in enumerate(zip(scalars, variables)):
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
    root.insert(position, _unit_definitions(variables))
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    index = {v.name: i + 1 for i, v in enumerate(variables)}  # ModelStructure counts from 1
    outputs = ET.SubElement(structure, "Outputs")
    initial_unknowns = []
    for var in variables:
        if var.causality == "output":
            ET.SubElement(outputs, "Unknown", index=str(index[var.name]),
                          dependencies=" ".join(str(index[name]) for name in var.depends_on))
            initial_unknowns.append(var)
    if initial_unknowns:
        node = ET.SubElement(structure, "InitialUnknowns")
        for var in initial_unknowns:  # no dependencies attribute: may depend on every known
            ET.SubElement(node, "Unknown", index=str(index[var.name]))
    pretty = minidom.parseString(ET.tostring(root, encoding="utf-8")).toprettyxml(indent="  ", encoding="UTF-8")
    return b"\n".join(line for line in pretty.splitlines() if line.strip())


def spec_metadata(spec: registry.FmuSpec) -> dict[str, object]:
    """description, author, license, version and the default experiment of an FMU, from its spec."""
    experiment = spec.default_experiment
    return {"description": spec.description, "author": spec.author, "license": spec.license,
            "version": spec.version, "default_experiment": {
                "start_time": experiment.start_time, "stop_time": experiment.stop_time,
                "step_size": experiment.step_size}}


def slave_metadata(script: str) -> dict[str, object]:
    """:func:`spec_metadata` of the FMU whose slave script in ``strut_fmi/slaves`` is ``script``."""
    spec = next((s for s in registry.FMUS if s.slave_script == script), None)
    if spec is None:
        raise BuildError(f"{script}: no FMU in strut_fmi/registry.py has this slave script")
    return spec_metadata(spec)


def native_skeleton(model_identifier: str, guid: str, variables, metadata: dict, source_files: list[str],
                    generation_tool: str) -> bytes:
    """The native flavour's model description before :func:`rewrite_model_description`: the
    model's attributes, its capabilities, the source files and the variables by name and type."""
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model_identifier, "guid": guid,
        "description": metadata["description"], "author": metadata["author"], "license": metadata["license"],
        "version": metadata["version"], "generationTool": generation_tool,
        "generationDateAndTime": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "variableNamingConvention": "structured", "numberOfEventIndicators": "0"})
    cosim = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": model_identifier, "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
        "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true", "providesDirectionalDerivative": "false"})
    files = ET.SubElement(cosim, "SourceFiles")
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
    ET.SubElement(root, "ModelStructure")
    return ET.tostring(root, encoding="utf-8")
