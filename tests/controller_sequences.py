"""Input sequences for the control unit's tests, and the decisions of the harness's laws
(cosim/harness/controllers.py) on them: the reference the unit and its FMUs must equal."""

import math

import numpy as np

from cosim.harness import controllers as harness
from strut_physics.controller import CORNERS

H = 1e-3
DAMPER_BAND = {"karnopp": 0.02, "hoelscher-huang": 0.1, "rakheja-sankar": 0.001}
SPRING_BAND = {"karnopp": 0.001, "acceleration": 0.002}


def corner_sequences(n: int, seed: int) -> dict[str, np.ndarray]:
    """Body accelerations, strut displacements and rates with many sign changes, for four corners."""
    rng = np.random.default_rng(seed)
    t = H * np.arange(n)
    out = {}
    for c in CORNERS:
        for name, scale in (("a_body", 2.0), ("x", 0.02), ("v", 0.2)):
            f = rng.uniform(0.5, 8.0, 3)
            phase = rng.uniform(0, 2 * np.pi, 3)
            out[f"{name}_{c}"] = scale * (np.sin(2 * np.pi * f[:, None] * t + phase[:, None]).sum(axis=0)
                                          + 0.3 * rng.standard_normal(n))
    out["steer"] = np.zeros(n)
    out["a_y"] = np.zeros(n)
    return out


def harness_law(damper: str | None, spring: str | None, dead_band: float, spring_dead_band: float, dwell: float):
    parts = []
    if spring is not None:
        parts.append(harness.SPRING_LAWS[spring](dead_band=spring_dead_band, min_dwell=dwell))
    if damper is not None:
        parts.append(harness.DAMPER_LAWS[damper](dead_band=dead_band, min_dwell=dwell))
    return parts[0] if len(parts) == 1 else harness.Combined(*parts)


def harness_decisions(seq, n, damper, spring, dead_band=0.0, spring_dead_band=0.0, dwell=0.05, f_body=0.2):
    """controllers.py per corner: its Estimator's body velocity, the strut's own v as v_rel."""
    out = {}
    for c in CORNERS:
        law = harness_law(damper, spring, dead_band, spring_dead_band, dwell)
        law.reset(0.0, H)
        estimator = harness.Estimator(H, f_body=f_body)
        rows = []
        for k in range(n):
            a, x, v = seq[f"a_body_{c}"][k], seq[f"x_{c}"][k], seq[f"v_{c}"][k]
            v_body, _ = estimator.update(a, x)
            command = law.update(harness.Measurement(k * H, a, x, math.nan, math.nan, v_body, v, 0, 0))
            rows.append((command.spring_cmd, command.damper_cmd))
        out[c] = rows
    return out


