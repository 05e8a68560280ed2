"""``strut-cosim demo``: the seed's programme on the FMUs, and ``report.md`` that puts each result
beside the seed's number with a verdict; ``strut-cosim polytropic``: the polytropic study's section.

The numbers and verdicts come from :mod:`cosim.seed.reproduce` (and :mod:`cosim.seed.polytropic`);
every word of the report is written here. Stages run one after the other; a stage that raises is
reported as an error and the others still run, so nothing computed is lost. Every run is written
under ``<out>/runs/`` (Parquet results with JSON sidecars) and the figures under ``<out>/``.
"""

from __future__ import annotations

import math
import sys
import time as wallclock
import traceback
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from datetime import datetime, timezone
from pathlib import Path

from cosim import __version__
from cosim.common.files import atomic_path
from cosim.common.machine import machine
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.seed import calibrated, polytropic, realisations, reproduce, trapped_oil
from cosim.seed.realisations import Spread
from cosim.seed.reported import by_id
from cosim.seed.reproduce import Criterion, Finding

STAGES = (
    ("steps (43 mm, four passive states, and a near-isothermal check)", reproduce.step_findings),
    ("Belgian paving over 8 roads: roughness unit, spring, Karnopp (25 km/h), ride height (20 km/h)",
     reproduce.belgian_findings),
    ("sine sweep 0.1-15 Hz (four passive states)", reproduce.sweep_findings),
    ("polytropic exponent and thermal damping (real gas and anelastic)", reproduce.polytropic_findings),
)


def _with_runs(roads, out, progress=False, **settings):
    """The Belgian-paving findings from the runs a thread made (its exception, if it raised)."""
    return reproduce.belgian_findings(out, progress, results=roads.result(), **settings)


# -- the demo ----------------------------------------------------------------------------------------
def run_demo(out: Path = Path("out"), fmu_dir: Path | None = None, progress: bool = True,
             log=print, flavour: str = "native", studies=None) -> tuple[Path, list[Finding], list[str]]:
    """Run every stage, write ``<out>/report.md``; returns the report, the findings and the errors.

    ``studies`` (``demo --studies``): a callable ``(out, progress, fmu_dir, flavour)`` returning the
    results tables of the seed's questions at scale by study name, run as a last stage."""
    out = Path(out)
    fmu_dir = Path(fmu_dir or DEFAULT_OUT)
    started, started_epoch = wallclock.perf_counter(), wallclock.time()
    log(f"FMUs: the {flavour} flavour in {fmu_dir} (built if missing)")
    ensure_built(fmu_dir, flavour)
    settings = {"fmu_dir": fmu_dir, "flavour": flavour, "fmt": "parquet"}
    findings: list[Finding] = []
    errors: list[str] = []
    total = len(STAGES) + (studies is not None)
    # The Belgian-paving runs go to worker processes from a thread, started first, so that this
    # process runs the other stages meanwhile; the findings and figures are made here, in order.
    with ThreadPoolExecutor(max_workers=1) as thread:
        needed = any(stage is reproduce.belgian_findings for _, stage in STAGES)
        roads = thread.submit(reproduce.belgian_runs, fmu_dir, flavour, progress=progress) if needed else None
        for i, (title, stage) in enumerate(STAGES, 1):
            log(f"[{i}/{total}] {title} ...")
            if stage is reproduce.belgian_findings:
                stage = partial(_with_runs, roads)
            found, error = _run_stage(title, stage, out / "runs", progress, settings, log)
            findings.extend(found)
            if error:
                errors.append(error)
    if studies is not None:
        def stage(_runs, progress=False, fmu_dir=fmu_dir, flavour=flavour, **_settings):
            found = reproduce.study_findings(studies(out, progress, fmu_dir, flavour))
            return found + reproduce.quarter_car_findings(fmu_dir, flavour, progress=progress)

        title = "the seed's questions at scale (studies on 2 worker processes)"
        log(f"[{total}/{total}] {title} ...")
        found, error = _run_stage(title, stage, out / "runs", progress, settings, log)
        findings.extend(found)
        if error:
            errors.append(error)
    findings.append(reproduce.speed_finding(reproduce.run_speeds(out / "runs", since=started_epoch)))
    report = write_report(out / "report.md", findings, errors, wallclock.perf_counter() - started)
    return report, findings, errors


def _run_stage(title: str, stage, runs: Path, progress: bool, settings: dict, log) -> tuple[list[Finding], str]:
    """One stage's findings, logged; or none and the error, when it raises."""
    t0 = wallclock.perf_counter()
    try:
        found = stage(runs, progress=progress, **settings)
    except Exception as exc:  # noqa: BLE001 - report it and go on with the other stages
        log(f"    error: {type(exc).__name__}: {exc}")
        traceback.print_exc(file=sys.stderr)
        return [], f"{title}: {type(exc).__name__}: {exc}"
    for f in found:
        verdict = "info" if f.passed is None else ("pass" if f.passed else "FAIL")
        text = render(f)
        log(f"    {verdict:4s}  {text.title}: {text.ours}")
    log(f"    ({wallclock.perf_counter() - t0:.0f} s)")
    return found, ""


def exit_status(findings: list[Finding], errors: list[str], strict: bool = False) -> int:
    """1 when a stage failed to run; with ``strict``, also when a judged result does not reproduce.

    A result that does not reproduce is a finding of the job, written in the report with its
    reason, not a failure to do the job."""
    return 1 if errors or (strict and any(f.passed is False for f in findings)) else 0


def summary_line(findings: list[Finding], errors: list[str]) -> str:
    judged = [f for f in findings if f.passed is not None]
    failed = [render(f).title for f in judged if not f.passed]
    text = f"{len(judged) - len(failed)} of {len(judged)} judged results reproduce"
    if failed:
        text += "; not reproduced: " + "; ".join(failed)
    if errors:
        text += f"; {len(errors)} stage(s) failed"
    return text


