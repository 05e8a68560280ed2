"""The seed's polytropic exponent (section 3.4, Figure 3-13) and its real-gas against anelastic
force-displacement loops (Table 3-1), derived on the strut FMU.

The seed ran its real-gas model of the characterisation rig through sines of 0.25-4 Hz and
10-30 mm, fitted a polytropic exponent n to each, and set the anelastic model (polytropic spring
with a series spring ``k1`` = 3e3 N/m and damper ``c`` = 2.5e3 N s/m in parallel) beside it. Here:

- :func:`exponent_table`: n, fit quality, loss per cycle and loss factor per (frequency, amplitude);
- :func:`anelastic_comparison`: the real-gas and anelastic struts on the same motion;
- :func:`plot_exponents` (Figure 3-13), :func:`plot_loops` (Table 3-1);
- :func:`study`: both, written as tables and figures; :func:`thermal_damping`: the loss factors
  against the "visible" and "negligible" thresholds.

``strut-cosim polytropic`` runs the study and writes its Markdown section
(:func:`cosim.seed.report.write_polytropic_report`).

The method is in :func:`exponent_table`'s docstring and ``docs/polytropic.md``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from strut_physics.parameters import StrutParameters

from cosim.analysis.metrics import energy_per_cycle
from cosim.analysis.plots import pyplot, save
from cosim.common import interrupt
from cosim.common.checks import number, positive, require
from cosim.common.progress import iterate
from cosim.fmu.build import DEFAULT_OUT
from cosim.fmu.hosting import STRUT, ensure_built
from cosim.harness.controllers import PASSIVE
from cosim.harness.master import simulate
from cosim.inputs import signals
from cosim.inputs.motion import CommandSchedule, Mode, SignalMotion
from cosim.inputs.presets import preset

FREQUENCIES = (0.25, 0.5, 1.0, 2.0, 4.0)  # Hz, the seed's Figure 3-13
AMPLITUDES = (0.010, 0.020, 0.030)  # m
SEED_FREQUENCIES = (0.25, 1.0, 4.0)  # Hz, the columns of the seed's Table 3-1

H_MAX = 1.0e-3  # s: the FMU's own internal step; no point in a longer communication step
STEPS_PER_CYCLE_MIN = 500  # measured: 250 steps per cycle already give n to 4e-6 (module doc)
SETTLE_TIME_CONSTANTS = 4.0  # settle 4 tau_thermal: leaves ~3e-4 of the start's offset in n
SETTLE_MAX = 600.0  # s: a longer default settle (a huge tau_thermal) must be asked for explicitly

SEED_K1 = 3.0e3  # N/m, the seed's anelastic series spring (section 3.4)
SEED_C = 2.5e3  # N s/m, the seed's anelastic series damper
SEED_N_BAND = (1.45, 1.70)  # acceptance band around the seed's Figure 3-13 (about 1.5-1.63)
VISIBLE_LOSS_FACTOR = 0.02  # thermal damping "visible" at 0.25 Hz: loss factor at least this
NEGLIGIBLE_LOSS_FACTOR = 0.01  # "negligible" at 1 Hz and above: loss factor at most this
# Nitrogen's real-gas isentropic exponent -(v/p)(dp/dv)_s at 293 K and the two rigs' static
# charges (CoolProp 8.0.0, Span et al. 2000; a test recomputes them): the adiabatic end of n.
N2_ISENTROPIC_EXPONENT = {6.33e6: 1.521, 9.42e6: 1.600}


def charge(table) -> tuple[float, float, float]:
    """(p_static [Pa], V1_static, V2_static [m3]) of the runs behind an exponent table."""
    parameters = {**asdict(StrutParameters()), **(table.attrs.get("parameters") or run_parameters())}
    return float(parameters["p_static"]), float(parameters["V1_static"]), float(parameters["V2_static"])


def charge_words(table) -> str:
    p, v1, v2 = charge(table)
    rig = {6.33e6: "the characterisation rig's charge", 9.42e6: "the SDOF rig's charge"}.get(p, "a charge")
    return f"{rig} ({p / 1e6:g} MPa, {v1 * 1e3:g} l + {v2 * 1e3:g} l)"


@dataclass
class SineRun:
    """One sine run on the strut FMU and the rows of its last whole cycle."""

    frequency_Hz: float
    amplitude_m: float
    h_s: float  # communication step
    settle_s: float  # time before the evaluated cycle (whole cycles)
    R_flow: float  # Pa s/m^3, the run's pipe flow loss (for the loss split)
    cycle: object  # pandas.DataFrame: the master's rows for t in [t_end - 1/f, t_end), 1/(f h) of them
    k_valve: float = 0.0  # Pa s^2/m^6, the open spring valve's quadratic drop (for the loss split)


def step_for(frequency: float, h: float | None = None) -> float:
    """The communication step [s] for a sine of ``frequency`` [Hz].

    Default: ``period / max(500, ceil(period / 1 ms))``, i.e. 1 ms up to 2 Hz and 500 steps per
    cycle above, always a whole number of steps per cycle, so the evaluated cycle lies on the grid.
    A given ``h`` must divide the period itself.
    """
    period = 1.0 / positive("step_for", "frequency", frequency)
    if h is None:
        return period / max(STEPS_PER_CYCLE_MIN, math.ceil(period / H_MAX - 1e-9))
    positive("step_for", "h", h)
    steps = round(period / h)
    if steps < 1 or abs(steps * h - period) > 1e-9 * period:
        raise ValueError(f"step_for: h = {number(h)} s must divide the period 1/f = {number(period)} s of "
                         f"f = {number(frequency)} Hz into a whole number of steps")
    return float(h)


def run_parameters(parameters: dict | None = None) -> dict:
    """Strut parameters of the runs: the characterisation rig's (``hidropsim.m``: 6.33 MPa,
    0.33 l + 0.70 l, no damper) where they differ from the defaults, ``parameters`` on top."""
    return {**preset("characterisation_rig"), **dict(parameters or {})}


def default_strut_fmu(fmu_dir: Path | None = None, flavour: str = "native") -> Path:
    """The strut FMU of ``flavour`` in ``fmu_dir`` (default: build/fmu/), built there if missing."""
    return ensure_built(Path(fmu_dir or DEFAULT_OUT), flavour)[STRUT]


def run_sine(frequency: float, amplitude: float, parameters: dict | None = None, spring: str = "off",
             h: float | None = None, settle: float | None = None, strut_fmu: Path | None = None) -> SineRun:
    """Drive the strut FMU alone (rig mode) by ``x = -amplitude sin(2 pi frequency t)``, compression
    first, for the settle time (rounded up to whole cycles) plus one cycle; keep the last cycle.

    ``parameters`` go on top of the characterisation rig's (:func:`run_parameters`); ``spring``
    "off" (valve open) or "on"; the damper is not fitted on that rig, its valve stays at 0.
    ``settle`` [s] defaults to 4 ``tau_thermal``; ``h`` to :func:`step_for`. An FMU failure raises
    ``RuntimeError`` with the case and the FMU's message.
    """
    frequency = positive("run_sine", "frequency", frequency)
    amplitude = positive("run_sine", "amplitude", amplitude)
    require("run_sine", "spring", spring, spring in PASSIVE, f"one of {list(PASSIVE)}")  # "off": valve open
    params = run_parameters(parameters)
    typed = StrutParameters.from_mapping(params)
    settle = _settle_time(settle, typed.tau_thermal)
    h = step_for(frequency, h)
    settle_cycles = math.ceil(settle * frequency - 1e-9)
    description = f"{amplitude * 1e3:g} mm sine at {frequency:g} Hz, compression first"
    frame = _simulate_sine(frequency, amplitude, settle_cycles + 1, h, spring, params, description,
                           strut_fmu or default_strut_fmu())
    return SineRun(frequency, amplitude, h, settle_cycles / frequency, typed.R_flow, _last_cycle(frame, frequency, h),
                   typed.k_spring_valve)


def _settle_time(settle: float | None, tau_thermal: float) -> float:
    """``settle`` [s] checked, or 4 ``tau_thermal`` by default (refused beyond :data:`SETTLE_MAX`)."""
    if settle is None:
        settle = SETTLE_TIME_CONSTANTS * tau_thermal
        if settle > SETTLE_MAX:
            raise ValueError(f"run_sine: settle = {SETTLE_TIME_CONSTANTS:g} tau_thermal = {number(settle)} s "
                             f"(tau_thermal = {number(tau_thermal)} s) is longer than {SETTLE_MAX:g} s: give settle "
                             "explicitly")
        return settle
    ok = not isinstance(settle, bool) and isinstance(settle, (int, float)) and math.isfinite(settle) and settle >= 0.0
    require("run_sine", "settle", settle, ok, "a finite number >= 0 [s]")
    return float(settle)


def _simulate_sine(frequency: float, amplitude: float, cycles: int, h: float, spring: str, params: dict,
                   description: str, strut_fmu: Path):
    """The master's rows of ``cycles`` whole cycles of the sine, strut alone; an FMU failure raises."""
    motion = SignalMotion(signals.sine(amplitude, frequency, cycles), description)
    commands = {"spring_cmd": CommandSchedule.constant(PASSIVE[spring]), "damper_cmd": CommandSchedule.constant(0)}
    result = simulate({STRUT: strut_fmu}, motion, cycles / frequency, h, mode=Mode.RIG, commands=commands,
                      parameters=params, description=description)
    if result.interrupted:
        interrupt.check()
    if not result.ok:
        failure = result.failure
        raise RuntimeError(f"{description} ({params.get('gas_model', 'bwr')}): the strut FMU failed at "
                           f"t = {number(failure.time)} s in {failure.call}: {failure.message}")
    steps = round(1.0 / (frequency * h))
    if len(result.frame) != cycles * steps + 1:  # the grid must end on the last cycle's end
        raise RuntimeError(f"{description}: {len(result.frame)} rows, expected {cycles} cycles of {steps} steps + 1")
    return result.frame


