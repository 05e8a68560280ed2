"""``strut-cosim demo``: the seed's programme on the FMUs, and ``report.md`` that puts each result
beside the seed's number with a verdict.

Stages run one after the other; a stage that raises is reported as an error and the others still
run, so nothing computed is lost. Every run is written under ``<out>/runs/`` (Parquet results
with JSON sidecars) and the figures under ``<out>/``.
"""

from __future__ import annotations

import sys
import time as wallclock
import traceback
from datetime import datetime, timezone
from pathlib import Path

from cosim.seed import reproduce
from cosim.common.machine import machine
from cosim.seed.reproduce import Finding

STAGES = (
    ("steps (43 mm, four passive states, and a near-isothermal check)", reproduce.step_findings),
    ("Belgian paving at 25 km/h (damper on, spring off/on; Karnopp)", reproduce.belgian_findings),
    ("sine sweep 0.1-15 Hz (four passive states)", reproduce.sweep_findings),
    ("ride height over Belgian paving at 20 km/h", reproduce.ride_height_findings),
    ("polytropic exponent and thermal damping (real gas and anelastic)", reproduce.polytropic_findings),
)


def run_demo(out: Path = Path("out"), fmu_dir: Path | None = None, progress: bool = True,
             log=print) -> tuple[Path, list[Finding], list[str]]:
    """Run every stage, write ``<out>/report.md``; returns the report, the findings and the errors."""
    from cosim.fmu.build import DEFAULT_OUT  # noqa: PLC0415
    from cosim.fmu.hosting import ensure_built  # noqa: PLC0415

    out = Path(out)
    fmu_dir = Path(fmu_dir or DEFAULT_OUT)
    started, started_epoch = wallclock.perf_counter(), wallclock.time()
    log(f"FMUs: {fmu_dir} (built if missing)")
    ensure_built(fmu_dir)
    settings = {"fmu_dir": fmu_dir, "fmt": "parquet"}
    stages = STAGES
    findings: list[Finding] = []
    errors: list[str] = []
    for i, (title, stage) in enumerate(stages, 1):
        log(f"[{i}/{len(stages)}] {title} ...")
        t0 = wallclock.perf_counter()
        try:
            found = stage(out / "runs", progress=progress, **settings)
        except Exception as exc:  # noqa: BLE001 - report it and go on with the other stages
            errors.append(f"{title}: {type(exc).__name__}: {exc}")
            log(f"    error: {type(exc).__name__}: {exc}")
            traceback.print_exc(file=sys.stderr)
            continue
        findings.extend(found)
        for f in found:
            verdict = "info" if f.passed is None else ("pass" if f.passed else "FAIL")
            log(f"    {verdict:4s}  {f.title}: {f.ours}")
        log(f"    ({wallclock.perf_counter() - t0:.0f} s)")
    speeds = _run_speeds(out / "runs", since=started_epoch)
    findings.append(reproduce.speed_finding(speeds))
    wall = wallclock.perf_counter() - started
    report = write_report(out / "report.md", findings, errors, wall)
    return report, findings, errors


def _run_speeds(folder: Path, since: float = 0.0) -> list[float]:
    """The speeds of the SDOF runs written since ``since`` (epoch s), from their sidecars; runs left
    in the folder by an earlier demo do not count."""
    import json  # noqa: PLC0415

    speeds = []
    for side in sorted(Path(folder).glob("*.json")):
        if side.stat().st_mtime < since:
            continue
        try:
            run = json.loads(side.read_text()).get("run", {})
        except (OSError, ValueError):
            continue
        if run.get("mode") == "sdof" and run.get("speed_sim_s_per_s"):
            speeds.append(float(run["speed_sim_s_per_s"]))
    return speeds


def _verdict(f: Finding) -> str:
    return "info" if f.passed is None else ("**pass**" if f.passed else "**FAIL**")


def write_report(path: Path, findings: list[Finding], errors: list[str], wall_s: float) -> Path:
    from cosim import __version__  # noqa: PLC0415

    path = Path(path)
    judged = [f for f in findings if f.passed is not None]
    passed = sum(bool(f.passed) for f in judged)
    lines = [
        "# The seed's results, reproduced on the strut FMU",
        "",
        f"hydropneumatic-strut-fmu {__version__}, {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, "
        f"{machine()}. Default parameters throughout (MODEL.md section 4: the SDOF rig's charge; the "
        f"polytropic rows also run the characterisation rig's); nothing was tuned to meet a criterion. "
        f"Run time {wall_s:.0f} s.",
        "",
        f"**{passed} of {len(judged)} judged results reproduce**"
        + (f"; {len(errors)} stage(s) failed to run" if errors else "") + ". The criteria were fixed before the "
        "runs (issue 5); where a result does not reproduce, the reason found is under it.",
        "",
        "Seed: C. L. Giliomee, *Analysis of a four state switchable hydro-pneumatic spring and damper system*, "
        "University of Pretoria, 2005. Its figures are lost; its numbers come from its text "
        "(`reference_data/seed_results.csv`).",
        "",
        "| result | seed | this model | criterion | verdict |",
        "|---|---|---|---|---|",
    ]
    for f in findings:
        cells = (f.title, f.seed, f.ours, f.criterion, _verdict(f))
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    if errors:
        lines += ["", "## Stages that did not run", ""] + [f"- {e}" for e in errors]
    lines += ["", "## Notes and figures", ""]
    shown: set[Path] = set()
    for f in findings:
        new = [figure for figure in dict.fromkeys(f.figures) if figure not in shown]
        if not f.explanation and not new:
            continue
        lines += [f"### {f.title}", ""]
        if f.explanation:
            lines += [f.explanation, ""]
        for figure in new:
            shown.add(figure)
            lines += [f"![{Path(figure).stem}]({_relative(figure, path.parent)})", ""]
    lines += ["## How to check this yourself", "",
              "- `strut-cosim run --protocol step-43 --spring off,on --damper off,on` repeats the step stage;",
              "- `strut-cosim validate` replays the seed's programme (`reference_data/cases/`) against the "
              "simulated reference outputs; add a measured trace there to validate against the rig "
              "(docs/validation.md);",
              "- every run of this report is in `runs/` with a sidecar of its inputs, parameters and FMU checksums."]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _relative(figure: Path, base: Path) -> str:
    try:
        return str(Path(figure).resolve().relative_to(Path(base).resolve()))
    except ValueError:
        return str(figure)


def exit_status(findings: list[Finding], errors: list[str], strict: bool = False) -> int:
    """1 when a stage failed to run; with ``strict``, also when a judged result does not reproduce.

    A result that does not reproduce is a finding of the job, written in the report with its
    reason, not a failure to do the job."""
    return 1 if errors or (strict and any(f.passed is False for f in findings)) else 0


def summary_line(findings: list[Finding], errors: list[str]) -> str:
    judged = [f for f in findings if f.passed is not None]
    failed = [f.title for f in judged if not f.passed]
    text = f"{len(judged) - len(failed)} of {len(judged)} judged results reproduce"
    if failed:
        text += "; not reproduced: " + "; ".join(failed)
    if errors:
        text += f"; {len(errors)} stage(s) failed"
    return text
