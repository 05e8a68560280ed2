"""A study as data: the TOML spec of ``strut-cosim sweep`` (docs/studies.md), checked, and its cases.

Everything is checked before any run: unknown keys and names, empty ranges, unknown protocols and
settings, traces that cannot be read. Every error names the file and the key.

The cases are the product of the design's points, the configurations, the inputs (the protocol,
or each trace) and the road realisations. Each case carries everything it needs as plain values
(its row in the results): the varied values, the configuration, the road's seed. The seeds come
from ``numpy.random.SeedSequence(study.seed)``: the design's draws from one child, realisation
``r``'s road seed from another, so the same realisation is the same road at every point of the
design (common random numbers: differences between points are not masked by the road).
"""

from __future__ import annotations

import hashlib
import inspect
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from strut_fmi.table import RIG_VARIABLES, STRUT_VARIABLES

from cosim.harness.controllers import DAMPER_LAWS, DAMPER_SETTINGS, SPRING_LAWS, SPRING_SETTINGS
from cosim.harness.parameters import split_qualified
from cosim.harness.traces import TraceError, load_trace
from cosim.inputs.protocols import PROTOCOLS

DESIGNS = ("grid", "lhs", "monte-carlo")
BUILDERS = ("belgian",)  # protocols built per case from its seed and speed
SPECIAL = ("speed_kmh", "seed", "damper_contrast")  # varied quantities that are not FMU parameters
TOP_KEYS = ("study", "run", "configurations", "vary")
STUDY_KEYS = ("name", "description", "seed", "design", "samples", "realisations", "metrics", "baseline")
RUN_KEYS = ("protocol", "traces", "t_end", "h", "speed_kmh", "length", "parameters")
CONFIG_KEYS = ("label", "spring", "damper", "spring_settings", "damper_settings")
VARY_KEYS = ("values", "low", "high", "count", "log")
DEFAULT_METRICS = ("rms_a_body", "wk_rms_a_body", "peak_F_N", "rms_x_m")

_FMU_PARAMETERS = {"strut": {v.name: v.type for v in STRUT_VARIABLES if v.causality == "parameter"},
                   "rig": {v.name: v.type for v in RIG_VARIABLES if v.causality == "parameter"}}


class SpecError(ValueError):
    """A study spec that cannot run; the message names the file and the key."""


@dataclass(frozen=True)
class Configuration:
    """Valve settings of a case: a setting per valve and the control laws' arguments."""

    label: str
    spring: str = "off"
    damper: str = "off"
    spring_settings: dict = field(default_factory=dict)
    damper_settings: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Quantity:
    """One varied quantity: explicit values, or a range (``count`` points on a grid; drawn otherwise)."""

    name: str
    values: tuple | None = None
    low: float | None = None
    high: float | None = None
    count: int | None = None
    log: bool = False

    def grid(self) -> list:
        if self.values is not None:
            return list(self.values)
        if self.log:
            return [float(v) for v in np.geomspace(self.low, self.high, self.count)]
        return [float(v) for v in np.linspace(self.low, self.high, self.count)]

    def from_unit(self, u: float):
        """The value at ``u`` in [0, 1): a value of the list, or a point of the range (log-uniform with ``log``)."""
        if self.values is not None:
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        if self.log:
            return float(math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low))))
        return float(self.low + u * (self.high - self.low))


@dataclass(frozen=True)
class Case:
    """One run of a study, reproducible from these values alone (its row in the results)."""

    index: int
    configuration: Configuration
    source: str  # the protocol's name, or the trace's path
    values: dict  # varied quantity -> value
    realisation: int
    road_seed: int
    key: str  # a hash of everything that makes the case: a result is reused only under the same key


