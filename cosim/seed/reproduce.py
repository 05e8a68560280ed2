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

from cosim.analysis import metrics
from cosim.harness.runner import RunOutcome, body_transmissibility, run_case, run_configurations
from cosim.inputs.protocols import protocol as named_protocol
from cosim.seed.reported import SeedResult, by_id

CRITERIA = {
    "fn_spring_off_Hz": (0.9, 1.3),
    "fn_spring_on_Hz": (1.35, 2.1),
    "second_overshoot_max": 0.05,  # "damped out within one cycle": the peak after one full cycle, of the step
    "resonance_band_Hz": (1.0, 2.0),
    "isolation_band_Hz": (3.0, 10.0),   # "above resonance": where the sweep still has coherence
    "ride_height_raise_m": 0.020,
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

    id: str                 # the seed result it answers (cosim.seed.reported)
    values: dict            # the model's numbers, by name; the criteria judge some of them
    criteria: tuple[Criterion, ...] = ()  # empty: reported, not judged
    diagnostics: dict = field(default_factory=dict)  # numbers behind the reason (diagnostic runs, bounds)
    figures: list[Path] = field(default_factory=list)
    tables: dict = field(default_factory=dict)  # data frames behind the numbers, by name
    passed: bool | None = field(init=False)  # every criterion holds; None: not judged

    def __post_init__(self):
        self.passed = all(c.holds(self.values) for c in self.criteria) if self.criteria else None

    @property
    def seed(self) -> SeedResult:
        """The seed's value, unit, words and place."""
        return by_id(self.id)


def _label(spring: str, damper: str) -> str:
    return f"spring {spring}, damper {damper}"


def _figures(outcomes) -> list[Path]:
    return sorted({p for o in outcomes.values() for p in o.files if p.suffix == ".png"})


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
    outcomes = run_configurations(PASSIVE_PAIRS, protocol=STEP, out=out, progress=progress, **settings)
    responses = {pair: _step(outcomes[_label(*pair)]) for pair in PASSIVE_PAIRS}
    iso = _step(run_case(protocol=STEP, spring="on", damper="off", parameters={"tau_thermal": ISOTHERMAL_TAU},
                         out=out, name=f"{STEP}_spring-on_damper-off_tau-{ISOTHERMAL_TAU:g}s", plot=False,
                         progress=progress, **settings))
    figures = _figures(outcomes)
    return [_natural_frequency("off", responses[("off", "off")], None, figures),
            _natural_frequency("on", responses[("on", "off")], iso, figures),
            _underdamped(responses, figures), _one_cycle(outcomes, responses, figures)]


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


# -- Belgian paving ----------------------------------------------------------------------------------
def belgian_findings(out: Path, progress: bool = False, **settings) -> list[Finding]:
    """RMS body acceleration on Belgian paving at 25 km/h: spring off against on (damper on), and
    Karnopp against the hard damper (spring off), with Karnopp's instant-valve diagnostic run."""
    outcomes = run_configurations(BELGIAN_PAIRS, protocol="belgian-25", out=out, progress=progress, **settings)
    rms = {pair: outcomes[_label(*pair)].summary.get("rms_a_body", math.nan) for pair in BELGIAN_PAIRS}
    instant = run_case(protocol="belgian-25", spring="off", damper="karnopp", parameters=INSTANT_VALVES, out=out,
                       name="belgian-25_spring-off_damper-karnopp_instant-valves", plot=False, progress=progress,
                       **settings).summary.get("rms_a_body", math.nan)
    figures = _figures(outcomes)
    spring = Finding("belgian_spring_improvement",
                     {"rms_spring_off": rms[("off", "on")], "rms_spring_on": rms[("on", "on")],
                      "improvement": 1.0 - rms[("off", "on")] / rms[("on", "on")]},
                     (Criterion("direction", ("rms_spring_off", "rms_spring_on")),), figures=figures)
    hard = rms[("off", "on")]
    karnopp = Finding("belgian_karnopp_improvement",
                      {"rms_damper_on": hard, "rms_karnopp": rms[("off", "karnopp")],
                       "improvement": 1.0 - rms[("off", "karnopp")] / hard},
                      (Criterion("direction", ("rms_karnopp", "rms_damper_on")),),
                      {"rms_damper_off": rms[("off", "off")], "soft_improvement": 1.0 - rms[("off", "off")] / hard,
                       "rms_karnopp_instant_valves": instant, "instant_improvement": 1.0 - instant / hard},
                      figures)
    return [spring, karnopp]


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
    outcomes = run_configurations(PASSIVE_PAIRS, protocol="sweep", out=out, progress=progress, **settings)
    spectra = {pair: _resonance_and_isolation(outcomes[_label(*pair)]) for pair in PASSIVE_PAIRS}
    keys = [f"{s}_{d}" for s, d in PASSIVE_PAIRS]
    resonance = {f"resonance_{k}_Hz": spectra[pair][0] for k, pair in zip(keys, PASSIVE_PAIRS)}
    magnitude = {f"magnitude_{k}": spectra[pair][1] for k, pair in zip(keys, PASSIVE_PAIRS)}
    isolation = {f"isolation_{k}": spectra[pair][2] for k, pair in zip(keys, PASSIVE_PAIRS)}
    stiff_undamped = outcomes[_label("on", "off")]
    diagnostics = {"spectral_resolution_Hz": spectra[PASSIVE_PAIRS[0]][3],
                   "mean_position_drift_m": mean_position_drift(stiff_undamped),
                   **{f"{k}_spring_{s}": v for s in ("off", "on") for k, v in linearised_band(s).items()}}
    figures = _figures(outcomes)
    band = Finding("sweep_resonance_band", {**resonance, **magnitude},
                   (Criterion("band", tuple(resonance), *CRITERIA["resonance_band_Hz"]),), diagnostics, figures)
    best = Finding("sweep_best_isolation", isolation, (Criterion("lowest", tuple(isolation)),), figures=figures)
    abort = Finding("sweep_spring_on_damper_off_abort",
                    {"resonance_Hz": resonance["resonance_on_off_Hz"],
                     "resonance_magnitude": magnitude["magnitude_on_off"],
                     "peak_abs_x_m": stiff_undamped.summary.get("peak_abs_x_m", math.nan),
                     "peak_F_N": stiff_undamped.summary.get("peak_F_N", math.nan)}, figures=figures)
    return [band, best, abort]


# -- ride height ------------------------------------------------------------------------------------
def _raise_over_last(frame, passive, window: float) -> float:
    """Mean of ``x`` above the passive run's over the last ``window`` s [m]."""
    t = frame["time"].to_numpy()
    return float(np.mean((frame["x"].to_numpy() - passive["x"].to_numpy())[t >= t[-1] - window]))


def _settled_height(frame) -> np.ndarray:
    """The height the body would settle at from the oil moved, ``(V2 - V2_static) / A`` while the
    spring valve is closed (accumulator 1 back at its static charge), else 0 [m]."""
    from strut_physics.parameters import StrutParameters  # noqa: PLC0415

    p = StrutParameters()
    return np.where(frame["spring_state"].to_numpy() == 1, (frame["V2"].to_numpy() - p.V2_static) / p.A_piston, 0.0)


def ride_height_findings(out: Path, progress: bool = False, **settings) -> list[Finding]:
    """The raise is measured against the same road with the valves passive (spring off, damper off),
    so the road's own low-frequency content cancels: ``x_control - x_passive``, averaged over the
    run's last 5 s. The settled height (:func:`_settled_height`) is reported beside it, and the same
    law with instant valves as a diagnostic run."""
    control = run_case(protocol="belgian-20", spring="ride-height", damper="off", out=out,
                       name="belgian-20_ride-height", progress=progress, **settings)
    passive = run_case(protocol="belgian-20", spring="off", damper="off", out=out,
                       name="belgian-20_spring-off_damper-off", plot=False, progress=progress, **settings)
    instant = run_case(protocol="belgian-20", spring="ride-height", damper="off", parameters=INSTANT_VALVES, out=out,
                       name="belgian-20_ride-height_instant-valves", plot=False, progress=progress, **settings)
    window, a, b = CRITERIA["ride_height_window_s"], control.result.frame, passive.result.frame
    settled = _settled_height(a)
    values = {"raise_end_m": _raise_over_last(a, b, window), "settled_end_m": float(settled[-1]),
              "window_s": window, "t_end_s": float(a["time"].iloc[-1])}
    diagnostics = {"raise_instant_valves_m": _raise_over_last(instant.result.frame, b, window),
                   "closed_fraction": float(np.mean(a["spring_state"].to_numpy())),
                   "settled_min_m": float(settled.min()), "settled_max_m": float(settled.max())}
    return [Finding("ride_height_raise", values, (Criterion("band", ("raise_end_m",),
                                                            low=CRITERIA["ride_height_raise_m"]),),
                    diagnostics, [p for p in control.files if p.suffix == ".png"])]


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
