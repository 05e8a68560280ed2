"""The vehicle studies' words and figure: ``<out>/vehicle/`` for ``strut-cosim demo --vehicle``, and
the generated section of ``docs/vehicle.md``.

:func:`run_vehicle_studies` runs :mod:`cosim.studies.vehicle` on the Vehicle4x4 system and writes
``vehicle_studies.json`` (every case's numbers and the summary), ``vehicle_studies.md`` (the tables
and the claim's verdicts) and ``vehicle_tradeoff.png``. The Markdown is rendered from the JSON
alone (:func:`markdown`), so the docs' section is the committed results rendered, never typed:
``python -m cosim.studies.vehicle_report --docs`` runs the whole grid and rewrites
``reference_data/vehicle_studies.json``, the section of ``docs/vehicle.md`` between its markers and
``docs/figures/vehicle_tradeoff.png``.
"""

from __future__ import annotations

import argparse
import json
import math
import time as clock
from dataclasses import asdict
from pathlib import Path

from cosim.analysis import plots
from cosim.common.files import atomic_path
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.fmu.ssp import vehicle_system, write_ssp
from cosim.seed.reported import by_id
from cosim.studies import vehicle
from cosim.studies.vehicle import FIXED, GRID, NEAR, RIDE_LEAD_IN, VEHICLE_WIDTH, Grid

BEGIN, END = "<!-- vehicle-studies:begin (generated) -->", "<!-- vehicle-studies:end -->"
FIGURE = "vehicle_tradeoff.png"
DOCS_JSON = Path("reference_data") / "vehicle_studies.json"
ROAD_WORDS = {"belgian": "Belgian paving"}
DEG = 180.0 / math.pi


def system_file(folder: Path, fmu_dir: Path = DEFAULT_OUT, flavour: str = "native") -> Path:
    """The Vehicle4x4 ``.ssp`` of the built FMUs (built first if missing), in ``folder``."""
    fmus = ensure_built(Path(fmu_dir), flavour)
    return write_ssp(vehicle_system(), fmus, Path(folder) / "Vehicle4x4.ssp")


def study_data(ssp: Path, grid: Grid = GRID, jobs: int = 1, progress: bool = False) -> dict:
    """Run the grid; every case, the summary and the time it took, as JSON-ready data."""
    started, cpu = clock.perf_counter(), clock.process_time()
    results = vehicle.run_studies(ssp, grid, jobs, progress)
    data = {"grid": asdict(grid), "jobs": jobs, "wall_s": clock.perf_counter() - started,
            "cpu_s_main": clock.process_time() - cpu, "cases": [asdict(r) for r in results]}
    for case in data["cases"]:
        case["case"].pop("ssp", None)
    return data


def summary(data: dict) -> dict:
    """The summary and the claims of the cases in ``data`` (computed from them, not stored)."""
    return vehicle.summarise([vehicle.CaseResult(**c) for c in data["cases"]])


def run_vehicle_studies(out: Path, fmu_dir: Path = DEFAULT_OUT, flavour: str = "native", jobs: int = 2,
                        progress: bool = False, grid: Grid = GRID) -> tuple[Path, dict]:
    """``strut-cosim demo --vehicle``: the studies under ``<out>/vehicle/``; the Markdown's path and the data."""
    folder = Path(out) / "vehicle"
    folder.mkdir(parents=True, exist_ok=True)
    data = study_data(system_file(folder, fmu_dir, flavour), grid, jobs, progress)
    return write_outputs(folder, data), data


def write_outputs(folder: Path, data: dict) -> Path:
    with atomic_path(folder / "vehicle_studies.json") as partial:
        partial.write_text(json.dumps(data, indent=1), encoding="utf-8")
    tradeoff_figure(data, folder / FIGURE)
    with atomic_path(folder / "vehicle_studies.md") as partial:
        partial.write_text("# Vehicle studies\n\n" + markdown(data, FIGURE), encoding="utf-8")
    return folder / "vehicle_studies.md"


