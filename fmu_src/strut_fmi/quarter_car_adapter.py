"""The quarter car (body, wheel, tyre) behind the QuarterCar slave."""

from __future__ import annotations

from typing import Any

from strut_physics.quarter_car import QuarterCar, QuarterCarParameters

from .body_adapter import BodyAdapter


class QuarterCarAdapter(BodyAdapter):
    parameters = QuarterCarParameters

    def make_body(self, params: QuarterCarParameters, values: dict[str, Any]) -> QuarterCar:
        return QuarterCar(params)  # its step checks F_strut, z_road and v_road itself
