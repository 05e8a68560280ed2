"""``strut-cosim sweep SPEC.toml``: run a study's cases on an executor, one Parquet part per case,
resumable, and assemble the results, the figures and the sensitivity ranking.

Layout under ``<out>/<study name>/``:

- ``parts/case-NNNNNN-<key>.parquet``: one finished case each, written atomically as it comes
  back (the key is a hash of the case's definition: a part is reused only for the same case);
- ``results.parquet``: every case that ran, one row each (assembled from the parts);
- ``<metric>_vs_<quantity>.png``: each metric against each varied quantity, with the spread;
- ``sensitivity.csv``, ``sensitivity.png``: the ranking (:mod:`cosim.analysis.sensitivity`).

A re-run skips the cases whose part exists with status ``ok`` or ``failed``; interrupted and
lost cases run again.
"""

from __future__ import annotations

import tempfile
import time as wallclock
from dataclasses import dataclass, field
from pathlib import Path

from strut_physics.damper import DamperTables, default_tables

from cosim.analysis import metrics, plots
from cosim.analysis.sensitivity import sensitivities
from cosim.common import interrupt
from cosim.common.executors import ExecutorSpec, Lost, run_tasks
from cosim.common.files import atomic_path, sha256_of, writable_folder
from cosim.fmu import pool as instance_pool
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.harness.controllers import make_controller
from cosim.harness.case import RunSetup, run_setup
from cosim.harness.master import harness_versions, simulate
from cosim.harness.runner import summarise
from cosim.harness.traces import load_trace
from cosim.inputs.protocols import belgian, protocol as named_protocol
from cosim.studies.spec import BUILDERS, Case, Study, law_arguments, load_study

STATUSES = ("ok", "failed", "interrupted")
RIDE_HEIGHT_WINDOW = 2.0  # s: the ride height is the mean extension over the run's last seconds


@dataclass(frozen=True)
class CaseTask:
    """What a worker needs for one case: plain values and paths, no FMU objects."""

    study: Study
    case: Case
    fmus: dict  # model identifier -> absolute path
    flavour: str


@dataclass
class SweepOutcome:
    study: Study
    folder: Path
    results: object  # pandas.DataFrame of every case that ran
    ran: int = 0  # cases run now
    reused: int = 0  # cases found done in parts/
    missing: list[int] = field(default_factory=list)  # cases with no result (interrupted, lost workers)
    files: list[Path] = field(default_factory=list)

    @property
    def failed(self) -> int:
        return int((self.results["status"] == "failed").sum()) if len(self.results) else 0


# -- one case (in a worker) -----------------------------------------------------------------------------
_TABLES: dict[float, Path] = {}


def _contrast_table(contrast: float) -> Path:
    """A damper table whose hard curve is ``D_off + contrast (D_on - D_off)`` of the built-in one,
    written once per value and process (a worker elsewhere writes its own)."""
    if contrast not in _TABLES:
        base = default_tables()
        hard = tuple(off + contrast * (on - off) for on, off in zip(base.D_on, base.D_off))
        folder = Path(tempfile.mkdtemp(prefix="cosim-damper-"))
        path = folder / f"damper_contrast_{contrast:.6g}.csv"
        DamperTables(base.v, hard, base.D_off, str(path)).to_csv(path)
        _TABLES[contrast] = path
    return _TABLES[contrast]


_CHECKSUMS: dict[tuple, str] = {}


def _checksum(path: Path) -> str:
    """The FMU's SHA-256, computed once per file version and process."""
    stat = path.stat()
    key = (str(path), stat.st_size, stat.st_mtime_ns)
    if key not in _CHECKSUMS:
        _CHECKSUMS[key] = sha256_of(path)
    return _CHECKSUMS[key]


def _fmu_values(values: dict) -> dict:
    return {k: v for k, v in values.items()
            if k not in ("speed_kmh", "seed", "damper_contrast") and not k.startswith(("spring.", "damper."))}


def case_setup(study: Study, case: Case) -> RunSetup:
    """The master's inputs of a study case: the study's protocol (a Belgian road at the case's speed
    and road seed) or the case's trace, the study's parameters and the case's varied values above
    it, the controller of its configuration with the case's law arguments."""
    values = case.values
    if study.protocol is not None:
        if study.protocol in BUILDERS:
            source = belgian(float(values.get("speed_kmh", study.speed_kmh)), case.road_seed, study.length)
        else:
            source = named_protocol(study.protocol)
    else:
        source = load_trace(case.source)
    overrides = dict(study.parameters)
    overrides.update(_fmu_values(values))
    if "damper_contrast" in values:
        overrides["strut.damper_table"] = str(_contrast_table(float(values["damper_contrast"])))
    return run_setup(source, h=study.h, duration=study.t_end, layers=overrides, controller=_controller(case),
                     description=f"{study.name} case {case.index}")


