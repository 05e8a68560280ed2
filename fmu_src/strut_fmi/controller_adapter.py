"""The control unit behind the StrutController slave."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from strut_physics.controller import ControllerParameters, StrutController

from .runtime import ModelAdapter


class ControllerAdapter(ModelAdapter):
    def __init__(self, values: dict[str, Any], start_time: float, explicitly_set: frozenset[str]):
        self.unit = StrutController(ControllerParameters(**{f.name: values[f.name]
                                                            for f in fields(ControllerParameters)}))

    def outputs(self, values: dict[str, Any], fresh: set[str]) -> dict[str, Any]:
        # The commands are states: decided in the last step, not fed through from the inputs.
        return self.unit.outputs()

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        self.unit.step(t, h, values)

    def get_state(self) -> Any:
        return self.unit.get_state()

    def set_state(self, state: Any) -> None:
        self.unit.set_state(state)
