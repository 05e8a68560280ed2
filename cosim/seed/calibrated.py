"""The report's second column: the seed-calibrated charge beside the defaults.

``reference_data/seed_calibration.json`` is the committed output of the seed calibration
(``cosim/studies/seed_calibration.py``, run once: the fit takes tens of minutes): the targets it was
fitted on with the model's values after the fit, and the seed's other results predicted at the
fitted values. The report reads it rather than refitting; each cell says whether its number was
fitted or is a prediction. No file: no column.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from cosim.validation.validate import packaged_reference_data

# the copy shipped with the package (the clone's own reference_data/ in a source tree)
SUMMARY = packaged_reference_data() / "seed_calibration.json"

# The report's findings and the seed_targets.toml targets that answer them, with a short label each.
FINDING_TARGETS = {
    "step_fn_spring_off": [("step_fn_spring_off", "")],
    "step_fn_spring_on": [("step_fn_spring_on", "")],
    "step_damper_on_one_cycle": [("step_damper_on_one_cycle", "spring soft"),
                                 ("step_damper_on_one_cycle_stiff", "spring stiff")],
    "belgian_roughness_unit": [("belgian_rms_spring_off_damper_on", "soft/soft"),
                               ("belgian_rms_spring_on_damper_on", "stiff/soft"),
                               ("belgian_rms_damper_on_spring_off", "soft/hard"),
                               ("belgian_rms_karnopp_spring_off", "soft/Karnopp")],
    "belgian_spring_improvement": [("belgian_spring_improvement", "")],
    "belgian_karnopp_improvement": [("belgian_karnopp_improvement", "")],
    "ride_height_raise": [("ride_height_raise", "")],
    "sweep_resonance_band": [("sweep_resonance_band_soft_soft", "soft/soft"),
                             ("sweep_resonance_band_stiff_soft", "stiff/soft"),
                             ("sweep_resonance_band_soft_hard", "soft/hard"),
                             ("sweep_resonance_band_stiff_hard", "stiff/hard")],
}
SHORT = {"belgian_rms_spring_off_damper_on": "4 Belgian RMS", "step_fn_spring_on": "2 step f_n"}


def load_summary(path: Path | None = None) -> dict | None:
    """The committed summary, or None when there is none (or it cannot be read: the report goes on)."""
    try:
        return json.loads(Path(path or SUMMARY).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def fitted_on_words(summary: dict) -> str:
    names = summary.get("fitted_on", [])
    words = [SHORT[n] for n in names if n in SHORT]
    rest = [n for n in names if n not in SHORT and not n.startswith(("belgian_rms_", "step_fn_"))]
    return ", ".join(words + rest) or ", ".join(names)


def table_head(summary: dict) -> list[str]:
    """The report table's header with the column, fitted-on named."""
    state = "" if summary.get("success") else "; the fit stopped early: " + summary.get("message", "")
    parameters = summary.get("parameters", {})
    if parameters and not any(p.get("identifiable") for p in parameters.values()):
        state += "; no parameter identified: the values are the fit's end point, presets/seed_calibrated.toml"
    return [f"| result | seed | this model (defaults) | seed-calibrated (fitted on: {fitted_on_words(summary)}"
            f"{state}) | criterion | verdict |", "|---|---|---|---|---|---|"]


def _number(target: dict, value: float) -> str:
    if target.get("over"):
        return f"{(1.0 - value) * 100.0:.0f} % better"
    return {"f_n": f"{value:.2f} Hz", "rms_a_body": f"{value:.2f} m/s^2", "ride_height_rise": f"{value * 1e3:.1f} mm",
            "peak_after_one_cycle": f"{value * 100.0:.1f} % of the step",
            "resonance_frequency": f"{value:.2f} Hz"}.get(target["metric"], f"{value:.3g}")


def cell(finding_id: str, summary: dict | None) -> str:
    """The column's cell for one finding: the calibrated model's values, marked fitted or
    prediction; empty where the calibration has no target for the finding."""
    if summary is None or finding_id not in FINDING_TARGETS:
        return ""
    fitted = {t["name"]: (t, t.get("model_after")) for t in summary.get("targets", [])}
    held = {t["name"]: (t, t.get("model_calibrated")) for t in summary.get("held_out", [])}
    parts, kinds = [], []
    for name, label in FINDING_TARGETS[finding_id]:
        target, value = fitted.get(name) or held.get(name) or (None, None)
        if target is None:
            continue
        kinds.append("fitted" if name in fitted else "prediction")
        shown = "n/a" if value is None or not math.isfinite(value) else _number(target, value)
        parts.append(f"{label} {shown}".strip())
    if not parts:
        return ""
    kind = kinds[0] if len(set(kinds)) == 1 else "mixed"
    return "; ".join(parts) + f" (**{kind}**)"