def _controller(case: Case):
    """The configuration's laws; a varied law argument goes to the configurations whose law takes
    it (not to a passive valve)."""
    c, values = case.configuration, case.values
    laws = {valve: {**getattr(c, f"{valve}_settings"),
                    **{k.split(".", 1)[1]: v for k, v in values.items() if k.startswith(f"{valve}.")
                       and k.split(".", 1)[1] in law_arguments(getattr(c, valve), valve)}}
            for valve in ("spring", "damper")}
    return make_controller(c.spring, c.damper, laws["spring"] or None, laws["damper"] or None)


def case_row(task: CaseTask) -> dict:
    """Run one case; never raises for the case's own failure (the row's status says so)."""
    instance_pool.enable()  # a worker reuses its FMU instances from case to case
    case = task.case
    c = case.configuration
    row = {"case": case.index, "key": case.key, "configuration": c.label, "spring": c.spring, "damper": c.damper,
           "source": case.source, "realisation": case.realisation, "road_seed": case.road_seed, **case.values}
    started = wallclock.perf_counter()
    try:
        setup = case_setup(task.study, case).but(flavour=task.flavour)
        row.update(_outcome(simulate(task.fmus, setup), setup))
    except Exception as exc:  # noqa: BLE001 - a case that cannot run is a row that says why; the others go on
        row["status"], row["message"] = "failed", f"{type(exc).__name__}: {exc}"
    row["wall_s"] = wallclock.perf_counter() - started
    row["flavour"] = task.flavour
    for model, path in sorted(task.fmus.items()):
        row[f"sha256_{model}"] = _checksum(Path(path))
    row["version"] = harness_versions()["hydropneumatic-strut-fmu"]
    return row


def _outcome(result, setup: RunSetup) -> dict:
    """A case's metrics and status."""
    row = {}
    frame = result.frame
    if len(frame) > 2:
        row.update(summarise(result, setup.step_time))
        row["ride_height_m"], row["ride_height_raise_m"] = metrics.ride_height(
            frame["time"].to_numpy(), frame["x"].to_numpy(), RIDE_HEIGHT_WINDOW)
    if result.interrupted:
        row["status"], row["message"] = "interrupted", result.failure.message
    elif not result.ok:
        f = result.failure
        row["status"], row["message"] = "failed", f"{f.instance} failed in {f.call} at t = {f.time:.6g} s: " \
                                                  f"{f.message}"
    else:
        row["status"], row["message"] = "ok", ""
    return row


# -- the study (in the client) --------------------------------------------------------------------------
def _part_name(case: Case) -> str:
    return f"case-{case.index:06d}-{case.key}.parquet"


def _done_parts(parts: Path, cases: list[Case]) -> dict[int, object]:
    """The finished cases already in ``parts/`` (ok or failed, same key), as one-row frames."""
    import pandas as pd  # noqa: PLC0415 - pandas loads only when a study runs

    done = {}
    for case in cases:
        path = parts / _part_name(case)
        if path.exists():
            try:
                frame = pd.read_parquet(path)
            except Exception:  # noqa: BLE001 - an unreadable part (a disk error) is run again
                continue
            if len(frame) == 1 and frame["status"].iloc[0] in ("ok", "failed"):
                done[case.index] = frame
    return done


def run_sweep(spec_path: Path | str, out: Path | str = Path("out"), executor: ExecutorSpec | None = None,
              fmu_dir: Path = DEFAULT_OUT, flavour: str = "native", progress: bool = False,
              plot: bool = True) -> SweepOutcome:
    """Run (or finish) the study of ``spec_path``; results under ``<out>/<study name>/``.

    The spec is checked before any run (:func:`cosim.studies.spec.load_study`). After Ctrl-C no
    new case starts; the finished ones are kept and assembled, and a re-run does the rest."""
    import pandas as pd  # noqa: PLC0415 - pandas loads only when a study runs

    executor = executor or ExecutorSpec()
    study = load_study(spec_path)
    folder = writable_folder(Path(out) / study.name)
    parts = folder / "parts"
    parts.mkdir(exist_ok=True)
    cases = study.cases()
    done = _done_parts(parts, cases)
    todo = [c for c in cases if c.index not in done]
    paths = {model: Path(p).resolve() for model, p in ensure_built(fmu_dir, flavour).items()}
    interrupt.check()
    outcome = SweepOutcome(study, folder, None, reused=len(done))
    tasks = [CaseTask(study, case, paths, flavour) for case in todo]
    with instance_pool.pooling():
        for i, row in run_tasks(case_row, tasks, executor, progress, study.name):
            case = todo[i]
            if isinstance(row, Lost):
                outcome.missing.append(case.index)
                continue
            frame = pd.DataFrame([row])
            with atomic_path(parts / _part_name(case)) as partial:
                frame.to_parquet(partial, index=False)
            done[case.index] = frame
            outcome.ran += 1
    outcome.missing.sort()
    outcome.results = assemble(done)
    target = folder / "results.parquet"
    with atomic_path(target) as partial:
        outcome.results.to_parquet(partial, index=False)
    outcome.files.append(target)
    if plot and len(outcome.results) and not interrupt.requested():
        outcome.files += figures(study, outcome.results, folder)
    return outcome


