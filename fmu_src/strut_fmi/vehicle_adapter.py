"""The four-corner vehicle behind the Vehicle4x4 slave."""

from __future__ import annotations

from typing import Any

from strut_physics.vehicle import CORNERS, Vehicle4x4, VehicleParameters

from .body_adapter import BodyAdapter

_FORCES = tuple(f"F_strut_{c}" for c in CORNERS)
_HEIGHTS = tuple(f"z_road_{c}" for c in CORNERS)
_RATES = tuple(f"v_road_{c}" for c in CORNERS)


class VehicleAdapter(BodyAdapter):
    """The bodies' shared rules (F_static, the state) on four corners: a strut force and a road each."""

    parameters = VehicleParameters

    def make_body(self, params: VehicleParameters, values: dict[str, Any]) -> Vehicle4x4:
        return Vehicle4x4(params)

    def initial_inputs(self) -> dict[str, Any]:
        # Unconnected strut forces hold the body in equilibrium.
        return {name: self.body.const.F_body for name in _FORCES}

    def _inputs(self, values: dict[str, Any]) -> tuple:
        return ([values[n] for n in _FORCES], [values[n] for n in _HEIGHTS], [values[n] for n in _RATES],
                values["steer"])

    def outputs(self, values: dict[str, Any], fresh: set[str]) -> dict[str, Any]:
        F, z, v, steer = self._inputs(values)
        if self.body.F_end is not None:  # after a step: the inputs not set since then as the step held them
            F = [F[i] if _FORCES[i] in fresh else self.body.F_end[i] for i in range(4)]
            z = [z[i] if _HEIGHTS[i] in fresh else z[i] + v[i] * self.body.h_prev for i in range(4)]
        return self.body.outputs(F, z, v, steer)

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        self.body.step(t, h, *self._inputs(values))
