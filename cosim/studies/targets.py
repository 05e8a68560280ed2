"""``strut-cosim calibrate --targets FILE.toml``: fit FMU parameters to reported numbers.

A user of a physical strut often has a handful of summary numbers from a test report (RMS
accelerations, natural frequencies, a settling, a ride-height rise), not traces. A target file
names the cases (a protocol, the valve settings, fixed parameters), the targets (a case, a
metric, the reported value and its tolerance or weight) and the parameters to fit:

```toml
[fit]
tau_thermal = { low = 0.5, high = 60.0 }     # or tau_thermal = [0.5, 60.0]; {} for no bounds

[case.belgian_hard]
protocol = "belgian-25"       # step-43, sweep, belgian-25, belgian-20, ... (SDOF protocols)
spring = "off"
damper = "on"                 # "off", "on" or a law's name (karnopp, ride-height, ...)
realisations = 8              # Belgian paving: the median over this many roads (at least 8)
parameters = { F_coulomb = 300.0 }   # fixed parameters of this case, named as for --param

[target.hard_rms]
case = "belgian_hard"
metric = "rms_a_body"         # see METRICS
value = 1.48
tolerance = 0.07              # residual (model - value) / tolerance; or weight = w: w (model - value) / |value|
# over = "belgian_soft"       # a ratio of two cases: metric(case) / metric(over), road by road
```

The fit is :mod:`cosim.studies.calibrate`'s: trust-region least squares on the parameters relative
to their start values, a forward-difference Jacobian whose runs all go through the executor at
once, the same outputs (``calibration.json``, ``calibrated_parameters.json`` for ``--params``).
The tolerances are the reported numbers' uncertainty, so the covariance is ``(JᵀJ)⁻¹`` in
tolerance units (not scaled by the residuals' variance: with as many targets as parameters it has
no degrees of freedom). A parameter along a direction the targets do not see (a singular value
of the scaled Jacobian below :data:`RANK_TOLERANCE` of the largest), or whose standard error
exceeds its value, is reported as not identifiable by these targets, with no value.

A file with an unknown metric, protocol, valve setting, case or parameter is refused before any
run, naming the file and the line (tomllib gives no line numbers: the line is found by scanning
the text for the table's header and the key).
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from strut_fmi.table import RIG_VARIABLES, STRUT_VARIABLES

from cosim.analysis import metrics as run_metrics
from cosim.common import interrupt
from cosim.common.executors import ExecutorSpec, Lost, run_tasks
from cosim.common.files import atomic_path, sha256_of
from cosim.fmu import pool as instance_pool
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.harness.case import run_setup
from cosim.harness.controllers import DAMPER_SETTINGS, SPRING_SETTINGS, make_controller
from cosim.harness.master import simulate
from cosim.harness.runner import body_transmissibility
from cosim.inputs import signals
from cosim.inputs.protocols import PROTOCOLS, READING_SUFFIX, protocol as named_protocol
from cosim.seed import realisations
from cosim.seed.reproduce import MIN_COHERENCE, RESONANCE_SEARCH_HZ, second_overshoot
from cosim.studies.calibrate import Calibration, Fit, parameters_report, parse_fit, write_fitted_parameters

METRICS = {
    "rms_a_body": "RMS body acceleration [m/s2] (any case)",
    "f_n": "natural frequency [Hz] of the step-response fit (step protocols)",
    "peak_after_one_cycle": "excursion at the peak after one full cycle, a fraction of the step (step protocols)",
    "ride_height_rise": "mean extension over the last 5 s less the passive run's on the same road [m] (Belgian)",
    "resonance_frequency": "peak of the body transmissibility in 0.5-5 Hz [Hz] (sweep)",
}
# The protocols on the SDOF rig, by name (building each to ask its mode would draw every road).
SDOF_PROTOCOLS = [name for name in PROTOCOLS if name.startswith(("step-", "belgian-")) or name == "sweep"]
STEP_METRICS = ("f_n", "peak_after_one_cycle")
MIN_REALISATIONS = 8
DIFF_STEP = 1e-2  # relative forward-difference step: medians over roads and valve switching are not smooth below it
RANK_TOLERANCE = 1e-6
FAILED_RESIDUAL = 1e3
H_STEP = 1e-3  # s, the step and sweep runs' communication step (as the report's)

_PARAMETERS = {"strut": {v.name for v in STRUT_VARIABLES if v.causality == "parameter"},
               "rig": {v.name for v in RIG_VARIABLES if v.causality == "parameter"}}


class TargetFileError(ValueError):
    """A target file refused before any run: the file, the line and what is wrong."""


@dataclass(frozen=True)
class Case:
    name: str
    protocol: str
    spring: str = "off"
    damper: str = "off"
    parameters: dict = field(default_factory=dict)
    realisations: int = 1

    @property
    def belgian(self) -> bool:
        return self.protocol.startswith("belgian-")


@dataclass(frozen=True)
class Target:
    name: str
    case: str
    metric: str
    value: float
    tolerance: float | None = None
    weight: float | None = None
    over: str | None = None  # a ratio: metric(case) / metric(over)

    def residual(self, model: float) -> float:
        if not math.isfinite(model):
            return FAILED_RESIDUAL
        if self.tolerance is not None:
            return (model - self.value) / self.tolerance
        return self.weight * (model - self.value) / (abs(self.value) or 1.0)


@dataclass
class TargetFile:
    path: Path
    cases: dict[str, Case]
    targets: list[Target]
    fits: list[Fit]


# -- reading the file, with line numbers -----------------------------------------------------------------------
def line_of(text: str, table: str, key: str | None = None) -> int:
    """The 1-based line of ``[table]`` (or of ``key`` inside it, or inside ``[table.SUB]``, or
    inline in it); the header's line when the key is not found, 1 when neither is."""
    lines = text.splitlines()
    header = re.compile(r"^\s*\[\s*" + r"\s*\.\s*".join(_quoted(p) for p in table.split(".")) + r"\s*\]")
    start = next((i for i, line in enumerate(lines) if header.match(line)), None)
    if start is None:
        return 1
    if key is None:
        return start + 1
    key_at = re.compile(r"(^|[{,\s])" + _quoted(key) + r"\s*=")
    for i in range(start + 1, len(lines)):
        if re.match(r"^\s*\[", lines[i]) and not lines[i].strip().startswith(f"[{table}."):
            break
        if key_at.search(lines[i].split("#", 1)[0]):
            return i + 1
    return start + 1


