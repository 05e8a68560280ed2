"""``strut-cosim calibrate TRACES --fit NAME[=LOW:HIGH] ...``: fit FMU parameters to measured traces.

Least squares (``scipy.optimize.least_squares``, trust-region reflective, bounds where given) on
the chosen channels of every trace, each trace driven as ``validate`` drives it (mode, step,
parameters and valve signals from its sidecar). A residual is ``(simulated - measured) / w`` on
the trace's own samples, ``w`` being the channel's tolerance in the sidecar (``max(abs, rel
rms(measured))`` of ``tolerances.signals.<name>``) where it has one, else the measured channel's
RMS. The parameters are fitted relative to their start values (the sidecar's, ``--params``, or
the FMU's defaults), so their scales do not matter to the optimiser.

The Jacobian is by forward differences, one FMU run per parameter and trace, all through the
executor at once (:mod:`cosim.common.executors`). At the optimum, the covariance is
``s² (JᵀJ)⁻¹`` with ``s² = 2 cost / (m - n)`` (the residuals' own variance: the weights need only
be right relative to each other). A parameter whose Jacobian column is zero to rounding, or
whose standard error exceeds its value (the covariance singular or huge), is reported as not
identifiable by these data, with no value.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from strut_fmi.table import RIG_VARIABLES, STRUT_VARIABLES

from cosim.analysis import plots
from cosim.common import interrupt
from cosim.common.executors import ExecutorSpec, Lost, run_tasks
from cosim.common.files import atomic_path, sha256_of
from cosim.fmu import pool as instance_pool
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.harness.case import run_setup
from cosim.harness.master import simulate
from cosim.harness.parameters import split_qualified
from cosim.harness.runner import comparable
from cosim.harness.traces import TraceError, load_trace, stem_of
from cosim.validation.validate import validate_case, write_markdown

STEP = 1e-3  # relative forward-difference step (of the start value's magnitude)
ZERO_COLUMN = 1e-9  # a Jacobian column this small against the largest is no information
FAILED_RESIDUAL = 1e3  # residual of a sample past the point where a run failed (in weights)

_REAL = {"strut": {v.name: v.start for v in STRUT_VARIABLES if v.causality == "parameter" and v.type == "Real"},
         "rig": {v.name: v.start for v in RIG_VARIABLES if v.causality == "parameter" and v.type == "Real"}}


@dataclass(frozen=True)
class Fit:
    """A parameter to fit (named as for ``--param``) and its optional bounds."""

    name: str
    low: float = -math.inf
    high: float = math.inf


def parse_fit(text: str) -> Fit:
    """``NAME`` or ``NAME=LOW:HIGH`` (either bound may be empty); refused by name if no FMU has a Real
    parameter of that name."""
    name, sep, bounds = text.partition("=")
    name = name.strip()
    low, high = -math.inf, math.inf
    if sep:
        lo, colon, hi = bounds.partition(":")
        if not colon:
            raise ValueError(f"--fit {text!r}: bounds are LOW:HIGH, e.g. --fit p_static=8e6:11e6")
        try:
            low = float(lo) if lo.strip() else -math.inf
            high = float(hi) if hi.strip() else math.inf
        except ValueError:
            raise ValueError(f"--fit {text!r}: bounds must be numbers") from None
        if not low < high:
            raise ValueError(f"--fit {text!r}: LOW = {low:g} must be below HIGH = {high:g} (an empty range)")
    _default(name, f"--fit {text!r}")
    return Fit(name, low, high)


def _default(name: str, where: str) -> float:
    """The FMU's default of a Real parameter (``strut.``/``rig.`` qualified or plain)."""
    try:
        plain, qualified = split_qualified({name: None})
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    for role, names in qualified.items():
        for n in names:
            if n in _REAL[role]:
                return float(_REAL[role][n])
            raise ValueError(f"{where}: the {role} FMU has no Real parameter {n!r}")
    n = next(iter(plain))
    owners = [role for role in _REAL if n in _REAL[role]]
    if len(owners) != 1:
        known = sorted(set(_REAL["strut"]) | set(_REAL["rig"]))
        raise ValueError(f"{where}: {n!r} is " + ("in both FMUs: write strut.NAME or rig.NAME" if owners
                                                  else f"not a Real parameter of either FMU ({known})"))
    return float(_REAL[owners[0]][n])


