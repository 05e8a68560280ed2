"""``strut-cosim validate``: run a folder of traces through the FMUs and hold them to their tolerances.

A *case* is a trace file (``.csv``, ``.csv.gz`` or ``.parquet``) with a sidecar, anywhere under
the folder. The trace drives the FMUs as ``strut-cosim run`` would (mode, communication step
and parameters from the sidecar's ``rig`` and ``parameters``; the recorded valve signals
replayed); every other channel the simulation also produces is a measurement to compare.
Files without a sidecar are not cases, and nor are a harness run's own results (sidecar
``provenance.kind`` ``simulated``) unless ``include_simulated``: both are listed as skipped, so
results written under a folder of traces do not become cases of themselves.

Criteria per signal (the sidecar's ``tolerances.signals.<name>``; a sidecar without a
``tolerances`` table gets :data:`MEASURED_DEFAULTS` on every compared channel)::

    {"abs": 500.0,            # absolute floor of the tube, in the signal's SI unit
     "rel": 0.05,             # relative width of the tube, of |measured(t)|
     "time": 0.01,            # time tolerance [s]: the tube is widened to the extremes within +-time
     "outside_max": 0.0,      # largest fraction of samples allowed outside the tube [%]
     "window": [0.5, null],   # time window [s] of every criterion of this signal (null: open end)
     "rms_ratio": [0.9, 1.1], # rms(sim) / rms(measured) (offsets included: a gain check)
     "nrmse_max": 0.2,        # rms(sim - measured) / rms(measured)
     "correlation_min": 0.9}  # Pearson correlation

The tube at sample i is ``[min_j (m_j - d_j), max_j (m_j + d_j)]`` over the samples j within
``time`` of i, with ``d_j = max(abs, rel |m_j|)``: the usual value-and-time tube of regression
testing, so a steep edge a millisecond early does not fail a case. ``tolerances.window`` sets a
window for all signals of the case. Unknown keys are refused, naming the file.

Outputs: a table on stdout (case, signal, metric, value, limit, pass), ``junit.xml`` (one
testcase per case, for CI), ``validation.md``, and for a failing case its simulated results and
an overlay figure. The exit code is the number of failing cases, capped at 100; a case fails if
a criterion fails, the run stops early, or its trace cannot be read.
"""

from __future__ import annotations

import importlib.util
import math
import time as wallclock
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim.analysis import metrics, plots
from cosim.common import interrupt
from cosim.common.executors import ExecutorSpec, Lost, run_tasks
from cosim.common.files import atomic_path
from cosim.fmu import pool as instance_pool
from cosim.fmu.hosting import ensure_built
from cosim.fmu.model_exchange import NoModelExchange
from cosim.harness.case import RunSetup, hosting_choice, run_setup
from cosim.harness.master import simulate
from cosim.harness.runner import comparable
from cosim.harness.traces import TraceError, load_trace, read_sidecar, sidecar_path, stem_of, trace_suffix
from cosim.inputs.motion import Mode

TUBE_KEYS = ("abs", "rel", "time", "outside_max")
STAT_KEYS = ("rms_ratio", "nrmse_max", "correlation_min")
SIGNAL_KEYS = (*TUBE_KEYS, "window", *STAT_KEYS)
CASE_KEYS = ("signals", "window")
EXIT_CAP = 100