def tradeoff_figure(data: dict, path: Path) -> Path:
    settings = summary(data)["settings"]
    points = {s: (v["a_w"], v["ltr_mean"]) for s, v in settings.items()}
    groups = {s: "fixed valve state" if s in FIXED else "control" for s in settings}
    return plots.tradeoff(points, path, "ride: Wk-weighted RMS at the seat, geometric mean over the roads [m/s²]",
                          "handling: peak |LTR| in the lane change, mean over the speeds",
                          "ride against handling, one point per setting (lower left is better)", groups)


# -- the words ------------------------------------------------------------------------------------------
def _f(value, digits: int = 2) -> str:
    return "-" if value is None or (isinstance(value, float) and not math.isfinite(value)) else f"{value:.{digits}f}"


def _speed(value) -> str:
    return "-" if value is None else f"{value:g}"


def _summary_lines(data: dict) -> list[str]:
    lines = ["| setting | a_w [m/s²] | VDV [m/s^1.75] | pitch rate RMS [deg/s] | roll rate RMS [deg/s] | "
             "peak \\|LTR\\|, mean | no lift-off up to [km/h] | first lift-off [km/h] |",
             "|---|---|---|---|---|---|---|---|"]
    for s, v in data["settings"].items():
        lines.append(f"| {s} | {_f(v['a_w'], 3)} | {_f(v['vdv'], 3)} | {_f(v['pitch_rate_rms'] * DEG)} | "
                     f"{_f(v['roll_rate_rms'] * DEG)} | {_f(v['ltr_mean'], 3)} | {_speed(v['lift_off_free_kmh'])} | "
                     f"{_speed(v['lift_off_kmh'])} |")
    return lines


def _claim_lines(data: dict) -> list[str]:
    c, s = data["claims"], data["settings"]
    verdict = {True: "**holds**", False: "**does not hold**", None: "**not judged** (runs failed, below)"}
    lines = [f"- Ride: soft spring and semi-active damper best. Lowest a_w: {c['ride']['best']} "
             f"({_f(s[c['ride']['best']]['a_w'], 3)} m/s²)" +
             (f"; ride mode {_f(s['ride mode']['a_w'], 3)} m/s²" if "ride mode" in s else "") +
             f". {verdict[c['ride']['holds']]}." + _gain_words(c["ride"]),
             f"- Handling: both hard best. Lowest mean peak |LTR|: {c['handling']['best']} "
             f"({_f(s[c['handling']['best']]['ltr_mean'], 3)}), free of lift-off up to "
             f"{_speed(s[c['handling']['best']]['lift_off_free_kmh'])} km/h. {verdict[c['handling']['holds']]}."]
    if "combined" in c:
        ride, handling = (_f(_share(c["combined"][k])) for k in ("ride_share", "handling_share"))
        lines.append(f"- The combined strategy near both: it lies at {ride} of the others' range from the best a_w "
                     f"and at {handling} from the best mean |LTR| (near: at most {NEAR:g} on both). "
                     f"{verdict[c['combined']['holds']]}." + _switch_words(c["combined"]))
    return lines


def _switch_words(combined: dict) -> str:
    if "a_w_over_ride_mode" not in combined:
        return ""
    return (f" Against the two settings it switches between: its a_w differs from the ride mode's by "
            f"{_signed(combined['a_w_over_ride_mode'])}, its mean |LTR| from stiff/hard's by "
            f"{_signed(combined['ltr_over_stiff_hard'])}.")


def _mode_words(data: dict) -> str:
    """How long the combined strategy held handling mode on the roads and in the lane changes."""
    shares = {kind: [r["metrics"].get("handling_share") for r in data["cases"] if r["kind"] == kind
                     and r["case"]["setting"] == "combined" and not r["error"]] for kind in ("ride", "handling")}
    if not shares["ride"] or None in shares["ride"] or not shares["handling"]:
        return ""
    roads = ("never entered handling mode on the roads" if max(shares["ride"]) == 0.0 else
             f"held handling mode for at most {_pct(max(shares['ride']))} of the time on any road")
    return (f"The combined strategy {roads}, and held it for {_pct(min(shares['handling']))} to "
            f"{_pct(max(shares['handling']))} of each lane change.")