# -- one run (in a worker) -------------------------------------------------------------------------------
@dataclass(frozen=True)
class RunTask:
    trace: Path
    fmus: dict
    layers: list  # parameter layers above the trace's sidecar
    signals: tuple


def run_channels(task: RunTask) -> dict:
    """Simulate one trace with the given parameters; the chosen channels on the trace's samples
    (NaN past the point where a run failed). Never raises for a failed run."""
    instance_pool.enable()
    trace = load_trace(task.trace)
    setup = run_setup(trace, layers=task.layers)
    try:
        run = simulate(task.fmus, setup)
    except Exception as exc:  # noqa: BLE001 - a parameter value the FMU refuses is a bad point, not a crash
        return {"ok": False, "message": f"{type(exc).__name__}: {exc}", "values": {}}
    t = trace.frame["time"].to_numpy()
    sim = run.frame
    values = {}
    for name in task.signals:
        v = np.interp(t, sim["time"].to_numpy(), sim[name].to_numpy()) if len(sim) > 1 else np.full(len(t), np.nan)
        if len(sim):
            v[t > sim["time"].iloc[-1] + 1e-12] = np.nan
        values[name] = v
    return {"ok": run.ok, "message": "" if run.ok else run.failure.message, "values": values}


# -- the fit (in the client) ------------------------------------------------------------------------------
@dataclass
class Calibration:
    fits: list[Fit]
    signals: list[str]
    start: dict[str, float]
    fitted: dict[str, float | None] = field(default_factory=dict)  # None: not identifiable
    standard_error: dict[str, float | None] = field(default_factory=dict)
    identifiable: dict[str, bool] = field(default_factory=dict)
    reason: dict[str, str] = field(default_factory=dict)
    correlations: dict[str, dict[str, float]] = field(default_factory=dict)
    cost_before: float = math.nan
    cost_after: float = math.nan
    runs: int = 0
    success: bool = False
    message: str = ""
    weights: dict = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    estimate: dict[str, float] = field(default_factory=dict)  # the optimiser's end point, identifiable or not


class _Problem:
    """Residuals and Jacobian over every trace, runs through the executor, a cache by point."""

    def __init__(self, traces, fits, start, signals, fmus, layers, executor, progress, max_runs):
        self.traces, self.fits, self.signals, self.fmus = traces, fits, signals, fmus
        self.layers, self.executor, self.progress = layers, executor, progress
        self.scale = np.array([abs(start[f.name]) or (f.high - f.low if math.isfinite(f.high - f.low) else 1.0)
                               for f in fits])
        self.measured, self.weights = {}, {}
        for path in traces:
            trace = load_trace(path)
            t_cols = {}
            for name in signals:
                m = trace.frame[name].to_numpy(dtype=float)
                t_cols[name] = m
            self.measured[path] = t_cols
            self.weights[path] = {name: _weight(trace, name, t_cols[name]) for name in signals}
        self.cache: dict[tuple, np.ndarray] = {}
        self.runs, self.max_runs = 0, max_runs * len(traces)

    def theta(self, u) -> dict[str, float]:
        return {f.name: float(x * s) for f, x, s in zip(self.fits, u, self.scale)}

    def _residuals(self, results: dict[Path, dict]) -> np.ndarray:
        parts = []
        for path in self.traces:
            values = results[path]["values"]
            for name in self.signals:
                m, w = self.measured[path][name], self.weights[path][name]
                sim = values.get(name, np.full(len(m), np.nan))
                r = (sim - m) / w
                parts.append(np.where(np.isfinite(r), r, FAILED_RESIDUAL))
        return np.concatenate(parts)

    def evaluate(self, points: list) -> list[np.ndarray]:
        """Residual vectors at several points, all runs in one batch through the executor."""
        keys = [tuple(np.round(np.asarray(u, dtype=float), 15)) for u in points]
        todo = [k for k in dict.fromkeys(keys) if k not in self.cache]
        if todo:
            if self.runs + len(todo) * len(self.traces) > self.max_runs:
                raise _Budget(f"the fit needs more than {self.max_runs} runs (--max-runs)")
            tasks = [RunTask(path, self.fmus, [*self.layers, self.theta(k)], tuple(self.signals))
                     for k in todo for path in self.traces]
            results: dict[int, dict] = {}
            for i, result in run_tasks(run_channels, tasks, self.executor, self.progress, "calibrate"):
                if isinstance(result, Lost):
                    raise _Budget(f"a run was lost: {result.reason}")
                results[i] = result
            self.runs += len(tasks)
            if interrupt.requested():
                raise _Budget("interrupted")
            n = len(self.traces)
            for j, k in enumerate(todo):
                self.cache[k] = self._residuals({path: results[j * n + i] for i, path in enumerate(self.traces)})
        return [self.cache[k] for k in keys]

    def fun(self, u) -> np.ndarray:
        return self.evaluate([u])[0]

    def jac(self, u) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        steps = []
        for j, fit in enumerate(self.fits):
            d = STEP * max(abs(u[j]), 1.0)
            if (u[j] + d) * self.scale[j] > fit.high:
                d = -d  # step away from an upper bound
            steps.append(d)
        points = [u] + [u + d * np.eye(len(u))[j] for j, d in enumerate(steps)]
        f = self.evaluate(points)
        return np.column_stack([(f[j + 1] - f[0]) / d for j, d in enumerate(steps)])