# Starting points for a measured trace whose sidecar gives no tolerances: loose enough for a
# model with illustrative damper tables against a real rig, tight enough to catch a wrong
# charge pressure or a sign error. Set your own in the sidecar for a decision.
_MEASURED_STATS = {"rms_ratio": [0.8, 1.25], "nrmse_max": 0.3, "correlation_min": 0.9}
MEASURED_DEFAULTS = {
    "x": {"abs": 2e-3, "rel": 0.1, "time": 0.02, "outside_max": 5.0, **_MEASURED_STATS},
    "z_body": {"abs": 2e-3, "rel": 0.1, "time": 0.02, "outside_max": 5.0, **_MEASURED_STATS},
    "a_body": {"abs": 0.2, "rel": 0.2, "time": 0.02, "outside_max": 5.0, **_MEASURED_STATS},
    "F": {"abs": 500.0, "rel": 0.05, "time": 0.02, "outside_max": 5.0, **_MEASURED_STATS},
    "p1": {"abs": 2e5, "rel": 0.05, "time": 0.02, "outside_max": 5.0, **_MEASURED_STATS},
    "p2": {"abs": 2e5, "rel": 0.05, "time": 0.02, "outside_max": 5.0, **_MEASURED_STATS},
    "T1": {"abs": 2.0, "rel": 0.0, "time": 0.5, "outside_max": 5.0},
    "T2": {"abs": 2.0, "rel": 0.0, "time": 0.5, "outside_max": 5.0},
}


@dataclass(frozen=True)
class Check:
    case: str
    signal: str
    metric: str
    value: float
    limit: str
    passed: bool
    detail: str = ""
    met: float = math.nan  # a failed criterion: the factor on its tolerance that it meets (nan: none)


@dataclass
class CaseResult:
    name: str
    path: str
    checks: list[Check] = field(default_factory=list)
    error: str | None = None   # the trace could not be read or run
    skipped: list[str] = field(default_factory=list)  # measured channels not compared, and why
    simulated_s: float = 0.0
    wall_s: float = 0.0
    files: list[str] = field(default_factory=list)
    interface: str = "cs"
    not_applicable: str | None = None  # why the case cannot run through the interface asked for

    @property
    def passed(self) -> bool:
        return self.error is None and bool(self.checks) and all(c.passed for c in self.checks)

    @property
    def failed(self) -> bool:
        """Run (or not readable) and out of its tolerance: a case that does not apply is not failed."""
        return self.not_applicable is None and not self.passed

    @property
    def met(self) -> float:
        """The factor on the case's tolerances that it meets: 1 if it passes, the largest factor of
        its failed criteria otherwise (inf where one cannot be met by widening, e.g. a stopped run)."""
        if self.not_applicable is not None or self.error is not None:
            return math.nan
        failed = self.failed_checks
        if not failed:
            return 1.0
        return max(c.met if math.isfinite(c.met) else math.inf for c in failed)

    @property
    def failed_checks(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]


# -- tolerances ------------------------------------------------------------------------------------
def _number(where: str, key: str, value, low: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < low:
        raise ValueError(f"{where}: {key} = {value!r} must be a finite number >= {low:g}")
    return float(value)


def _window(where: str, value) -> tuple[float, float]:
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or any(v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))) for v in value)):
        raise ValueError(f"{where}: window = {value!r} must be [start, end] in s (null for an open end)")
    start = -math.inf if value[0] is None else float(value[0])
    end = math.inf if value[1] is None else float(value[1])
    if not start < end:
        raise ValueError(f"{where}: window = {value!r} must have start < end")
    return start, end


