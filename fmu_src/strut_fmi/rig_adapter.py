"""The seed's single-degree-of-freedom rig behind the SprungMassRig slave."""

from __future__ import annotations

import math
from typing import Any

from strut_physics.errors import InvalidInputError, InvalidParameterError
from strut_physics.rig import RigParameters, SprungMass

from .runtime import ModelAdapter

_DEFAULT_F_STATIC = RigParameters().static_force  # the start value of F_static in the table


class RigAdapter(ModelAdapter):
    def __init__(self, values: dict[str, Any], start_time: float, explicitly_set: frozenset[str]):
        # F_static follows m g unless the master set it to something other than its start value
        # (some masters set every parameter to its start value, which must not pin it).
        F_static = values["F_static"]
        if "F_static" not in explicitly_set or F_static == _DEFAULT_F_STATIC:
            F_static = None
        params = RigParameters(m=values["m"], g=values["g"], F_static=F_static,
                               F_bearing=values["F_bearing"], v_bearing=values["v_bearing"],
                               tau_actuator=values["tau_actuator"], F_actuator_max=values["F_actuator_max"])
        self.rig = SprungMass(params)
        for name in ("z_body_start", "v_body_start"):
            if not math.isfinite(values[name]):
                raise InvalidParameterError(f"parameter {name} = {values[name]!r} is not finite")
        self.rig.reset(values["z_body_start"], values["v_body_start"])
        self.rig.t = start_time

    def initial_inputs(self) -> dict[str, Any]:
        # An unconnected strut force holds the mass in equilibrium.
        return {"F_strut": self.rig.params.static_force}

    def outputs(self, values: dict[str, Any], fresh: set[str]) -> dict[str, Any]:
        F_strut, z_road = values["F_strut"], values["z_road"]
        if self.rig.F_end is not None:  # after a step: the inputs not set since then as the step held them
            if "F_strut" not in fresh:
                F_strut = self.rig.F_end
            if "z_road" not in fresh:
                z_road = z_road + values["v_road"] * self.rig.h_prev
        return self.rig.outputs(F_strut, z_road, values["v_road"])

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        for name, unit in (("z_road", "m"), ("v_road", "m/s")):
            if not math.isfinite(values[name]):
                raise InvalidInputError(f"input {name} = {values[name]!r} {unit} is not finite")
        self.rig.step(t, h, values["F_strut"])
        self.rig.step_actuator(h, values["z_road"], values["v_road"])

    def get_state(self) -> Any:
        return self.rig.get_state()

    def set_state(self, state: Any) -> None:
        self.rig.set_state(state)
