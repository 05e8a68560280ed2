"""The seed's two strut charges by name, as the parameter values where each differs from the FMU's
defaults (which are the SDOF rig's)."""

from __future__ import annotations

from dataclasses import asdict

from strut_physics.parameters import StrutParameters, characterisation_rig, sdof_rig

_DEFAULT = asdict(StrutParameters())


def _difference(parameters: StrutParameters) -> dict:
    return {name: value for name, value in asdict(parameters).items() if value != _DEFAULT[name]}


# sdof_rig: SDOFsim.m, 9.42 MPa, 0.35 l + 0.60 l, damper fitted (the FMU's defaults);
# characterisation_rig: hidropsim.m, 6.33 MPa, 0.33 l + 0.70 l, no damper.
PRESETS: dict[str, dict] = {"sdof_rig": _difference(sdof_rig()),
                            "characterisation_rig": _difference(characterisation_rig())}
DEFAULT_PRESET = "sdof_rig"


def preset(name: str, where: str = "preset") -> dict:
    """The strut parameter values of a named charge."""
    if name not in PRESETS:
        raise ValueError(f"{where} = {name!r} must be one of {list(PRESETS)}")
    return dict(PRESETS[name])