def parse_tolerances(tolerances: dict | None, where: str, channels: list[str]) -> tuple[dict, dict[str, dict]]:
    """The per-signal criteria of a sidecar's ``tolerances`` (or the measured defaults for
    ``channels``), checked: returns (case window, {signal: criteria})."""
    if tolerances is None:
        return {}, {name: dict(MEASURED_DEFAULTS[name]) for name in channels if name in MEASURED_DEFAULTS}
    if not isinstance(tolerances, dict):
        raise ValueError(f"{where}: 'tolerances' must be a table, not {type(tolerances).__name__}")
    unknown = sorted(set(tolerances) - set(CASE_KEYS))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown} in 'tolerances'; known: {list(CASE_KEYS)}")
    case = {}
    if "window" in tolerances:
        case["window"] = _window(f"{where}: tolerances", tolerances["window"])
    signals = tolerances.get("signals", {})
    if not isinstance(signals, dict) or not signals:
        raise ValueError(f"{where}: 'tolerances.signals' must name at least one signal and its criteria")
    parsed = {}
    for name, spec in signals.items():
        at = f"{where}: tolerances.signals.{name}"
        if not isinstance(spec, dict):
            raise ValueError(f"{at} must be a table of criteria, not {spec!r}")
        unknown = sorted(set(spec) - set(SIGNAL_KEYS))
        if unknown:
            raise ValueError(f"{at}: unknown key(s) {unknown}; known: {list(SIGNAL_KEYS)}")
        if not any(k in spec for k in ("abs", "rel", *STAT_KEYS)):
            raise ValueError(f"{at}: no criterion (give abs/rel for a tube, or {', '.join(STAT_KEYS)})")
        criteria: dict = {}
        for key in ("abs", "rel", "time", "outside_max", "nrmse_max"):
            if key in spec:
                criteria[key] = _number(at, key, spec[key])
        if "correlation_min" in spec:
            criteria["correlation_min"] = _number(at, "correlation_min", spec["correlation_min"], -1.0)
        if "rms_ratio" in spec:
            pair = spec["rms_ratio"]
            if (not isinstance(pair, (list, tuple)) or len(pair) != 2
                    or not _number(at, "rms_ratio[0]", pair[0]) <= _number(at, "rms_ratio[1]", pair[1])):
                raise ValueError(f"{at}: rms_ratio = {pair!r} must be [low, high] with low <= high")
            criteria["rms_ratio"] = (float(pair[0]), float(pair[1]))
        if "window" in spec:
            criteria["window"] = _window(at, spec["window"])
        parsed[name] = criteria
    return case, parsed


# -- the checks --------------------------------------------------------------------------------------
def tube_bounds(t: np.ndarray, measured: np.ndarray, abs_tol: float, rel_tol: float, time_tol: float):
    """Lower and upper edge of the value-and-time tube around ``measured`` (see the module doc)."""
    from scipy.ndimage import maximum_filter1d, minimum_filter1d  # noqa: PLC0415 - scipy loads only for a tube check

    d = np.maximum(abs_tol, rel_tol * np.abs(measured))
    upper, lower = measured + d, measured - d
    if time_tol > 0.0 and len(t) > 1:
        step = float(np.median(np.diff(t)))
        half = int(math.floor(time_tol / step + 1e-9))
        if half > 0:
            upper = maximum_filter1d(upper, 2 * half + 1, mode="nearest")
            lower = minimum_filter1d(lower, 2 * half + 1, mode="nearest")
    return lower, upper


def check_signal(case: str, name: str, t: np.ndarray, measured: np.ndarray, simulated: np.ndarray,
                 criteria: dict) -> list[Check]:
    """The tube and statistical criteria of one signal (arrays on the trace's samples, in the window)."""
    checks = []
    if "abs" in criteria or "rel" in criteria:
        lower, upper = tube_bounds(t, measured, criteria.get("abs", 0.0), criteria.get("rel", 0.0),
                                   criteria.get("time", 0.0))
        excess = np.maximum(simulated - upper, lower - simulated)
        outside = excess > 0.0
        fraction = 100.0 * float(outside.mean())
        limit = criteria.get("outside_max", 0.0)
        detail = ""
        if outside.any():
            worst = int(np.argmax(excess))
            detail = (f"worst at t = {t[worst]:.6g} s: simulated {simulated[worst]:.6g}, tube "
                      f"[{lower[worst]:.6g}, {upper[worst]:.6g}]")
        tube = (f"abs {criteria.get('abs', 0.0):g}, rel {criteria.get('rel', 0.0):g}, "
                f"time {criteria.get('time', 0.0):g} s")
        met = math.nan if fraction <= limit else tube_factor(t, measured, simulated, criteria)
        checks.append(Check(case, name, "outside tube [%]", fraction, f"<= {limit:g} ({tube})",
                            fraction <= limit, detail, met))
    if any(k in criteria for k in STAT_KEYS):
        try:
            c = metrics.compare(measured, simulated)
        except ValueError as exc:  # a measured channel of zero RMS: the ratios are undefined
            checks.append(Check(case, name, "statistics", math.nan, "defined", False, str(exc)))
            return checks
        checks.extend(_statistics(case, name, c, criteria))
    return checks


