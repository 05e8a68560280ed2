"""The seed-calibrated charge: fitted on one part of the seed's numbers, judged on the rest.

The rig's damper tables are lost (the built-in ones are illustrative), and the valve delay, the
thermal time constant and the friction are estimates. This fits their calibration factors (the
four damper-table scales, ``valve_delay_fraction``, ``tau_thermal``, ``F_coulomb``) to
:data:`FITTED_ON`: the four Belgian-paving RMS body accelerations (the median over 8 roads each)
and the two step frequencies of ``reference_data/seed_targets.toml``. The seed's other results
(:data:`HELD_OUT`: the two improvements, the ride height, the damping within one cycle, the sweep
resonance) are not fitted; at the fitted values they are predictions.

The fit is run once (``python -m cosim.studies.seed_calibration --jobs 2``, tens of minutes on two
cores); its outputs are committed: ``presets/seed_calibrated.toml`` (the identifiable values only,
for ``--params``; the parameters the targets cannot identify are listed in its header and keep
their defaults) and ``reference_data/seed_calibration.json`` (the fit's summary and the held-out
predictions), which the report reads. The FMU defaults stay the seed's.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from cosim.common.executors import ExecutorSpec
from cosim.common.files import atomic_path
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.studies.calibrate import parse_fit
from cosim.studies.targets import calibrate_targets, load_targets, model_values, subset

ROOT = Path(__file__).resolve().parents[2]
SEED_TARGETS = ROOT / "reference_data" / "seed_targets.toml"
PRESET = ROOT / "presets" / "seed_calibrated.toml"
SUMMARY = ROOT / "reference_data" / "seed_calibration.json"
FITTED_ON = ["belgian_rms_spring_off_damper_on", "belgian_rms_spring_on_damper_on",
             "belgian_rms_damper_on_spring_off", "belgian_rms_karnopp_spring_off",
             "step_fn_spring_on", "step_fn_spring_off"]
HELD_OUT = ["belgian_spring_improvement", "belgian_karnopp_improvement", "ride_height_raise",
            "step_damper_on_one_cycle", "step_damper_on_one_cycle_stiff", "sweep_resonance_band_soft_soft",
            "sweep_resonance_band_stiff_soft", "sweep_resonance_band_soft_hard", "sweep_resonance_band_stiff_hard"]
# Bounds: a factor 5 either way on the tables; the delay as its parameter's range; tau and the
# friction over what a strut of this size could have.
FITS = ["damper_scale_hard_compression=0.2:5", "damper_scale_hard_rebound=0.2:5",
        "damper_scale_soft_compression=0.2:5", "damper_scale_soft_rebound=0.2:5",
        "valve_delay_fraction=0:1", "tau_thermal=0.5:60", "F_coulomb=0:2000"]


def fit(out: Path, executor: ExecutorSpec, fmu_dir: Path = DEFAULT_OUT, progress: bool = False,
        max_runs: int = 200) -> dict:
    """Fit :data:`FITS` to :data:`FITTED_ON`; write the preset and the summary with the
    held-out predictions at the fitted values. Returns the summary."""
    targets = load_targets(SEED_TARGETS)
    result = calibrate_targets(subset(targets, FITTED_ON), Path(out), [parse_fit(f) for f in FITS],
                               executor=executor, fmu_dir=fmu_dir, progress=progress, max_runs=max_runs)
    report = json.loads((Path(out) / "calibration.json").read_text())
    fitted = {name: value for name, value in result.fitted.items() if value is not None}
    fmus = {k: str(Path(p).resolve()) for k, p in ensure_built(fmu_dir, "native").items()}
    held = subset(targets, HELD_OUT)
    at_defaults, at_fitted = model_values(held, [[{}], [fitted]], fmus, executor, progress)
    report["held_out"] = [{"name": t.name, "case": t.case, "over": t.over, "metric": t.metric, "value": t.value,
                           "tolerance": t.tolerance, "model_defaults": _finite(at_defaults[t.name]),
                           "model_calibrated": _finite(at_fitted[t.name])} for t in held.targets]
    report["fitted_on"] = FITTED_ON
    write_summary(report)
    write_preset(report)
    return report


def _finite(value: float):
    return value if math.isfinite(value) else None


def write_summary(report: dict) -> None:
    with atomic_path(SUMMARY) as partial:
        partial.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")


def write_preset(report: dict) -> None:
    """The preset: the identifiable fitted values as a ``[parameters]`` table; the others named
    in its header with the reason, keeping their defaults."""
    lines = ["# The seed-calibrated charge (cosim/studies/seed_calibration.py): "
             "`--params presets/seed_calibrated.toml`.",
             f"# Fitted on: {', '.join(report['fitted_on'])} (reference_data/seed_targets.toml);",
             "# the seed's other results are predictions at these values (reference_data/seed_calibration.json).",
             f"# The fit: {report['runs']} FMU runs, cost {report['cost_before']:.4g} -> {report['cost_after']:.4g}: "
             f"{report['message']}", "#", "# Not identified by these targets (they keep the FMU defaults):"]
    chosen = []
    for name, p in report["parameters"].items():
        if p["identifiable"]:
            chosen.append(f"{name} = {p['fitted']!r}  # standard error {p['standard_error']:.3g}, "
                          f"start {p['start']:g}")
        else:
            end = p["optimiser_end_point"]
            lines.append(f"#   {name} (the optimiser ended at {end:.4g}): {p['reason']}")
    if len(lines) == 6:
        lines.append("#   none")
    text = "\n".join(lines + ["", "[parameters]", *chosen]) + "\n"
    PRESET.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(PRESET) as partial:
        partial.write_text(text, encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="fit the seed-calibrated charge (tens of minutes)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("out") / "seed_calibration")
    parser.add_argument("--max-runs", type=int, default=200, help="most FMU runs per fitted target")
    parser.add_argument("--fmu-dir", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    report = fit(args.out, ExecutorSpec("local", args.jobs), args.fmu_dir, max_runs=args.max_runs)
    print(json.dumps({n: (p["fitted"], p["standard_error"]) for n, p in report["parameters"].items()}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
