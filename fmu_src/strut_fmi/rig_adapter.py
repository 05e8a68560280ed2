"""The seed's single-degree-of-freedom rig behind the SprungMassRig slave."""

from __future__ import annotations

from typing import Any

from strut_physics.rig import RigParameters, SprungMass

from .body_adapter import BodyAdapter, require_finite


class RigAdapter(BodyAdapter):
    parameters = RigParameters

    def make_body(self, params: RigParameters, values: dict[str, Any]) -> SprungMass:
        rig = SprungMass(params)
        require_finite(values, (("z_body_start", ""), ("v_body_start", "")), kind="parameter")
        rig.reset(values["z_body_start"], values["v_body_start"])
        return rig

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        # The rig's physics takes the strut force; the road moves the actuator, after the body's step.
        require_finite(values, (("z_road", "m"), ("v_road", "m/s")))
        self.body.step(t, h, values["F_strut"])
        self.body.step_actuator(h, values["z_road"], values["v_road"])