def _last_cycle(frame, frequency: float, h: float):
    """The rows of the last whole cycle, its end row left out: the sine's velocity drops to 0 there,
    and the cycle's first row stands for it (the loop integrals close the loop back to it)."""
    steps = round(1.0 / (frequency * h))
    return frame.iloc[-steps - 1:-1].reset_index(drop=True)


def cycle_metrics(run: SineRun) -> dict:
    """The exponent, fit quality, pressure and temperature ranges and losses of a run's last cycle
    (the columns of :func:`exponent_table` after frequency, amplitude, step and settle time)."""
    from scipy.stats import linregress  # noqa: PLC0415 - heavy: loads with the first fit

    c = run.cycle
    x, F_gas = c["x"].to_numpy(), c["F_gas"].to_numpy()
    V1, p1, V2, p2 = (c[name].to_numpy() for name in ("V1", "p1", "V2", "p2"))
    Q1, Q2 = c["Q1"].to_numpy(), c["Q2"].to_numpy()
    fit = linregress(np.log(V1), np.log(p1))  # p V^n = const: ln p = const - n ln V
    F_a = 0.5 * float(np.ptp(F_gas))
    reference = math.pi * F_a * run.amplitude_m  # loss factor = loss / (pi F_a X)
    loss = energy_per_cycle(x, F_gas, cycles=1)
    # Work done on the gas over a closed cycle = heat it rejects: the thermal damping.
    thermal = energy_per_cycle(V1, p1, cycles=1) + energy_per_cycle(V2, p2, cycles=1)
    # Periodic samples over one cycle: the trapezoid rule is the plain sum times the step.
    # The flow loss: the pipes' R (Q1^2 + Q2^2) and the open spring valve's k |Q2|^3.
    flow = (run.R_flow * float(np.sum(Q1 * Q1 + Q2 * Q2)) + run.k_valve * float(np.sum(np.abs(Q2) ** 3))) * run.h_s
    return {"n": -float(fit.slope), "n_r2": float(fit.rvalue) ** 2,
            "p1_min_Pa": float(p1.min()), "p1_max_Pa": float(p1.max()),
            "T1_min_K": float(c["T1"].min()), "T1_max_K": float(c["T1"].max()),
            "F_a_N": F_a, "loss_per_cycle_J": loss, "loss_factor": loss / reference,
            "thermal_loss_J": thermal, "thermal_loss_factor": thermal / reference,
            "flow_loss_J": flow, "other_loss_J": loss - thermal - flow}


