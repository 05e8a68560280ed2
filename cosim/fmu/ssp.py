"""Systems of FMUs as SSP 1.0 files (``.ssp``): the named systems, writing them, reading them back checked.

An ``.ssp`` is a zip of ``SystemStructure.ssd`` (the components, their connectors and every
connection), the FMUs under ``resources/`` and one parameter set (``.ssv``) per component whose
parameters the system sets, bound to that component. The SSD carries the Open Simulation Platform's
``FixedStepAlgorithm`` annotation on its default experiment, so libcosim's
``CosimExecution.from_ssp_file`` runs the file as it is; its prefixes are the ones libcosim's SSP 1.0
reader expects (``ssd``, ``ssc``, ``ssv``, ``osp``).

Drive inputs. An input that no connection feeds is driven by the master: ``z_road``/``v_road``
(``z_road_c``/``v_road_c`` for corner c) from the road, ``steer`` from the manoeuvre; any other
one keeps its start value.
"""

from __future__ import annotations

import math
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import fmpy
from fmpy import read_model_description
from lxml import etree
from strut_fmi import registry
from strut_fmi.units import BASE_UNITS, base_exponents

from cosim.fmu.build import build_one
from cosim.fmu.hosting import KINDS
from cosim.fmu.model_description import BuildError
from cosim.fmu.native_build import build_native_one
from cosim.fmu.native_build_fmi3 import build_native_fmi3_one

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}
SSD_NAME = "SystemStructure.ssd"
FMU_TYPE = "application/x-fmu-sharedlibrary"
SCHEMA_DIR = Path(fmpy.__file__).resolve().parent / "ssp" / "schema"
CORNERS = ("fl", "fr", "rl", "rr")


class SspError(ValueError):
    """A system file that cannot be run; the message names the file and the element."""

    def __init__(self, file: str | Path, element: str, problem: str):
        self.file, self.element, self.problem = str(file), element, problem
        super().__init__(f"{file}: {element}: {problem}")


@dataclass(frozen=True)
class Component:
    name: str
    model: str                                   # model identifier (strut_fmi.registry)
    parameters: dict = field(default_factory=dict)  # the component's .ssv: name -> value


@dataclass(frozen=True)
class Connection:
    start: tuple[str, str]  # (component, output)
    end: tuple[str, str]    # (component, input)


@dataclass(frozen=True)
class System:
    name: str
    description: str
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]
    step_size: float = 1e-3
    stop_time: float = 10.0

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"system {self.name}: no component {name!r}")


# -- the named systems --------------------------------------------------------------------------------
def _strut_on(body: str, model: str, name: str, description: str) -> System:
    wiring = (Connection((body, "x"), ("strut", "x")), Connection((body, "v"), ("strut", "v")),
              Connection(("strut", "F"), (body, "F_strut")))
    return System(name, description, (Component("strut", "HydroPneumaticStrut"), Component(body, model)), wiring,
                  stop_time=2.0)


def vehicle_system(law: str = "combined") -> System:
    """Four struts on the Vehicle4x4, with the StrutController closing the valves' loop."""
    connections = []
    for c in CORNERS:
        strut = f"strut_{c}"
        connections += [Connection(("vehicle", f"x_{c}"), (strut, "x")),
                        Connection(("vehicle", f"v_{c}"), (strut, "v")),
                        Connection((strut, "F"), ("vehicle", f"F_strut_{c}")),
                        Connection(("controller", f"spring_cmd_{c}"), (strut, "spring_cmd")),
                        Connection(("controller", f"damper_cmd_{c}"), (strut, "damper_cmd"))]
        connections += [Connection(("vehicle", f"{q}_{c}"), ("controller", f"{q}_{c}")) for q in ("a_body", "x", "v")]
    connections.append(Connection(("vehicle", "a_y"), ("controller", "a_y")))
    components = (*(Component(f"strut_{c}", "HydroPneumaticStrut") for c in CORNERS),
                  Component("vehicle", "Vehicle4x4"), Component("controller", "StrutController", {"law": law}))
    return System("Vehicle4x4", "four hydro-pneumatic struts on a 4x4 vehicle, with the semi-active control unit",
                  components, tuple(connections))