def _quoted(name: str) -> str:
    return "(?:" + re.escape(name) + "|\"" + re.escape(name) + "\"|'" + re.escape(name) + "')"


def load_targets(path: Path | str) -> TargetFile:
    """Read and check a target file; :class:`TargetFileError` names the line of the first fault."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text)
    except OSError as exc:
        raise TargetFileError(f"--targets {path}: cannot read it ({exc.strerror or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise TargetFileError(f"--targets {path}: not valid TOML ({exc})") from None

    def refuse(table: str, key: str | None, message: str) -> TargetFileError:
        return TargetFileError(f"{path}:{line_of(text, table, key)}: [{table}] {message}")

    unknown = sorted(set(data) - {"fit", "case", "target"})
    if unknown:
        raise refuse(unknown[0], None, "is not a table of a target file (fit, case.NAME, target.NAME)")
    cases = {name: _case(name, body, refuse) for name, body in data.get("case", {}).items()}
    targets = [_target(name, body, cases, refuse) for name, body in data.get("target", {}).items()]
    if not targets:
        raise TargetFileError(f"{path}: no [target.NAME] table: nothing to fit to")
    fits = [_fit(name, bounds, refuse) for name, bounds in data.get("fit", {}).items()]
    return TargetFile(path, cases, targets, fits)


def _case(name: str, body: dict, refuse) -> Case:
    table = f"case.{name}"
    known = {"protocol", "spring", "damper", "parameters", "realisations"}
    for key in body:
        if key not in known:
            raise refuse(table, key, f"{key!r} is not a key of a case ({sorted(known)})")
    proto = body.get("protocol")
    if proto not in SDOF_PROTOCOLS:
        raise refuse(table, "protocol", f"protocol = {proto!r} is not one of the SDOF protocols {SDOF_PROTOCOLS}")
    for valve, known_settings in (("spring", SPRING_SETTINGS), ("damper", DAMPER_SETTINGS)):
        if body.get(valve, "off") not in known_settings:
            raise refuse(table, valve, f"{valve} = {body[valve]!r} is not one of {list(known_settings)}")
    parameters = body.get("parameters", {})
    for key, value in parameters.items():
        _check_parameter(key, lambda message, k=key: refuse(table, k, message))
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise refuse(table, key, f"parameter {key} = {value!r} must be a number or a string")
    count = body.get("realisations", MIN_REALISATIONS if proto.startswith("belgian-") else 1)
    if isinstance(count, bool) or not isinstance(count, int) or count < 1 or (
            proto.startswith("belgian-") and count < MIN_REALISATIONS) or (not proto.startswith("belgian-")
                                                                            and count != 1):
        raise refuse(table, "realisations", f"realisations = {count!r}: Belgian paving takes the median over at "
                     f"least {MIN_REALISATIONS} roads; other protocols have one input (1)")
    return Case(name, proto, body.get("spring", "off"), body.get("damper", "off"), dict(parameters), count)


def _check_parameter(name: str, refuse) -> None:
    role, dot, plain = name.partition(".")
    if dot and role in _PARAMETERS:
        if plain not in _PARAMETERS[role]:
            raise refuse(f"the {role} FMU has no parameter {plain!r}")
        return
    if not any(name in names for names in _PARAMETERS.values()):
        raise refuse(f"{name!r} is not a parameter of either FMU")


def _target(name: str, body: dict, cases: dict[str, Case], refuse) -> Target:
    table = f"target.{name}"
    known = {"case", "metric", "value", "tolerance", "weight", "over"}
    for key in body:
        if key not in known:
            raise refuse(table, key, f"{key!r} is not a key of a target ({sorted(known)})")
    for key in ("case", "over"):
        if key in body and body[key] not in cases:
            raise refuse(table, key, f"{key} = {body[key]!r} names no [case.NAME] table (cases: {sorted(cases)})")
    if "case" not in body:
        raise refuse(table, None, "has no case = NAME")
    metric = body.get("metric")
    if metric not in METRICS:
        raise refuse(table, "metric", f"metric = {metric!r} is not one of {sorted(METRICS)}")
    for case_name in filter(None, (body["case"], body.get("over"))):
        why = _metric_refusal(metric, cases[case_name])
        if why:
            raise refuse(table, "metric", why)
    value = body.get("value")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise refuse(table, "value", f"value = {value!r} must be a finite number")
    if ("tolerance" in body) == ("weight" in body):
        raise refuse(table, "weight" if "weight" in body else None,
                     "needs one of tolerance = T (> 0) or weight = W (> 0), not both or neither")
    spread = body.get("tolerance", body.get("weight"))
    if isinstance(spread, bool) or not isinstance(spread, (int, float)) or not spread > 0:
        raise refuse(table, "tolerance" if "tolerance" in body else "weight", f"{spread!r} must be a number > 0")
    return Target(name, body["case"], metric, float(value), body.get("tolerance"), body.get("weight"),
                  body.get("over"))


def _metric_refusal(metric: str, case: Case) -> str:
    if metric in STEP_METRICS and not case.protocol.startswith("step-"):
        return f"metric = {metric!r} needs a step protocol; case {case.name!r} runs {case.protocol!r}"
    if metric == "ride_height_rise" and not case.belgian:
        return f"metric = 'ride_height_rise' needs Belgian paving; case {case.name!r} runs {case.protocol!r}"
    if metric == "resonance_frequency" and case.protocol != "sweep":
        return f"metric = 'resonance_frequency' needs the sweep; case {case.name!r} runs {case.protocol!r}"
    return ""


def _fit(name: str, bounds, refuse) -> Fit:
    if isinstance(bounds, dict):
        unknown = set(bounds) - {"low", "high"}
        if unknown:
            raise refuse("fit", name, f"{name}: bounds are {{ low = L, high = H }}, not {sorted(unknown)}")
        low, high = bounds.get("low", ""), bounds.get("high", "")
    elif isinstance(bounds, list) and len(bounds) == 2:
        low, high = bounds
    else:
        raise refuse("fit", name, f"{name} = {bounds!r}: give {{ low = L, high = H }}, [L, H] or {{}}")
    try:
        return parse_fit(f"{name}={low}:{high}")
    except ValueError as exc:
        raise refuse("fit", name, str(exc).replace("--fit ", "")) from None


# -- the runs (in a worker) --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Run:
    """One FMU run of a case at one parameter point; ``seed``: the Belgian road's realisation."""

    protocol: str
    spring: str
    damper: str
    seed: int | None
    parameters: tuple  # layers, later ones winning
    fmus: dict


