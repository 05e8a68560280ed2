"""The four-corner vehicle behind the Vehicle4x4 slave."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from strut_physics.vehicle import CORNERS, Vehicle4x4, VehicleParameters

from .runtime import ModelAdapter

_DEFAULT_F_STATIC = VehicleParameters().static_force  # the start value of F_static in the table
_PARAMETERS = tuple(f.name for f in fields(VehicleParameters))
_FORCES = tuple(f"F_strut_{c}" for c in CORNERS)
_HEIGHTS = tuple(f"z_road_{c}" for c in CORNERS)
_RATES = tuple(f"v_road_{c}" for c in CORNERS)


class VehicleAdapter(ModelAdapter):
    def __init__(self, values: dict[str, Any], start_time: float, explicitly_set: frozenset[str]):
        chosen = {name: values[name] for name in _PARAMETERS}
        # F_static follows m_body g / 4 unless the master set it to something other than its start value.
        if "F_static" not in explicitly_set or chosen["F_static"] == _DEFAULT_F_STATIC:
            chosen["F_static"] = None
        self.car = Vehicle4x4(VehicleParameters(**chosen))
        self.car.t = start_time

    def initial_inputs(self) -> dict[str, Any]:
        # Unconnected strut forces hold the body in equilibrium.
        return {name: self.car.const.F_body for name in _FORCES}

    def _inputs(self, values: dict[str, Any]) -> tuple:
        return ([values[n] for n in _FORCES], [values[n] for n in _HEIGHTS], [values[n] for n in _RATES],
                values["steer"])

    def outputs(self, values: dict[str, Any], fresh: set[str]) -> dict[str, Any]:
        F, z, v, steer = self._inputs(values)
        if self.car.F_end is not None:  # after a step: the inputs not set since then as the step held them
            F = [F[i] if _FORCES[i] in fresh else self.car.F_end[i] for i in range(4)]
            z = [z[i] if _HEIGHTS[i] in fresh else z[i] + v[i] * self.car.h_prev for i in range(4)]
        return self.car.outputs(F, z, v, steer)

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        self.car.step(t, h, *self._inputs(values))

    def get_state(self) -> Any:
        return self.car.get_state()

    def set_state(self, state: Any) -> None:
        self.car.set_state(state)