def exponent_table(frequencies=FREQUENCIES, amplitudes=AMPLITUDES, spring: str = "off",
                   parameters: dict | None = None, h: float | None = None, progress: bool = False,
                   settle: float | None = None, strut_fmu: Path | None = None):
    """The seed's polytropic exponent (Figure 3-13) per frequency [Hz] and amplitude [m].

    The strut FMU alone (rig mode) on the characterisation rig's charge (:func:`run_parameters`,
    ``parameters`` on top; default gas: real-gas BWR, tau_thermal 6 s), spring valve ``spring``,
    driven by :func:`run_sine` for ``settle`` (default 4 tau_thermal) and evaluated on the next
    whole cycle (:func:`cycle_metrics`). Step ``h``: by default :func:`step_for`. The method, and
    the measurements behind the settle time and the step, are in ``docs/polytropic.md``.

    Columns: ``n`` (the negated slope of ln p1 against ln V1 over the cycle) and ``n_r2`` (its
    fit's R^2); ``loss_per_cycle_J`` (``-closed integral F_gas dx``) and ``loss_factor`` (loss /
    (pi F_a X), ``F_a_N`` half the peak-to-peak of F_gas); ``thermal_loss_J`` (``-closed integral
    (p1 dV1 + p2 dV2)``, the heat the gas rejects) and ``thermal_loss_factor``; ``flow_loss_J``
    (``closed integral (R_flow (Q1^2 + Q2^2) + k_valve abs(Q2)^3) dt``) and ``other_loss_J``, what is left.
    Also ``h_s``, ``settle_s``, ``p1_min_Pa``/``p1_max_Pa``, ``T1_min_K``/``T1_max_K``. One row
    per case; ``attrs``: ``spring``, ``parameters`` (the runs' strut parameters) and ``loops``,
    ``{(frequency_Hz, amplitude_m): (x, F_gas)}`` of each last cycle (for
    :func:`anelastic_comparison`).
    """
    import pandas as pd  # noqa: PLC0415 - heavy: loads with the first table

    cases = [(float(f), float(a)) for f in frequencies for a in amplitudes]
    if not cases:
        raise ValueError(f"exponent_table: frequencies = {frequencies!r} and amplitudes = {amplitudes!r} give no "
                         "case")
    strut_fmu = strut_fmu or default_strut_fmu()
    rows, loops = [], {}
    for f, a in iterate(cases, progress, "polytropic exponent", total=len(cases)):
        run = run_sine(f, a, parameters, spring, h, settle, strut_fmu)
        rows.append({"frequency_Hz": f, "amplitude_m": a, "h_s": run.h_s, "settle_s": run.settle_s,
                     **cycle_metrics(run)})
        loops[(f, a)] = (run.cycle["x"].to_numpy(), run.cycle["F_gas"].to_numpy())
    table = pd.DataFrame(rows)
    table.attrs.update(spring=spring, parameters=run_parameters(parameters), loops=loops)
    return table