def run_group(runs: tuple[Run, ...]) -> list[dict]:
    """The runs of one input (a road, or a protocol), one after the other, so a worker draws a
    road once; each result holds every metric the run gives (NaN where it does not)."""
    instance_pool.enable()
    return [run_numbers(run) for run in runs]


def _merged(layers) -> dict:
    merged: dict = {}
    for layer in layers:
        merged.update(layer)
    return merged


def _road_of(name: str) -> tuple[float, str]:
    """A Belgian protocol's speed [km/h] and roughness reading, from its name."""
    unit = next((u for u, suffix in READING_SUFFIX.items() if name.endswith(suffix)), signals.ROUGHNESS_UNIT)
    return float(name.split("-")[1]), unit


def run_numbers(run: Run) -> dict:
    """Simulate one run; its numbers by metric (``mean_x_end`` for the ride height). Never raises."""
    numbers = {m: math.nan for m in (*METRICS, "mean_x_end")}
    if run.protocol.startswith("belgian-"):
        speed, unit = _road_of(run.protocol)
        road = realisations.run_one(realisations.RoadCase(speed, run.seed, run.spring, run.damper, run.fmus, unit,
                                                          _merged(run.parameters)))
        numbers.update(rms_a_body=road.rms_a_body, mean_x_end=road.mean_x_end, error=road.error)
        return numbers
    proto = named_protocol(run.protocol)
    try:
        result = simulate(run.fmus, run_setup(proto, h=H_STEP, layers=list(run.parameters),
                                              controller=make_controller(run.spring, run.damper)))
    except Exception as exc:  # noqa: BLE001 - a parameter point the FMU refuses is a bad point, not a crash
        return {**numbers, "error": f"{type(exc).__name__}: {exc}"}
    if not result.ok:
        return {**numbers, "error": f"stopped at t = {result.failure.time:.6g} s: {result.failure.message}"}
    frame = result.frame
    numbers["rms_a_body"] = float(np.sqrt(np.mean(frame["a_body"].to_numpy() ** 2)))
    if proto.step_time is not None:
        response = run_metrics.step_response_frequency(frame["time"].to_numpy(), frame["z_body"].to_numpy(),
                                                       proto.step_time)
        numbers["f_n"] = response.natural_frequency_Hz
        numbers["peak_after_one_cycle"] = second_overshoot(SimpleNamespace(result=result), response)
    if run.protocol == "sweep":
        numbers["resonance_frequency"] = resonance_frequency(result)
    return {**numbers, "error": ""}


