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
    calibrate_targets(subset(load_targets(SEED_TARGETS), FITTED_ON), Path(out), [parse_fit(f) for f in FITS],
                      executor=executor, fmu_dir=fmu_dir, progress=progress, max_runs=max_runs)
    return finish(out, executor, fmu_dir, progress)


def charge(report: dict) -> dict:
    """The charge the fit arrived at: every fitted parameter's end point (the preset marks those the
    targets do not identify), so the preset reproduces the fitted column and the predictions."""
    return {name: p["optimiser_end_point"] for name, p in report["parameters"].items()}


def finish(out: Path, executor: ExecutorSpec, fmu_dir: Path = DEFAULT_OUT, progress: bool = False) -> dict:
    """From the fit's ``calibration.json`` in ``out``: the held-out results predicted at the
    charge; write the summary and the preset."""
    report = json.loads((Path(out) / "calibration.json").read_text())
    fmus = {k: str(Path(p).resolve()) for k, p in ensure_built(fmu_dir, "native").items()}
    held = subset(load_targets(SEED_TARGETS), HELD_OUT)
    predicted = model_values(held, [[charge(report)]], fmus, executor, progress)[0]
    report["held_out"] = [{"name": t.name, "case": t.case, "over": t.over, "metric": t.metric, "value": t.value,
                           "tolerance": t.tolerance, "model_calibrated": _finite(predicted[t.name])}
                          for t in held.targets]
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
    """The preset: the charge (:func:`charge`) as a ``[parameters]`` table, each value marked
    identified (with its standard error) or NOT IDENTIFIED (with the reason)."""
    lines = ["# The seed-calibrated charge (cosim/studies/seed_calibration.py): "
             "`--params presets/seed_calibrated.toml`.",
             f"# Fitted on: {', '.join(report['fitted_on'])} (reference_data/seed_targets.toml);",
             "# the seed's other results are predictions at these values (reference_data/seed_calibration.json).",
             f"# The fit: {report['runs']} FMU runs, cost {report['cost_before']:.4g} -> {report['cost_after']:.4g}: "
             f"{report['message']}", "#",
             "# Each value is the fit's end point. A value marked NOT IDENTIFIED is one these targets cannot fix:",
             "# the charge reproduces the fit, but that parameter's value is not a measurement of it."]
    chosen = []
    for name, p in report["parameters"].items():
        why = (f"identified: standard error {p['standard_error']:.3g}" if p["identifiable"]
               else f"NOT IDENTIFIED: {p['reason']}")
        chosen.append(f"{name} = {p['optimiser_end_point']!r}  # start {p['start']:g}; {why}")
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
    parser.add_argument("--finish", action="store_true", help="only predict from a finished fit's calibration.json")
    args = parser.parse_args(argv)
    executor = ExecutorSpec("local", args.jobs)
    report = (finish(args.out, executor, args.fmu_dir) if args.finish
              else fit(args.out, executor, args.fmu_dir, max_runs=args.max_runs))
    print(json.dumps({n: (p["fitted"], p["standard_error"]) for n, p in report["parameters"].items()}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