def assemble(done: dict[int, object]):
    """The one-row frames of the finished cases as one table, in case order."""
    import pandas as pd  # noqa: PLC0415

    if not done:
        return pd.DataFrame(columns=["case", "status", "message"])
    frames = [done[i] for i in sorted(done)]
    return pd.concat(frames, ignore_index=True, sort=False)


def with_baseline(results, study: Study, metric: str):
    """``<metric>_ratio``: each case's metric over the baseline configuration's at the same design
    point, source and realisation (e.g. the Karnopp gain: rms_a_body of Karnopp over passive)."""
    if study.baseline is None or metric not in results:
        return results
    keys = ["source", "realisation", "road_seed", *[q.name for q in study.quantities]]
    base = results[results["configuration"] == study.baseline][[*keys, metric]].rename(columns={metric: "_base"})
    merged = results.merge(base, on=keys, how="left")
    merged[f"{metric}_ratio"] = merged[metric] / merged["_base"]
    return merged.drop(columns="_base")


def sensitivity_table(study: Study, results) -> list:
    """The sensitivity rows of every metric on the numeric varied quantities (ok cases), per
    configuration when there are several (the configuration's name leads the metric's)."""
    ok = results[results["status"] == "ok"]
    numeric = [q.name for q in study.quantities if q.name != "seed" and q.name in ok
               and ok[q.name].map(lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)).all()]
    rows = []
    for label, part in ok.groupby("configuration", sort=False):
        for metric in study.metrics:
            if metric not in part:
                continue
            name = metric if len(study.configurations) == 1 else f"{label}: {metric}"
            rows += sensitivities({q: part[q].to_numpy(dtype=float) for q in numeric}, name,
                                  part[metric].to_numpy(dtype=float))
    return rows


def figures(study: Study, results, folder: Path) -> list[Path]:
    files = []
    ok = results[results["status"] == "ok"]
    if not len(ok):
        return files
    ratio_metrics = []
    if study.baseline is not None:
        for metric in study.metrics:
            ok = with_baseline(ok, study, metric)
            ratio_metrics.append(f"{metric}_ratio")
    for quantity in [q.name for q in study.quantities]:
        for metric in [*study.metrics, *ratio_metrics]:
            if metric in ok and ok[metric].notna().any():
                files.append(plots.metric_against(ok, quantity, metric, folder / f"{metric}_vs_{quantity}.png",
                                                  title=f"{study.name}: {metric} against {quantity}"))
    rows = sensitivity_table(study, results)
    if rows:
        table = folder / "sensitivity.csv"
        with atomic_path(table) as partial:
            lines = ["metric,quantity,src,spearman,r_squared,cases"]
            lines += [f"{r.metric},{r.quantity},{r.src:.6g},{r.spearman:.6g},{r.r_squared:.6g},{r.cases}"
                      for r in rows]
            partial.write_text("\n".join(lines) + "\n", encoding="utf-8")
        files += [table, plots.sensitivity_bars(rows, folder / "sensitivity.png",
                                                title=f"{study.name}: sensitivity (SRC)")]
    return files


def format_outcome(outcome: SweepOutcome) -> str:
    """What ``strut-cosim sweep`` prints: counts, then the mean of each metric per configuration."""
    results, study = outcome.results, outcome.study
    lines = [f"{study.name}: {len(results)} of {len(study.cases())} cases have results ({outcome.ran} run now, "
             f"{outcome.reused} from earlier runs), {outcome.failed} failed, {len(outcome.missing)} not run"]
    if len(results):
        for label, part in results[results["status"] == "ok"].groupby("configuration", sort=False):
            means = [f"{m} {part[m].mean():.4g}" for m in study.metrics if m in part and part[m].notna().any()]
            lines.append(f"  {label}: {len(part)} ok; mean " + ", ".join(means))
        for _, row in results[results["status"] == "failed"].head(5).iterrows():
            lines.append(f"  case {row['case']} failed: {row['message']}")
    if outcome.missing:
        shown = ", ".join(str(i) for i in outcome.missing[:10]) + (" ..." if len(outcome.missing) > 10 else "")
        lines.append(f"  not run: cases {shown} (run the same command again to finish)")
    return "\n".join(lines)