def resonance_frequency(result) -> float:
    """The peak of |z_body / z_road| in :data:`RESONANCE_SEARCH_HZ`, coherent lines only [Hz]."""
    spectrum = body_transmissibility(result)
    f, mag, coh = spectrum.frequency_Hz, spectrum.magnitude, spectrum.coherence
    near = (f >= RESONANCE_SEARCH_HZ[0]) & (f <= RESONANCE_SEARCH_HZ[1]) & (coh >= MIN_COHERENCE)
    return float(f[near][np.argmax(mag[near])]) if near.any() else math.nan


# -- the targets' values at parameter points (in the client) ---------------------------------------------------
def passive_of(case: Case) -> Case:
    """The ride height's reference: the same road and parameters with both valves passive (soft)."""
    return Case(f"{case.name} (passive reference)", case.protocol, "off", "off", case.parameters, case.realisations)


def needed_cases(tf: TargetFile) -> list[Case]:
    """Every case the targets run, the ride height's passive references included, once each."""
    chosen: dict[str, Case] = {}
    for target in tf.targets:
        for name in filter(None, (target.case, target.over)):
            case = tf.cases[name]
            chosen[case.name] = case
            if target.metric == "ride_height_rise":
                chosen[passive_of(case).name] = passive_of(case)
    return list(chosen.values())