@dataclass(frozen=True)
class Study:
    path: Path
    name: str
    description: str
    seed: int
    design: str
    samples: int
    realisations: int
    metrics: tuple[str, ...]
    baseline: str | None
    protocol: str | None
    traces: tuple[Path, ...]
    t_end: float | None
    h: float
    speed_kmh: float
    length: float
    parameters: dict
    configurations: tuple[Configuration, ...]
    quantities: tuple[Quantity, ...]

    @property
    def sources(self) -> list[str]:
        return [self.protocol] if self.protocol is not None else [str(p) for p in self.traces]

    @property
    def uses_road(self) -> bool:
        return self.protocol in BUILDERS

    def cases(self) -> list[Case]:
        """Every case, in a fixed order (configuration, source, design point, realisation)."""
        root = np.random.SeedSequence(self.seed)
        design_seq, road_seq = root.spawn(2)
        points = self._points(design_seq)
        realisations = self.realisations if self.uses_road else 1
        road_seeds = [int(s.generate_state(1)[0]) for s in road_seq.spawn(realisations)]
        run = {k: getattr(self, k) for k in ("t_end", "h", "speed_kmh", "length")}
        cases = []
        for configuration, source, values, r in itertools.product(self.configurations, self.sources, points,
                                                                  range(realisations)):
            seed = int(values["seed"]) if "seed" in values else road_seeds[r]
            blob = json.dumps({"configuration": configuration.__dict__, "source": source, "values": values,
                               "road_seed": seed, "parameters": self.parameters, "run": run},
                              sort_keys=True, default=str)
            cases.append(Case(len(cases), configuration, source, dict(values), r, seed,
                              hashlib.sha256(blob.encode()).hexdigest()[:16]))
        return cases

    def _points(self, seq: np.random.SeedSequence) -> list[dict]:
        if not self.quantities:
            return [{}]
        names = [q.name for q in self.quantities]
        if self.design == "grid":
            return [dict(zip(names, combo)) for combo in itertools.product(*(q.grid() for q in self.quantities))]
        rng = np.random.default_rng(seq)
        d = len(self.quantities)
        if self.design == "lhs":
            from scipy.stats import qmc  # noqa: PLC0415 - scipy loads only for a Latin hypercube

            unit = qmc.LatinHypercube(d=d, seed=rng).random(self.samples)
        else:
            unit = rng.random((self.samples, d))
        return [{q.name: q.from_unit(float(u)) for q, u in zip(self.quantities, row)} for row in unit]


# -- reading and checking -------------------------------------------------------------------------------
def load_study(path: Path | str) -> Study:
    """Read and check a spec; :class:`SpecError` names the file and the key of the first problem."""
    path = Path(path)
    raw = _read_spec(path)
    where = str(path)
    _known(where, "", raw, TOP_KEYS)
    study = _table(where, "study", raw.get("study", {}))
    _known(where, "study", study, STUDY_KEYS)
    run = _table(where, "run", raw.get("run", {}))
    _known(where, "run", run, RUN_KEYS)
    seed, design, samples, realisations, metrics = _study_settings(where, study)
    protocol, trace_paths = _run_source(where, path, run)
    t_end, h, speed, length, parameters = _run_settings(where, run)
    configurations, baseline = _checked_configurations(where, raw, study)
    quantities = tuple(_quantity(where, name, spec, design, configurations, protocol)
                       for name, spec in _table(where, "vary", raw.get("vary", {})).items())
    if design != "grid" and not quantities:
        raise SpecError(f"{where}: study.design = {design!r} needs at least one [vary.NAME] range")
    return Study(path, study.get("name", path.stem), study.get("description", ""), seed, design, samples,
                 realisations, tuple(metrics), baseline, protocol, trace_paths, t_end, h, speed, length,
                 dict(parameters), configurations, quantities)


def _read_spec(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SpecError(f"{path}: cannot read the spec ({exc.strerror or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not valid TOML ({exc})") from None


def _study_settings(where: str, study: dict) -> tuple[int, str, int, int, list]:
    """The ``[study]`` table's seed, design, samples, realisations and metrics, checked."""
    seed = study.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"{where}: study.seed = {seed!r} must be an integer >= 0")
    design = study.get("design", "grid")
    if design not in DESIGNS:
        raise SpecError(f"{where}: study.design = {design!r} must be one of {list(DESIGNS)}")
    samples = _count(where, "study.samples", study.get("samples", 10))
    realisations = _count(where, "study.realisations", study.get("realisations", 1))
    metrics = study.get("metrics", list(DEFAULT_METRICS))
    if not isinstance(metrics, list) or not metrics or not all(isinstance(m, str) for m in metrics):
        raise SpecError(f"{where}: study.metrics = {metrics!r} must be a list of metric names")
    return seed, design, samples, realisations, metrics