SYSTEMS = {
    "rig": lambda: _strut_on("rig", "SprungMassRig", "StrutRig",
                             "the strut on the seed's single-degree-of-freedom rig"),
    "quarter-car": lambda: _strut_on("car", "QuarterCar", "StrutQuarterCar", "the strut in a quarter car"),
    "vehicle": vehicle_system,
}


def system(name: str) -> System:
    if name not in SYSTEMS:
        raise ValueError(f"--system {name!r}: choose one of {', '.join(SYSTEMS)} (or give an .ssp file to run)")
    made = SYSTEMS[name]()
    missing = [c.model for c in made.components if c.model not in {s.model_identifier for s in registry.FMUS}]
    if missing:
        raise ValueError(f"--system {name}: this build has no FMU {', '.join(sorted(set(missing)))}")
    return made


# -- building the FMUs and the file ---------------------------------------------------------------------
def build_fmus(identifiers: tuple[str, ...], out: Path, flavour: str = "native", fmi: int = 2) -> dict[str, Path]:
    """Build the FMUs of the registry named ``identifiers`` into ``out`` (one flavour, one FMI
    version: 3 is native only); their paths."""
    if flavour not in ("native", "python"):
        raise BuildError(f"flavour {flavour!r}: choose native or python")
    if fmi not in (2, 3) or isinstance(fmi, bool):
        raise BuildError(f"fmi = {fmi!r}: choose FMI version 2 or 3")
    if fmi == 3 and flavour != "native":
        raise BuildError(f"the {flavour} flavour is FMI 2.0 only (pythonfmu writes no FMI 3.0): use the native one")
    paths = {}
    for identifier in dict.fromkeys(identifiers):
        spec = registry.spec(identifier)
        if fmi == 3:
            paths[identifier] = build_native_fmi3_one(spec, Path(out)).fmu
        elif flavour == "native":
            paths[identifier] = build_native_one(spec, Path(out)).fmu
        else:
            paths[identifier] = build_one(spec, Path(out))
    return paths


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _type_element(parent, prefix: str, kind: str, unit: str = "", value=None):
    attributes = {"unit": unit} if unit and kind == "Real" else {}
    if value is not None:
        attributes["value"] = _xml_value(kind, value)
    return etree.SubElement(parent, _q(prefix, kind), attributes)


def _xml_value(kind: str, value) -> str:
    if kind == "Real":
        return repr(float(value))
    if kind == "Boolean":
        return "true" if value else "false"
    return str(int(value)) if kind == "Integer" else str(value)


def _component_element(elements, comp: Component, variables, fed: set) -> None:
    """A component with a connector per output and per connected input. An input no connection feeds
    has none: fmpy's simulate_ssp (0.3.32) would wire it to the source of the connector before it."""
    node = etree.SubElement(elements, _q("ssd", "Component"), name=comp.name, type=FMU_TYPE,
                            source=f"resources/{comp.model}.fmu")
    connectors = etree.SubElement(node, _q("ssd", "Connectors"))
    for var in variables:
        if var.causality == "output" or (var.causality == "input" and (comp.name, var.name) in fed):
            connector = etree.SubElement(connectors, _q("ssd", "Connector"), name=var.name, kind=var.causality)
            _type_element(connector, "ssc", var.type, var.unit)
    if comp.parameters:
        bindings = etree.SubElement(node, _q("ssd", "ParameterBindings"))
        etree.SubElement(bindings, _q("ssd", "ParameterBinding"), source=f"resources/{comp.name}.ssv")