def _seeds(case: Case) -> list[int | None]:
    return list(range(case.realisations)) if case.belgian else [None]


def _per_input(results: dict, case: Case, metric: str) -> dict:
    """The metric of ``case`` by input (road seed), from the runs' numbers."""
    values = {seed: results[(case.name, seed)][metric if metric != "ride_height_rise" else "mean_x_end"]
              for seed in _seeds(case)}
    if metric == "ride_height_rise":
        passive = passive_of(case)
        values = {seed: v - results[(passive.name, seed)]["mean_x_end"] for seed, v in values.items()}
    return values


def _median(values) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.median(finite)) if len(finite) == len(values) and finite else math.nan


def target_value(tf: TargetFile, target: Target, results: dict) -> float:
    """The model's value of one target: the median over the case's inputs; a ratio road by road
    where both cases run the same roads, else the ratio of the two medians."""
    mine = _per_input(results, tf.cases[target.case], target.metric)
    if target.over is None:
        return _median(list(mine.values()))
    theirs = _per_input(results, tf.cases[target.over], target.metric)
    if set(mine) == set(theirs) and None not in mine:
        return _median([mine[s] / theirs[s] if theirs[s] else math.nan for s in mine])
    below = _median(list(theirs.values()))
    return _median(list(mine.values())) / below if below else math.nan


def model_values(tf: TargetFile, points: list[list[dict]], fmus: dict, executor: ExecutorSpec | None = None,
                 progress: bool = False) -> list[dict]:
    """Each target's model value at each point (a point: parameter layers); all runs in one batch
    through the executor, grouped by input. Raises :class:`FitStopped` for a lost run or Ctrl-C."""
    cases = needed_cases(tf)
    groups: dict[tuple, list[tuple]] = {}
    for k, layers in enumerate(points):
        for case in cases:
            for seed in _seeds(case):
                run = Run(case.protocol, case.spring, case.damper, seed, (*layers, case.parameters), fmus)
                groups.setdefault((case.protocol, seed), []).append(((k, case.name, seed), run))
    keys = list(groups)
    numbers: dict[tuple, dict] = {}
    for i, outcome in run_tasks(run_group, [tuple(r for _, r in groups[key]) for key in keys],
                                executor or ExecutorSpec(), progress, "targets", worker_setup=instance_pool.enable):
        if isinstance(outcome, Lost):
            raise FitStopped(f"a run was lost: {outcome.reason}")
        for (index, _), result in zip(groups[keys[i]], outcome):
            numbers[index] = result
    if interrupt.requested():
        raise FitStopped("interrupted")
    values = []
    for k in range(len(points)):
        results = {(name, seed): r for (j, name, seed), r in numbers.items() if j == k}
        values.append({t.name: target_value(tf, t, results) for t in tf.targets})
    return values