def _statistics(case: str, name: str, c: metrics.Comparison, criteria: dict) -> list[Check]:
    """The RMS ratio, NRMSE and correlation criteria; a failed one with the factor it meets: its
    distance from a perfect value (1, 0, 1) over the limit's."""
    checks = []
    if "rms_ratio" in criteria:
        low, high = criteria["rms_ratio"]
        ok = low <= c.rms_ratio <= high
        room = 1.0 - low if c.rms_ratio < 1.0 else high - 1.0
        met = math.nan if ok else _ratio(abs(c.rms_ratio - 1.0), room)
        checks.append(Check(case, name, "rms ratio", c.rms_ratio, f"{low:g} .. {high:g}", ok, "", met))
    if "nrmse_max" in criteria:
        ok = c.nrmse <= criteria["nrmse_max"]
        checks.append(Check(case, name, "nrmse", c.nrmse, f"<= {criteria['nrmse_max']:g}", ok, "",
                            math.nan if ok else _ratio(c.nrmse, criteria["nrmse_max"])))
    if "correlation_min" in criteria:
        ok = math.isfinite(c.correlation) and c.correlation >= criteria["correlation_min"]
        met = math.nan if ok or not math.isfinite(c.correlation) else _ratio(1.0 - c.correlation,
                                                                             1.0 - criteria["correlation_min"])
        checks.append(Check(case, name, "correlation", c.correlation, f">= {criteria['correlation_min']:g}", ok,
                            "" if math.isfinite(c.correlation) else "a constant signal has no correlation", met))
    return checks


def _ratio(distance: float, room: float) -> float:
    return distance / room if room > 0.0 else math.inf


def tube_factor(t: np.ndarray, measured: np.ndarray, simulated: np.ndarray, criteria: dict) -> float:
    """The smallest factor on the tube's ``abs`` and ``rel`` (its ``time`` and ``outside_max`` as
    they are) at which ``simulated`` stays inside it, to 1 %; inf if no factor up to 1e6 does."""
    limit = criteria.get("outside_max", 0.0)

    def inside(factor: float) -> bool:
        lower, upper = tube_bounds(t, measured, factor * criteria.get("abs", 0.0), factor * criteria.get("rel", 0.0),
                                   criteria.get("time", 0.0))
        return 100.0 * float(((simulated > upper) | (simulated < lower)).mean()) <= limit

    low, high = 1.0, 2.0
    while not inside(high):
        low, high = high, 2.0 * high
        if high > 1e6:
            return math.inf
    while high - low > 0.01 * low:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if inside(middle) else (middle, high)
    return high


def packaged_reference_data() -> Path:
    """The reference cases that travel with the package: the clone's ``reference_data/``, installed as
    the data package ``strut_reference_data`` (pyproject.toml); in a source tree run without an
    install, the clone's folder itself."""
    spec = importlib.util.find_spec("strut_reference_data")
    if spec is not None and spec.submodule_search_locations:
        return Path(next(iter(spec.submodule_search_locations)))
    return Path(__file__).resolve().parents[2] / "reference_data"


@dataclass
class Found:
    """The cases under a folder, and the trace files that are not cases, each with why."""

    cases: list[Path] = field(default_factory=list)
    skipped: list[tuple[Path, str]] = field(default_factory=list)