def _row(table, frequency: float, amplitude: float):
    match = table[np.isclose(table["frequency_Hz"], frequency) & np.isclose(table["amplitude_m"], amplitude)]
    if len(match) != 1:
        raise ValueError(f"the exponent table has {len(match)} rows for frequency = {number(frequency)} Hz, "
                         f"amplitude = {number(amplitude)} m; it has frequencies {sorted(set(table['frequency_Hz']))} "
                         f"and amplitudes {sorted(set(table['amplitude_m']))}")
    return match.iloc[0]


def anelastic_comparison(table, frequencies=SEED_FREQUENCIES, amplitudes=AMPLITUDES, progress: bool = False,
                         strut_fmu: Path | None = None):
    """The seed's Table 3-1: the real-gas strut against the anelastic strut on the same motion.

    For each case the anelastic strut (``gas_model="anelastic"``: polytropic accumulators with
    ``polytropic_n`` = the case's n from ``table``, the seed's series spring ``k1`` = 3e3 N/m and
    damper ``c`` = 2.5e3 N s/m) runs the sine of that row (same step and settle time, the table's
    parameters and spring setting). The real-gas loop is the table's own (``attrs["loops"]``), or
    is run again if the table has none (read back from CSV, say).

    Columns: frequency_Hz, amplitude_m, n, loss_real_J, loss_anelastic_J (``energy_per_cycle`` on
    x and F_gas), loss_factor_real, loss_factor_anelastic (both on the real gas's F_a X), and
    ``max_dF_fraction``: the largest |F_gas difference| over the cycle as a fraction of the real
    gas's F_gas peak-to-peak. ``attrs["loops"]``: ``{(frequency_Hz, amplitude_m): {"x", "F_gas_real",
    "F_gas_anelastic"}}`` arrays of the last cycle, for :func:`plot_loops`.
    """
    import pandas as pd  # noqa: PLC0415 - heavy: loads with the first table

    parameters = dict(table.attrs.get("parameters") or run_parameters())
    spring = table.attrs.get("spring", "off")
    known = table.attrs.get("loops") or {}
    strut_fmu = strut_fmu or default_strut_fmu()
    cases = [_row(table, f, a) for f in frequencies for a in amplitudes]
    rows, loops = [], {}
    for row in iterate(cases, progress, "anelastic comparison", total=len(cases)):
        f, a, n = float(row["frequency_Hz"]), float(row["amplitude_m"]), float(row["n"])
        same_motion = dict(spring=spring, h=float(row["h_s"]), settle=float(row["settle_s"]), strut_fmu=strut_fmu)
        if (f, a) in known:
            x, F_real = known[(f, a)]
        else:
            real = run_sine(f, a, parameters, **same_motion)
            x, F_real = real.cycle["x"].to_numpy(), real.cycle["F_gas"].to_numpy()
        anelastic = run_sine(f, a, {**parameters, "gas_model": "anelastic", "polytropic_n": n,
                                    "anelastic_k1": SEED_K1, "anelastic_c": SEED_C}, **same_motion)
        F_an = _same_motion_force(anelastic, x)
        rows.append({"frequency_Hz": f, "amplitude_m": a, "n": n, **_loop_difference(x, F_real, F_an, a)})
        loops[(f, a)] = {"x": x, "F_gas_real": F_real, "F_gas_anelastic": F_an}
    comparison = pd.DataFrame(rows)
    comparison.attrs.update(loops=loops, parameters=parameters)
    return comparison