def subset(tf: TargetFile, names: list[str]) -> TargetFile:
    """The file's targets named in ``names`` (in the file's order), its cases and fits."""
    unknown = sorted(set(names) - {t.name for t in tf.targets})
    if unknown:
        raise ValueError(f"{tf.path}: no target {unknown} (targets: {[t.name for t in tf.targets]})")
    return TargetFile(tf.path, tf.cases, [t for t in tf.targets if t.name in names], tf.fits)


def runs_per_point(tf: TargetFile) -> int:
    return sum(len(_seeds(case)) for case in needed_cases(tf))


class FitStopped(RuntimeError):
    """The fit stopped: too many runs, a lost run, or Ctrl-C."""


# -- the fit ------------------------------------------------------------------------------------------------------
def fmu_default(name: str) -> float:
    """A Real parameter's FMU default (``strut.``/``rig.`` qualified or plain; :func:`parse_fit` checked it)."""
    role, dot, plain = name.partition(".")
    tables = {"strut": STRUT_VARIABLES, "rig": RIG_VARIABLES}
    chosen = [tables[role]] if dot and role in tables else list(tables.values())
    key = plain if dot and role in tables else name
    return next(float(v.start) for table in chosen for v in table if v.name == key and v.type == "Real")


def start_values(fits: list[Fit], layers: list[dict]) -> dict[str, float]:
    """Each fitted parameter's start: the last ``--params`` layer that sets it, else the FMU's default."""
    start = {}
    for fit in fits:
        plain = fit.name.split(".", 1)[-1]
        value = fmu_default(fit.name)
        for layer in layers:
            for key in (plain, f"strut.{plain}", f"rig.{plain}"):
                if isinstance(layer.get(key), (int, float)) and not isinstance(layer.get(key), bool):
                    value = float(layer[key])
        start[fit.name] = value
    return start


class TargetProblem:
    """Residuals and a forward-difference Jacobian over the targets, a cache by point."""

    def __init__(self, tf: TargetFile, fits: list[Fit], start: dict, fmus: dict, layers: list[dict],
                 executor: ExecutorSpec, progress: bool, max_runs: float):
        self.tf, self.fits, self.fmus, self.layers = tf, fits, fmus, layers
        self.executor, self.progress, self.max_runs = executor, progress, max_runs
        self.scale = np.array([abs(start[f.name]) or 1.0 for f in fits])
        self.cache: dict[tuple, dict] = {}
        self.runs = 0

    def theta(self, u) -> dict[str, float]:
        return {f.name: float(x * s) for f, x, s in zip(self.fits, u, self.scale)}

    def values(self, points: list) -> list[dict]:
        keys = [tuple(np.round(np.asarray(u, dtype=float), 15)) for u in points]
        todo = [k for k in dict.fromkeys(keys) if k not in self.cache]
        if todo:
            cost = len(todo) * runs_per_point(self.tf)
            if self.runs + cost > self.max_runs:
                raise FitStopped(f"the fit needs more than {self.max_runs} runs (--max-runs)")
            found = model_values(self.tf, [[*self.layers, self.theta(k)] for k in todo], self.fmus, self.executor,
                                 self.progress)
            self.runs += cost
            self.cache.update(zip(todo, found))
        return [self.cache[k] for k in keys]

    def residuals(self, values: dict) -> np.ndarray:
        return np.array([t.residual(values[t.name]) for t in self.tf.targets])

    def fun(self, u) -> np.ndarray:
        return self.residuals(self.values([u])[0])

    def jac(self, u) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        steps = []
        for j, fit in enumerate(self.fits):
            d = DIFF_STEP * max(abs(u[j]), 1.0)
            steps.append(-d if (u[j] + d) * self.scale[j] > fit.high else d)  # step away from an upper bound
        points = [u] + [u + d * np.eye(len(u))[j] for j, d in enumerate(steps)]
        f = [self.residuals(v) for v in self.values(points)]
        return np.column_stack([(f[j + 1] - f[0]) / d for j, d in enumerate(steps)])


