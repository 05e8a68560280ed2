"""The ride-height rise of four spring laws over the same 16 runs (issue 20, seed 4.6.4).

Beside the two laws of the report (``ride-height``: the low-passed extension; ``ride-height-pressure``:
the seed's pressure law with a 2 bar dead band) it runs ``ride-height-oil`` (on the trapped oil,
each switch a valve delay ahead: :class:`cosim.harness.controllers.RideHeightTrappedOil`) and the
seed's pressure law as written, with no dead band (``ride-height-pressure-as-written``). Each law
runs on 8 roads at 20 km/h from both spring-valve start states (16 runs), damper soft; the rise
is the mean extension over the last 5 s less the passive run's on the same road, as the report's.
``python -m cosim.seed.trapped_oil`` writes ``reference_data/ride_height_laws.json``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from cosim.common.files import atomic_path
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.inputs import signals
from cosim.seed import realisations
from cosim.seed.realisations import RoadCase, Spread
from cosim.validation.validate import packaged_reference_data

LAWS = ("ride-height", "ride-height-pressure", "ride-height-oil", "ride-height-pressure-as-written")
STARTS = (0, 1)
SPEED_KMH = 20.0
RESULT = Path(__file__).resolve().parents[2] / "reference_data" / "ride_height_laws.json"


def cases(fmus: dict, n: int = realisations.REALISATIONS) -> list[RoadCase]:
    unit = signals.ROUGHNESS_UNIT
    laws = [RoadCase(SPEED_KMH, seed, law, "off", fmus, unit, {"strut.spring_cmd_start": start})
            for law in LAWS for start in STARTS for seed in range(n)]
    return laws + [RoadCase(SPEED_KMH, seed, "off", "off", fmus, unit) for seed in range(n)]


def rises(results: list) -> dict:
    """Each law's rise over its runs (a Spread, m), and its runs' failures."""
    passive = {r.case.seed: r.mean_x_end for r in results if r.case.spring == "off"}
    table = {}
    for law in LAWS:
        runs = [r for r in results if r.case.spring == law]
        table[law] = {"rise_m": Spread.of([r.mean_x_end - passive.get(r.case.seed, float("nan")) for r in runs]),
                      "closed_fraction": Spread.of([r.closed_fraction for r in runs]),
                      "errors": [r.error for r in runs if r.error]}
    return table


def compare(fmu_dir: Path = DEFAULT_OUT, jobs: int = realisations.JOBS, n: int = realisations.REALISATIONS,
            parameters: dict | None = None) -> dict:
    fmus = {k: str(Path(v).resolve()) for k, v in ensure_built(Path(fmu_dir), "native").items()}
    chosen = cases(fmus, n)
    if parameters:
        chosen = [RoadCase(c.speed_kmh, c.seed, c.spring, c.damper, c.fmus, c.roughness_unit,
                           {**parameters, **c.parameters}) for c in chosen]
    return rises(realisations.run_cases(chosen, jobs))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="the ride-height rise of four spring laws over 16 runs")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--fmu-dir", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    table = {"default delays": compare(args.fmu_dir, args.jobs),
             "instant valves": compare(args.fmu_dir, args.jobs, parameters={"valve_delay_fraction": 0.0})}
    text = json.dumps(table, indent=2, default=lambda s: s.__dict__)
    with atomic_path(RESULT) as partial:
        partial.write_text(text + "\n", encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


LAW_WORDS = {"ride-height": "height law (low-passed extension)",
             "ride-height-pressure": "pressure law (seed 4.6.4, 2 bar dead band)",
             "ride-height-oil": "trapped-oil law (switches a valve delay ahead)",
             "ride-height-pressure-as-written": "pressure law as written (no dead band)"}


def report_lines(path: Path | None = None) -> list[str]:
    """The report's section: the four laws' rise over the same 16 runs, with the default valve
    delays and with instant valves, from the committed results (none: no section)."""
    try:
        # the copy shipped with the package (the clone's own folder in a source tree)
        table = json.loads(Path(path or packaged_reference_data() / RESULT.name).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    lines = ["### Ride height: four laws over the same 16 runs", "",
             "8 roads at 20 km/h from both spring-valve start states, damper soft; the rise is the mean extension "
             "over the last 5 s less the passive run's on the same road, median (range) in mm "
             "(`python -m cosim.seed.trapped_oil`, `reference_data/ride_height_laws.json`). The seed: 25 mm. With "
             "instant valves the trapped-oil law still anticipates its 85/65 ms delays.", "",
             "| law | " + " | ".join(table) + " |", "|---" * (len(table) + 1) + "|"]
    for law in LAWS:
        cells = []
        for setting in table.values():
            rise = setting.get(law, {}).get("rise_m", {})
            cells.append(f"{rise['median'] * 1e3:.1f} ({rise['low'] * 1e3:.1f}-{rise['high'] * 1e3:.1f}), "
                         f"{rise['n']} runs" if rise.get("n") else "n/a")
        lines.append(f"| {LAW_WORDS[law]} | " + " | ".join(cells) + " |")
    return lines + [""]