def _same_motion_force(run: SineRun, x) -> np.ndarray:
    """The run's F_gas over its cycle, refused unless the run followed the motion ``x``."""
    if not np.array_equal(x, run.cycle["x"].to_numpy()):
        raise RuntimeError(f"f = {number(run.frequency_Hz)} Hz, amplitude = {number(run.amplitude_m)} m: the "
                           "anelastic run did not repeat the real gas's motion (a table from other FMUs or another "
                           "step?)")
    return run.cycle["F_gas"].to_numpy()


def _loop_difference(x, F_real, F_an, amplitude: float) -> dict:
    """Losses per cycle of the two loops, as energies and on the real gas's pi F_a X, and the largest
    force difference as a fraction of the real gas's peak-to-peak."""
    reference = math.pi * 0.5 * float(np.ptp(F_real)) * amplitude
    loss_real, loss_an = energy_per_cycle(x, F_real, cycles=1), energy_per_cycle(x, F_an, cycles=1)
    return {"loss_real_J": loss_real, "loss_anelastic_J": loss_an, "loss_factor_real": loss_real / reference,
            "loss_factor_anelastic": loss_an / reference,
            "max_dF_fraction": float(np.max(np.abs(F_an - F_real)) / np.ptp(F_real))}


def plot_exponents(table, path: Path | str) -> Path:
    """The seed's Figure 3-13: n against frequency, one line per amplitude, with linear and
    logarithmic frequency axes side by side; the seed's range (about 1.5-1.63) shaded and
    nitrogen's isentropic exponent at the runs' charge dotted (where it is tabulated)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for ax in axes:
        ax.axhspan(1.50, 1.63, color="0.85", label="seed, Figure 3-13: about 1.5-1.63")
        p_static = charge(table)[0]
        if p_static in N2_ISENTROPIC_EXPONENT:
            ax.axhline(N2_ISENTROPIC_EXPONENT[p_static], color="black", ls=":", lw=1.0,
                       label=f"isentropic, {p_static / 1e6:g} MPa, 293 K (CoolProp): "
                             f"{N2_ISENTROPIC_EXPONENT[p_static]}")
        for amplitude, group in table.groupby("amplitude_m"):
            group = group.sort_values("frequency_Hz")
            ax.plot(group["frequency_Hz"], group["n"], marker="o", lw=1.2, label=f"{amplitude * 1e3:g} mm")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_xlabel("excitation frequency [Hz]")
    axes[1].set_xscale("log")
    frequencies = sorted(set(table["frequency_Hz"]))
    axes[1].set_xticks(frequencies, [f"{f:g}" for f in frequencies])
    axes[1].tick_params(axis="x", which="minor", labelbottom=False)
    axes[1].set_xlabel("excitation frequency [Hz], log scale")
    axes[0].set_ylabel("polytropic exponent n [-]")
    axes[0].legend(fontsize=8, loc="best")
    fig.suptitle(f"Polytropic exponent of accumulator 1 (real-gas BWR, {charge_words(table)}, "
                 f"spring {table.attrs.get('spring', 'off')})", fontsize=10)
    return save(fig, path)


def plot_loops(comparison, path: Path | str) -> Path:
    """The seed's Table 3-1: a grid of force-displacement loops (rows amplitudes, columns
    frequencies), x in mm and F_gas in kN, real gas and anelastic overlaid."""
    loops = comparison.attrs.get("loops")
    if not loops:
        raise ValueError("plot_loops: the comparison has no loops in attrs['loops'] (use anelastic_comparison)")
    plt = pyplot()
    frequencies = sorted(set(comparison["frequency_Hz"]))
    amplitudes = sorted(set(comparison["amplitude_m"]))
    fig, axes = plt.subplots(len(amplitudes), len(frequencies), figsize=(3.7 * len(frequencies),
                             3.0 * len(amplitudes) + 0.6), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")  # cells without a case stay empty
    for _, row in comparison.iterrows():
        i, j = amplitudes.index(row["amplitude_m"]), frequencies.index(row["frequency_Hz"])
        loop = loops[(row["frequency_Hz"], row["amplitude_m"])]
        x = np.append(loop["x"], loop["x"][0]) * 1e3  # closed loop, mm
        ax = axes[i, j]
        ax.axis("on")
        ax.plot(x, np.append(loop["F_gas_real"], loop["F_gas_real"][0]) * 1e-3, lw=1.2, label="real gas (BWR)")
        ax.plot(x, np.append(loop["F_gas_anelastic"], loop["F_gas_anelastic"][0]) * 1e-3, lw=1.0, ls="--",
                label=f"anelastic, n = {row['n']:.3f}")
        ax.set_title(f"{row['frequency_Hz']:g} Hz, {row['amplitude_m'] * 1e3:g} mm", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6, loc="upper right")
        if i == len(amplitudes) - 1:
            ax.set_xlabel("strut extension x [mm]", fontsize=8)
        if j == 0:
            ax.set_ylabel("gas force F_gas [kN]", fontsize=8)
    fig.suptitle(f"Real gas against anelastic model (seed Table 3-1), {charge_words(comparison)}", fontsize=10)
    return save(fig, path)


@dataclass(frozen=True)
class ThermalDamping:
    """A loss factor against the thresholds fixed in advance (None where the table has no case):
    ``visible``, at least :data:`VISIBLE_LOSS_FACTOR` at 0.25 Hz; ``negligible``, at most
    :data:`NEGLIGIBLE_LOSS_FACTOR` at 1 Hz and above; with the loss factor's range in each."""

    visible: bool | None
    negligible: bool | None
    low_range: tuple[float, float] | None  # (min, max) at 0.25 Hz
    high_range: tuple[float, float] | None  # (min, max) at 1 Hz and above