def calibrate_targets(path: "Path | str | TargetFile", out: Path, fits: list[Fit] | None = None,
                      executor: ExecutorSpec | None = None, fmu_dir: Path = DEFAULT_OUT, flavour: str = "native",
                      parameters: list[dict] | None = None, progress: bool = False,
                      max_runs: int = 200) -> Calibration:
    """Fit the file's ``[fit]`` parameters and ``fits`` to its targets; write ``calibration.json``
    and ``calibrated_parameters.json`` (for ``--params``) to ``out``. ``max_runs``: most FMU runs
    per target (as ``calibrate``'s per trace)."""
    from scipy.optimize import least_squares  # noqa: PLC0415 - scipy loads only for a fit

    tf = path if isinstance(path, TargetFile) else load_targets(path)
    fits = _all_fits(tf, fits or [])
    layers = list(parameters or [])
    start = start_values(fits, layers)
    for fit in fits:
        if not fit.low <= start[fit.name] <= fit.high:
            raise ValueError(f"fit {fit.name}: the start value {start[fit.name]:g} is outside "
                             f"[{fit.low:g}, {fit.high:g}]")
    fmus = {model: str(Path(p).resolve()) for model, p in ensure_built(fmu_dir, flavour).items()}
    problem = TargetProblem(tf, fits, start, fmus, layers, executor or ExecutorSpec(), progress,
                            max_runs * len(tf.targets))
    result = Calibration(list(fits), [t.name for t in tf.targets], start)
    u0 = np.ones(len(fits))
    bounds = (np.array([f.low for f in fits]) / problem.scale, np.array([f.high for f in fits]) / problem.scale)
    with instance_pool.pooling():
        try:
            before = problem.fun(u0)
            result.cost_before = 0.5 * float(before @ before)
            fit = least_squares(problem.fun, u0, jac=problem.jac, bounds=bounds, method="trf", x_scale=1.0,
                                xtol=1e-6, ftol=1e-6, gtol=1e-8)
            u, result.message, result.success = fit.x, fit.message, bool(fit.success)
        except FitStopped as exc:
            u = np.array(min(problem.cache, key=lambda k: float(np.sum(problem.residuals(problem.cache[k]) ** 2))))
            result.message, result.success = str(exc), False
        problem.max_runs = math.inf  # the Jacobian at the end point is owed even when the budget ran out
        try:
            J = None if interrupt.requested() else problem.jac(u)
        except FitStopped:
            J = None
    r = problem.fun(u)
    result.cost_after, result.runs, result.estimate = 0.5 * float(r @ r), problem.runs, problem.theta(u)
    uncertainty(result, J, problem.scale)
    values = {"before": problem.values([u0])[0], "after": problem.values([u])[0]}
    result.files = write_outputs(result, tf, values, Path(out), fmus, flavour)
    return result


def _all_fits(tf: TargetFile, extra: list[Fit]) -> list[Fit]:
    fits = {f.name: f for f in tf.fits}
    fits.update({f.name: f for f in extra})  # --fit wins over the file's bounds
    if not fits:
        raise ValueError(f"{tf.path}: no parameter to fit: give a [fit] table or --fit NAME")
    return list(fits.values())


def _unseen(J: np.ndarray, keep: list[int]) -> int | None:
    """The kept column that leans most on a direction the targets do not see (a null direction of
    the Jacobian), or None when the kept columns have full rank."""
    Jk = J[:, keep]
    _, s, Vt = np.linalg.svd(Jk, full_matrices=True)
    seen = int(np.sum(s > RANK_TOLERANCE * (s.max() if s.size else 0.0)))
    if seen == len(keep):
        return None
    loading = np.linalg.norm(Vt[seen:, :], axis=0)
    return keep[int(np.argmax(loading))]


