"""The strut physics behind the HydroPneumaticStrut slave."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from strut_physics.parameters import StrutParameters
from strut_physics.strut import Strut

from .runtime import ModelAdapter
from .table import STRUT_OUTPUTS

_PARAMETERS = tuple(f.name for f in fields(StrutParameters))
_OUTPUTS = tuple(var.name for var in STRUT_OUTPUTS)


class StrutAdapter(ModelAdapter):
    def __init__(self, values: dict[str, Any], start_time: float, explicitly_set: frozenset[str]):
        params = StrutParameters.from_mapping({name: values[name] for name in _PARAMETERS})
        self.strut = Strut(params)
        self.strut.reset(start_time, values["x"], values["v"])

    def initial_inputs(self) -> dict[str, Any]:
        # Until the master commands the valves, they stay where the parameters started them.
        p = self.strut.params
        return {"spring_cmd": p.spring_cmd_start, "damper_cmd": p.damper_cmd_start}

    def outputs(self, values: dict[str, Any], fresh: set[str]) -> dict[str, Any]:
        x = values["x"]
        if "x" not in fresh and self.strut.x_end is not None:
            x = self.strut.x_end  # where the step carried x at rate v
        out = self.strut.outputs(x, values["v"])
        return {name: getattr(out, name) for name in _OUTPUTS}

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        self.strut.step(t, h, values["x"], values["v"], values["spring_cmd"], values["damper_cmd"])

    def get_state(self) -> Any:
        return self.strut.get_state()

    def set_state(self, state: Any) -> None:
        self.strut.set_state(state)
