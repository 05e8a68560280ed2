"""The quarter car (body, wheel, tyre) behind the QuarterCar slave."""

from __future__ import annotations

from typing import Any

from strut_physics.quarter_car import QuarterCar, QuarterCarParameters

from .runtime import ModelAdapter

_DEFAULT_F_STATIC = QuarterCarParameters().static_force  # the start value of F_static in the table


class QuarterCarAdapter(ModelAdapter):
    def __init__(self, values: dict[str, Any], start_time: float, explicitly_set: frozenset[str]):
        # F_static follows m_body g unless the master set it to something other than its start value.
        F_static = values["F_static"]
        if "F_static" not in explicitly_set or F_static == _DEFAULT_F_STATIC:
            F_static = None
        params = QuarterCarParameters(m_body=values["m_body"], m_wheel=values["m_wheel"], k_tyre=values["k_tyre"],
                                      c_tyre=values["c_tyre"], g=values["g"], F_static=F_static,
                                      max_step=values["max_step"])
        self.car = QuarterCar(params)
        self.car.t = start_time

    def initial_inputs(self) -> dict[str, Any]:
        # An unconnected strut force holds the body in equilibrium.
        return {"F_strut": self.car.params.static_force}

    def outputs(self, values: dict[str, Any], fresh: set[str]) -> dict[str, Any]:
        F_strut, z_road = values["F_strut"], values["z_road"]
        if self.car.F_end is not None:  # after a step: the inputs not set since then as the step held them
            if "F_strut" not in fresh:
                F_strut = self.car.F_end
            if "z_road" not in fresh:
                z_road = z_road + values["v_road"] * self.car.h_prev
        return self.car.outputs(F_strut, z_road, values["v_road"])

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        self.car.step(t, h, values["F_strut"], values["z_road"], values["v_road"])

    def get_state(self) -> Any:
        return self.car.get_state()

    def set_state(self, state: Any) -> None:
        self.car.set_state(state)