def find_cases(folder: Path, include_simulated: bool = False) -> Found:
    """Trace files under ``folder`` with a sidecar (the cases); without one, or a harness run's
    results (``provenance.kind`` simulated, unless ``include_simulated``), skipped."""
    folder = Path(folder)
    if not folder.exists():
        raise FileNotFoundError(f"validate: folder {folder} does not exist")
    files = [folder] if folder.is_file() else sorted(p for p in folder.rglob("*") if p.is_file() and trace_suffix(p))
    found = Found()
    for path in files:
        side = sidecar_path(path)
        if side is None:
            found.skipped.append((path, "no sidecar, not a case"))
            continue
        try:
            kind = read_sidecar(side).get("provenance", {}).get("kind", "unknown")
        except TraceError:
            kind = "unknown"  # the case reports its own sidecar error when it runs
        if kind == "simulated" and not include_simulated:
            found.skipped.append((path, "a harness run's simulated results, not a case (--include-simulated "
                                        "runs them)"))
            continue
        found.cases.append(path)
    return found


def validate_case(path: Path, fmu_dir: Path, out: Path | None = None, progress: bool = False,
                  keep: bool = False, flavour: str = "native", parameters: list[dict] | None = None,
                  interface: str = "cs", fmi: int = 2, rtol: float | None = None) -> CaseResult:
    """Run one case and check it; never raises for a bad trace or a failed run (the result says so).
    ``parameters``: layers above the sidecar's (``--params FILE``), later ones winning;
    ``interface``, ``fmi``, ``rtol``: how the strut is hosted (:func:`~cosim.harness.case.run_setup`).
    A case whose strut FMU offers no Model Exchange is not applicable under ``interface`` ``me``."""
    path = Path(path)
    name = stem_of(path)
    result = CaseResult(name, str(path), interface=interface)
    started = wallclock.perf_counter()
    try:
        setup = run_setup(load_trace(path), layers=parameters, description=f"validate {name}", flavour=flavour,
                          interface=interface, fmi=fmi, rtol=rtol)
        case_window, criteria = _criteria(setup, path, result)
        run = simulate(ensure_built(fmu_dir, flavour, fmi), setup, progress=progress)
    except NoModelExchange as exc:
        result.not_applicable, result.wall_s = str(exc), wallclock.perf_counter() - started
        return result
    except Exception as exc:  # noqa: BLE001 - a bad case is reported, and the other cases still run
        result.error = f"{type(exc).__name__}: {exc}"
        result.wall_s = wallclock.perf_counter() - started
        return result
    sim = run.frame
    result.simulated_s = float(sim["time"].iloc[-1] - sim["time"].iloc[0]) if len(sim) else 0.0
    if not run.ok:
        f = run.failure
        result.checks.append(Check(name, "run", "completed to [s]", f.time, f"{setup.t_end:g}", False,
                                   f"{f.instance} failed in {f.call}: {f.message}"))
    result.checks.extend(_compare(name, setup.trace.frame, sim, criteria, case_window))
    result.wall_s = wallclock.perf_counter() - started
    if out is not None and (keep or not result.passed):
        result.files = [str(p) for p in _write_diagnostics(run, setup.trace.frame, list(criteria), Path(out), name,
                                                           setup.mode)]
    return result


def _criteria(setup: RunSetup, path: Path, result: CaseResult) -> tuple[dict, dict[str, dict]]:
    """The case's window and criteria by signal, from its sidecar's tolerances over the channels
    both the trace measures and the run simulates; the others go to ``result.skipped``."""
    trace, mode = setup.trace, setup.mode
    driven = ("z_road", "v_road") if mode is Mode.SDOF or not trace.has("x") else ("x", "v")
    inputs = (*driven, "spring_cmd", "damper_cmd")
    measured_channels = [c for c in trace.columns[1:] if c not in inputs]
    compared = [c for c in measured_channels if c in comparable(mode)]
    result.skipped = [f"{c}: not simulated in {mode} mode" for c in measured_channels if c not in compared]
    side = sidecar_path(path)  # the tolerances live there: errors name that file
    case_window, criteria = parse_tolerances(trace.sidecar.get("tolerances"), str(side), compared)
    result.skipped += [f"{c}: no criteria for it" for c in compared if c not in criteria]
    missing = [c for c in criteria if c not in compared]
    if missing:
        raise ValueError(f"{side}: tolerances name {missing}, which {path.name} does not carry as measurements "
                         f"(measured channels: {compared})")
    if not criteria:
        raise ValueError(f"{path}: nothing to compare: the trace has no measured channel with criteria "
                         f"(columns {trace.columns})")
    return case_window, criteria