# -- report.md ---------------------------------------------------------------------------------------
def write_report(path: Path, findings: list[Finding], errors: list[str], wall_s: float) -> Path:
    """``report.md``: a table of every finding, the stages that did not run, notes and figures."""
    path = Path(path)
    texts = [render(f) for f in findings]
    lines = _header_lines(findings, errors, wall_s)
    summary = calibrated.load_summary()  # the seed-calibrated charge's column, fitted once and committed
    if summary is not None:
        lines[-2:] = calibrated.table_head(summary)
    for f, text in zip(findings, texts):
        cells = (text.title, text.seed, text.ours, text.criterion, _verdict(f))
        if summary is not None:
            cells = (*cells[:3], calibrated.cell(f.id, summary), *cells[3:])
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    if errors:
        lines += ["", "## Stages that did not run", ""] + [f"- {e}" for e in errors]
    lines += ["", "## Notes and figures", ""] + _notes_lines(findings, texts, path.parent)
    lines += trapped_oil.report_lines() + _check_lines()
    with atomic_path(path) as partial:
        partial.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


JUDGES = {"direction": "direction only", "band": "band", "lowest": "lowest of the set"}


def _verdict(f: Finding) -> str:
    """pass/FAIL and what was judged: a direction, a band or the lowest; on medians where the
    values are over road realisations."""
    if f.passed is None:
        return "info"
    what = []
    for c in f.criteria:
        spreads = [f.values[q] for q in c.quantities if isinstance(f.values[q], Spread)]
        if spreads:
            n = spreads[0].n
            runs = f"{n} roads" if n == realisations.REALISATIONS else f"{n} runs"
            what.append(f"{JUDGES[c.judges]}, on the median of {runs}")
        else:
            what.append(JUDGES[c.judges])
    return ("**pass**" if f.passed else "**FAIL**") + " (" + "; ".join(dict.fromkeys(what)) + ")"


def spread(value: Spread, scale: float = 1.0, digits: int = 2, unit: str = "") -> str:
    """``1.06 (1.05-1.07)``: the median and range over road realisations."""
    if not value.n:
        return "n/a"
    f = f".{digits}f"
    return (f"{value.median * scale:{f}}{unit} ({value.low * scale:{f}}-{value.high * scale:{f}})")


def spread_pct(value: Spread) -> str:
    return f"{spread(value, 100.0, 0)} %" if value.n else "n/a"


def _header_lines(findings: list[Finding], errors: list[str], wall_s: float) -> list[str]:
    judged = [f for f in findings if f.passed is not None]
    passed = sum(bool(f.passed) for f in judged)
    return [
        "# The seed's results, reproduced on the strut FMU",
        "",
        f"hydropneumatic-strut-fmu {__version__}, {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, "
        f"{machine()}. Default parameters throughout (docs/model.md, section 4: the SDOF rig's charge; the "
        f"polytropic rows also run the characterisation rig's); nothing was tuned to meet a criterion. "
        f"Run time {wall_s:.0f} s.",
        "",
        f"**{passed} of {len(judged)} judged results reproduce**"
        + (f"; {len(errors)} stage(s) failed to run" if errors else "") + ". The criteria were fixed before the "
        "runs; where a result does not reproduce, the reason found is under it.",
        "",
        "Seed: C. L. Giliomee, *Analysis of a four state switchable hydro-pneumatic spring and damper system*, "
        "University of Pretoria, 2005. Its figures are lost; its numbers come from its text "
        "(`reference_data/seed_results.csv`).",
        "",
        "Words: spring on = stiff (accumulator 2 isolated), off = soft (both accumulators); damper on = hard "
        "(bypass closed), off = soft. Belgian-paving results are the median (range) over "
        f"{realisations.REALISATIONS} road realisations; a verdict says what it judges (a direction only, a band, "
        "the lowest of a set).",
        "",
        "| result | seed | this model | criterion | verdict |",
        "|---|---|---|---|---|",
    ]


def _notes_lines(findings: list[Finding], texts: list, base: Path) -> list[str]:
    """Each finding's reason and the figures not shown yet, under its title."""
    lines: list[str] = []
    shown: set[Path] = set()
    for f, text in zip(findings, texts):
        new = [figure for figure in dict.fromkeys(f.figures) if figure not in shown]
        if not text.reason and not new:
            continue
        lines += [f"### {text.title}", ""]
        if text.reason:
            lines += [text.reason, ""]
        for figure in new:
            shown.add(figure)
            lines += [f"![{Path(figure).stem}]({_relative(figure, base)})", ""]
    return lines


def _check_lines() -> list[str]:
    return ["## How to check this yourself", "",
            f"- `strut-cosim run --protocol {reproduce.STEP} --spring off,on --damper off,on` repeats the step "
            "stage;",
            "- `strut-cosim validate` replays the seed's programme (`reference_data/cases/`) against the "
            "simulated reference outputs; add a measured trace there to validate against the rig "
            "(docs/validation.md);",
            "- `strut-cosim polytropic` repeats the polytropic-exponent study on its own (docs/polytropic.md);",
            "- `strut-cosim run --protocol belgian-20 --spring ride-height-pressure --damper off` runs the seed's "
            "ride-height law on road 0; `belgian-25-cycles` is the road in the other reading of its roughness;",
            "- `strut-cosim demo --studies` adds the seed's questions at scale (ride height over 50 roads, Karnopp "
            "against the damper contrast, step frequency against tau_thermal, the quarter car), under `studies/`;",
            "- every run of this report is in `runs/` with a sidecar of its inputs, parameters and FMU checksums."]


def _relative(figure: Path, base: Path) -> str:
    try:
        return str(Path(figure).resolve().relative_to(Path(base).resolve()))
    except ValueError:
        return str(figure)


# -- a finding in words --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Text:
    """A finding in words: the cells of its row in the report and the reason under it."""

    title: str
    seed: str
    ours: str
    criterion: str
    reason: str = ""


def render(f: Finding) -> Text:
    """The words for a finding (a finding the report has no words for is shown by its numbers)."""
    renderer = RENDERERS.get(f.id)
    if renderer is None:
        values = "; ".join(f"{k} {_num(v)}" for k, v in f.values.items())
        return Text(f.id, "", values, "; ".join(_criterion_words(c) for c in f.criteria) or "reported")
    return renderer(f)