def thermal_damping(table, column: str = "thermal_loss_factor") -> ThermalDamping:
    """:class:`ThermalDamping` of the loss factor ``column`` of an :func:`exponent_table`:
    "thermal_loss_factor" (the gas alone) or "loss_factor" (the whole x-F_gas loop)."""
    low = table[np.isclose(table["frequency_Hz"], 0.25)][column]
    high = table[table["frequency_Hz"] >= 1.0 - 1e-12][column]
    low_range = None if low.empty else (float(low.min()), float(low.max()))
    high_range = None if high.empty else (float(high.min()), float(high.max()))
    return ThermalDamping(None if low_range is None else low_range[0] >= VISIBLE_LOSS_FACTOR,
                          None if high_range is None else high_range[1] <= NEGLIGIBLE_LOSS_FACTOR,
                          low_range, high_range)


def exponents_in_band(table) -> bool:
    """Every n of the table within :data:`SEED_N_BAND`."""
    lo, hi = SEED_N_BAND
    return bool(((table["n"] >= lo) & (table["n"] <= hi)).all())


def isentropic_exponent(table) -> float | None:
    """Nitrogen's real-gas isentropic exponent at the table's static charge, where tabulated."""
    return N2_ISENTROPIC_EXPONENT.get(charge(table)[0])