def _compare(name: str, measured, sim, criteria: dict[str, dict], case_window: dict) -> list[Check]:
    """Every criterion of every signal on the trace's samples inside its window and the run."""
    checks = []
    t = measured["time"].to_numpy()
    for signal, spec in criteria.items():
        start, end = spec.get("window", case_window.get("window", (-math.inf, math.inf)))
        inside = (t >= max(start, sim["time"].iloc[0] if len(sim) else math.inf) - 1e-12) & (t <= end + 1e-12)
        if len(sim):
            inside &= t <= sim["time"].iloc[-1] + 1e-12
        if inside.sum() < 2:
            checks.append(Check(name, signal, "samples compared", float(inside.sum()), ">= 2", False,
                                "no overlap of the window with the simulated time"))
            continue
        simulated = np.interp(t[inside], sim["time"].to_numpy(), sim[signal].to_numpy())
        checks.extend(check_signal(name, signal, t[inside], measured[signal].to_numpy()[inside], simulated, spec))
    return checks


def _write_diagnostics(run, measured, signals: list[str], out: Path, name: str, mode: Mode) -> list[Path]:
    files = [run.write(out / "runs" / f"{name}_sim.csv")]
    if len(run.frame) > 2:
        columns = [c for c in ("z_road", "x") if c in run.frame] + [s for s in signals if s != "x"]
        files.append(plots.time_history({"simulated": run.frame}, out / "runs" / f"{name}.png", columns,
                                        measured=measured, title=f"validate {name}"))
    return files


def _run_one(args):
    instance_pool.enable()  # a worker reuses its FMU instances from case to case (fmi2Reset)
    return validate_case(*args)


def validate_folder(folder: Path, fmu_dir: Path, out: Path, jobs: int = 1, progress: bool = False,
                    keep: bool = False, include_simulated: bool = False, flavour: str = "native",
                    executor: ExecutorSpec | None = None, parameters: list[dict] | None = None,
                    interface: str = "cs", fmi: int = 2, rtol: float | None = None) -> tuple[list[CaseResult], Found]:
    """Every case under ``folder`` (see :func:`find_cases`), with ``jobs`` local worker processes,
    or on the ``executor`` given (:mod:`cosim.common.executors`: local processes or Dask), in the
    order of the cases. ``parameters``: layers above each sidecar's (``--params FILE``);
    ``interface``, ``fmi``, ``rtol`` as for :func:`validate_case`.

    After Ctrl-C no new case starts, and the results so far come back. A case whose worker was
    lost comes back as an error."""
    hosting_choice(flavour, interface, fmi, rtol)  # a choice no case can run is refused before any runs
    found = find_cases(Path(folder), include_simulated)
    if not found.cases:
        return [], found
    spec = executor or ExecutorSpec("local", jobs)
    ensure_built(fmu_dir, flavour, fmi)  # once, before any worker looks for the FMUs
    # The workers get the FMU folder as an absolute path: a Dask worker may run elsewhere.
    work = [(Path(path).resolve(), Path(fmu_dir).resolve(), None if out is None else Path(out).resolve(), False, keep,
             flavour, parameters, interface, fmi, rtol) for path in found.cases]
    done: dict[int, CaseResult] = {}
    with instance_pool.pooling():
        for index, result in run_tasks(_run_one, work, spec, progress, "validate"):
            if isinstance(result, Lost):
                if interrupt.requested():
                    continue
                path = found.cases[index]
                result = CaseResult(stem_of(path), str(path), error=f"the case's worker was lost: {result.reason}",
                                    interface=interface)
            done[index] = result
    return [done[i] for i in sorted(done)], found