class _Budget(RuntimeError):
    """The fit stopped: too many runs, a lost run, or Ctrl-C."""


def _weight(trace, name: str, measured: np.ndarray) -> float:
    spec = (trace.sidecar.get("tolerances") or {}).get("signals", {}).get(name, {})
    rms = float(np.sqrt(np.mean(measured ** 2)))
    if "abs" in spec or "rel" in spec:
        w = max(float(spec.get("abs", 0.0)), float(spec.get("rel", 0.0)) * rms)
        if w > 0.0:
            return w
    if rms == 0.0:
        raise ValueError(f"{trace.path}: channel {name!r} is zero throughout: nothing to weight its residuals by")
    return rms


def _start_values(traces: list[Path], fits: list[Fit], layers: list[dict]) -> dict[str, float]:
    """The start of each fitted parameter: the last layer that sets it (the first trace's sidecar,
    then ``--params``), else the FMU's default."""
    setup = run_setup(load_trace(traces[0]))
    start = {}
    for fit in fits:
        plain = fit.name.split(".", 1)[-1]
        value = _default(fit.name, "--fit")
        for layer in [*setup.parameters, *layers]:
            for key in (plain, f"strut.{plain}", f"rig.{plain}"):
                if key in layer and isinstance(layer[key], (int, float)):
                    value = float(layer[key])
        start[fit.name] = value
    return start


def check_inputs(traces: list[Path], fits: list[Fit], signals: list[str]) -> None:
    """Everything a fit needs, refused before any run: readable traces carrying the channels."""
    if not traces:
        raise ValueError("calibrate: give at least one trace file")
    if not signals:
        raise ValueError("calibrate: --signals names no channel")
    names = [f.name for f in fits]
    if len(set(names)) != len(names):
        raise ValueError(f"calibrate: --fit names a parameter twice ({names})")
    for path in traces:
        try:
            trace = load_trace(path)
        except (OSError, TraceError) as exc:
            raise ValueError(f"calibrate: trace {path} cannot be read: {exc}") from None
        setup = run_setup(trace)  # refuses a trace that cannot drive a run (its mode, step and columns)
        for name in signals:
            if name not in comparable(setup.mode):
                raise ValueError(f"calibrate: --signals {name!r}: not simulated in {setup.mode} mode "
                                 f"({list(comparable(setup.mode))})")
            if not trace.has(name):
                raise ValueError(f"calibrate: trace {path} has no measured {name!r} column (columns {trace.columns})")