def _run_source(where: str, path: Path, run: dict) -> tuple[str | None, tuple[Path, ...]]:
    """What the ``[run]`` table drives the cases with: a protocol's name, or readable traces."""
    protocol, traces = run.get("protocol"), run.get("traces")
    if (protocol is None) == (traces is None):
        raise SpecError(f"{where}: run: give either 'protocol' or 'traces', not both or neither")
    if protocol is not None:
        if protocol not in PROTOCOLS and protocol not in BUILDERS:
            raise SpecError(f"{where}: run.protocol = {protocol!r} is not one of {[*PROTOCOLS, *BUILDERS]}")
        return protocol, ()
    if isinstance(traces, str):
        traces = [traces]
    if not isinstance(traces, list) or not traces:
        raise SpecError(f"{where}: run.traces = {traces!r} must name at least one trace file")
    trace_paths = tuple((path.parent / t).resolve() for t in traces)
    for text, trace in zip(traces, trace_paths):
        try:
            load_trace(trace)
        except (OSError, TraceError) as exc:
            raise SpecError(f"{where}: run.traces: {text!r} cannot be read: {exc}") from None
    return None, trace_paths


def _run_settings(where: str, run: dict) -> tuple[float | None, float, float, float, dict]:
    """The ``[run]`` table's t_end, h, speed_kmh, length and parameters, checked."""
    t_end = run.get("t_end")
    if t_end is not None:
        t_end = _positive(where, "run.t_end", t_end)
    h = _positive(where, "run.h", run.get("h", 1e-3))
    speed = _positive(where, "run.speed_kmh", run.get("speed_kmh", 25.0))
    length = _positive(where, "run.length", run.get("length", 100.0))
    parameters = _table(where, "run.parameters", run.get("parameters", {}))
    for name, value in parameters.items():
        _parameter_name(where, f"run.parameters.{name}", name)
        _plain(where, f"run.parameters.{name}", value)
    return t_end, h, speed, length, parameters


def _checked_configurations(where: str, raw: dict, study: dict) -> tuple[tuple, str | None]:
    """The configurations, each label once, and the baseline among them."""
    configurations = tuple(_configurations(where, raw.get("configurations")))
    labels = [c.label for c in configurations]
    if len(set(labels)) != len(labels):
        raise SpecError(f"{where}: configurations: labels {labels} repeat; give each a 'label'")
    baseline = study.get("baseline")
    if baseline is not None and baseline not in labels:
        raise SpecError(f"{where}: study.baseline = {baseline!r} is not a configuration's label ({labels})")
    return configurations, baseline


def _known(where: str, at: str, table: dict, keys) -> None:
    unknown = sorted(set(table) - set(keys))
    if unknown:
        place = f"{at}: " if at else ""
        raise SpecError(f"{where}: {place}unknown key(s) {unknown}; known: {list(keys)}")


def _table(where: str, key: str, value) -> dict:
    if not isinstance(value, dict):
        raise SpecError(f"{where}: {key} must be a table, not {value!r}")
    return value