# -- reporting ---------------------------------------------------------------------------------------
def failing_cases(results: list[CaseResult]) -> int:
    """Cases run (or unreadable) and out of their tolerance; cases that do not apply do not count."""
    return sum(r.failed for r in results)


def not_applicable(results: list[CaseResult]) -> int:
    return sum(r.not_applicable is not None for r in results)


def _verdict(r: CaseResult) -> str:
    if r.not_applicable is not None:
        return "n/a"
    return "pass" if r.passed else "FAIL"


def met_summary(results: list[CaseResult]) -> str:
    """One line: how many cases pass at their tolerance through the interface, how many only at a
    wider one (the widest and its case), how many do not apply."""
    interface = results[0].interface if results else "cs"
    ran = [r for r in results if r.not_applicable is None and r.error is None]
    passing = [r for r in ran if r.passed]
    widened = sorted((r for r in ran if not r.passed), key=lambda r: r.met, reverse=True)
    line = (f"interface {interface}: {len(passing)} of {len(results)} cases meet their tolerance, "
            f"{len(widened)} only widened")
    if widened:
        line += f" (widest: x{_fmt(widened[0].met)} for {widened[0].name})"
    errors = sum(r.error is not None and r.not_applicable is None for r in results)
    return line + f", {errors} error(s), {not_applicable(results)} not applicable"


def exit_code(results: list[CaseResult]) -> int:
    return min(failing_cases(results), EXIT_CAP)


def _fmt(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:.4g}"


def table_rows(results: list[CaseResult]) -> list[tuple[str, str, str, str, str, str]]:
    rows = []
    for r in results:
        if r.not_applicable is not None:
            rows.append((r.name, "-", f"interface {r.interface}", "-", "-", "n/a"))
        elif r.error is not None:
            rows.append((r.name, "-", "trace/run", "error", "-", "FAIL"))
        for c in r.checks:
            verdict = "pass" if c.passed else "FAIL" + (f" (met x{_fmt(c.met)})" if not math.isnan(c.met) else "")
            rows.append((c.case, c.signal, c.metric, _fmt(c.value), c.limit, verdict))
    return rows


def format_table(results: list[CaseResult]) -> str:
    header = ("case", "signal", "metric", "value", "limit", "pass")
    rows = table_rows(results)
    widths = [max(len(header[i]), *(len(row[i]) for row in rows)) if rows else len(header[i]) for i in range(6)]
    widths[4] = min(widths[4], 48)
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths))]
    lines += ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)) for row in rows]
    for r in results:
        if r.not_applicable is not None:
            lines.append(f"{r.name}: not applicable: {r.not_applicable}")
        elif r.error is not None:
            lines.append(f"{r.name}: {r.error}")
        for c in r.failed_checks:
            if c.detail:
                lines.append(f"{r.name} {c.signal} {c.metric}: {c.detail}")
    return "\n".join(lines)


def write_junit(results: list[CaseResult], path: Path, suite: str = "strut-cosim validate") -> Path:
    """JUnit XML, one testcase per case (what CI systems show as a test report)."""
    failures = sum(1 for r in results if r.error is None and r.failed)
    errors = sum(1 for r in results if r.error is not None)
    root = ET.Element("testsuite", name=suite, tests=str(len(results)), failures=str(failures), errors=str(errors),
                      skipped=str(not_applicable(results)), time=f"{sum(r.wall_s for r in results):.3f}")
    for r in results:
        case = ET.SubElement(root, "testcase", classname=Path(r.path).parent.name or "reference_data", name=r.name,
                             time=f"{r.wall_s:.3f}")
        if r.not_applicable is not None:
            ET.SubElement(case, "skipped", message=f"not applicable: {r.not_applicable}")
        elif r.error is not None:
            ET.SubElement(case, "error", message=r.error).text = r.error
        elif not r.passed:
            failed = r.failed_checks
            message = "; ".join(f"{c.signal} {c.metric} {_fmt(c.value)} (limit {c.limit})" for c in failed) \
                or "no criterion was checked"
            ET.SubElement(case, "failure", message=message).text = "\n".join(
                f"{c.signal} {c.metric}: {_fmt(c.value)}, limit {c.limit}. {c.detail}" for c in failed)
        ET.SubElement(case, "system-out").text = "\n".join(
            f"{c.signal} {c.metric} = {_fmt(c.value)} (limit {c.limit}): {'pass' if c.passed else 'FAIL'}"
            for c in r.checks) + ("\n" + "\n".join(f"not compared: {s}" for s in r.skipped) if r.skipped else "")
    with atomic_path(path) as partial:
        ET.ElementTree(root).write(partial, encoding="utf-8", xml_declaration=True)
    return Path(path)