def calibrate(traces: list[Path], fits: list[Fit], signals: list[str], out: Path,
              executor: ExecutorSpec | None = None, fmu_dir: Path = DEFAULT_OUT, flavour: str = "native",
              parameters: list[dict] | None = None, progress: bool = False, max_runs: int = 200,
              plot: bool = True) -> Calibration:
    """Fit ``fits`` to ``traces`` on ``signals``; write ``calibration.json``, the parameters file
    ``calibrated_parameters.json`` (for ``--params``), overlays and validation tables to ``out``."""
    traces = [Path(p).resolve() for p in traces]
    check_inputs(traces, fits, signals)
    layers = list(parameters or [])
    start = _start_values(traces, fits, layers)
    for fit in fits:
        if not fit.low <= start[fit.name] <= fit.high:
            raise ValueError(f"--fit {fit.name}: the start value {start[fit.name]:g} is outside "
                             f"[{fit.low:g}, {fit.high:g}]")
    fmus = {model: Path(p).resolve() for model, p in ensure_built(fmu_dir, flavour).items()}
    problem = _Problem(traces, fits, start, list(signals), fmus, layers, executor or ExecutorSpec(), progress,
                       max_runs)
    result = Calibration(list(fits), list(signals), start,
                         weights={str(p): w for p, w in problem.weights.items()})
    with instance_pool.pooling():
        u, J, message, success = _least_squares(problem, fits, result)
    r = problem.fun(u) if tuple(np.round(u, 15)) in problem.cache else None
    result.runs, result.message, result.success = problem.runs, message, success
    if r is not None:
        result.cost_after = 0.5 * float(r @ r)
    theta = problem.theta(u)
    result.estimate = theta
    if J is not None and r is not None:
        _uncertainty(result, J, r, problem.scale, theta)
    else:
        for f in fits:
            result.fitted[f.name], result.standard_error[f.name] = None, None
            result.identifiable[f.name], result.reason[f.name] = False, "the fit did not finish"
    result.files = _write(result, traces, Path(out), fmus, fmu_dir, flavour, layers, plot)
    return result


def _least_squares(problem: _Problem, fits: list[Fit], result: Calibration):
    """The optimiser from the start values (``u = 1``; ``result.cost_before`` there): its end point
    (the best point run when the budget ran out), the Jacobian there (None when a run was lost or
    Ctrl-C), its message and whether it converged."""
    from scipy.optimize import least_squares  # noqa: PLC0415 - scipy loads only for a fit

    u0 = np.ones(len(fits))
    lower = np.array([f.low for f in fits]) / problem.scale
    upper = np.array([f.high for f in fits]) / problem.scale
    try:
        f0 = problem.fun(u0)
        result.cost_before = 0.5 * float(f0 @ f0)
        fit = least_squares(problem.fun, u0, jac=problem.jac, bounds=(lower, upper), method="trf",
                            x_scale=1.0, xtol=1e-10, ftol=1e-10, gtol=1e-10)
        u, message, success = fit.x, fit.message, bool(fit.success)
    except _Budget as exc:
        cached = min(problem.cache.items(), key=lambda kv: float(kv[1] @ kv[1]))
        u, message, success = np.array(cached[0]), str(exc), False
    problem.max_runs = math.inf  # the Jacobian at the end point is owed even when the budget ran out
    try:
        J = problem.jac(u) if not interrupt.requested() else None
    except _Budget:  # a lost run, or Ctrl-C while it ran
        J = None
    return u, J, message, success


def _uncertainty(result: Calibration, J: np.ndarray, r: np.ndarray, scale: np.ndarray, theta: dict) -> None:
    names = [f.name for f in result.fits]
    norms = np.linalg.norm(J, axis=0)
    biggest = float(norms.max()) if norms.size else 0.0
    keep = [j for j in range(len(names)) if norms[j] > ZERO_COLUMN * max(biggest, 1e-300)]
    for j, name in enumerate(names):
        if j not in keep:
            result.identifiable[name] = False
            result.reason[name] = "no influence on the fitted channels (Jacobian column zero)"
    cov = np.full((len(names), len(names)), np.nan)
    if keep:
        Jk = J[:, keep]
        dof = max(len(r) - len(keep), 1)
        s2 = float(r @ r) / dof
        JtJ = Jk.T @ Jk
        if np.linalg.cond(JtJ) < 1e14:
            ck = s2 * np.linalg.inv(JtJ)
        else:
            ck = s2 * np.linalg.pinv(JtJ)
            for j in keep:
                result.reason.setdefault(names[j], "")
        for a, i in enumerate(keep):
            for b, k in enumerate(keep):
                cov[i, k] = ck[a, b] * scale[i] * scale[k]
    for j, name in enumerate(names):
        if j not in keep:
            result.fitted[name] = result.standard_error[name] = None
            continue
        se = math.sqrt(cov[j, j]) if cov[j, j] >= 0 else math.inf
        value = theta[name]
        if not math.isfinite(se) or se > abs(value):
            result.identifiable[name] = False
            result.reason[name] = (f"the data cannot fix it: standard error {se:.3g} exceeds the value {value:.3g} "
                                   "(covariance singular or huge)")
            result.fitted[name] = result.standard_error[name] = None
        else:
            result.identifiable[name], result.reason[name] = True, ""
            result.fitted[name], result.standard_error[name] = value, se
    ok = [j for j, n in enumerate(names) if result.identifiable[n]]
    for i in ok:
        result.correlations[names[i]] = {names[k]: float(cov[i, k] / math.sqrt(cov[i, i] * cov[k, k])) for k in ok}