def study(out_dir: Path | str, frequencies=FREQUENCIES, amplitudes=AMPLITUDES, parameters: dict | None = None,
          progress: bool = False, settle: float | None = None, strut_fmu: Path | None = None):
    """Run :func:`exponent_table` and :func:`anelastic_comparison` (at the seed's 0.25, 1 and 4 Hz,
    those of ``frequencies``) and write ``polytropic_exponents.csv``, ``polytropic_anelastic.csv``,
    ``polytropic_exponents.png`` and ``polytropic_loops.png`` to ``out_dir``; returns the table,
    the comparison and the files written. ``parameters`` as for :func:`exponent_table`."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    strut_fmu = strut_fmu or default_strut_fmu()
    table = exponent_table(frequencies, amplitudes, parameters=parameters, progress=progress, settle=settle,
                           strut_fmu=strut_fmu)
    seed_frequencies = [f for f in SEED_FREQUENCIES if np.isclose(table["frequency_Hz"], f).any()]
    comparison = anelastic_comparison(table, seed_frequencies, amplitudes, progress=progress, strut_fmu=strut_fmu)
    files = [out / "polytropic_exponents.csv", out / "polytropic_anelastic.csv"]
    table.to_csv(files[0], index=False)
    comparison.to_csv(files[1], index=False)
    files.append(plot_exponents(table, out / "polytropic_exponents.png"))
    if len(comparison):
        files.append(plot_loops(comparison, out / "polytropic_loops.png"))
    return table, comparison, files