def _met(r: CaseResult) -> str:
    """The tolerance a case meets, as a factor on its own ("x1" when it passes), and the criterion
    that needs the widest."""
    if math.isnan(r.met) or r.met == 1.0:
        return "-" if math.isnan(r.met) else "x1"
    if math.isinf(r.met):
        return "none (a criterion no widening meets)"
    worst = max((c for c in r.failed_checks if math.isfinite(c.met)), key=lambda c: c.met)
    return f"x{r.met:.3g} ({worst.signal} {worst.metric})"


def _failing_section(bad: list[CaseResult]) -> list[str]:
    if not bad:
        return []
    lines = ["", "## Failing", ""]
    for r in bad:
        if r.error:
            lines.append(f"- **{r.name}**: {r.error}")
        for c in r.failed_checks:
            lines.append(f"- **{r.name}** `{c.signal}` {c.metric} = {_fmt(c.value)}, limit {c.limit}"
                         + (f", met at x{_fmt(c.met)} the tolerance" if not math.isnan(c.met) else "")
                         + (f": {c.detail}" if c.detail else ""))
        if r.files:
            lines.append(f"  - results and overlay: {', '.join(f'`{f}`' for f in r.files)}")
    return lines


def write_markdown(results: list[CaseResult], path: Path, folder: Path,
                   skipped: list[tuple[Path, str]] = ()) -> Path:
    """A summary for people: one line per case (with the factor on its tolerances it meets), then
    the failing criteria, then every criterion."""
    failing, interface = failing_cases(results), results[0].interface if results else "cs"
    lines = [f"# Validation of `{folder}` (interface {interface})", "",
             f"{len(results)} cases, {len(results) - failing - not_applicable(results)} pass, {failing} fail, "
             f"{not_applicable(results)} not applicable ({sum(r.simulated_s for r in results):.0f} s simulated in "
             f"{sum(r.wall_s for r in results):.0f} s).", "", met_summary(results), "",
             "| case | result | criteria | tolerance met | simulated [s] | wall [s] |", "|---|---|---|---|---|---|"]
    for r in results:
        verdict = {"n/a": "n/a", "pass": "pass"}.get(_verdict(r), "**error**" if r.error else "**FAIL**")
        lines.append(f"| {r.name} | {verdict} | {sum(c.passed for c in r.checks)}/{len(r.checks)} | "
                     f"{_met(r)} | {r.simulated_s:.1f} | {r.wall_s:.1f} |")
    lines += _failing_section([r for r in results if r.failed])
    lines += ["", "## Every criterion", "", "| case | signal | metric | value | limit | pass |",
              "|---|---|---|---|---|---|"]
    lines += [f"| {' | '.join(row)} |" for row in table_rows(results)]
    notes = [f"- {r.name}: {s}" for r in results for s in r.skipped] + [f"- `{p}`: {why}" for p, why in skipped]
    notes += [f"- {r.name}: not applicable: {r.not_applicable}" for r in results if r.not_applicable is not None]
    if notes:
        lines += ["", "## Not compared", ""] + notes
    with atomic_path(path) as partial:
        partial.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return Path(path)