def write_fitted_parameters(result: Calibration, out: Path) -> tuple[dict[str, float], Path]:
    """``calibrated_parameters.json``: the identified parameters only, as a ``--params`` layer."""
    fitted = {n: v for n, v in result.fitted.items() if v is not None}
    params = out / "calibrated_parameters.json"
    with atomic_path(params) as partial:
        partial.write_text(json.dumps(fitted, indent=2) + "\n", encoding="utf-8")
    return fitted, params


def parameters_report(result: Calibration) -> dict[str, dict]:
    """Each fitted parameter's start, estimate, uncertainty, verdict and bounds, for ``calibration.json``."""
    return {f.name: {"start": result.start[f.name], "fitted": result.fitted.get(f.name),
                     "standard_error": result.standard_error.get(f.name),
                     "identifiable": result.identifiable.get(f.name, False),
                     "reason": result.reason.get(f.name, ""),
                     "optimiser_end_point": result.estimate.get(f.name),
                     "low": None if math.isinf(f.low) else f.low,
                     "high": None if math.isinf(f.high) else f.high} for f in result.fits}


def _write(result: Calibration, traces, out: Path, fmus, fmu_dir, flavour, layers, plot) -> list[Path]:
    fitted, params = write_fitted_parameters(result, out)
    files = [params]
    report = {
        "traces": [str(p) for p in traces], "signals": result.signals,
        "weights": result.weights,
        "parameters": parameters_report(result),
        "correlations": result.correlations,
        "cost_before": result.cost_before, "cost_after": result.cost_after, "runs": result.runs,
        "success": result.success, "message": result.message, "flavour": flavour,
        "fmus": {model: sha256_of(p) for model, p in fmus.items()},
    }
    target = out / "calibration.json"
    with atomic_path(target) as partial:
        partial.write_text(json.dumps(report, indent=2, default=_json) + "\n", encoding="utf-8")
    files.append(target)
    if interrupt.requested():
        return files
    before = [validate_case(p, fmu_dir, flavour=flavour, parameters=layers) for p in traces]
    after = [validate_case(p, fmu_dir, flavour=flavour, parameters=[*layers, fitted]) for p in traces]
    files.append(write_markdown(before, out / "validation_before.md", Path(traces[0]).parent))
    files.append(write_markdown(after, out / "validation_after.md", Path(traces[0]).parent))
    if plot:
        for path in traces:
            trace = load_trace(path)
            setup = run_setup(trace, flavour=flavour)
            frames = {label: simulate(fmus, setup.layered(*extra)).frame
                      for label, extra in (("before", layers), ("after", [*layers, fitted]))}
            files.append(plots.time_history(frames, out / f"{stem_of(path)}_overlay.png", tuple(result.signals),
                                            measured=trace.frame, title=f"calibration: {stem_of(path)}"))
    return files


def _json(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return str(value)


def format_calibration(result: Calibration) -> str:
    lines = [f"{'parameter':20s} {'start':>12s} {'fitted':>12s} {'std error':>10s}"]
    for f in result.fits:
        value, se = result.fitted.get(f.name), result.standard_error.get(f.name)
        if value is None:
            lines.append(f"{f.name:20s} {result.start[f.name]:12.5g} {'-':>12s} {'-':>10s}  not identifiable: "
                         f"{result.reason.get(f.name, '')}")
        else:
            lines.append(f"{f.name:20s} {result.start[f.name]:12.5g} {value:12.5g} {se:10.3g}")
    lines.append(f"cost {result.cost_before:.6g} -> {result.cost_after:.6g} in {result.runs} runs: {result.message}")
    return "\n".join(lines)