def ssd_xml(sys_: System) -> bytes:
    """The SystemStructure.ssd of a system (SSP 1.0, with the OSP fixed-step annotation)."""
    root = etree.Element(_q("ssd", "SystemStructureDescription"), nsmap=NS, version="1.0", name=sys_.name,
                         generationTool="hydropneumatic-strut-fmu (cosim/fmu/ssp.py)")
    top = etree.SubElement(root, _q("ssd", "System"), name=sys_.name, description=sys_.description)
    elements = etree.SubElement(top, _q("ssd", "Elements"))
    units = set()
    for comp in sys_.components:
        variables = registry.spec(comp.model).variables
        _component_element(elements, comp, variables, {c.end for c in sys_.connections})
        units |= {v.unit for v in variables if v.unit and v.type == "Real" and v.causality != "parameter"}
    connections = etree.SubElement(top, _q("ssd", "Connections"))
    for c in sys_.connections:
        etree.SubElement(connections, _q("ssd", "Connection"), startElement=c.start[0], startConnector=c.start[1],
                         endElement=c.end[0], endConnector=c.end[1])
    unit_list = etree.SubElement(root, _q("ssd", "Units"))
    for unit in sorted(units):
        node = etree.SubElement(unit_list, _q("ssc", "Unit"), name=unit)
        exponents = base_exponents(unit)
        etree.SubElement(node, _q("ssc", "BaseUnit"), {b: str(exponents[b]) for b in BASE_UNITS if b in exponents})
    experiment = etree.SubElement(root, _q("ssd", "DefaultExperiment"), startTime="0.0",
                                  stopTime=repr(float(sys_.stop_time)))
    annotation = etree.SubElement(etree.SubElement(experiment, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                                  type="com.opensimulationplatform")
    algorithm = etree.SubElement(annotation, _q("osp", "Algorithm"))
    etree.SubElement(algorithm, _q("osp", "FixedStepAlgorithm"), baseStepSize=repr(float(sys_.step_size)))
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def ssv_xml(comp: Component) -> bytes:
    """The parameter set of one component: the values the system gives its parameters."""
    kinds = {v.name: v.type for v in registry.spec(comp.model).variables if v.causality == "parameter"}
    root = etree.Element(_q("ssv", "ParameterSet"), nsmap={"ssv": NS["ssv"], "ssc": NS["ssc"]}, version="1.0",
                         name=comp.name)
    parameters = etree.SubElement(root, _q("ssv", "Parameters"))
    for name, value in comp.parameters.items():
        if name not in kinds:
            raise BuildError(f"system component {comp.name}: {comp.model} has no parameter {name!r}")
        _type_element(etree.SubElement(parameters, _q("ssv", "Parameter"), name=name), "ssv", kinds[name],
                      value=value)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def schema_problems(ssd: bytes) -> list[str]:
    """What the SSP 1.0 schema (as fmpy ships it) finds wrong with an SSD; empty if it is valid."""
    import xmlschema  # noqa: PLC0415 - the [test] extra; only to validate

    schema = xmlschema.XMLSchema(str(SCHEMA_DIR / "SystemStructureDescription.xsd"))
    try:
        return [f"{error.path}: {error.reason}" for error in schema.iter_errors(ssd.decode("utf-8"))]
    except xmlschema.XMLResourceError as exc:  # not well-formed XML
        return [str(exc)]


def write_ssp(sys_: System, fmus: dict[str, Path], target: Path) -> Path:
    """Write the ``.ssp`` of a system with these FMUs (by model identifier); written whole, then renamed."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    missing = sorted({c.model for c in sys_.components} - set(fmus))
    if missing:
        raise BuildError(f"{target}: no FMU given for {missing}")
    with tempfile.NamedTemporaryFile(dir=target.parent, suffix=".part", delete=False) as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr(SSD_NAME, ssd_xml(sys_))
            for model in dict.fromkeys(c.model for c in sys_.components):
                zf.write(fmus[model], f"resources/{model}.fmu")
            for comp in sys_.components:
                if comp.parameters:
                    zf.writestr(f"resources/{comp.name}.ssv", ssv_xml(comp))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp.name, 0o666 & ~umask)  # a temporary file is private; the system file is not
    Path(tmp.name).replace(target)
    return target


def ssp_path(out: Path, system_name: str, fmi: int = 2) -> Path:
    """Where ``build --system`` writes a system's file: ``<out>/ssp/<System>.ssp`` with FMI 2.0
    FMUs, ``<out>/ssp/<System>-fmi3.ssp`` with FMI 3.0 ones."""
    return Path(out) / "ssp" / f"{system_name}{'-fmi3' if fmi == 3 else ''}.ssp"


def build_system(name: str, out: Path = Path("build"), flavour: str = "native", fmi: int = 2) -> Path:
    """``strut-cosim build --system NAME``: the FMUs it needs (``<out>/ssp/fmu/<flavour>/``, FMI
    3.0: ``native-fmi3/``), then the file (:func:`ssp_path`). The SSD is the same for both
    versions: SSP 1.0's connector types (``Real``, ``Integer``) name FMI 3.0's ``Float64`` and
    ``Int32`` at the same value references (docs/interface.md, "FMI 3.0")."""
    sys_ = system(name)
    folder = Path(out) / "ssp" / "fmu" / (flavour if fmi == 2 else f"{flavour}-fmi3")
    fmus = build_fmus(tuple(c.model for c in sys_.components), folder, flavour, fmi)
    return write_ssp(sys_, fmus, ssp_path(out, sys_.name, fmi))


# -- reading a file back, checked -----------------------------------------------------------------------
@dataclass
class LoadedSystem:
    """An ``.ssp`` extracted and checked: the system, where its FMUs are, their variables by name."""

    path: Path
    folder: Path
    system: System
    fmus: dict[str, Path]        # component -> FMU file
    variables: dict[str, dict]   # component -> {name: fmpy ScalarVariable}
    descriptions: dict[str, object] = field(default_factory=dict)  # component -> fmpy ModelDescription

    def driven_inputs(self) -> dict[str, list[str]]:
        """Per component, the inputs no connection feeds (the master drives or leaves them)."""
        fed = {c.end for c in self.system.connections}
        return {name: [v for v, var in variables.items() if var.causality == "input" and (name, v) not in fed]
                for name, variables in self.variables.items()}


def _ssd_root(path: Path, folder: Path):
    try:
        with zipfile.ZipFile(path) as zf:
            zf.extractall(folder)
    except (zipfile.BadZipFile, OSError) as exc:
        raise SspError(path, "the archive", f"cannot be read as an .ssp (zip): {exc}") from None
    ssd = folder / SSD_NAME
    if not ssd.exists():
        raise SspError(path, SSD_NAME, "missing: an .ssp holds its system in SystemStructure.ssd")
    try:
        return etree.parse(str(ssd)).getroot()
    except etree.XMLSyntaxError as exc:
        raise SspError(f"{path}!/{SSD_NAME}", "the XML", str(exc)) from None


def _read_component(where: str, node, folder: Path, descriptions: dict) -> tuple[Component, Path, dict]:
    """One component, checked; ``descriptions``: the model descriptions read so far, by FMU file
    (components of one FMU share one)."""
    name, source = node.get("name"), node.get("source", "")
    element = f"<ssd:Component name={name!r}>"
    fmu = folder / source
    if not source or not fmu.is_file():
        raise SspError(where, element, f"source {source!r}: no such FMU in the archive")
    if fmu not in descriptions:
        descriptions[fmu] = read_model_description(str(fmu))
    md = descriptions[fmu]
    variables = {v.name: v for v in md.modelVariables}
    for connector in node.iterfind("ssd:Connectors/ssd:Connector", NS):
        _check_connector(where, element, connector, variables)
    parameters = {}
    for binding in node.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        parameters.update(_read_ssv(folder, binding.get("source", ""), f"{where} {element}", name, variables))
    return Component(name, md.coSimulation.modelIdentifier, parameters), fmu, variables


def _check_connector(where: str, element: str, connector, variables: dict) -> None:
    name = connector.get("name")
    here = f"{element} <ssd:Connector name={name!r}>"
    var = variables.get(name)
    if var is None:
        raise SspError(where, here, "the FMU has no such variable")
    if connector.get("kind") != var.causality:
        raise SspError(where, here, f"kind {connector.get('kind')!r}, but the FMU's {name} is an {var.causality}")
    typed = next(iter(connector), None)
    if typed is not None and etree.QName(typed).localname in ("Real",) and typed.get("unit") not in (None, var.unit):
        raise SspError(where, here, f"unit {typed.get('unit')!r} does not match the FMU's {var.unit!r}")


def _read_ssv(folder: Path, source: str, where: str, component: str, variables: dict) -> dict:
    path = folder / source
    if not source or not path.is_file():
        raise SspError(where, f"<ssd:ParameterBinding source={source!r}>", "no such parameter set in the archive")
    values = {}
    for parameter in etree.parse(str(path)).getroot().iterfind("ssv:Parameters/ssv:Parameter", NS):
        name = parameter.get("name")
        typed = next(iter(parameter))
        archive = where.split("!/")[0]
        values[name] = _check_parameter(f"{archive}!/{source}", name, etree.QName(typed).localname,
                                        typed.get("value"), variables.get(name))
    return values


def _check_parameter(source: str, name: str, kind: str, text: str, var) -> object:
    element = f"<ssv:Parameter name={name!r}>"
    if var is None or var.causality != "parameter":
        raise SspError(source, element, "the component's FMU has no such parameter")
    if kind != KINDS.get(var.type, var.type):  # an FMI 3.0 FMU's Float64 and Int32: SSP 1.0's Real and Integer
        raise SspError(source, element, f"a {kind} value for the FMU's {var.type} parameter")
    value = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true", "String": str}[kind](text)
    if kind in ("Real", "Integer"):
        low = float(var.min) if var.min is not None else -math.inf
        high = float(var.max) if var.max is not None else math.inf
        if not (low <= value <= high):
            raise SspError(source, element, f"value {value!r} {var.unit or ''} is outside the FMU's range "
                           f"[{var.min}, {var.max}]".replace("  ", " "))
    return value


def _read_connection(where: str, node, variables: dict) -> Connection:
    start = (node.get("startElement"), node.get("startConnector"))
    end = (node.get("endElement"), node.get("endConnector"))
    element = f"<ssd:Connection {start[0]}.{start[1]} -> {end[0]}.{end[1]}>"
    found = []
    for (comp, connector), causality in ((start, "output"), (end, "input")):
        if comp not in variables:
            raise SspError(where, element, f"no component {comp!r} in the system")
        var = variables[comp].get(connector)
        if var is None or var.causality != causality:
            raise SspError(where, element, f"{comp} has no {causality} {connector!r}")
        found.append(var)
    if KINDS.get(found[0].type, found[0].type) != KINDS.get(found[1].type, found[1].type):  # FMI 3.0's in FMI 2.0's
        raise SspError(where, element, f"a {found[0].type} output into a {found[1].type} input")
    if (found[0].unit or "") != (found[1].unit or ""):
        raise SspError(where, element, f"unit mismatch: {found[0].unit!r} into {found[1].unit!r}")
    return Connection(start, end)


def _fixed_step(where: str, root) -> float:
    step = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    if step is None:
        raise SspError(where, "<ssd:DefaultExperiment>", "no OSP FixedStepAlgorithm annotation: no step size")
    return float(step.get("baseStepSize"))


def read_ssp(path: Path, folder: Path) -> LoadedSystem:
    """Extract an ``.ssp`` into ``folder`` and check it: every FMU, connector, connection and parameter."""
    path = Path(path)
    if not path.is_file():
        raise SspError(path, "the file", "does not exist")
    root = _ssd_root(path, Path(folder))
    where = f"{path}!/{SSD_NAME}"
    top = root.find("ssd:System", NS)
    if top is None:
        raise SspError(where, "<ssd:SystemStructureDescription>", "no <ssd:System>")
    components, fmus, variables, descriptions = [], {}, {}, {}
    for node in top.iterfind("ssd:Elements/ssd:Component", NS):
        comp, fmus[comp.name], variables[comp.name] = _read_component(where, node, Path(folder), descriptions)
        components.append(comp)
    connections = tuple(_read_connection(where, node, variables)
                        for node in top.iterfind("ssd:Connections/ssd:Connection", NS))
    experiment = root.find("ssd:DefaultExperiment", NS)
    stop = float(experiment.get("stopTime", 10.0)) if experiment is not None else 10.0
    sys_ = System(top.get("name", ""), top.get("description", ""), tuple(components), connections,
                  _fixed_step(where, root), stop)
    return LoadedSystem(path, Path(folder), sys_, fmus, variables, {c: descriptions[f] for c, f in fmus.items()})
