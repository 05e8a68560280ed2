"""The seed's reported results, reproduced on the FMUs with default parameters: what ``demo`` reports.

Each ``*_findings`` function runs its part of the programme (through :mod:`cosim.harness.runner`, so
every run is written with its sidecar and figures) and returns :class:`Finding` records: numbers
and verdicts, no prose. A finding holds the seed's result it answers (value, words and place,
:mod:`cosim.seed.reported`), the model's values, the criteria fixed before the runs as
:class:`Criterion` data, the verdict, and the diagnostic numbers behind the reason where the model
and the seed part. :mod:`cosim.seed.report` puts them into words. Nothing here tunes a parameter
to meet a criterion; the numbers the criteria use are in :data:`CRITERIA`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim.analysis import metrics, plots
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.harness.runner import RunOutcome, body_transmissibility, run_case, run_configurations
from cosim.inputs import signals
from cosim.inputs.protocols import protocol as named_protocol
from cosim.seed import realisations
from cosim.seed.realisations import RoadCase, RoadResult, Spread
from cosim.seed.reported import SeedResult, by_id

CRITERIA = {
    "fn_spring_off_Hz": (0.9, 1.3),
    "fn_spring_on_Hz": (1.35, 2.1),
    "second_overshoot_max": 0.05,  # "damped out within one cycle": the peak after one full cycle, of the step
    "resonance_band_Hz": (1.0, 2.0),
    "isolation_band_Hz": (3.0, 10.0),   # "above resonance": where the sweep still has coherence
    "ride_height_raise_m": 0.020,
    "ride_height_target_m": 0.025,  # the laws' target, the seed's 25 mm
    "ride_height_window_s": 5.0,   # the raise is the mean over the run's last 5 s (it ends at 18 s, within 20 s)
}
ISOTHERMAL_TAU = 0.005  # s
INSTANT_VALVES = {"valve_delay_fraction": 0.0}  # diagnostic runs: valves switch at the command
STEP = "step-43"       # the seed's Figure 4-12 and its 1.5 Hz / 1 Hz: a 43 mm step (section 4.6.1)
STEP_TIME = named_protocol(STEP).step_time  # s, when the actuator starts the step
PASSIVE_PAIRS = [("off", "off"), ("on", "off"), ("off", "on"), ("on", "on")]
BELGIAN_PAIRS = [("off", "on"), ("on", "on"), ("off", "karnopp"), ("off", "off")]
RESONANCE_SEARCH_HZ = (0.5, 5.0)  # where the sweep's transmissibility peak is looked for
MIN_COHERENCE = 0.5


@dataclass(frozen=True)
class Criterion:
    """A criterion fixed before the runs, as data. ``judges`` says what it judges:

    - ``"band"``: every value named in ``quantities`` is finite and within [``low``, ``high``]
      (None: that side is open);
    - ``"direction"``: the first value is below the second (the seed's result as a direction);
    - ``"lowest"``: the first value is the lowest of them.

    A value over road realisations (:class:`cosim.seed.realisations.Spread`) is judged by its
    median; the report gives its range beside it.
    """

    judges: str
    quantities: tuple[str, ...]
    low: float | None = None
    high: float | None = None

    def __post_init__(self):
        if self.judges not in ("band", "direction", "lowest"):
            raise ValueError(f"Criterion: judges = {self.judges!r} must be 'band', 'direction' or 'lowest'")

    def holds(self, values: Mapping[str, float]) -> bool:
        numbers = [float(values[q]) for q in self.quantities]
        if self.judges == "band":
            return all(math.isfinite(v) and (self.low is None or v >= self.low)
                       and (self.high is None or v <= self.high) for v in numbers)
        if self.judges == "direction":
            return numbers[0] < numbers[1]
        finite = [v for v in numbers if math.isfinite(v)]
        return math.isfinite(numbers[0]) and numbers[0] <= min(finite)


@dataclass
class Finding:
    """One of the seed's results against the model's: numbers and a verdict, no prose."""

    id: str                 # the result's name: the seed result it answers (cosim.seed.reported), unless ``answers``
    values: dict            # the model's numbers, by name (a Spread: over road realisations); the criteria judge some
    criteria: tuple[Criterion, ...] = ()  # empty: reported, not judged
    diagnostics: dict = field(default_factory=dict)  # numbers behind the reason (diagnostic runs, bounds)
    figures: list[Path] = field(default_factory=list)
    tables: dict = field(default_factory=dict)  # data frames behind the numbers, by name
    answers: str = ""       # the seed result it answers, where that is not ``id``
    passed: bool | None = field(init=False)  # every criterion holds; None: not judged

    def __post_init__(self):
        self.passed = all(c.holds(self.values) for c in self.criteria) if self.criteria else None

    @property
    def seed(self) -> SeedResult:
        """The seed's value, unit, words and place."""
        return by_id(self.answers or self.id)


def _label(spring: str, damper: str) -> str:
    return f"spring {spring}, damper {damper}"


# -- linearised natural frequency, for the reason -------------------------------------------------
def linearised_frequency(spring: str, process: str, mass: float | None = None) -> float:
    """Small-amplitude natural frequency [Hz] of the SDOF rig about static, isothermal or isentropic
    gas (the project's BWR gas with real-gas c_v), accumulators in parallel (spring off) or 1 alone;
    ``mass`` defaults to the rig's (3186 kg)."""
    from strut_physics.accumulator import gas_mass_from_charge  # noqa: PLC0415
    from strut_physics.gas import make_gas_model  # noqa: PLC0415
    from strut_physics.parameters import StrutParameters  # noqa: PLC0415
    from strut_physics.rig import RigParameters  # noqa: PLC0415

    if process not in ("isothermal", "isentropic"):
        raise ValueError(f"linearised_frequency: process = {process!r} must be 'isothermal' or 'isentropic'")
    p = StrutParameters()
    mass = RigParameters().m if mass is None else mass
    gas = make_gas_model("bwr")
    volumes = [p.V1_static] + ([p.V2_static] if spring == "off" else [])
    compliance = 0.0  # dV/dp of the gas, summed over the accumulators in the circuit
    for volume in volumes:
        mass_gas = gas_mass_from_charge(gas, p.p_static, p.T_static, volume)
        v = volume / mass_gas
        dv = 1e-6 * v
        dp_dv = (gas.pressure(p.T_static, v + dv) - gas.pressure(p.T_static, v - dv)) / (2.0 * dv)
        if process == "isentropic":  # (dp/dv)_s = (dp/dv)_T - T (dp/dT)_v^2 / c_v
            dp_dv -= p.T_static * gas.dp_dT(p.T_static, v) ** 2 / gas.cv(p.T_static, v)
        compliance += mass_gas / -dp_dv
    stiffness = p.A_piston ** 2 / compliance
    return math.sqrt(stiffness / mass) / (2.0 * math.pi)


def linearised_band(spring: str) -> dict:
    """The linearised natural frequencies [Hz], isothermal and adiabatic, by name."""
    return {"linearised_isothermal_Hz": linearised_frequency(spring, "isothermal"),
            "linearised_adiabatic_Hz": linearised_frequency(spring, "isentropic")}


# -- steps -----------------------------------------------------------------------------------------
def _step(outcome: RunOutcome) -> metrics.StepResponse:
    frame = outcome.result.frame
    return metrics.step_response_frequency(frame["time"].to_numpy(), frame["z_body"].to_numpy(), STEP_TIME)


def _excursion_after(outcome: RunOutcome, response: metrics.StepResponse, delay: float) -> float:
    """Largest |z_body - final| later than ``delay`` s after the step, as a fraction of the step."""
    frame = outcome.result.frame
    t, z = frame["time"].to_numpy(), frame["z_body"].to_numpy()
    size = abs(response.final_value - response.initial_value)
    return float(np.max(np.abs(z[t >= STEP_TIME + delay] - response.final_value)) / size)


def second_overshoot(outcome: RunOutcome, response: metrics.StepResponse) -> float:
    """The body's excursion beyond its final position at the peak after one full cycle (the third
    extremum after the step: overshoot, undershoot, overshoot), as a fraction of the step; 0 if the
    motion has no such peak. Extrema count when they stand out by 1 % of the step."""
    from scipy.signal import find_peaks  # noqa: PLC0415

    frame = outcome.result.frame
    t, z = frame["time"].to_numpy(), frame["z_body"].to_numpy()
    z = z[t >= STEP_TIME]
    size = abs(response.final_value - response.initial_value)
    maxima = find_peaks(z, prominence=0.01 * size)[0]
    minima = find_peaks(-z, prominence=0.01 * size)[0]
    extrema = np.sort(np.concatenate([maxima, minima]))
    return float(abs(z[extrema[2]] - response.final_value) / size) if len(extrema) >= 3 else 0.0


def step_findings(out: Path, progress: bool = False, **settings) -> list[Finding]:
    """The 43 mm step in the four passive states, and the stiff spring again with a near-isothermal
    gas (omega tau = 0.06 at 1.9 Hz): natural frequencies and damping against the seed's."""
    outcomes = run_configurations(PASSIVE_PAIRS, protocol=STEP, out=out, plot=False, progress=progress, **settings)
    responses = {pair: _step(outcomes[_label(*pair)]) for pair in PASSIVE_PAIRS}
    iso = _step(run_case(protocol=STEP, spring="on", damper="off", parameters={"tau_thermal": ISOTHERMAL_TAU},
                         out=out, name=f"{STEP}_spring-on_damper-off_tau-{ISOTHERMAL_TAU:g}s", plot=False,
                         progress=progress, **settings))
    figures = _step_figure(outcomes, responses, Path(out))
    return [_natural_frequency("off", responses[("off", "off")], None, figures),
            _natural_frequency("on", responses[("on", "off")], iso, figures),
            _underdamped(responses, figures), _one_cycle(outcomes, responses, figures)]


def moving_until(outcomes: dict, responses: dict, fraction: float = 0.02) -> float:
    """The last time [s] any of the step runs is more than ``fraction`` of the step from its final
    position: where the step figure may end."""
    last = STEP_TIME
    for pair, response in responses.items():
        frame = outcomes[_label(*pair)].result.frame
        t, z = frame["time"].to_numpy(), frame["z_body"].to_numpy()
        far = np.abs(z - response.final_value) > fraction * abs(response.final_value - response.initial_value)
        if far.any():
            last = max(last, float(t[far][-1]))
    return last


def _step_figure(outcomes: dict, responses: dict, out: Path) -> list[Path]:
    frames = {_words(*pair): outcomes[_label(*pair)].result.frame for pair in PASSIVE_PAIRS}
    end = min(max(frame["time"].iloc[-1] for frame in frames.values()), moving_until(outcomes, responses) + 0.3)
    title = (f"{STEP[-2:]} mm actuator step, SDOF rig (until every run is within 2 % of its final position); "
             "spring on = stiff (accumulator 2 isolated), damper on = hard")
    return [plots.time_history(frames, out / f"{STEP}_overlay.png", ("z_road", "z_body", "x", "a_body", "F"),
                               title=title, window=(0.0, end))]


def _natural_frequency(spring: str, r: metrics.StepResponse, iso: metrics.StepResponse | None,
                       figures: list[Path]) -> Finding:
    diagnostics = linearised_band(spring)
    if iso is not None:
        from strut_physics.parameters import StrutParameters  # noqa: PLC0415

        tau = StrutParameters().tau_thermal
        diagnostics.update(near_isothermal_natural_frequency_Hz=iso.natural_frequency_Hz,
                           near_isothermal_tau_s=ISOTHERMAL_TAU, tau_thermal_s=tau,
                           omega_tau_at_seed_frequency=2.0 * math.pi * by_id(f"step_fn_spring_{spring}").value * tau)
    low, high = CRITERIA[f"fn_spring_{spring}_Hz"]
    return Finding(f"step_fn_spring_{spring}",
                   {"natural_frequency_Hz": r.natural_frequency_Hz, "damped_frequency_Hz": r.damped_frequency_Hz,
                    "damping_ratio": r.damping_ratio},
                   (Criterion("band", ("natural_frequency_Hz",), low, high),), diagnostics, figures)


def _underdamped(responses: dict, figures: list[Path]) -> Finding:
    under = {s: responses[(s, "off")] for s in ("off", "on")}
    values = {**{f"zeta_spring_{s}": r.damping_ratio for s, r in under.items()},
              **{f"extrema_spring_{s}": r.extrema for s, r in under.items()},
              **{f"overshoot_spring_{s}": r.overshoot for s, r in under.items()}}
    return Finding("step_damper_off_underdamped", values,
                   (Criterion("band", ("zeta_spring_off", "zeta_spring_on"), high=1.0),
                    Criterion("band", ("extrema_spring_off", "extrema_spring_on"), low=2)), figures=figures)


def _one_cycle(outcomes: dict, responses: dict, figures: list[Path]) -> Finding:
    """The peak after one full cycle; beside it, as a diagnostic, the largest excursion later than
    one natural period (1/f_n of the damper-off run) after the step start."""
    second = {f"second_overshoot_spring_{s}_damper_{d}": second_overshoot(outcomes[_label(s, d)], responses[(s, d)])
              for s, d in PASSIVE_PAIRS}
    excursion = {f"excursion_after_one_period_spring_{s}": _excursion_after(
        outcomes[_label(s, "on")], responses[(s, "on")], 1.0 / responses[(s, "off")].natural_frequency_Hz)
        for s in ("off", "on")}
    judged = ("second_overshoot_spring_off_damper_on", "second_overshoot_spring_on_damper_on")
    return Finding("step_damper_on_one_cycle", second,
                   (Criterion("band", judged, high=CRITERIA["second_overshoot_max"]),), excursion, figures)


# -- Belgian paving over road realisations -----------------------------------------------------------
# The seed's four RMS body accelerations (sections 4.6.2, 5.3.2) by valve setting. The 0.72 and 1.36
# runs are read as damper soft: Table D-2 lists Figure D-12 (spring soft) as damper OFF and D-13 (spring
# stiff) as damper OFF, while the text and D-12's caption say damper "on" (docs/model.md, section 7).
SEED_RMS = {("off", "off"): "belgian_rms_spring_off_damper_on", ("on", "off"): "belgian_rms_spring_on_damper_on",
            ("off", "on"): "belgian_rms_damper_on_spring_off", ("off", "karnopp"): "belgian_rms_karnopp_spring_off"}
ROUGHNESS_PAIRS = list(SEED_RMS)
UNIT_KEYS = {"cycles/m": "cycles", "rad/m": "rad"}
RIDE_HEIGHT_LAWS = ("ride-height", "ride-height-pressure")
SPRING_STARTS = (0, 1)  # the spring valve open (soft) or closed (stiff) at t = 0


def _pair_key(spring: str, damper: str) -> str:
    return f"{spring}_{damper}"


def road_cases(fmus: dict, n: int = realisations.REALISATIONS) -> list[RoadCase]:
    """Every Belgian-paving run of the report: the four valve settings in both readings of the
    roughness at 25 km/h, Karnopp with instant valves, and the two ride-height laws from either
    valve start state, their instant-valve runs and the passive reference at 20 km/h; ``n`` roads
    each. Seed 0's runs in the default reading keep their frames (for the figures)."""
    default = signals.ROUGHNESS_UNIT
    cases = [RoadCase(25.0, seed, s, d, fmus, unit, keep_frame=seed == 0 and unit == default)
             for unit in UNIT_KEYS for s, d in ROUGHNESS_PAIRS for seed in range(n)]
    cases += [RoadCase(25.0, seed, "off", "karnopp", fmus, default, INSTANT_VALVES) for seed in range(n)]
    cases += [RoadCase(20.0, seed, law, "off", fmus, default, {"strut.spring_cmd_start": start},
                       keep_frame=seed == 0 and start == 0)
              for law in RIDE_HEIGHT_LAWS for start in SPRING_STARTS for seed in range(n)]
    cases += [RoadCase(20.0, seed, law, "off", fmus, default, INSTANT_VALVES) for law in RIDE_HEIGHT_LAWS
              for seed in range(n)]
    cases += [RoadCase(20.0, seed, "off", "off", fmus, default, keep_frame=seed == 0) for seed in range(n)]
    return cases


def _select(results: list[RoadResult], speed: float, spring: str, damper: str, unit: str | None = None,
            instant: bool = False, start: int | None = None) -> list[RoadResult]:
    unit = unit or signals.ROUGHNESS_UNIT
    chosen = [r for r in results if r.case.speed_kmh == speed and r.case.spring == spring
              and r.case.damper == damper and r.case.roughness_unit == unit
              and ("valve_delay_fraction" in r.case.parameters) == instant
              and (start is None or r.case.parameters.get("strut.spring_cmd_start", 0) == start)]
    return sorted(chosen, key=lambda r: r.case.seed)


def _rms(results: list[RoadResult]) -> dict[int, float]:
    return {r.case.seed: r.rms_a_body for r in results}


def _paired_gain(better: dict[int, float], worse: dict[int, float]) -> Spread:
    """1 - better / worse, road by road (the same seed), over the roads both have."""
    return Spread.of([1.0 - better[k] / worse[k] for k in better if k in worse])


def log_distance(model: dict[tuple, float], seed: dict[tuple, float]) -> float:
    """Root mean square of ln(model / seed) over the settings: how far, as a factor, the model's
    RMS body accelerations are from the seed's (0: equal; 0.69: a factor 2 off on average)."""
    terms = [math.log(model[k] / seed[k]) ** 2 for k in seed]
    return math.sqrt(sum(terms) / len(terms))


def belgian_runs(fmu_dir: Path | None = None, flavour: str = "native", jobs: int = realisations.JOBS,
                 n: int = realisations.REALISATIONS, progress: bool = False) -> list[RoadResult]:
    """The Belgian-paving runs of :func:`road_cases` on ``jobs`` worker processes (no figures: this
    may run on a thread beside the other stages)."""
    fmus = {k: str(Path(v).resolve()) for k, v in ensure_built(Path(fmu_dir or DEFAULT_OUT), flavour).items()}
    return realisations.run_cases(road_cases(fmus, n), jobs, progress)


def belgian_findings(out: Path, progress: bool = False, fmu_dir: Path | None = None, flavour: str = "native",
                     jobs: int = realisations.JOBS, n: int = realisations.REALISATIONS,
                     results: list[RoadResult] | None = None, **_settings) -> list[Finding]:
    """Belgian paving over ``n`` road realisations (two worker processes): the roughness unit the
    seed's four RMS accelerations support; spring soft against stiff (damper soft); Karnopp
    against the hard damper (spring soft); the ride-height raise of both laws at 20 km/h.
    ``results``: the runs of :func:`belgian_runs`, if already made."""
    results = belgian_runs(fmu_dir, flavour, jobs, n, progress) if results is None else results
    errors = [f"{r.case.spring}/{r.case.damper} seed {r.case.seed}: {r.error}" for r in results if r.error]
    out = Path(out)
    figures = _belgian_figure(results, out)
    return [_roughness(results, n, errors), *_belgian_gains(results, figures), *_ride_heights(results, out)]


def _roughness(results: list[RoadResult], n: int, errors: list[str]) -> Finding:
    seed = {pair: by_id(i).value for pair, i in SEED_RMS.items()}
    values: dict = {}
    distances = {}
    for unit, key in UNIT_KEYS.items():
        spreads = {pair: Spread.of(_rms(_select(results, 25.0, *pair, unit)).values()) for pair in ROUGHNESS_PAIRS}
        values.update({f"rms_{key}_{_pair_key(*pair)}": spread for pair, spread in spreads.items()})
        distances[unit] = log_distance({pair: sp.median for pair, sp in spreads.items()}, seed)
        values[f"log_distance_{key}"] = distances[unit]
    supported = min(distances, key=distances.get)
    values["supported_unit"] = supported
    values["default_unit"] = signals.ROUGHNESS_UNIT
    other = next(u for u in UNIT_KEYS if u != signals.ROUGHNESS_UNIT)
    criterion = Criterion("direction", (f"log_distance_{UNIT_KEYS[signals.ROUGHNESS_UNIT]}",
                                        f"log_distance_{UNIT_KEYS[other]}"))
    return Finding("belgian_roughness_unit", values, (criterion,),
                   {"realisations": n, "failed_runs": errors, "h_s": realisations.H}, answers=SEED_RMS[("off", "off")])


def _belgian_gains(results: list[RoadResult], figures: list[Path]) -> list[Finding]:
    soft, stiff = _rms(_select(results, 25.0, "off", "off")), _rms(_select(results, 25.0, "on", "off"))
    hard, karnopp = _rms(_select(results, 25.0, "off", "on")), _rms(_select(results, 25.0, "off", "karnopp"))
    instant = _rms(_select(results, 25.0, "off", "karnopp", instant=True))
    spring = Finding("belgian_spring_improvement",
                     {"rms_spring_off": Spread.of(soft.values()), "rms_spring_on": Spread.of(stiff.values()),
                      "improvement": _paired_gain(soft, stiff)},
                     (Criterion("direction", ("rms_spring_off", "rms_spring_on")),), figures=figures)
    gain = Finding("belgian_karnopp_improvement",
                   {"rms_damper_on": Spread.of(hard.values()), "rms_karnopp": Spread.of(karnopp.values()),
                    "improvement": _paired_gain(karnopp, hard)},
                   (Criterion("direction", ("rms_karnopp", "rms_damper_on")),),
                   {"rms_damper_off": Spread.of(soft.values()), "soft_improvement": _paired_gain(soft, hard),
                    "rms_karnopp_instant_valves": Spread.of(instant.values()),
                    "instant_improvement": _paired_gain(instant, hard)}, figures)
    return [spring, gain]


def _words(spring: str, damper: str) -> str:
    """A valve setting in the legend's words: spring on = stiff, damper on = hard."""
    s = {"off": "soft (off)", "on": "stiff (on)"}.get(spring, spring)
    d = {"off": "soft (off)", "on": "hard (on)"}.get(damper, damper)
    return f"spring {s}, damper {d}"


def _belgian_figure(results: list[RoadResult], out: Path) -> list[Path]:
    frames = {_words(r.case.spring, r.case.damper): r.frame for r in results
              if r.frame is not None and r.case.speed_kmh == 25.0}
    if not frames:
        return []
    title = (f"Belgian paving at 25 km/h, road 0 of {realisations.REALISATIONS} (C = 2e-5 per "
             f"{signals.ROUGHNESS_UNIT}); spring on = stiff (accumulator 2 isolated), damper on = hard")
    return [plots.time_history(frames, out / "belgian-25_realisation-0.png", ("z_road", "x", "a_body", "F"),
                               title=title, window=(0.0, 6.0))]


def _raise(results: list[RoadResult], passive: dict[int, float]) -> Spread:
    return Spread.of([r.mean_x_end - passive[r.case.seed] for r in results if r.case.seed in passive])


def _ride_heights(results: list[RoadResult], out: Path) -> list[Finding]:
    """The raise is measured against the same road with the valves passive (spring soft, damper
    soft): the mean extension over the run's last 5 s less the passive run's, so the road's own
    low-frequency content cancels."""
    passive_runs = _select(results, 20.0, "off", "off")
    passive = {r.case.seed: r.mean_x_end for r in passive_runs}
    figure = _ride_height_figure(results, out)
    findings = []
    for law in RIDE_HEIGHT_LAWS:
        runs = _select(results, 20.0, law, "off")
        by_start = {start: _raise(_select(results, 20.0, law, "off", start=start), passive)
                    for start in SPRING_STARTS}
        values = {"raise_m": _raise(runs, passive), "window_s": realisations.WINDOW_S,
                  **{f"raise_start_{start}_m": spread for start, spread in by_start.items()},
                  "t_end_s": 100.0 / (20.0 / 3.6)}
        diagnostics = {"raise_instant_valves_m": _raise(_select(results, 20.0, law, "off", instant=True), passive),
                       "settled_end_m": Spread.of([r.settled_end for r in runs]),
                       "closed_fraction": Spread.of([r.closed_fraction for r in runs])}
        findings.append(Finding("ride_height_raise" if law == "ride-height" else "ride_height_raise_pressure",
                                values, (Criterion("band", ("raise_m",), low=CRITERIA["ride_height_raise_m"]),),
                                diagnostics, figure, answers="ride_height_raise"))
    return findings


def _ride_height_figure(results: list[RoadResult], out: Path) -> list[Path]:
    names = {"ride-height": "height law", "ride-height-pressure": "pressure law (seed 4.6.4)",
             "off": "passive reference: spring soft, damper soft"}
    frames = {names[r.case.spring]: r.frame for r in results if r.frame is not None and r.case.speed_kmh == 20.0}
    if not frames:
        return []
    title = ("Ride height on Belgian paving at 20 km/h, road 0, damper soft; spring valve 1 = closed = stiff "
             "(accumulator 2 isolated); dashed: the 25 mm target")
    return [plots.time_history(frames, out / "belgian-20_ride-height.png", ("z_road", "x", "p1", "p2", "spring_state"),
                               title=title, references={"x": [(CRITERIA["ride_height_target_m"], "target")]})]


# -- sine sweep ----------------------------------------------------------------------------------------
def mean_position_drift(outcome: RunOutcome, window: float = 10.0) -> float:
    """Largest shift of the body's 10 s mean position from its first 10 s mean [m]."""
    frame = outcome.result.frame
    t, z = frame["time"].to_numpy(), frame["z_body"].to_numpy()
    edges = np.arange(t[0], t[-1], window)
    means = [float(np.mean(z[(t >= a) & (t < a + window)])) for a in edges]
    return max(abs(m - means[0]) for m in means)


def _resonance_and_isolation(outcome: RunOutcome) -> tuple[float, float, float, float]:
    """Peak frequency [Hz] and magnitude of |z_body/z_road| within :data:`RESONANCE_SEARCH_HZ`, its
    mean over the isolation band, and the spectral resolution [Hz]; coherent lines only."""
    spectrum = body_transmissibility(outcome.result)
    f, mag, coh = spectrum.frequency_Hz, spectrum.magnitude, spectrum.coherence
    near = (f >= RESONANCE_SEARCH_HZ[0]) & (f <= RESONANCE_SEARCH_HZ[1]) & (coh >= MIN_COHERENCE)
    low, high = CRITERIA["isolation_band_Hz"]
    band = (f >= low) & (f <= high) & (coh >= MIN_COHERENCE)
    isolation = float(np.mean(mag[band])) if band.any() else math.nan
    resolution = float(np.diff(f[:2])[0])
    return float(f[near][np.argmax(mag[near])]), float(np.max(mag[near])), isolation, resolution


def sweep_findings(out: Path, progress: bool = False, **settings) -> list[Finding]:
    """The sine sweep in the four passive states: resonance band, isolation above resonance, and
    the stiff undamped strut's resonance (where the seed's rig aborted)."""
    outcomes = run_configurations(PASSIVE_PAIRS, protocol="sweep", out=out, plot=False, progress=progress, **settings)
    spectra = {pair: _resonance_and_isolation(outcomes[_label(*pair)]) for pair in PASSIVE_PAIRS}
    keys = [f"{s}_{d}" for s, d in PASSIVE_PAIRS]
    resonance = {f"resonance_{k}_Hz": spectra[pair][0] for k, pair in zip(keys, PASSIVE_PAIRS)}
    magnitude = {f"magnitude_{k}": spectra[pair][1] for k, pair in zip(keys, PASSIVE_PAIRS)}
    isolation = {f"isolation_{k}": spectra[pair][2] for k, pair in zip(keys, PASSIVE_PAIRS)}
    stiff_undamped = outcomes[_label("on", "off")]
    diagnostics = {"spectral_resolution_Hz": spectra[PASSIVE_PAIRS[0]][3],
                   "mean_position_drift_m": mean_position_drift(stiff_undamped),
                   **{f"{k}_spring_{s}": v for s in ("off", "on") for k, v in linearised_band(s).items()}}
    title = ("sine sweep 15 mm, 0.1-15 Hz over 78 s: body per actuator displacement; shaded: the seed's 1-2 Hz "
             "resonance band; spring on = stiff (accumulator 2 isolated), damper on = hard")
    figures = [plots.transmissibility({_words(*pair): body_transmissibility(outcomes[_label(*pair)].result)
                                       for pair in PASSIVE_PAIRS}, Path(out) / "sweep_transmissibility.png",
                                      title=title, band=CRITERIA["resonance_band_Hz"])]
    band = Finding("sweep_resonance_band", {**resonance, **magnitude},
                   (Criterion("band", tuple(resonance), *CRITERIA["resonance_band_Hz"]),), diagnostics, figures)
    best = Finding("sweep_best_isolation", isolation, (Criterion("lowest", tuple(isolation)),), figures=figures)
    abort = Finding("sweep_spring_on_damper_off_abort",
                    {"resonance_Hz": resonance["resonance_on_off_Hz"],
                     "resonance_magnitude": magnitude["magnitude_on_off"],
                     "peak_abs_x_m": stiff_undamped.summary.get("peak_abs_x_m", math.nan),
                     "peak_F_N": stiff_undamped.summary.get("peak_F_N", math.nan)}, figures=figures)
    return [band, best, abort]


# -- speed ------------------------------------------------------------------------------------------
def run_speeds(folder: Path, since: float = 0.0) -> list[float]:
    """The speeds [simulated s per s] of the SDOF runs written to ``folder`` since ``since`` (epoch
    s), from their sidecars; runs left in the folder by another demo do not count."""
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


def speed_finding(speeds: list[float]) -> Finding:
    """The median speed of the runs against the seed's CPU time (reported, not judged)."""
    finite = [s for s in speeds if math.isfinite(s)]
    # The seed: 5-10 CPU minutes per 10 s simulated (a 333 MHz Pentium II).
    return Finding("cpu_time", {"speed": float(np.median(finite)) if finite else math.nan},
                   diagnostics={"seed_speed_min": 10.0 / 600.0, "seed_speed_max": 10.0 / 300.0, "runs": len(finite)})


# -- polytropic exponent, thermal damping, anelastic model ---------------------------------------------
def sdof_charge() -> dict:
    """The SDOF rig's gas charge (the FMU defaults: 9.42 MPa, 0.35 l + 0.60 l)."""
    from strut_physics.parameters import StrutParameters  # noqa: PLC0415

    p = StrutParameters()
    return {"p_static": p.p_static, "V1_static": p.V1_static, "V2_static": p.V2_static}


def polytropic_findings(out: Path, progress: bool = False, fmu_dir: Path | None = None, flavour: str = "native",
                        **_settings) -> list[Finding]:
    """Figure 3-13 and Table 3-1 at the SDOF rig's charge, where the seed's Table 3-1 force axes put
    them (3.1-3.3e4 N at 10 mm: the 31.3 kN static force of 9.42 MPa; the characterisation rig's
    6.33 MPa gives 21 kN), and the exponent on the characterisation rig's charge beside it."""
    from cosim.seed import polytropic  # noqa: PLC0415

    strut_fmu = polytropic.default_strut_fmu(fmu_dir, flavour)
    table, comparison, files = polytropic.study(out, parameters=sdof_charge(), progress=progress,
                                                strut_fmu=strut_fmu)
    characterisation = polytropic.exponent_table(polytropic.SEED_FREQUENCIES, (0.020,), progress=progress,
                                                 strut_fmu=strut_fmu)
    figures = [f for f in files if f.suffix == ".png"]
    tables = {"exponents": table, "anelastic": comparison, "characterisation": characterisation}
    return [_exponent(table, characterisation, figures, tables), _thermal(table, figures),
            _anelastic(comparison, figures)]


def _exponent(table, characterisation, figures: list[Path], tables: dict) -> Finding:
    from cosim.seed import polytropic  # noqa: PLC0415

    values = {"n_min": float(table["n"].min()), "n_max": float(table["n"].max()),
              "n_characterisation": characterisation["n"].tolist(),
              "frequencies_characterisation_Hz": characterisation["frequency_Hz"].tolist()}
    diagnostics = {"isentropic_exponent_sdof": polytropic.N2_ISENTROPIC_EXPONENT[9.42e6],
                   "isentropic_exponent_characterisation": polytropic.N2_ISENTROPIC_EXPONENT[6.33e6],
                   "n_r2_min": float(table["n_r2"].min())}
    return Finding("polytropic_exponent_range", values,
                   (Criterion("band", ("n_min", "n_max"), *polytropic.SEED_N_BAND),), diagnostics, figures, tables)


def _thermal(table, figures: list[Path]) -> Finding:
    from cosim.seed import polytropic  # noqa: PLC0415

    gas, loop = polytropic.thermal_damping(table), polytropic.thermal_damping(table, "loss_factor")
    values = {"thermal_loss_factor_0.25Hz_min": gas.low_range[0], "thermal_loss_factor_0.25Hz_max": gas.low_range[1],
              "thermal_loss_factor_high_max": gas.high_range[1]}
    return Finding("thermal_hysteresis", values,
                   (Criterion("band", ("thermal_loss_factor_0.25Hz_min",), low=polytropic.VISIBLE_LOSS_FACTOR),
                    Criterion("band", ("thermal_loss_factor_high_max",), high=polytropic.NEGLIGIBLE_LOSS_FACTOR)),
                   {"loop_loss_factor_high_min": loop.high_range[0], "loop_loss_factor_high_max": loop.high_range[1]},
                   figures)


def _anelastic(comparison, figures: list[Path]) -> Finding:
    fast = comparison[comparison["frequency_Hz"] >= 1.0 - 1e-12]
    slow = comparison[np.isclose(comparison["frequency_Hz"], 0.25)]
    values = {"max_dF_fraction_fast": float(fast["max_dF_fraction"].max()),
              "max_dF_fraction_slow": float(slow["max_dF_fraction"].max()),
              "loss_ratio_slow": float(slow["loss_anelastic_J"].sum() / slow["loss_real_J"].sum())}
    return Finding("anelastic_match", values, figures=figures)


# -- the seed's questions at scale (demo --studies) ---------------------------------------------------
def crossing(x, y, level: float, log_x: bool = True) -> float:
    """The first x at which y reaches ``level``, interpolated between neighbouring points
    (linearly in log x when ``log_x``); NaN if y never reaches it."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    order = np.argsort(x)
    x, y = x[order], y[order]
    for i in range(len(x) - 1):
        a, b = y[i] - level, y[i + 1] - level
        if a == 0.0:
            return float(x[i])
        if a * b < 0.0:
            u = (np.log(x[i]), np.log(x[i + 1])) if log_x else (x[i], x[i + 1])
            t = u[0] + (u[1] - u[0]) * a / (a - b)
            return float(np.exp(t) if log_x else t)
    return float(x[-1]) if len(y) and y[-1] == level else math.nan


def _ok(table):
    return table[table["status"] == "ok"]


def study_findings(tables: dict) -> list[Finding]:
    """Findings from the three studies of ``demo --studies`` (their results tables by study name,
    :mod:`cosim.studies.seed_questions`): numbers only."""
    findings = []
    if "seed-ride-height" in tables:
        findings.append(_study_ride_height(_ok(tables["seed-ride-height"])))
    if "seed-karnopp-contrast" in tables:
        findings.append(_study_contrast(_ok(tables["seed-karnopp-contrast"])))
    if "seed-karnopp-soft" in tables:
        findings.append(study_soft_contrast(_ok(tables["seed-karnopp-soft"])))
    if "seed-step-tau" in tables:
        findings.append(_study_tau(_ok(tables["seed-step-tau"])))
    return findings


def _study_ride_height(t) -> Finding:
    passive = t[t["configuration"] == "passive soft"].set_index("road_seed")["ride_height_m"]
    values = {}
    for law, key in (("height law", "height"), ("pressure law", "pressure")):
        rows = t[t["configuration"] == law].set_index("road_seed")["ride_height_m"]
        raises = (rows - passive.reindex(rows.index)).dropna()
        values[f"raise_{key}_m"] = Spread.of(raises.tolist())
        values[f"share_{key}_reaching"] = float(np.mean(raises.to_numpy() >= CRITERIA["ride_height_raise_m"])) \
            if len(raises) else math.nan
    return Finding("study_ride_height", values,
                   (Criterion("band", ("raise_height_m", "raise_pressure_m"), low=CRITERIA["ride_height_raise_m"]),),
                   {"window_s": 2.0, "threshold_m": CRITERIA["ride_height_raise_m"]}, answers="ride_height_raise")


def _study_contrast(t) -> Finding:
    gains = {}
    for contrast, group in t.groupby("damper_contrast"):
        hard = group[group["configuration"] == "damper hard"].set_index("road_seed")["rms_a_body"]
        karnopp = group[group["configuration"] == "Karnopp"].set_index("road_seed")["rms_a_body"]
        gains[float(contrast)] = Spread.of((1.0 - karnopp / hard.reindex(karnopp.index)).dropna().tolist())
    contrasts = sorted(gains)
    seed_gain = by_id("belgian_karnopp_improvement").value / 100.0
    values = {"contrasts": contrasts, "gains": [gains[c] for c in contrasts],
              "contrast_for_seed_gain": crossing(contrasts, [gains[c].median for c in contrasts], seed_gain, False),
              "largest_gain": max(gains[c].median for c in contrasts)}
    return Finding("study_karnopp_contrast", values, answers="belgian_karnopp_improvement")


SOFT_SCALES = ("damper_scale_soft_compression", "damper_scale_soft_rebound")


def study_soft_contrast(t) -> Finding:
    """Karnopp's gain over the hard damper with the soft table scaled (compression x rebound), road
    by road; along the diagonal (both sides by s) the contrast is 1/s, where the seed's gain is sought."""
    points = []
    for (compression, rebound), group in t.groupby(list(SOFT_SCALES)):
        hard = group[group["configuration"] == "damper hard"].set_index("road_seed")["rms_a_body"]
        karnopp = group[group["configuration"] == "Karnopp"].set_index("road_seed")["rms_a_body"]
        gain = Spread.of((1.0 - karnopp / hard.reindex(karnopp.index)).dropna().tolist())
        points.append((float(compression), float(rebound), gain))
    diagonal = sorted((1.0 / c, g) for c, r, g in points if c == r)
    seed_gain = by_id("belgian_karnopp_improvement").value / 100.0
    best = max(points, key=lambda p: p[2].median)
    values = {"points": points, "diagonal_contrasts": [c for c, _ in diagonal],
              "diagonal_gains": [g for _, g in diagonal],
              "contrast_for_seed_gain": crossing([c for c, _ in diagonal], [g.median for _, g in diagonal],
                                                 seed_gain, False),
              "largest_gain": best[2].median, "largest_gain_at": best[:2]}
    return Finding("study_karnopp_soft", values, answers="belgian_karnopp_improvement")


def _study_tau(t) -> Finding:
    curves = {}
    for label, key in (("spring soft", "off"), ("spring stiff", "on")):
        rows = t[t["configuration"] == label].sort_values("tau_thermal")
        curves[key] = (rows["tau_thermal"].tolist(), rows["natural_frequency_Hz"].tolist())
    target = by_id("step_fn_spring_on").value
    tau, fn = curves["on"]
    values = {"tau_s": tau, "fn_spring_on_Hz": fn, "fn_spring_off_Hz": curves["off"][1],
              "tau_for_seed_fn_s": crossing(tau, fn, target), "fn_spring_on_min_Hz": min(fn),
              "tau_at_min_s": tau[int(np.argmin(fn))]}
    return Finding("study_step_tau", values, diagnostics=linearised_band("on"), answers="step_fn_spring_on")


def quarter_car_findings(fmu_dir: Path | None = None, flavour: str = "native", jobs: int = realisations.JOBS,
                         n: int = realisations.REALISATIONS, progress: bool = False) -> list[Finding]:
    """The four Belgian-paving settings at 25 km/h on the SDOF rig (the seed's set-up) and in the
    quarter car (the same strut between the body and a wheel on a tyre), over ``n`` roads each."""
    fmus = {k: str(Path(v).resolve()) for k, v in ensure_built(Path(fmu_dir or DEFAULT_OUT), flavour).items()}
    cases = [RoadCase(25.0, seed, s, d, fmus, signals.ROUGHNESS_UNIT, mode=mode)
             for mode in (None, "quarter-car") for s, d in ROUGHNESS_PAIRS for seed in range(n)]
    results = realisations.run_cases(cases, jobs, progress)
    values = {}
    for mode, key in ((None, "sdof"), ("quarter-car", "quarter_car")):
        for pair in ROUGHNESS_PAIRS:
            rms = [r.rms_a_body for r in results if r.case.mode == mode and (r.case.spring, r.case.damper) == pair]
            values[f"rms_{key}_{_pair_key(*pair)}"] = Spread.of(rms)
    errors = [f"{r.case.mode} {r.case.spring}/{r.case.damper} seed {r.case.seed}: {r.error}" for r in results
              if r.error]
    return [Finding("quarter_car_comparison", values, diagnostics={"failed_runs": errors},
                    answers=SEED_RMS[("off", "off")])]