def _num(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _criterion_words(c: Criterion) -> str:
    names = ", ".join(c.quantities)
    if c.judges == "direction":
        return f"{c.quantities[0]} below {c.quantities[1]}"
    if c.judges == "lowest":
        return f"{c.quantities[0]} the lowest of {names}"
    return f"{names} within [{c.low}, {c.high}]"


def _sci(x: float) -> str:
    """``3e3``, ``2.5e3``: a number as the seed writes it."""
    mantissa, exponent = f"{x:.3e}".split("e")
    return f"{float(mantissa):g}e{int(exponent)}"


def _pct(x: float, digits: int = 0) -> str:
    return f"{100 * x:.{digits}f} %" if math.isfinite(x) else "n/a"


def _step_fn(f: Finding) -> Text:
    v, d, c = f.values, f.diagnostics, f.criteria[0]
    spring = f.id.rsplit("_", 1)[1]
    ours = (f"f_n {v['natural_frequency_Hz']:.2f} Hz (damped {v['damped_frequency_Hz']:.2f} Hz, zeta "
            f"{v['damping_ratio']:.2f}); linearised: {d['linearised_isothermal_Hz']:.2f} Hz isothermal to "
            f"{d['linearised_adiabatic_Hz']:.2f} Hz adiabatic")
    reason = _step_fn_reason(f) if "near_isothermal_natural_frequency_Hz" in d else ""
    return Text(f"step {reproduce.STEP[-2:]} mm: natural frequency, spring {spring}, damper off",
                f"about {f.seed.value:g} Hz ({f.seed.source})", ours, f"f_n within {c.low:g}-{c.high:g} Hz",
                reason)


def _step_fn_reason(f: Finding) -> str:
    v, d = f.values, f.diagnostics
    return (
        f"The seed measured about {f.seed.value:g} Hz on the rig; the model gives {v['natural_frequency_Hz']:.2f} Hz. "
        f"With tau = {d['tau_thermal_s']:g} s a {f.seed.value:g}-2 Hz oscillation has omega tau = "
        f"{d['omega_tau_at_seed_frequency']:.0f}: the gas has no time to exchange heat and runs near its "
        f"adiabatic end ({d['linearised_adiabatic_Hz']:.2f} Hz linearised), so the model cannot fall to "
        f"{f.seed.value:g} Hz with the seed's time constant. The same step with tau = {d['near_isothermal_tau_s']:g} s "
        f"(near-isothermal gas) gives f_n {d['near_isothermal_natural_frequency_Hz']:.2f} Hz, next to the "
        f"isothermal {d['linearised_isothermal_Hz']:.2f} Hz and the seed's {f.seed.value:g} Hz. So the rig's "
        "spring was softer than an adiabatic nitrogen charge: either the heat exchange of the real accumulators "
        f"is much faster than tau = {d['tau_thermal_s']:g} s suggests, or compliance the model leaves out (hoses, "
        "seals, oil with entrained air) softens the circuit; a measured pressure-volume loop at 1-2 Hz would tell "
        f"the two apart. Reading the period off a plot gives the damped frequency, {v['damped_frequency_Hz']:.2f} "
        f"Hz, hardly lower. Defaults are left as the seed gives them (tau = {d['tau_thermal_s']:g} s).")


def _underdamped(f: Finding) -> Text:
    v = f.values
    ours = "; ".join(f"spring {s}: zeta {v[f'zeta_spring_{s}']:.2f}, {v[f'extrema_spring_{s}']} extrema, "
                     f"overshoot {v[f'overshoot_spring_{s}']:.0%}" for s in ("off", "on"))
    zeta, extrema = f.criteria
    return Text("step: damper off is underdamped", f.seed.statement, ours,
                f"zeta < {zeta.high:g} and at least {extrema.low:g} extrema after the step, both springs")


def _one_cycle(f: Finding) -> Text:
    v, d, limit = f.values, f.diagnostics, f.criteria[0].high
    ours = "peak after one full cycle, of the step: " + "; ".join(
        f"spring {s}: {v[f'second_overshoot_spring_{s}_damper_on']:.1%} with damper on "
        f"({v[f'second_overshoot_spring_{s}_damper_off']:.0%} off)" for s in ("off", "on"))
    excursions = ", ".join(f"spring {s}: {d[f'excursion_after_one_period_spring_{s}']:.0%}" for s in ("off", "on"))
    reason = ("The criterion reads \"damped out within one cycle\" as: after one full cycle (overshoot, undershoot) "
              "the next peak is negligible. Another reading, the largest excursion later than one natural period "
              "(1/f_n of the damper-off run) after the step start, gives " + excursions + " of the step; for the "
              "stiff spring that instant falls on the first undershoot (the rise takes a quarter period, so the "
              "first cycle is not over yet). Both numbers are shown so the reader can judge.")
    return Text("step: damper on damps the motion within one cycle", f.seed.statement, ours,
                f"damper on: the peak after one full cycle within {limit:.0%} of the step, both springs", reason)


SETTINGS = {"off_off": "spring soft, damper soft", "on_off": "spring stiff, damper soft",
            "off_on": "spring soft, damper hard", "off_karnopp": "spring soft, damper Karnopp"}


def _reading_words() -> str:
    return ("The 0.72 and 1.36 m/s^2 runs are read as damper soft, after Table D-2 (Figures D-12 and D-13: damper "
            "OFF), although the text of section 4.6.2 and D-12's caption say damper \"on\"; with the hard damper "
            "the seed's two spring-soft runs (0.72 and 1.48 m/s^2) would contradict each other.")


def _roads(v: Spread) -> str:
    return f"median (range) of {v.n} roads"


UNIT_WORDS = {"cycles/m": "cycle/m", "rad/m": "rad/m"}


def _roughness(f: Finding) -> Text:
    v, d = f.values, f.diagnostics
    seed = {k: by_id(i).value for k, i in zip(SETTINGS, (reproduce.SEED_RMS[p] for p in reproduce.ROUGHNESS_PAIRS))}
    units = {u: k for u, k in reproduce.UNIT_KEYS.items()}
    n = v[f"rms_rad_{next(iter(SETTINGS))}"].n
    ours = (f"RMS of ln(model / seed) over the four settings, medians of {n} roads: "
            + "; ".join(f"C per {UNIT_WORDS[u]}: {v[f'log_distance_{k}']:.2f}" for u, k in units.items())
            + f". The seed's values support C per {UNIT_WORDS[v['supported_unit']]}")
    lines = ["RMS body acceleration [m/s^2] on the Belgian paving at 25 km/h, median (range) over "
             f"{n} road realisations (seeds 0-{n - 1}), in both readings of the seed's C = 2e-5, w = 2:", "",
             "| setting | seed | C per cycle/m: S(n) = C n^-2 | C per rad/m: S(Omega) = C Omega^-2 |",
             "|---|---|---|---|"]
    for key, words in SETTINGS.items():
        lines.append(f"| {words} | {seed[key]:g} | {spread(v[f'rms_cycles_{key}'])} | "
                     f"{spread(v[f'rms_rad_{key}'])} |")
    lines += ["", f"Per rad/m the road has 2 pi less power at every wavelength than per cycle/m. {_reading_words()} "
              f"The runs use {d['h_s'] * 1e3:g} ms communication steps (the strut integrates at 1 ms inside). The "
              f"default reading of random_road and the belgian protocols is C per {UNIT_WORDS[v['default_unit']]}."
              + (" Runs that failed: " + "; ".join(d["failed_runs"]) if d["failed_runs"] else "")]
    criterion = f.criteria[0]
    return Text("Belgian paving 25 km/h: the unit of the seed's roughness coefficient",
                "C = 2e-5, terrain index 2, no unit (section 4.6.2); RMS a_body " + " / ".join(
                    f"{seed[k]:g}" for k in SETTINGS) + " m/s^2 (" + "; ".join(SETTINGS.values()) + ")",
                ours, f"the default reading (per {UNIT_WORDS[v['default_unit']]}) is the closer one: "
                      f"{criterion.quantities[0]} below {criterion.quantities[1]}", "\n".join(lines))


BELGIAN_COMMON = (
    "The seed's two spring-soft damper-hard figures disagree unless its 0.72 run had the damper soft. "
    "The default damper tables are illustrative (the seed's measured ones are lost), so absolute RMS values are "
    "not expected to match; each value is the median (range) over the same road realisations, and the gain is "
    "taken road by road.")


def _belgian_common() -> str:
    return BELGIAN_COMMON


def _belgian_spring(f: Finding) -> Text:
    v = f.values
    off, on = by_id("belgian_rms_spring_off_damper_on").value, by_id("belgian_rms_spring_on_damper_on").value
    return Text("Belgian paving 25 km/h, damper soft: spring soft (off) against stiff (on)",
                f"RMS a_body {off:g} (soft) vs {on:g} (stiff) m/s^2: {f.seed.value:g} % better",
                f"RMS a_body {spread(v['rms_spring_off'])} (soft) vs {spread(v['rms_spring_on'])} (stiff) m/s^2: "
                f"{spread_pct(v['improvement'])} better; {_roads(v['improvement'])}",
                "RMS a_body lower with the spring soft", _reading_words() + " " + _belgian_common())


def _belgian_karnopp(f: Finding) -> Text:
    v, d = f.values, f.diagnostics
    on, karnopp = by_id("belgian_rms_damper_on_spring_off").value, by_id("belgian_rms_karnopp_spring_off").value
    reason = _belgian_common() + (
        " Karnopp switches between the two damper settings, so what it can gain over the hard damper is of the "
        f"order of what the soft setting gains: here the passive soft damper gives {spread(d['rms_damper_off'])} "
        f"m/s^2, {spread_pct(d['soft_improvement'])} below the hard one, and Karnopp "
        f"{spread_pct(v['improvement'])}. The seed's {f.seed.value:g} % needs a soft setting much softer, relative "
        "to the hard one, than the illustrative tables (soft about half of hard in compression above 0.25 m/s, as "
        "the seed's text says); with the measured tables lost this is the part of the result that cannot be "
        "checked. The valve delay (40-145 ms) costs the law phase at the 1 Hz body mode: with valves that switch at "
        f"once (valve_delay_fraction = 0, a diagnostic run on the same roads) Karnopp gives "
        f"{spread(d['rms_karnopp_instant_valves'])} m/s^2, {spread_pct(d['instant_improvement'])} better than the "
        "hard damper. The verdict judges the direction only (Karnopp below the hard damper), not the size of the "
        "gain.")
    return Text("Belgian paving 25 km/h, spring soft: Karnopp against damper hard (on)",
                f"RMS a_body {on:g} (hard) vs {karnopp:g} (Karnopp) m/s^2: {f.seed.value:g} % better",
                f"RMS a_body {spread(v['rms_damper_on'])} (hard) vs {spread(v['rms_karnopp'])} (Karnopp) m/s^2: "
                f"{spread_pct(v['improvement'])} better; {_roads(v['improvement'])}",
                "RMS a_body lower with Karnopp control", reason)


def _pairs():
    return [(s, d, f"{s}_{d}") for s, d in reproduce.PASSIVE_PAIRS]


def _sweep_band(f: Finding) -> Text:
    v, c = f.values, f.criteria[0]
    ours = "; ".join(f"spring {s}, damper {d}: {v[f'resonance_{k}_Hz']:.2f} Hz (|H| {v[f'magnitude_{k}']:.2f})"
                     for s, d, k in _pairs())
    return Text("sine sweep: resonance of every passive configuration", f.seed.statement, ours,
                f"peak of |z_body/z_road| (coherence >= {reproduce.MIN_COHERENCE:g}) within {c.low:g}-{c.high:g} Hz, "
                "every configuration", _sweep_reason(f))


def _sweep_reason(f: Finding) -> str:
    v, d, c = f.values, f.diagnostics, f.criteria[0]
    low = (f"Below about 0.4 Hz |H1| rises steeply: passing its resonance, the progressive gas spring rides up (the "
           f"stiff undamped run's mean body position moves by {d['mean_position_drift_m'] * 1e3:.0f} mm), a slow "
           f"motion the road does not have, so H1 there is no transmissibility; the peak search starts at "
           f"{reproduce.RESONANCE_SEARCH_HZ[0]:g} Hz.")
    outside = [(s, dd, k) for s, dd, k in _pairs()
               if not Criterion("band", (f"resonance_{k}_Hz",), c.low, c.high).holds(v)]
    if not outside:
        return low
    notes = {"off_on": (
        "Damping moves the peak of a base-excited system's transmissibility below its natural frequency (linear: "
        "f_peak = f_n sqrt((sqrt(1 + 8 zeta^2) - 1) / (4 zeta^2)), 0.91 f_n at zeta = 0.35); the soft spring's "
        f"natural frequency is {d['linearised_isothermal_Hz_spring_off']:.2f}-"
        f"{d['linearised_adiabatic_Hz_spring_off']:.2f} Hz linearised, so with the hard (illustrative) damper "
        "its peak lands near 1 Hz."),
        "on_on": (
        "The stiff spring with the hard damper peaks near its linearised adiabatic natural frequency "
        f"({d['linearised_adiabatic_Hz_spring_on']:.2f} Hz), on the band's upper edge at this resolution.")}
    return " ".join([
        low, "Outside the band: " + ", ".join(f"spring {s}, damper {dd} at {v[f'resonance_{k}_Hz']:.2f} Hz"
                                              for s, dd, k in outside)
        + f" (spectral lines {d['spectral_resolution_Hz']:.3f} Hz apart).",
        *[notes[k] for _, _, k in outside if k in notes],
        "The damper tables are illustrative (the seed's measured ones are lost); other tables would move these "
        "peaks. The seed's band is a reading of a lost figure, so a peak one or two spectral lines outside it is "
        "a near miss, but it is counted as a miss."])


def _sweep_isolation(f: Finding) -> Text:
    low, high = reproduce.CRITERIA["isolation_band_Hz"]
    ours = f"mean |H| over {low:g}-{high:g} Hz: " + "; ".join(
        f"spring {s}, damper {d}: {f.values[f'isolation_{k}']:.3f}" for s, d, k in _pairs())
    best = f.criteria[0].quantities[0].removeprefix("isolation_").split("_")
    return Text("sine sweep: best isolation above resonance", f.seed.statement, ours,
                f"spring {best[0]}, damper {best[1]} has the lowest mean |H| over {low:g}-{high:g} Hz")


def _sweep_abort(f: Finding) -> Text:
    v = f.values
    return Text("sine sweep: spring on, damper off", f.seed.statement,
                f"resonance |H| {v['resonance_magnitude']:.1f} at {v['resonance_Hz']:.2f} Hz, the largest of the "
                f"four; peak stroke {v['peak_abs_x_m'] * 1e3:.0f} mm, peak strut force {v['peak_F_N'] / 1e3:.0f} kN",
                "reported (the rig's actuator force limit is not in the model)")


LAW_WORDS = {"ride_height_raise": "height law (regulates the low-passed strut extension)",
             "ride_height_raise_pressure": "pressure law (seed 4.6.4: open only while p2 > p1, until p2 falls to "
                                           "the set value)"}


def _ride_height(f: Finding) -> Text:
    v, d, limit = f.values, f.diagnostics, f.criteria[0].low
    t1 = v["t_end_s"]
    runs = v["raise_m"]
    ours = (f"x above the passive run over the last {v['window_s']:g} s: {spread(runs, 1e3, 1)} mm, median (range) "
            f"of {runs.n} runs (the roads × both spring-valve start states: open "
            f"{spread(v['raise_start_0_m'], 1e3, 1)}, closed {spread(v['raise_start_1_m'], 1e3, 1)} mm); instant "
            f"valves: {spread(d['raise_instant_valves_m'], 1e3, 1)} mm")
    return Text(f"ride height over Belgian paving at 20 km/h, damper soft: {LAW_WORDS[f.id]}",
                f"raised by {f.seed.value:g} mm within 20 s", ours,
                f"median of x above the passive run's >= {limit * 1e3:g} mm over the last {v['window_s']:g} s of the "
                f"{t1:.0f} s run", _ride_height_reason(f))


def _ride_height_reason(f: Finding) -> str:
    v, d = f.values, f.diagnostics
    common = (
        f"The raise is the mean extension over the last {v['window_s']:g} s less that of the same road with the "
        "valves passive (spring soft, damper soft), so the road's own slow content cancels; the spring valve is "
        f"closed (stiff) {spread_pct(d['closed_fraction'])} of the time, and the height the oil moved would settle "
        f"at, (V2 - V2_static) / A with the valve closed at the end, is {spread(d['settled_end_m'], 1e3, 1)} mm. A "
        "progressive gas spring, stiff and undamped here (damper soft, as in the seed's configuration 10), also "
        "rides higher the harder it is shaken, which the raise includes. The valves take 70-170 ms to act, and by "
        "then the road has often swung the pressures round; with valves that switch at once "
        "(valve_delay_fraction = 0, a diagnostic run on the same roads) the raise is "
        f"{spread(d['raise_instant_valves_m'], 1e3, 1)} mm. The seed names the weakness: the strategy \"works well "
        "for big suspension inputs, but not very well when accumulator pressure fluctuates rapidly\" (section "
        "4.6.4). Until one of them reaches its target the two laws move the valve at the same instants (both open "
        "it when p2 - p1 exceeds 2 bar and close it when the difference falls to zero), so their raises part only "
        "where a law stops at its target. ")
    if f.id == "ride_height_raise":
        return common + ("This law regulates the 0.1 Hz low-passed strut extension to 25 mm, opening the valve only "
                         "while p2 exceeds p1 by a 2 bar dead band; its target, band and filter are this project's.")
    from cosim.harness.controllers import pressure_after_raise  # noqa: PLC0415 - the set value, for its words

    return common + (
        "This law is the seed's as written: the spring valve opens only while p2 - p1 exceeds a 2 bar dead band "
        "(the seed's remedy for chatter) and stays open while p2 > p1, so oil only ever flows from accumulator 2 "
        "into the strut, pumped across by the road; it closes for good once p2 has fallen to the set value. The "
        f"seed gives none: {pressure_after_raise(0.025) / 1e6:.2f} MPa is accumulator 2's charge (9.42 MPa, 0.60 "
        "l) after giving up the oil of a 25 mm raise (A x 25 mm) at the charge temperature, where it settles once "
        "its gas, cooled by the expansion, has warmed again (tau_thermal 6 s); until then p2 reads low, the valve "
        "closes early and opens again as the gas warms.")


def _speed(f: Finding) -> Text:
    d = f.diagnostics
    return Text("speed of the SDOF model", "5-10 CPU minutes per 10 s simulated (Pentium II, 333 MHz): "
                f"{d['seed_speed_min']:.3f}-{d['seed_speed_max']:.3f} simulated s per s",
                f"{f.values['speed']:.1f} simulated s per wall-clock s (median of the runs here; BWR gas, 1 ms "
                "steps, fmpy)", "reported")


def _exponent(f: Finding) -> Text:
    v, d, c = f.values, f.diagnostics, f.criteria[0]
    n_char = ", ".join(f"{n:.3f} at {fr:g} Hz" for n, fr in zip(v["n_characterisation"],
                                                                   v["frequencies_characterisation_Hz"]))
    reason = (
        "n is the negated slope of ln p1 against ln V1 over one cycle after 24 s of settling (docs/polytropic.md). "
        f"Nitrogen's real-gas isentropic exponent is {d['isentropic_exponent_sdof']:.2f} at 9.42 MPa and "
        f"{d['isentropic_exponent_characterisation']:.2f} at 6.33 MPa (CoolProp), the values n approaches: with "
        "tau = 6 s even 0.25 Hz is nearly adiabatic (omega tau = 9.4), so n varies little with frequency and "
        "amplitude, while the seed's Figure 3-13 shows it rising from about 1.5 to 1.63. The seed's Table 3-1 force "
        "axes (3.1-3.3e4 N at 10 mm) show its loops at the SDOF charge, which is why the table here is run there; "
        "its legend values (1.518-1.629) bracket these.")
    tables = f.tables
    if "exponents" in tables:
        reason += "\n\n" + "\n".join(_polytropic_body(tables["exponents"], tables.get("anelastic")))
    return Text("polytropic exponent from the real-gas model, 0.25-4 Hz, 10-30 mm",
                "about 1.5-1.63 (Figure 3-13); Table 3-1 labels n = 1.518-1.629",
                f"n = {v['n_min']:.3f}-{v['n_max']:.3f} at the SDOF charge (9.42 MPa); {n_char} at the "
                "characterisation rig's 6.33 MPa (20 mm)", f"every n within {c.low:g}-{c.high:g}", reason)


def _thermal(f: Finding) -> Text:
    v, d = f.values, f.diagnostics
    visible, negligible = f.criteria[0].low, f.criteria[1].high
    return Text("thermal damping: the gas's hysteresis loop", f.seed.statement,
                f"loss factor of the gas's own loop {100 * v['thermal_loss_factor_0.25Hz_min']:.2f}-"
                f"{_pct(v['thermal_loss_factor_0.25Hz_max'], 2)} at 0.25 Hz, at most "
                f"{_pct(v['thermal_loss_factor_high_max'], 2)} at 1-4 Hz",
                f"visible: loss factor >= {_pct(visible)} at 0.25 Hz; negligible: <= {_pct(negligible)} at 1 Hz "
                "and above",
                "Loss factor = energy lost per cycle / (pi F_a X), the gas's share being the heat it rejects "
                "(-closed integral of p dV over both accumulators). The loop of the strut force F_gas = A p_junction "
                f"is wider at 1-4 Hz ({100 * d['loop_loss_factor_high_min']:.1f}-"
                f"{_pct(d['loop_loss_factor_high_max'], 1)}): that is the pipes' linear flow loss R_flow, which "
                "grows with frequency, not thermal damping.")


def _anelastic(f: Finding) -> Text:
    from cosim.seed.polytropic import SEED_C, SEED_K1  # noqa: PLC0415

    v = f.values
    return Text(f"anelastic model (n from the table, k1 {_sci(SEED_K1)} N/m, c {_sci(SEED_C)} N s/m) against the "
                "real gas",
                "matches the real-gas model at higher excitation frequencies (section 6, Table 3-1)",
                f"largest force difference {_pct(v['max_dF_fraction_fast'], 1)} of the loop's force range at 1-4 Hz, "
                f"{_pct(v['max_dF_fraction_slow'], 1)} at 0.25 Hz; loss per cycle at 0.25 Hz "
                f"{v['loss_ratio_slow']:.0%} of the real gas's", "reported",
                "At 1-4 Hz the series damper is nearly rigid (omega c / k1 = 5-21), so the series spring k1 adds to "
                "the gas's stiffness, and that is most of the difference between the loops. At 0.25 Hz the seed's "
                f"k1 and c dissipate {v['loss_ratio_slow']:.0%} of what the real gas does at this charge.")


def _study_ride_height(f: Finding) -> Text:
    v, d = f.values, f.diagnostics
    ours = "; ".join(f"{name}: {spread(v[f'raise_{k}_m'], 1e3, 1)} mm, {_pct(v[f'share_{k}_reaching'])} of the roads "
                     f"at {d['threshold_m'] * 1e3:g} mm or more" for name, k in (("height law", "height"),
                                                                               ("pressure law", "pressure")))
    n = v["raise_height_m"].n
    return Text(f"ride height at scale: {n} roads at 20 km/h, both laws, damper soft",
                f"raised by {f.seed.value:g} mm within 20 s (one run)", ours + f"; median (range) of {n} roads",
                f"median raise >= {f.criteria[0].low * 1e3:g} mm, both laws",
                f"The raise is the mean extension over the run's last {d['window_s']:g} s less the passive run's "
                "(spring soft, damper soft) on the same road; roads drawn from the study's seed (not the demo's "
                "eight), start state open. The spread says how much of the seed's single 25 mm the road alone "
                "could explain.")


def _study_contrast(f: Finding) -> Text:
    v = f.values
    rows = ["| contrast c (hard = D_off + c (D_on - D_off)) | Karnopp gain over damper hard |", "|---|---|"]
    rows += [f"| {c:g} | {spread_pct(g)} |" for c, g in zip(v["contrasts"], v["gains"])]
    needed = v["contrast_for_seed_gain"]
    ours = (f"gain {spread_pct(v['gains'][0])} at the built-in tables (c = 1), at most {_pct(v['largest_gain'])} "
            f"(median) up to c = {v['contrasts'][-1]:g}; "
            + (f"the seed's {f.seed.value:g} % at c = {needed:.2f}" if math.isfinite(needed)
               else f"the seed's {f.seed.value:g} % is not reached"))
    return Text("Karnopp gain against the damper's soft-to-hard contrast, 25 km/h, spring soft",
                f"{f.seed.value:g} % better than damper hard", ours, "reported",
                "The hard curve is scaled away from the soft one (the sweep's damper_contrast); gain = 1 - RMS "
                "a_body with Karnopp / with the hard damper, road by road, median (range) of the study's roads:\n\n"
                + "\n".join(rows))


def _study_soft(f: Finding) -> Text:
    v = f.values
    rows = ["| soft compression scale | soft rebound scale | Karnopp gain over damper hard |", "|---|---|---|"]
    rows += [f"| {c:g} | {r:g} | {spread_pct(g)} |" for c, r, g in v["points"]]
    needed = v["contrast_for_seed_gain"]
    c, r = v["largest_gain_at"]
    ours = (f"at most {_pct(v['largest_gain'])} (median; soft compression x {c:g}, rebound x {r:g}); with both sides "
            f"scaled alike (contrast 1/s up to {v['diagonal_contrasts'][-1]:g}): "
            + (f"the seed's {f.seed.value:g} % at a contrast of {needed:.2f}" if math.isfinite(needed)
               else f"the seed's {f.seed.value:g} % is not reached at any contrast tried"))
    return Text("Karnopp gain against the soft table's scale, measured valve delays, 25 km/h, spring soft",
                f"{f.seed.value:g} % better than damper hard", ours, "reported",
                "The soft table is scaled down (the strut's damper_scale_soft_compression and _rebound), the hard one "
                "kept; valve delays as measured (the defaults); the same roads as the hard-curve study; gain = 1 - "
                "RMS a_body with Karnopp / with the hard damper, road by road, median (range):\n\n" + "\n".join(rows))


def _study_tau(f: Finding) -> Text:
    v, d = f.values, f.diagnostics
    rows = ["| tau_thermal [s] | f_n spring stiff [Hz] | f_n spring soft [Hz] |", "|---|---|---|"]
    rows += [f"| {t:.3g} | {a:.2f} | {b:.2f} |" for t, a, b in zip(v["tau_s"], v["fn_spring_on_Hz"],
                                                                     v["fn_spring_off_Hz"])]
    tau = v["tau_for_seed_fn_s"]
    ours = (f"the stiff spring reaches {f.seed.value:g} Hz at tau_thermal = {tau:.3g} s" if math.isfinite(tau) else
            f"no tau_thermal from {v['tau_s'][0]:g} to {v['tau_s'][-1]:g} s gives {f.seed.value:g} Hz: the lowest f_n "
            f"is {v['fn_spring_on_min_Hz']:.2f} Hz (tau {v['tau_at_min_s']:.3g} s)")
    return Text("step natural frequency against tau_thermal (43 mm, damper soft)",
                f"about {f.seed.value:g} Hz spring stiff, about 1 Hz soft (section 4.6.1)", ours, "reported",
                "The stiff spring's linearised natural frequency runs from "
                f"{d['linearised_isothermal_Hz']:.2f} Hz (isothermal) to {d['linearised_adiabatic_Hz']:.2f} Hz "
                "(adiabatic); the fitted f_n of the 43 mm step, against the accumulators' thermal time constant:\n\n"
                + "\n".join(rows))


def _quarter_car(f: Finding) -> Text:
    v, d = f.values, f.diagnostics
    seed = {k: by_id(reproduce.SEED_RMS[p]).value for k, p in zip(SETTINGS, reproduce.ROUGHNESS_PAIRS)}
    n = v[f"rms_sdof_{next(iter(SETTINGS))}"].n
    rows = ["| setting | seed (SDOF rig) | SDOF rig | quarter car |", "|---|---|---|---|"]
    rows += [f"| {words} | {seed[k]:g} | {spread(v[f'rms_sdof_{k}'])} | {spread(v[f'rms_quarter_car_{k}'])} |"
             for k, words in SETTINGS.items()]
    ours = "; ".join(f"{words}: {v[f'rms_sdof_{k}'].median:.2f} (SDOF) vs {v[f'rms_quarter_car_{k}'].median:.2f} "
                     "(quarter car)" for k, words in SETTINGS.items())
    return Text("SDOF rig against the quarter car, Belgian paving 25 km/h: RMS body acceleration [m/s^2]",
                "the SDOF rig only (no tyre: section 4.6.2)", ours + f"; medians of {n} roads", "reported",
                "The same strut and road: on the SDOF rig the actuator drives the strut's foot, in the quarter car "
                "it drives a tyre under a wheel (the wheel and tyre values are assumptions). Median (range) of "
                f"{n} roads:\n\n" + "\n".join(rows)
                + ("\n\nRuns that failed: " + "; ".join(d["failed_runs"]) if d["failed_runs"] else ""))


RENDERERS = {
    "step_fn_spring_off": _step_fn, "step_fn_spring_on": _step_fn, "step_damper_off_underdamped": _underdamped,
    "step_damper_on_one_cycle": _one_cycle, "belgian_spring_improvement": _belgian_spring,
    "belgian_karnopp_improvement": _belgian_karnopp, "sweep_resonance_band": _sweep_band,
    "sweep_best_isolation": _sweep_isolation, "sweep_spring_on_damper_off_abort": _sweep_abort,
    "ride_height_raise": _ride_height, "ride_height_raise_pressure": _ride_height,
    "belgian_roughness_unit": _roughness, "cpu_time": _speed, "study_ride_height": _study_ride_height,
    "study_karnopp_contrast": _study_contrast, "study_step_tau": _study_tau, "quarter_car_comparison": _quarter_car,
    "polytropic_exponent_range": _exponent, "study_karnopp_soft": _study_soft,
    "thermal_hysteresis": _thermal, "anelastic_match": _anelastic,
}


# -- the polytropic study's section (strut-cosim polytropic) ---------------------------------------------
def write_polytropic_report(out_dir: Path | str, progress: bool = False, frequencies=None, amplitudes=None,
                            settle: float | None = None, strut_fmu: Path | None = None,
                            fmu_dir: Path | None = None, flavour: str = "native") -> tuple[Path, list[Path]]:
    """:func:`cosim.seed.polytropic.study` on the characterisation rig's charge, and its Markdown
    section in ``<out_dir>/polytropic_report.md``; returns that file and the study's tables and
    figures. ``frequencies``, ``amplitudes`` default to the study's; the strut FMU is ``strut_fmu``,
    else the one in ``fmu_dir`` (built there if missing)."""
    strut_fmu = strut_fmu or polytropic.default_strut_fmu(fmu_dir, flavour)
    table, comparison, files = polytropic.study(out_dir, frequencies or polytropic.FREQUENCIES,
                                                amplitudes or polytropic.AMPLITUDES, progress=progress,
                                                settle=settle, strut_fmu=strut_fmu)
    path = Path(out_dir) / "polytropic_report.md"
    with atomic_path(path) as partial:
        partial.write_text(polytropic_markdown(table, comparison), encoding="utf-8")
    return path, files


def polytropic_markdown(table, comparison) -> str:
    """The polytropic study as a Markdown section: exponents, loss factors, the thermal-damping
    verdict and the anelastic comparison."""
    heading = "## Polytropic exponent and thermal damping (seed section 3.4, Figure 3-13, Table 3-1)"
    return "\n".join([heading, "", *_polytropic_body(table, comparison)])


def _polytropic_body(table, comparison) -> list[str]:
    lines = _exponent_lines(table) + _loss_lines(table)
    if comparison is not None and len(comparison):
        lines += _anelastic_lines(comparison)
    return lines + ["Figures: `polytropic_exponents.png` (Figure 3-13), `polytropic_loops.png` (Table 3-1); "
                    "data: `polytropic_exponents.csv`, `polytropic_anelastic.csv`.", ""]


def _grid_lines(table, cell) -> list[str]:
    """Rows frequencies, columns amplitudes, ``cell(row)`` in each."""
    amplitudes = sorted(set(table["amplitude_m"]))
    lines = ["| f [Hz] | " + " | ".join(f"{a * 1e3:g} mm" for a in amplitudes) + " |",
             "|---|" + "---|" * len(amplitudes)]
    for frequency in sorted(set(table["frequency_Hz"])):
        rows = [table[(table["frequency_Hz"] == frequency) & (table["amplitude_m"] == a)] for a in amplitudes]
        lines.append(f"| {frequency:g} | " + " | ".join(cell(r.iloc[0]) if len(r) else "" for r in rows) + " |")
    return lines


def _exponent_lines(table) -> list[str]:
    from cosim.seed import polytropic  # noqa: PLC0415

    lo, hi = polytropic.SEED_N_BAND
    isentropic = polytropic.isentropic_exponent(table)
    p_static = polytropic.charge(table)[0]
    return [
        f"The strut FMU alone on {polytropic.charge_words(table)}, no damper, spring "
        f"{table.attrs.get('spring', 'off')}, real-gas BWR, tau_thermal 6 s, driven by x = -A sin(2 pi f t); each "
        "run settles for 4 tau_thermal (whole cycles) and is evaluated on the next whole cycle. n is the "
        "least-squares slope of ln p1 against ln V1 over that cycle, negated (accumulator 1 is a closed gas mass). "
        "Method: `docs/polytropic.md`.", "",
        f"Polytropic exponent n (fit R^2 at least {table['n_r2'].min():.5f}):", "",
        *_grid_lines(table, lambda r: f"{r['n']:.3f}"), "",
        f"Every n within {lo:.2f}-{hi:.2f}: **{'yes' if polytropic.exponents_in_band(table) else 'no'}** (measured "
        f"{table['n'].min():.3f}-{table['n'].max():.3f}). The seed's Figure 3-13 shows about 1.5-1.63."
        + ("" if isentropic is None else f" Nitrogen's real-gas isentropic exponent at the static charge, "
           f"{p_static / 1e6:g} MPa and 293 K, is {isentropic} (CoolProp 8.0.0): the adiabatic end that n "
           "approaches."), "",
    ]


def _damping_cells(verdict) -> tuple[str, str]:
    """The "visible" and "negligible" cells of a :class:`cosim.seed.polytropic.ThermalDamping`."""
    def cell(ok, bounds, missing):
        if ok is None:
            return f"not evaluated ({missing})"
        return f"{'yes' if ok else 'no'} ({100 * bounds[0]:.2f}-{100 * bounds[1]:.2f} %)"

    return (cell(verdict.visible, verdict.low_range, "no 0.25 Hz case"),
            cell(verdict.negligible, verdict.high_range, "no case at 1 Hz or above"))


def _loss_lines(table) -> list[str]:
    from cosim.seed import polytropic  # noqa: PLC0415

    loop = _damping_cells(polytropic.thermal_damping(table, "loss_factor"))
    gas = _damping_cells(polytropic.thermal_damping(table, "thermal_loss_factor"))
    return [
        "Loss factor loss / (pi F_a X) of the x-F_gas loop, and in brackets its thermal part (the heat the gas "
        "rejects per cycle, -closed integral p dV; the rest is the pipes' flow loss R_flow):", "",
        *_grid_lines(table, lambda r: f"{100 * r['loss_factor']:.2f} % ({100 * r['thermal_loss_factor']:.2f} %)"),
        "",
        f"Thermal damping verdict (fixed in advance: \"visible\" loss factor >= "
        f"{100 * polytropic.VISIBLE_LOSS_FACTOR:g} % at 0.25 Hz, \"negligible\" <= "
        f"{100 * polytropic.NEGLIGIBLE_LOSS_FACTOR:g} % at 1 Hz and above):", "",
        "| loss factor of | visible at 0.25 Hz | negligible at >= 1 Hz |", "|---|---|---|",
        f"| the x-F_gas loop (thermal + flow loss) | {loop[0]} | {loop[1]} |",
        f"| the gas alone (thermal damping) | {gas[0]} | {gas[1]} |", "",
        "F_gas = A p_junction includes the pressure drop of the pipes' linear flow loss (R_flow, the seed's "
        "\"damping\" gain), whose share of the loop grows with frequency, while the thermal part falls as "
        "1/(omega tau).", "",
    ]


def _anelastic_lines(comparison) -> list[str]:
    from cosim.seed.polytropic import SEED_C, SEED_K1  # noqa: PLC0415

    lines = [f"Real gas against the anelastic model (n from the table, k1 = {SEED_K1:g} N/m, c = {SEED_C:g} N s/m), "
             "on the same motion:", "",
             "| f [Hz] | X [mm] | n | loss, real gas [J] | loss, anelastic [J] | max abs F_gas difference / "
             "F_gas peak-to-peak |", "|---|---|---|---|---|---|"]
    for _, r in comparison.sort_values(["frequency_Hz", "amplitude_m"]).iterrows():
        lines.append(f"| {r['frequency_Hz']:g} | {r['amplitude_m'] * 1e3:g} | {r['n']:.3f} | {r['loss_real_J']:.3f} "
                     f"| {r['loss_anelastic_J']:.3f} | {100 * r['max_dF_fraction']:.2f} % |")
    return lines + [""]
