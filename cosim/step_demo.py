"""Preview of the main job: the seed's 30 mm step on the SDOF rig in its four passive states.

Runs the physics library directly (strut and sprung mass coupled as two co-simulation slaves at
1 ms), writes the time histories, a figure and a summary, and returns the summary rows. The
FMU-based programme (``strut-cosim demo`` after issues 3-5) replaces the direct calls by FMUs.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from strut_physics import RigParameters, SprungMass, Strut, StrutParameters
from strut_physics.sdof import simulate_cosim

from .signals import actuator_step

CONFIGURATIONS = {  # name: (spring_cmd, damper_cmd)
    "spring off, damper off": (0, 0),
    "spring off, damper on": (0, 1),
    "spring on, damper off": (1, 0),
    "spring on, damper on": (1, 1),
}


@dataclass
class StepSummary:
    configuration: str
    peak_overshoot_mm: float
    extrema_after_step: int
    damped_frequency_Hz: float  # nan when the response does not oscillate
    peak_force_kN: float


def summarise(name: str, result: dict, amplitude: float, t0: float) -> StepSummary:
    after = result["time"] > t0
    deviation = result["z_body"][after] - amplitude
    times = result["time"][after]
    slope = np.diff(deviation)
    turning = np.nonzero(np.sign(slope[1:]) != np.sign(slope[:-1]))[0] + 1
    # only extrema that stand out of the noise floor (0.5 mm) count as oscillation
    turning = [i for i in turning if abs(deviation[i]) > 5e-4]
    frequency = math.nan
    if len(turning) >= 2:
        half_periods = np.diff(times[turning])
        frequency = 1.0 / (2.0 * float(np.mean(half_periods)))
    return StepSummary(name, 1000.0 * max(0.0, float(deviation.max())), len(turning), frequency,
                       float(result["F"].max()) / 1000.0)


def run_step_programme(out_dir: Path, amplitude: float = 0.03, t_end: float = 6.0, h: float = 1e-3,
                       plot: bool = True) -> list[StepSummary]:
    out_dir.mkdir(parents=True, exist_ok=True)
    road = actuator_step(amplitude)
    results, summaries = {}, []
    for name, (spring, damper) in CONFIGURATIONS.items():
        strut = Strut(StrutParameters(spring_cmd_start=spring, damper_cmd_start=damper))
        result = simulate_cosim(strut, SprungMass(RigParameters()), road, t_end, h, spring, damper)
        results[name] = result
        summaries.append(summarise(name, result, amplitude, t0=0.1))
    _write_csv(out_dir / "step_response.csv", results)
    _write_summary(out_dir / "step_summary.md", summaries, amplitude)
    if plot:
        _plot(out_dir / "step_response.png", results, amplitude)
    return summaries


def _write_csv(path: Path, results: dict) -> None:
    names = list(results)
    columns = ["time", "z_road"] + [f"{key}[{i}]" for i in range(len(names)) for key in ("z_body", "F")]
    first = results[names[0]]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["# configurations: " + "; ".join(f"[{i}] {n}" for i, n in enumerate(names))])
        writer.writerow(columns)
        for k in range(len(first["time"])):
            row = [first["time"][k], first["z_road"][k]]
            for name in names:
                row += [results[name]["z_body"][k], results[name]["F"][k]]
            writer.writerow(f"{value:.9g}" for value in row)


def _write_summary(path: Path, summaries: list[StepSummary], amplitude: float) -> None:
    lines = [f"# {1000 * amplitude:g} mm step, SDOF rig (physics library, not yet the FMUs)", "",
             "| configuration | overshoot [mm] | extrema | damped frequency [Hz] | peak force [kN] |",
             "|---|---|---|---|---|"]
    for s in summaries:
        f = "no oscillation" if math.isnan(s.damped_frequency_Hz) else f"{s.damped_frequency_Hz:.2f}"
        lines.append(f"| {s.configuration} | {s.peak_overshoot_mm:.1f} | {s.extrema_after_step} | {f} | "
                     f"{s.peak_force_kN:.1f} |")
    lines += ["", "Seed (section 5.3): about 1.5 Hz spring on, about 1 Hz spring off; damper on settles "
              "within one cycle, damper off is underdamped. Damper tables are illustrative."]
    path.write_text("\n".join(lines) + "\n")


def _plot(path: Path, results: dict, amplitude: float) -> None:
    import matplotlib  # noqa: PLC0415 - heavy, only for the figure

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig, (ax_z, ax_f) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    first = next(iter(results.values()))
    ax_z.plot(first["time"], 1000 * first["z_road"], "k:", label="actuator")
    for name, result in results.items():
        ax_z.plot(result["time"], 1000 * result["z_body"], label=name)
        ax_f.plot(result["time"], result["F"] / 1000, label=name)
    ax_z.set_ylabel("body displacement [mm]")
    ax_z.set_title(f"{1000 * amplitude:g} mm step, SDOF rig, 3186 kg")
    ax_z.legend(fontsize=8)
    ax_z.grid(True)
    ax_f.set_ylabel("strut force [kN]")
    ax_f.set_xlabel("time [s]")
    ax_f.grid(True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
