"""What the bodies that carry the strut share: the SprungMassRig, the QuarterCar and the bodies
that follow. Each is driven by the strut force ``F_strut`` and the road (``z_road``, ``v_road``).

:class:`BodyAdapter` holds the rules they have in common:

- the static force: ``F_static`` follows the body's weight unless the master set it to something
  other than its start value (some masters set every parameter to its start value, which must
  not pin it);
- until the master connects ``F_strut``, it holds the body in equilibrium;
- the input hold: after a step, an input not set since then is taken where the step held it
  (``F_strut`` at the force the step reached, ``z_road`` carried on at ``v_road``);
- the checks of finite inputs and start values, named and valued in the message.

A body names its parameter dataclass (``parameters``: every field is a parameter of its table,
``F_static`` among them, None = follows the weight) and builds its physics (:meth:`make_body`).
The physics object offers ``params.static_force``, ``F_end`` (None before the first step),
``h_prev``, ``t``, ``outputs(F_strut, z_road, v_road)``, ``get_state()`` and ``set_state()``.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

from strut_physics.errors import InvalidInputError, InvalidParameterError

from .runtime import ModelAdapter


def require_finite(values: dict[str, Any], names: tuple[tuple[str, str], ...], kind: str = "input") -> None:
    """Refuse a non-finite value of one of ``names`` (pairs of name and unit), naming it."""
    error = InvalidInputError if kind == "input" else InvalidParameterError
    for name, unit in names:
        if not math.isfinite(values[name]):
            raise error(f"{kind} {name} = {values[name]!r} {unit} is not finite".replace("  ", " "))


class BodyAdapter(ModelAdapter):
    parameters: type  # the body's parameter dataclass

    def __init__(self, values: dict[str, Any], start_time: float, explicitly_set: frozenset[str]):
        settings = {f.name: values[f.name] for f in fields(self.parameters)}
        settings["F_static"] = self.static_force_setting(values["F_static"], explicitly_set)
        self.body = self.make_body(self.parameters(**settings), values)
        self.body.t = start_time

    def static_force_setting(self, F_static: float, explicitly_set: frozenset[str]) -> float | None:
        """The ``F_static`` the parameters get: None (follows the weight) unless the master set another value."""
        if "F_static" not in explicitly_set or F_static == self.parameters().static_force:
            return None
        return F_static

    def make_body(self, params: Any, values: dict[str, Any]) -> Any:
        """The body's physics from its parameters (``values``: the other parameters, start values)."""
        raise NotImplementedError

    def initial_inputs(self) -> dict[str, Any]:
        # An unconnected strut force holds the body in equilibrium.
        return {"F_strut": self.body.params.static_force}

    def outputs(self, values: dict[str, Any], fresh: set[str]) -> dict[str, Any]:
        F_strut, z_road = values["F_strut"], values["z_road"]
        if self.body.F_end is not None:  # after a step: the inputs not set since then as the step held them
            if "F_strut" not in fresh:
                F_strut = self.body.F_end
            if "z_road" not in fresh:
                z_road = z_road + values["v_road"] * self.body.h_prev
        return self.body.outputs(F_strut, z_road, values["v_road"])

    def step(self, t: float, h: float, values: dict[str, Any]) -> None:
        self.body.step(t, h, values["F_strut"], values["z_road"], values["v_road"])

    def get_state(self) -> Any:
        return self.body.get_state()

    def set_state(self, state: Any) -> None:
        self.body.set_state(state)