def _count(where: str, key: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise SpecError(f"{where}: {key} = {value!r} must be an integer >= 1")
    return value


def _positive(where: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise SpecError(f"{where}: {key} = {value!r} must be a finite number > 0")
    return float(value)


def _plain(where: str, key: str, value) -> None:
    ok = isinstance(value, (bool, int, str)) or (isinstance(value, float) and math.isfinite(value))
    if not ok:
        raise SpecError(f"{where}: {key} = {value!r} must be a finite number, a boolean or a string")


def _parameter_name(where: str, key: str, name: str) -> None:
    """An FMU parameter, named as for ``--param``: refused by name if no FMU has it."""
    try:
        plain, qualified = split_qualified({name: None})
    except ValueError as exc:
        raise SpecError(f"{where}: {key}: {exc}") from None
    for role, names in qualified.items():
        for n in names:
            if n not in _FMU_PARAMETERS[role]:
                raise SpecError(f"{where}: {key}: the {role} FMU has no parameter {n!r}; its parameters are "
                                f"{sorted(_FMU_PARAMETERS[role])}")
    for n in plain:
        if not any(n in names for names in _FMU_PARAMETERS.values()):
            raise SpecError(f"{where}: {key}: unknown parameter {n!r}: not a parameter of either FMU, nor one of "
                            f"{list(SPECIAL)}, nor spring.ARG / damper.ARG of a control law")


def law_arguments(setting: str, valve: str) -> list[str]:
    laws = SPRING_LAWS if valve == "spring" else DAMPER_LAWS
    if setting not in laws:
        return []
    return [p for p in inspect.signature(laws[setting].__init__).parameters if p != "self"]


def _configurations(where: str, raw) -> list[Configuration]:
    if raw is None:
        return [Configuration("spring off, damper off")]
    if not isinstance(raw, list) or not raw:
        raise SpecError(f"{where}: configurations must be a list of tables ([[configurations]]), not {raw!r}")
    out = []
    for i, item in enumerate(raw):
        at = f"configurations[{i}]"
        _table(where, at, item)
        _known(where, at, item, CONFIG_KEYS)
        spring, damper = item.get("spring", "off"), item.get("damper", "off")
        if spring not in SPRING_SETTINGS:
            raise SpecError(f"{where}: {at}.spring = {spring!r} is not one of {SPRING_SETTINGS}")
        if damper not in DAMPER_SETTINGS:
            raise SpecError(f"{where}: {at}.damper = {damper!r} is not one of {DAMPER_SETTINGS}")
        settings = {}
        for valve, setting in (("spring", spring), ("damper", damper)):
            table = _table(where, f"{at}.{valve}_settings", item.get(f"{valve}_settings", {}))
            allowed = law_arguments(setting, valve)
            for name, value in table.items():
                if name not in allowed:
                    raise SpecError(f"{where}: {at}.{valve}_settings.{name}: {valve} = {setting!r} takes "
                                    f"{allowed or 'no settings'}")
                _plain(where, f"{at}.{valve}_settings.{name}", value)
            settings[valve] = dict(table)
        label = item.get("label", f"spring {spring}, damper {damper}")
        out.append(Configuration(str(label), spring, damper, settings["spring"], settings["damper"]))
    return out


def _quantity(where: str, name: str, spec, design: str, configurations, protocol) -> Quantity:
    at = f"vary.{name}"
    spec = _table(where, at, spec)
    _known(where, at, spec, VARY_KEYS)
    valve, dot, argument = name.partition(".")
    if dot and valve in ("spring", "damper"):
        takers = [c.label for c in configurations if argument in law_arguments(getattr(c, valve), valve)]
        if not takers:
            raise SpecError(f"{where}: {at}: no configuration's {valve} law takes {argument!r}")
    elif name in ("speed_kmh", "seed"):
        if protocol not in BUILDERS:
            raise SpecError(f"{where}: {at}: the road's {name} varies only with run.protocol = 'belgian'")
    elif name != "damper_contrast":
        _parameter_name(where, at, name)
    if "values" in spec:
        if any(k in spec for k in ("low", "high", "count", "log")):
            raise SpecError(f"{where}: {at}: give 'values' or a range (low, high), not both")
        values = spec["values"]
        if not isinstance(values, list) or not values:
            raise SpecError(f"{where}: {at}.values = {values!r} must be a non-empty list (an empty range)")
        for i, value in enumerate(values):
            _plain(where, f"{at}.values[{i}]", value)
        if name == "seed" and not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in values):
            raise SpecError(f"{where}: {at}.values = {values!r}: road seeds are integers >= 0")
        return Quantity(name, values=tuple(values))
    if "low" not in spec or "high" not in spec:
        raise SpecError(f"{where}: {at}: give 'values' or a range 'low' and 'high'")
    low, high = (spec["low"], spec["high"])
    for key, value in (("low", low), ("high", high)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise SpecError(f"{where}: {at}.{key} = {value!r} must be a finite number")
    if not low < high:
        raise SpecError(f"{where}: {at}: low = {low!r} must be below high = {high!r} (an empty range)")
    log = spec.get("log", False)
    if not isinstance(log, bool):
        raise SpecError(f"{where}: {at}.log = {log!r} must be true or false")
    if log and low <= 0:
        raise SpecError(f"{where}: {at}: a log range needs low > 0, not {low!r}")
    if name == "seed":
        raise SpecError(f"{where}: {at}: road seeds are listed ('values'), or drawn with study.realisations")
    count = spec.get("count")
    if design == "grid":
        count = _count(where, f"{at}.count", count if count is not None else 0)
    elif count is not None:
        raise SpecError(f"{where}: {at}.count: only a grid takes a count (study.samples sets the draws)")
    return Quantity(name, low=float(low), high=float(high), count=count, log=log)
