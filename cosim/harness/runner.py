"""One co-simulation as ``strut-cosim run`` does it: inputs from a trace file or a named protocol,
valves from the trace, a passive setting or a control law; results, summary and figures written.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from cosim.analysis import metrics, plots
from cosim.common import interrupt
from cosim.common.files import atomic_path, writable_folder
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import ensure_built
from cosim.harness.controllers import make_controller
from cosim.harness.coupling import COUPLINGS, STRUT_SIGNALS
from cosim.harness.case import RunSetup, run_setup
from cosim.harness.master import RunResult, simulate
from cosim.harness.traces import load_trace, stem_of
from cosim.inputs.motion import Mode
from cosim.inputs.protocols import protocol as named_protocol

SPECTRUM_MIN_S = 20.0  # s: shorter SDOF runs get no transmissibility figure (too few Welch averages)


def comparable(mode: Mode | str) -> tuple[str, ...]:
    """The channels a run records that a trace may carry as measurements: what the coupling of
    ``mode`` records, less the inputs that drive it."""
    coupling = COUPLINGS[Mode.parse(mode)]
    inputs = set(coupling.drives)  # what the motion fills in, value and rate
    columns = (*coupling.leading, "x", "v", *STRUT_SIGNALS, "spring_state", "damper_state")
    return tuple(c for c in columns if c not in inputs)


@dataclass
class RunOutcome:
    result: RunResult
    files: list[Path] = field(default_factory=list)
    summary: dict[str, float] = field(default_factory=dict)
    comparisons: dict[str, metrics.Comparison] = field(default_factory=dict)


def run_case(trace: Path | None = None, protocol: str | None = None, mode: Mode | str | None = None,
             spring: str | None = None, damper: str | None = None, h: float = 1e-3, t_end: float | None = None,
             parameters: dict | list[dict] | None = None, out: Path = Path("out"), name: str | None = None,
             fmt: str = "csv", plot: bool = True, progress: bool = True, fmu_dir: Path = DEFAULT_OUT,
             flavour: str = "native", interface: str = "cs", fmi: int = 2, rtol: float | None = None) -> RunOutcome:
    """Run one case and write ``<out>/<name>.<fmt>`` with its sidecar (and ``<name>.png``).

    Valves: ``spring``/``damper`` ("off", "on" or a law's name) override the trace's
    ``spring_cmd``/``damper_cmd`` columns; a valve given neither keeps the trace's signal, or
    stays "off" if the trace has none. ``parameters`` (``--param``; or layers, later ones winning:
    ``--params FILE`` then ``--param``) go to the FMU that has each and win over the trace's
    sidecar and the protocol's charge. ``interface`` ``me`` runs the strut through Model Exchange
    (CVode to ``rtol``), a body FMU through co-simulation; ``fmi`` picks the FMI version's files
    (:func:`cosim.fmu.hosting.fmu_folder`). A run interrupted (Ctrl-C) before its first step
    writes nothing.
    """
    if (trace is None) == (protocol is None):
        raise ValueError("give either a trace file or a protocol name, not both or neither")
    if fmt not in ("csv", "parquet"):
        raise ValueError(f"format = {fmt!r} must be 'csv' or 'parquet'")
    out = writable_folder(out)
    source = load_trace(trace) if trace is not None else named_protocol(protocol)
    setup = run_setup(source, mode=mode, h=h, duration=t_end, layers=_layers(parameters), flavour=flavour,
                      interface=interface, fmi=fmi, rtol=rtol)
    # A fixed setting replaces the trace's signal for its valve and a law takes its valve over
    # (the master does both); a valve given neither keeps the trace's signal (or stays off).
    setup = setup.but(controller=make_controller(spring, damper))
    paths = ensure_built(fmu_dir, setup.flavour, setup.fmi)
    interrupt.check()
    result = simulate(paths, setup, progress=progress)
    if setup.trace is not None:
        result.info.input_trace = {"file": str(trace), "sha256": setup.trace.sha256,
                                   "provenance": setup.trace.provenance}
    return _keep(RunOutcome(result), setup, out, name or default_name(trace, protocol), fmt, plot)


def _keep(outcome: RunOutcome, setup: RunSetup, out: Path, name: str, fmt: str, plot: bool) -> RunOutcome:
    """The run's summary, its comparison with the trace's measurements, its files."""
    result = outcome.result
    measured = setup.trace.frame if setup.trace is not None else None
    if result.interrupted and len(result.frame) <= 1:
        return outcome  # stopped before the first step: nothing ran, nothing to keep
    if len(result.frame) > 2:
        outcome.summary = summarise(result, setup.step_time)
        if measured is not None:
            outcome.comparisons = compare_with(measured, result.frame, setup.mode)
    # The numbers go into the sidecar too, for scripts that check a run without parsing stdout.
    result.info.summary = outcome.summary
    result.info.comparison = {column: asdict(c) for column, c in outcome.comparisons.items()}
    outcome.files.append(result.write(out / f"{name}.{fmt}"))
    if plot and len(result.frame) > 2 and not result.interrupted:
        outcome.files.extend(_figures(result, measured, out / name, setup.mode, setup.description))
    return outcome


def _layers(parameters: dict | list[dict] | None) -> list[dict]:
    if parameters is None:
        return []
    return [dict(parameters)] if isinstance(parameters, dict) else [dict(layer) for layer in parameters]


def default_name(trace: Path | None, protocol: str | None) -> str:
    """File stem of a run's results: the protocol's name, or the trace's stem + ``_sim``."""
    return protocol if protocol is not None else stem_of(trace) + "_sim"


def summarise(result: RunResult, step_time: float | None = None) -> dict[str, float]:
    """The numbers an engineer looks at first, in SI."""
    frame = result.frame
    fs = 1.0 / result.info.h
    summary = {"simulated_s": float(frame["time"].iloc[-1] - frame["time"].iloc[0]),
               "peak_F_N": metrics.peak(frame["F"]), "peak_abs_x_m": metrics.peak(frame["x"]),
               "rms_x_m": metrics.rms(frame["x"] - frame["x"].mean())}
    if result.mode.road_driven:
        a = frame["a_body"].to_numpy()
        summary.update(rms_a_body=metrics.rms(a), peak_a_body=metrics.peak(a))
        if len(a) * (1.0 / fs) >= 1.0 and fs >= 250.0:
            summary.update(wk_rms_a_body=metrics.weighted_rms(a, fs), vdv_a_body=metrics.vdv(a, fs))
        if step_time is not None:
            try:
                step = metrics.step_response_frequency(frame["time"].to_numpy(), frame["z_body"].to_numpy(),
                                                       step_time)
            except ValueError:  # the run stopped before (or without) a step in z_body
                step = None
            if step is not None:
                summary.update(natural_frequency_Hz=step.natural_frequency_Hz, damping_ratio=step.damping_ratio,
                               overshoot=step.overshoot)
    else:
        try:  # the loop's area, per cycle of x (whole cycles only make sense here)
            summary["energy_per_cycle_J"] = metrics.energy_per_cycle(frame["x"].to_numpy(), frame["F"].to_numpy())
        except ValueError:  # no full cycle in the record
            pass
    summary["speed_sim_s_per_s"] = result.info.speed_sim_s_per_s
    return summary


def compare_with(measured, sim, mode: Mode | str) -> dict[str, metrics.Comparison]:
    """Measured-versus-simulated statistics on the trace's own samples, where both exist
    (``measured`` a trace's frame, ``sim`` the results' frame)."""
    t = measured["time"].to_numpy()
    inside = (t >= sim["time"].iloc[0]) & (t <= sim["time"].iloc[-1])
    comparisons = {}
    for column in comparable(mode):
        if column in measured and column in sim and inside.sum() >= 2:
            simulated = np.interp(t[inside], sim["time"], sim[column])
            observed = measured[column].to_numpy()[inside]
            if metrics.rms(observed) > 0.0:
                comparisons[column] = metrics.compare(observed, simulated)
    return comparisons


def _figures(result: RunResult, measured, stem: Path, mode: Mode, title: str) -> list[Path]:
    """Time histories; in rig mode also the force-displacement loop (the seed's Figures 5-1, 5-4)."""
    columns = (("z_road", "x", "a_body", "F", "damper_state", "spring_state") if mode.road_driven
               else ("x", "F", "p1", "p2", "spring_state"))
    figure = stem.with_name(stem.name + ".png")
    files = [plots.time_history({"simulated": result.frame}, figure, columns, measured=measured, title=title)]
    if mode.road_driven and _long_enough_for_spectra(result):
        files.append(plots.transmissibility({"simulated": body_transmissibility(result)},
                                            stem.with_name(stem.name + "_transmissibility.png"), title=title))
    if mode is Mode.RIG:
        loop_measured = measured if measured is not None and {"x", "F"} <= set(measured.columns) else None
        files.append(plots.force_displacement({"simulated": result.frame}, stem.with_name(stem.name + "_loop.png"),
                                              measured=loop_measured, title=title))
    return files


def _long_enough_for_spectra(result: RunResult) -> bool:
    frame = result.frame
    return len(frame) > 1 and frame["time"].iloc[-1] - frame["time"].iloc[0] >= SPECTRUM_MIN_S


def body_transmissibility(result: RunResult) -> metrics.Transmissibility:
    """Body displacement per actuator displacement (the seed's Figure 4-15, D-32)."""
    frame = result.frame
    return metrics.transmissibility(1.0 / result.info.h, frame["z_road"].to_numpy(), frame["z_body"].to_numpy())


def run_configurations(configurations: list[tuple[str, str]], trace: Path | None = None, protocol: str | None = None,
                       name: str | None = None, out: Path = Path("out"), plot: bool = True,
                       **settings) -> dict[str, RunOutcome]:
    """The same input under several valve configurations (``(spring, damper)`` pairs, as for
    :func:`run_case`), each written as ``<name>_spring-<s>_damper-<d>``; with ``plot``, one figure
    overlaying them, one of summary bars (RMS body acceleration, or peak force on the rig) and,
    for SDOF runs of 20 s or more, their transmissibilities.
    """
    base = name or default_name(trace, protocol)
    outcomes: dict[str, RunOutcome] = {}
    for spring, damper in configurations:
        label = f"spring {spring}, damper {damper}"
        outcomes[label] = run_case(trace=trace, protocol=protocol, spring=spring, damper=damper, out=out,
                                   name=f"{base}_spring-{spring}_damper-{damper}", plot=False, **settings)
        if interrupt.requested():  # Ctrl-C: the configurations after this one do not run
            break
    finished = {label: o for label, o in outcomes.items() if len(o.result.frame) > 2 and not o.result.interrupted}
    if finished:
        table = Path(out) / f"{base}_summary.md"
        with atomic_path(table) as partial:
            partial.write_text(summary_table(finished))
        for o in outcomes.values():
            o.files.append(table)
    if plot and finished:
        out = Path(out)
        first = next(iter(finished.values())).result
        sdof = first.mode.road_driven
        columns = ("z_road", "x", "a_body", "F") if sdof else ("x", "F", "p1", "p2")
        frames = {label: o.result.frame for label, o in finished.items()}
        files = [plots.time_history(frames, out / f"{base}_overlay.png", columns, title=first.info.description)]
        key, ylabel = ("rms_a_body", "RMS body acceleration [m/s²]") if sdof else ("peak_F_N", "peak strut force [N]")
        files.append(plots.summary_bars({label: o.summary.get(key, float("nan")) for label, o in finished.items()},
                                        out / f"{base}_summary.png", ylabel, title=first.info.description))
        if sdof and all(_long_enough_for_spectra(o.result) for o in finished.values()):
            spectra = {label: body_transmissibility(o.result) for label, o in finished.items()}
            files.append(plots.transmissibility(spectra, out / f"{base}_transmissibility.png",
                                                title=first.info.description))
        for o in finished.values():
            o.files.extend(files)
    return outcomes


def summary_table(outcomes: dict[str, RunOutcome]) -> str:
    """The summaries of several runs side by side, as a Markdown table (metrics in rows)."""
    labels = list(outcomes)
    keys = list(dict.fromkeys(k for o in outcomes.values() for k in o.summary))
    lines = ["| metric | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for key in keys:
        cells = []
        for label in labels:
            value = outcomes[label].summary.get(key, math.nan)
            cells.append(f"{value:.5g}" if math.isfinite(value) else "-")
        lines.append(f"| {key} | " + " | ".join(cells) + " |")
    failed = [f"- {label}: stopped at t = {o.result.failure.time:.6g} s: {o.result.failure.message}"
              for label, o in outcomes.items() if not o.result.ok]
    return "\n".join(lines + ([""] + failed if failed else [])) + "\n"


def format_summary(outcome: RunOutcome) -> str:
    lines = []
    for key, value in outcome.summary.items():
        lines.append(f"  {key:24s} {value:12.5g}" if math.isfinite(value) else f"  {key:24s} {'-':>12s}")
    if outcome.comparisons:
        lines.append(f"  {'measured vs simulated':24s} {'rms ratio':>10s} {'nrmse':>8s} {'corr':>7s} {'peak err':>9s}")
        for column, c in outcome.comparisons.items():
            lines.append(f"  {column:24s} {c.rms_ratio:10.3f} {c.nrmse:8.3f} {c.correlation:7.3f} {c.peak_error:9.3f}")
    return "\n".join(lines)