def _signed(share: float) -> str:
    return f"{100.0 * share + 0.0:+.1f} %"


def _share(value: float) -> float:
    """A share as printed: rounded to two places, never -0.00."""
    return round(value, 2) + 0.0


def _gain_words(ride: dict) -> str:
    if "semi_active_gain" not in ride:
        return ""
    return (f" The seed's own comparisons: the ride mode's a_w is {_pct(ride['semi_active_gain'])} below the hard "
            f"damper's (spring soft; the seed, one corner: {_seed('belgian_karnopp_improvement')}), and the soft "
            f"spring's {_pct(ride['soft_spring_gain'])} below the stiff one's (damper hard; the seed: "
            f"{_seed('belgian_spring_improvement')}).")


def _seed(result: str) -> str:
    seed = by_id(result)
    return f"{seed.value:g} {seed.unit}"


def _pct(share: float) -> str:
    return f"{100.0 * share:.0f} %"


def _deviation_words(data: dict) -> str:
    kept = [r["metrics"]["deviation"] for r in data["cases"]
            if r["kind"] == "handling" and not r["error"] and not r["metrics"]["rollover"]]
    if not kept:
        return ""
    inside = sum(r["metrics"].get("in_lanes", False) for r in data["cases"]
                 if r["kind"] == "handling" and not r["error"] and not r["metrics"]["rollover"])
    return (f"The steer is open loop (the inverse of the linear single-track model): where no rollover ends "
            f"the run, the vehicle leaves the centre line by {_f(min(kept))} to {_f(max(kept))} m, and {inside} of "
            f"these {len(kept)} runs stay inside the lanes (a vehicle {VEHICLE_WIDTH:g} m wide, the ISO 3888-1 "
            f"lane widths).")


def _ride_lines(data: dict) -> list[str]:
    settings = list(data["settings"])
    lines = ["| road | km/h | " + " | ".join(settings) + " |", "|---|---|" + "---|" * len(settings)]
    rows: dict = {}
    for r in (r for r in data["cases"] if r["kind"] == "ride"):
        cell = "failed" if r["error"] else f"{_f(r['metrics']['a_w'], 3)} / {_f(r['metrics']['vdv'], 2)}"
        rows.setdefault((r["case"]["road"], r["case"]["speed_kmh"]), {})[r["case"]["setting"]] = cell
    for (road, speed), cells in rows.items():
        name = ROAD_WORDS.get(road, f"ISO 8608 class {road}")
        lines.append(f"| {name} | {speed:g} | " + " | ".join(cells.get(s, "") for s in settings) + " |")
    return lines


def _handling_cell(r: dict) -> str:
    if r["error"]:
        return "failed"
    m = r["metrics"]
    mark = " rollover" if m["rollover"] else " lift-off" if m["lift_off"] else ""
    return f"{_f(m['roll_peak'] * DEG, 1)}° / {_f(m['ltr_peak'])}{mark}"


def _handling_lines(data: dict) -> list[str]:
    settings = list(data["settings"])
    lines = ["| km/h | peak a_y [m/s²] | " + " | ".join(settings) + " |", "|---|---|" + "---|" * len(settings)]
    rows: dict = {}
    for r in (r for r in data["cases"] if r["kind"] == "handling"):
        rows.setdefault(r["case"]["speed_kmh"], {})[r["case"]["setting"]] = r
    for speed, cells in rows.items():
        a_y = max((c["metrics"]["a_y_peak"] for c in cells.values() if not c["error"]), default=math.nan)
        lines.append(f"| {speed:g} | {_f(a_y, 1)} | " + " | ".join(
            _handling_cell(cells[s]) if s in cells else "" for s in settings) + " |")
    return lines