def uncertainty(result: Calibration, J: np.ndarray | None, scale: np.ndarray) -> None:
    """Standard errors ``sqrt(diag((JᵀJ)⁻¹))`` (residuals in tolerance units) of the parameters the
    targets identify; the others get no value and the reason."""
    names = [f.name for f in result.fits]
    result.fitted = dict.fromkeys(names)
    result.standard_error = dict.fromkeys(names)
    result.identifiable = dict.fromkeys(names, False)
    if J is None:
        result.reason = dict.fromkeys(names, "the fit did not finish")
        return
    norms = np.linalg.norm(J, axis=0)
    keep = [j for j in range(len(names)) if norms[j] > 1e-9 * max(float(norms.max()), 1e-300)]
    for j in set(range(len(names))) - set(keep):
        result.reason[names[j]] = "no influence on the targets (Jacobian column zero)"
    while keep and (j := _unseen(J, keep)) is not None:
        keep.remove(j)
        result.reason[names[j]] = ("the targets cannot separate it from the others fitted (it lies along a null "
                                   "direction of the Jacobian: more parameters than the targets fix)")
    cov = np.linalg.inv(J[:, keep].T @ J[:, keep]) * np.outer(scale[keep], scale[keep]) if keep else np.zeros((0, 0))
    for a, j in enumerate(list(keep)):
        name, se = names[j], math.sqrt(max(cov[a, a], 0.0))
        value = result.estimate[name]
        if se > abs(value):
            result.reason[name] = f"the data cannot fix it: standard error {se:.3g} exceeds the value {value:.3g}"
            continue
        result.fitted[name], result.standard_error[name], result.identifiable[name] = value, se, True
        result.reason[name] = ""
    ok = [a for a, j in enumerate(keep) if result.identifiable[names[j]]]
    for a in ok:
        result.correlations[names[keep[a]]] = {names[keep[b]]: float(cov[a, b] / math.sqrt(cov[a, a] * cov[b, b]))
                                               for b in ok}


def _finite(value):
    return value if isinstance(value, float) and math.isfinite(value) else None


def write_outputs(result: Calibration, tf: TargetFile, values: dict, out: Path, fmus: dict, flavour: str) -> list[Path]:
    """``calibration.json`` (parameters, targets before and after) and ``calibrated_parameters.json``."""
    out.mkdir(parents=True, exist_ok=True)
    _, params = write_fitted_parameters(result, out)
    report = {
        "targets_file": str(tf.path),
        "targets": [{"name": t.name, "case": t.case, "over": t.over, "metric": t.metric, "value": t.value,
                     "tolerance": t.tolerance, "weight": t.weight, "model_before": _finite(values["before"][t.name]),
                     "model_after": _finite(values["after"][t.name])} for t in tf.targets],
        "cases": {name: {"protocol": c.protocol, "spring": c.spring, "damper": c.damper,
                         "parameters": c.parameters, "realisations": c.realisations} for name, c in tf.cases.items()},
        "parameters": parameters_report(result),
        "correlations": result.correlations, "cost_before": _finite(result.cost_before),
        "cost_after": _finite(result.cost_after), "runs": result.runs, "success": result.success,
        "message": result.message, "flavour": flavour, "fmus": {m: sha256_of(Path(p)) for m, p in fmus.items()},
    }
    target = out / "calibration.json"
    with atomic_path(target) as partial:
        partial.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    return [params, target]


def format_targets(report_path: Path) -> str:
    """The targets before and after, for the terminal (the parameters: ``format_calibration``)."""
    report = json.loads(Path(report_path).read_text())
    lines = [f"{'target':28s} {'value':>10s} {'before':>10s} {'after':>10s}"]
    for t in report["targets"]:
        cells = [f"{v:10.4g}" if v is not None else f"{'-':>10s}" for v in (t["model_before"], t["model_after"])]
        lines.append(f"{t['name']:28s} {t['value']:10.4g} {cells[0]} {cells[1]}")
    return "\n".join(lines)
