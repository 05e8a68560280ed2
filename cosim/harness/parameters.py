"""Parameters of a run: routed to the FMU that has each, from the command line or a sidecar.

``--param NAME=VALUE`` goes to whichever FMU of the set-up declares ``NAME``; a name that both
declare must be qualified as ``strut.NAME`` or ``rig.NAME``. A name no FMU has is refused by
name, with what each FMU does have.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from strut_fmi.table import RIG_VARIABLES, STRUT_VARIABLES

QUALIFIERS = ("strut", "rig")


@dataclass
class ParameterSet:
    """Parameter values for each FMU of a run, by role."""

    strut: dict = field(default_factory=dict)
    rig: dict = field(default_factory=dict)

    def as_dict(self) -> dict[str, dict]:
        return {"strut": dict(self.strut), "rig": dict(self.rig)}


def split_qualified(parameters: dict) -> tuple[dict, dict[str, dict]]:
    """Unqualified names, and ``strut.``/``rig.`` names by their role."""
    plain, qualified = {}, {role: {} for role in QUALIFIERS}
    for key, value in parameters.items():
        role, dot, name = str(key).partition(".")
        if dot:
            if role not in QUALIFIERS or not name:
                raise ValueError(f"parameter {key!r}: qualify a name as strut.NAME or rig.NAME")
            qualified[role][name] = value
        else:
            plain[key] = value
    return plain, qualified


def route_parameters(layers: dict | list[dict], instances: dict) -> ParameterSet:
    """Each value to the FMU (``instances``: role -> FmuInstance) that declares it as a parameter.

    ``layers``: one mapping, or several applied in order (a preset, a sidecar, the command line),
    a later value of the same parameter winning however it is qualified."""
    routed = ParameterSet()
    for layer in [layers] if isinstance(layers, dict) else layers:
        one = _route_one(layer, instances)
        routed.strut.update(one.strut)
        routed.rig.update(one.rig)
    return routed


def _route_one(parameters: dict, instances: dict) -> ParameterSet:
    declared = {role: {name for name, var in instance.variables.items() if var.causality == "parameter"}
                for role, instance in instances.items()}
    plain, qualified = split_qualified(parameters)
    routed = {role: {} for role in QUALIFIERS}
    for role, values in qualified.items():
        if values and role not in instances:
            raise ValueError(f"parameters {sorted(values)} are for the {role} FMU, which this run does not use")
        for name, value in values.items():
            if name not in declared[role]:
                raise ValueError(f"the {role} FMU has no parameter {name!r}; its parameters are "
                                 f"{sorted(declared[role])}")
            routed[role][name] = value
    for name, value in plain.items():
        owners = [role for role in instances if name in declared[role]]
        if not owners:
            known = "; ".join(f"{role}: {sorted(names)}" for role, names in declared.items())
            raise ValueError(f"no FMU of this run has a parameter {name!r} ({known})")
        if len(owners) > 1:
            raise ValueError(f"parameter {name!r} belongs to {' and '.join(owners)}: write "
                             + " or ".join(f"{role}.{name}" for role in owners))
        routed[owners[0]][name] = value
    return ParameterSet(routed["strut"], routed["rig"])


def load_parameters_file(path: Path | str, option: str = "--params") -> dict:
    """A parameters file (``--params FILE``): a JSON or TOML table ``{NAME: VALUE}`` of numbers,
    booleans and strings, names as for ``--param`` (``strut.NAME``/``rig.NAME`` where both FMUs
    have one). A JSON file may hold the table under a ``parameters`` key (what ``strut-cosim
    calibrate`` writes beside its fitted values). Refused with the file's name when unreadable or
    when a value is not a plain number, boolean or string; unknown names are refused when routed."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise OSError(f"{option} {path}: cannot read it ({exc.strerror or exc})") from None
    try:
        table = tomllib.loads(text) if path.suffix.lower() == ".toml" else json.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        kind = "TOML" if path.suffix.lower() == ".toml" else "JSON"
        raise ValueError(f"{option} {path}: not valid {kind} ({exc})") from None
    if isinstance(table, dict) and set(table) >= {"parameters"} and isinstance(table["parameters"], dict):
        table = table["parameters"]
    if not isinstance(table, dict):
        raise ValueError(f"{option} {path}: must hold a table of NAME = VALUE, not {type(table).__name__}")
    for name, value in table.items():
        plain = isinstance(value, (bool, int, str)) or (isinstance(value, float) and math.isfinite(value))
        if not plain:
            raise ValueError(f"{option} {path}: parameter {name!r} = {value!r} must be a finite number, a boolean "
                             f"or a string")
    try:
        plain, qualified = split_qualified(table)
    except ValueError as exc:  # a bad qualifier, named with the file
        raise ValueError(f"{option} {path}: {exc}") from None
    declared = {"strut": {v.name for v in STRUT_VARIABLES if v.causality == "parameter"},
                "rig": {v.name for v in RIG_VARIABLES if v.causality == "parameter"}}
    unknown = [f"{role}.{name}" for role, names in qualified.items() for name in names if name not in declared[role]]
    unknown += [name for name in plain if not any(name in names for names in declared.values())]
    if unknown:
        raise ValueError(f"{option} {path}: no FMU has the parameter(s) {unknown}")
    return dict(table)