def _grid_words(data: dict) -> str:
    g = data["grid"]
    return (f"Grid: ride on {', '.join(ROAD_WORDS.get(r, 'class ' + r) for r in g['ride_roads'])} at "
            f"{', '.join(f'{v:g}' for v in g['ride_speeds_kmh'])} km/h, {g['ride_duration']:g} s each (the metrics "
            f"over the last {g['ride_duration'] - RIDE_LEAD_IN:g} s), road seed {g['seed']}; the lane change at "
            f"{', '.join(f'{v:g}' for v in g['dlc_speeds_kmh'])} km/h. {len(data['cases'])} runs in "
            f"{data['wall_s']:.0f} s wall-clock on {data['jobs']} worker process(es).")


def markdown(data: dict, figure: str) -> str:
    """The section: grid, summary table, the claim's verdicts, the figure, the tables per case."""
    data = {**data, **summary(data)}
    failed = [f for v in data["settings"].values() for f in v["failed"]]
    parts = [_grid_words(data), "", *_summary_lines(data), "", *_claim_lines(data), "",
             f"![ride against handling]({figure})", "",
             "Ride per case, a_w [m/s²] / VDV [m/s^1.75] at the seat:", "", *_ride_lines(data), "",
             "Double lane change per speed, peak roll / peak |LTR| (up to a rollover, where |LTR| reaches 1):",
             "", *_handling_lines(data), "", _deviation_words(data), "", _mode_words(data)]
    if failed:
        parts += ["", "Runs that failed:", "", *(f"- {f}" for f in failed)]
    return "\n".join(parts) + "\n"


def claim_line(data: dict) -> str:
    """One line for the command line: each part of the seed's claim and its verdict."""
    c = summary(data)["claims"]
    words = {"ride": "soft spring + semi-active damper best for ride", "handling": "both hard best for handling",
             "combined": "the combined strategy near both"}
    verdicts = {True: "holds", False: "does not hold", None: "not judged (runs failed)"}
    return "; ".join(f"{words[k]}: {verdicts[v['holds']]}" for k, v in c.items())


# -- the docs -------------------------------------------------------------------------------------------
def docs_section(doc: str, data: dict, figure: str) -> str:
    """``doc`` with the text between :data:`BEGIN` and :data:`END` replaced by the rendered data."""
    if BEGIN not in doc or END not in doc:
        raise ValueError(f"the document has no generated section: it needs the markers {BEGIN!r} and {END!r}")
    head, rest = doc.split(BEGIN, 1)
    return head + BEGIN + "\n" + markdown(data, figure) + END + rest.split(END, 1)[1]


def write_docs(root: Path, data: dict) -> None:
    """The committed results, the figure under ``docs/figures/`` and the section of ``docs/vehicle.md``."""
    root = Path(root)
    with atomic_path(root / DOCS_JSON) as partial:
        partial.write_text(json.dumps(data, indent=1), encoding="utf-8")
    tradeoff_figure(data, root / "docs" / "figures" / FIGURE)
    doc = root / "docs" / "vehicle.md"
    text = docs_section(doc.read_text(encoding="utf-8"), data, f"figures/{FIGURE}")
    with atomic_path(doc) as partial:
        partial.write_text(text, encoding="utf-8")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="the vehicle studies on the whole grid, written into the docs")
    parser.add_argument("--docs", action="store_true", help="rewrite reference_data/, docs/vehicle.md, docs/figures/")
    parser.add_argument("--render", action="store_true", help="only render docs/vehicle.md and the figure again "
                                                              "from reference_data/vehicle_studies.json")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", default="out")
    args = parser.parse_args(argv)
    if args.render:
        write_docs(Path("."), json.loads(DOCS_JSON.read_text(encoding="utf-8")))
    elif args.docs:
        folder = Path(args.out) / "vehicle"
        folder.mkdir(parents=True, exist_ok=True)
        write_docs(Path("."), study_data(system_file(folder), GRID, args.jobs, progress=True))
    else:
        print(run_vehicle_studies(Path(args.out), jobs=args.jobs, progress=True)[0])


if __name__ == "__main__":
    main()
