"""The seed's polytropic exponent (section 3.4, Figure 3-13) and its real-gas against anelastic
force-displacement loops (Table 3-1), derived on the strut FMU.

The seed ran its real-gas model of the characterisation rig through sines of 0.25-4 Hz and
10-30 mm, fitted a polytropic exponent n to each, and set the anelastic model (polytropic spring
with a series spring ``k1`` = 3e3 N/m and damper ``c`` = 2.5e3 N s/m in parallel) beside it. Here:

- :func:`exponent_table`: n, fit quality, loss per cycle and loss factor per (frequency, amplitude);
- :func:`anelastic_comparison`: the real-gas and anelastic struts on the same motion;
- :func:`plot_exponents` (Figure 3-13), :func:`plot_loops` (Table 3-1);
- :func:`study`: both, written as tables and figures; :func:`write_polytropic_report`: the same
  with a Markdown section;
  ``python -m cosim.seed.polytropic [--out DIR]`` runs it.

The method is in :func:`exponent_table`'s docstring and ``docs/polytropic.md``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time as wallclock
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from strut_physics.parameters import StrutParameters

from cosim.inputs import signals
from cosim.harness.controllers import PASSIVE
from cosim.harness.master import CommandSchedule, SignalMotion, simulate
from cosim.analysis.metrics import energy_per_cycle
from cosim.inputs.protocols import _characterisation_parameters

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


def _charge_words(table) -> str:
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


def _positive(name: str, value: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} = {value!r} {unit} must be a finite number > 0")
    return float(value)


def step_for(frequency: float, h: float | None = None) -> float:
    """The communication step [s] for a sine of ``frequency`` [Hz].

    Default: ``period / max(500, ceil(period / 1 ms))``, i.e. 1 ms up to 2 Hz and 500 steps per
    cycle above, always a whole number of steps per cycle, so the evaluated cycle lies on the grid.
    A given ``h`` must divide the period itself.
    """
    period = 1.0 / _positive("frequency", frequency, "Hz")
    if h is None:
        return period / max(STEPS_PER_CYCLE_MIN, math.ceil(period / H_MAX - 1e-9))
    _positive("h", h, "s")
    steps = round(period / h)
    if steps < 1 or abs(steps * h - period) > 1e-9 * period:
        raise ValueError(f"h = {h!r} s must divide the period 1/f = {period!r} s of f = {frequency!r} Hz "
                         "into a whole number of steps")
    return float(h)


def run_parameters(parameters: dict | None = None) -> dict:
    """Strut parameters of the runs: the characterisation rig's (``hidropsim.m``: 6.33 MPa,
    0.33 l + 0.70 l, no damper) where they differ from the defaults, ``parameters`` on top."""
    return {**_characterisation_parameters(), **dict(parameters or {})}


def _default_strut_fmu() -> Path:
    from cosim.fmu.hosting import STRUT, ensure_built  # noqa: PLC0415 - builds the FMUs on first use

    return ensure_built()[STRUT]


def run_sine(frequency: float, amplitude: float, parameters: dict | None = None, spring: str = "off",
             h: float | None = None, settle: float | None = None, strut_fmu: Path | None = None) -> SineRun:
    """Drive the strut FMU alone (rig mode) by ``x = -amplitude sin(2 pi frequency t)``, compression
    first, for the settle time (rounded up to whole cycles) plus one cycle; keep the last cycle.

    ``parameters`` go on top of the characterisation rig's (:func:`run_parameters`); ``spring``
    "off" (valve open) or "on"; the damper is not fitted on that rig, its valve stays at 0.
    ``settle`` [s] defaults to 4 ``tau_thermal``; ``h`` to :func:`step_for`. An FMU failure raises
    ``RuntimeError`` with the case and the FMU's message.
    """
    frequency = _positive("frequency", frequency, "Hz")
    amplitude = _positive("amplitude", amplitude, "m")
    if spring not in PASSIVE:  # "off": valve open, both accumulators; "on": stiff
        raise ValueError(f"spring = {spring!r} must be one of {list(PASSIVE)}")
    params = run_parameters(parameters)
    typed = StrutParameters.from_mapping(params)
    if settle is None:
        settle = SETTLE_TIME_CONSTANTS * typed.tau_thermal
        if settle > SETTLE_MAX:
            raise ValueError(f"settle = {SETTLE_TIME_CONSTANTS:g} tau_thermal = {settle!r} s (tau_thermal = "
                             f"{typed.tau_thermal!r} s) is longer than {SETTLE_MAX:g} s: give settle explicitly")
    elif isinstance(settle, bool) or not isinstance(settle, (int, float)) or not (math.isfinite(settle)
                                                                                   and settle >= 0.0):
        raise ValueError(f"settle = {settle!r} s must be a finite number >= 0")
    h = step_for(frequency, h)
    steps = round(1.0 / (frequency * h))
    settle_cycles = math.ceil(settle * frequency - 1e-9)
    cycles = settle_cycles + 1
    description = f"{amplitude * 1e3:g} mm sine at {frequency:g} Hz, compression first"
    motion = SignalMotion(signals.sine(amplitude, frequency, cycles), description)
    commands = {"spring_cmd": CommandSchedule.constant(PASSIVE[spring]), "damper_cmd": CommandSchedule.constant(0)}
    result = simulate(strut_fmu or _default_strut_fmu(), motion, cycles / frequency, h, commands=commands,
                      strut_parameters=params, description=description)
    if not result.ok:
        failure = result.failure
        raise RuntimeError(f"{description} ({params.get('gas_model', 'bwr')}): the strut FMU failed at "
                           f"t = {failure['time']} s in {failure['call']}: {failure['message']}")
    frame = result.frame
    if len(frame) != cycles * steps + 1:  # the grid must end on the last cycle's end
        raise RuntimeError(f"{description}: {len(frame)} rows, expected {cycles} cycles of {steps} steps + 1")
    # The last row (t_end) is left out: the sine's velocity drops to 0 there, and the cycle's
    # first row stands for it (the loop integrals close the loop back to it).
    cycle = frame.iloc[-steps - 1:-1].reset_index(drop=True)
    return SineRun(frequency, amplitude, h, settle_cycles / frequency, typed.R_flow, cycle)


def cycle_metrics(run: SineRun) -> dict:
    """The exponent, fit quality, pressure and temperature ranges and losses of a run's last cycle
    (the columns of :func:`exponent_table` after frequency, amplitude, step and settle time)."""
    from scipy.stats import linregress  # noqa: PLC0415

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
    flow = run.R_flow * float(np.sum(Q1 * Q1 + Q2 * Q2)) * run.h_s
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

    Method (as the seed derived n from its real-gas "characterisation" model):

    - The strut FMU alone (rig mode), on the characterisation rig's charge (6.33 MPa, 0.33 l +
      0.70 l, no damper; ``parameters`` on top, default gas model: real-gas BWR, tau_thermal 6 s),
      spring valve ``spring`` ("off": open, both accumulators in the circuit), driven by
      ``x = -A sin(2 pi f t)``, compression first.
    - Settling: the run starts at ambient temperature and leaves an offset in the mean gas
      temperature that decays as ``exp(-t / tau_thermal)``. Each run settles for ``settle``
      (default 4 tau_thermal = 24 s), rounded up to whole cycles, and is evaluated on the one whole
      cycle after that. Measured (0.25 Hz, 30 mm): n = 1.5062 after 8 s, 1.5093 after 20 s,
      1.5098 after 32 s; the exponential decay leaves about 3e-4 in n after 4 tau.
    - Step ``h``: by default :func:`step_for`, 1 ms up to 2 Hz and 500 steps per cycle above.
      Measured (4 Hz, 30 mm): from 250 to 2000 steps per cycle n changes by 4e-6 and the loss per
      cycle by 0.05 %.
    - ``n``: accumulator 1 holds a fixed gas mass, so its (V1, p1) cycle is the gas's own process;
      n is the least-squares slope of ln p1 against ln V1 over the cycle, negated; ``n_r2`` is that
      fit's coefficient of determination (1 on a polytrope, lower as the hysteresis loop opens).
    - ``loss_per_cycle_J``: ``-closed integral F_gas dx`` over the cycle
      (:func:`cosim.analysis.metrics.energy_per_cycle`); ``loss_factor`` = loss / (pi F_a X), F_a = half the
      peak-to-peak of F_gas (``F_a_N``), X the amplitude: the standard loss factor.
    - The loss split: ``F_gas = A p_junction`` carries the pipes' flow loss as well as the gas, so
      ``thermal_loss_J`` = ``-closed integral (p1 dV1 + p2 dV2)`` (the heat the gas rejects per
      cycle: the thermal damping, ``thermal_loss_factor`` on the same F_a X), ``flow_loss_J`` =
      ``R_flow closed integral (Q1^2 + Q2^2) dt``, and ``other_loss_J`` what is left: the energy
      balance's error for the thermal gas models, the series damper for the anelastic one.

    Also ``h_s``, ``settle_s``, ``p1_min_Pa``/``p1_max_Pa``, ``T1_min_K``/``T1_max_K``. One row
    per case; ``attrs``: ``spring``, ``parameters`` (the runs' strut parameters) and ``loops``,
    ``{(frequency_Hz, amplitude_m): (x, F_gas)}`` of each last cycle (for
    :func:`anelastic_comparison`).
    """
    import pandas as pd  # noqa: PLC0415

    cases = [(float(f), float(a)) for f in frequencies for a in amplitudes]
    if not cases:
        raise ValueError(f"frequencies = {frequencies!r} and amplitudes = {amplitudes!r} give no case")
    strut_fmu = strut_fmu or _default_strut_fmu()
    rows, loops = [], {}
    for f, a in _progress(cases, progress, "polytropic exponent"):
        run = run_sine(f, a, parameters, spring, h, settle, strut_fmu)
        rows.append({"frequency_Hz": f, "amplitude_m": a, "h_s": run.h_s, "settle_s": run.settle_s,
                     **cycle_metrics(run)})
        loops[(f, a)] = (run.cycle["x"].to_numpy(), run.cycle["F_gas"].to_numpy())
    table = pd.DataFrame(rows)
    table.attrs.update(spring=spring, parameters=run_parameters(parameters), loops=loops)
    return table


def _progress(cases: list, enabled: bool, label: str):
    if not enabled:
        return cases
    from tqdm import tqdm  # noqa: PLC0415

    return tqdm(cases, desc=label, unit="case", leave=False)


def _row(table, frequency: float, amplitude: float):
    match = table[np.isclose(table["frequency_Hz"], frequency) & np.isclose(table["amplitude_m"], amplitude)]
    if len(match) != 1:
        raise ValueError(f"the exponent table has {len(match)} rows for frequency = {frequency!r} Hz, "
                         f"amplitude = {amplitude!r} m; it has frequencies {sorted(set(table['frequency_Hz']))} "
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
    import pandas as pd  # noqa: PLC0415

    parameters = dict(table.attrs.get("parameters") or run_parameters())
    spring = table.attrs.get("spring", "off")
    known = table.attrs.get("loops") or {}
    strut_fmu = strut_fmu or _default_strut_fmu()
    cases = [_row(table, f, a) for f in frequencies for a in amplitudes]
    rows, loops = [], {}
    for row in _progress(cases, progress, "anelastic comparison"):
        f, a, n = float(row["frequency_Hz"]), float(row["amplitude_m"]), float(row["n"])
        same_motion = dict(spring=spring, h=float(row["h_s"]), settle=float(row["settle_s"]), strut_fmu=strut_fmu)
        if (f, a) in known:
            x, F_real = known[(f, a)]
        else:
            real = run_sine(f, a, parameters, **same_motion)
            x, F_real = real.cycle["x"].to_numpy(), real.cycle["F_gas"].to_numpy()
        anelastic = run_sine(f, a, {**parameters, "gas_model": "anelastic", "polytropic_n": n,
                                    "anelastic_k1": SEED_K1, "anelastic_c": SEED_C}, **same_motion)
        x_an, F_an = anelastic.cycle["x"].to_numpy(), anelastic.cycle["F_gas"].to_numpy()
        if not np.array_equal(x, x_an):
            raise RuntimeError(f"f = {f} Hz, amplitude = {a} m: the anelastic run did not repeat the real gas's "
                               "motion (a table from other FMUs or another step?)")
        reference = math.pi * 0.5 * float(np.ptp(F_real)) * a
        loss_real, loss_an = energy_per_cycle(x, F_real, cycles=1), energy_per_cycle(x, F_an, cycles=1)
        rows.append({"frequency_Hz": f, "amplitude_m": a, "n": n, "loss_real_J": loss_real,
                     "loss_anelastic_J": loss_an, "loss_factor_real": loss_real / reference,
                     "loss_factor_anelastic": loss_an / reference,
                     "max_dF_fraction": float(np.max(np.abs(F_an - F_real)) / np.ptp(F_real))})
        loops[(f, a)] = {"x": x, "F_gas_real": F_real, "F_gas_anelastic": F_an}
    comparison = pd.DataFrame(rows)
    comparison.attrs.update(loops=loops, parameters=parameters)
    return comparison


def plot_exponents(table, path: Path | str) -> Path:
    """The seed's Figure 3-13: n against frequency, one line per amplitude, with linear and
    logarithmic frequency axes side by side; the seed's range (about 1.5-1.63) shaded and
    nitrogen's isentropic exponent at the runs' charge dotted (where it is tabulated)."""
    from cosim.analysis.plots import _pyplot, _save  # noqa: PLC0415

    plt = _pyplot()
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
    fig.suptitle(f"Polytropic exponent of accumulator 1 (real-gas BWR, {_charge_words(table)}, "
                 f"spring {table.attrs.get('spring', 'off')})", fontsize=10)
    return _save(fig, path)


def plot_loops(comparison, path: Path | str) -> Path:
    """The seed's Table 3-1: a grid of force-displacement loops (rows amplitudes, columns
    frequencies), x in mm and F_gas in kN, real gas and anelastic overlaid."""
    from cosim.analysis.plots import _pyplot, _save  # noqa: PLC0415

    loops = comparison.attrs.get("loops")
    if not loops:
        raise ValueError("plot_loops: the comparison has no loops in attrs['loops'] (use anelastic_comparison)")
    plt = _pyplot()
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
    fig.suptitle(f"Real gas against anelastic model (seed Table 3-1), {_charge_words(comparison)}", fontsize=10)
    return _save(fig, path)


def _grid_markdown(table, cell) -> list[str]:
    """Rows frequencies, columns amplitudes, ``cell(row)`` in each."""
    amplitudes = sorted(set(table["amplitude_m"]))
    lines = ["| f [Hz] | " + " | ".join(f"{a * 1e3:g} mm" for a in amplitudes) + " |",
             "|---|" + "---|" * len(amplitudes)]
    for f in sorted(set(table["frequency_Hz"])):
        cells = [cell(_row(table, f, a)) for a in amplitudes]
        lines.append(f"| {f:g} | " + " | ".join(cells) + " |")
    return lines


def _verdict(table, column: str) -> tuple[str, str]:
    """Whether the loss factor ``column`` is "visible" at 0.25 Hz and "negligible" at 1 Hz and above."""
    low = table[np.isclose(table["frequency_Hz"], 0.25)][column]
    high = table[table["frequency_Hz"] >= 1.0 - 1e-12][column]
    visible = ("not evaluated (no 0.25 Hz case)" if low.empty else
               f"{'yes' if low.min() >= VISIBLE_LOSS_FACTOR else 'no'} ({100 * low.min():.2f}-{100 * low.max():.2f} %)")
    negligible = ("not evaluated (no case at 1 Hz or above)" if high.empty else
                  f"{'yes' if high.max() <= NEGLIGIBLE_LOSS_FACTOR else 'no'} "
                  f"({100 * high.min():.2f}-{100 * high.max():.2f} %)")
    return visible, negligible


def polytropic_markdown(table, comparison) -> str:
    """The Markdown section of :func:`write_polytropic_report`."""
    lo, hi = SEED_N_BAND
    inside = bool(((table["n"] >= lo) & (table["n"] <= hi)).all())
    lines = [
        "## Polytropic exponent and thermal damping (seed section 3.4, Figure 3-13, Table 3-1)", "",
        f"The strut FMU alone on {_charge_words(table)}, no damper, "
        f"spring {table.attrs.get('spring', 'off')}, real-gas BWR, tau_thermal 6 s, driven by "
        "x = -A sin(2 pi f t); each run settles for 4 tau_thermal (whole cycles) and is evaluated on the "
        "next whole cycle. n is the least-squares slope of ln p1 against ln V1 over that cycle, negated "
        "(accumulator 1 is a closed gas mass). Method: `docs/polytropic.md`.", "",
        "Polytropic exponent n (fit R^2 at least "
        f"{table['n_r2'].min():.5f}):", "",
        *_grid_markdown(table, lambda r: f"{r['n']:.3f}"), "",
        f"Every n within {lo:.2f}-{hi:.2f}: **{'yes' if inside else 'no'}** (measured {table['n'].min():.3f}-"
        f"{table['n'].max():.3f}). The seed's Figure 3-13 shows about 1.5-1.63."
        + (f" Nitrogen's real-gas isentropic exponent at the static charge, {charge(table)[0] / 1e6:g} MPa and "
           f"293 K, is {N2_ISENTROPIC_EXPONENT[charge(table)[0]]} (CoolProp 8.0.0): the adiabatic end that n "
           "approaches." if charge(table)[0] in N2_ISENTROPIC_EXPONENT else ""), "",
        "Loss factor loss / (pi F_a X) of the x-F_gas loop, and in brackets its thermal part "
        "(the heat the gas rejects per cycle, -closed integral p dV; the rest is the pipes' flow loss R_flow):", "",
        *_grid_markdown(table, lambda r: f"{100 * r['loss_factor']:.2f} % "
                                         f"({100 * r['thermal_loss_factor']:.2f} %)"), "",
    ]
    visible, negligible = _verdict(table, "loss_factor")
    visible_thermal, negligible_thermal = _verdict(table, "thermal_loss_factor")
    lines += [
        f"Thermal damping verdict (fixed in advance: \"visible\" loss factor >= {100 * VISIBLE_LOSS_FACTOR:g} % "
        f"at 0.25 Hz, \"negligible\" <= {100 * NEGLIGIBLE_LOSS_FACTOR:g} % at 1 Hz and above):", "",
        "| loss factor of | visible at 0.25 Hz | negligible at >= 1 Hz |", "|---|---|---|",
        f"| the x-F_gas loop (thermal + flow loss) | {visible} | {negligible} |",
        f"| the gas alone (thermal damping) | {visible_thermal} | {negligible_thermal} |", "",
        "F_gas = A p_junction includes the pressure drop of the pipes' linear flow loss "
        "(R_flow, the seed's \"damping\" gain), whose share of the loop grows with frequency, while the "
        "thermal part falls as 1/(omega tau).", "",
    ]
    if comparison is not None and len(comparison):
        lines += [
            f"Real gas against the anelastic model (n from the table, k1 = {SEED_K1:g} N/m, c = {SEED_C:g} N s/m), "
            "on the same motion:", "",
            "| f [Hz] | X [mm] | n | loss, real gas [J] | loss, anelastic [J] | max abs F_gas difference / "
            "F_gas peak-to-peak |", "|---|---|---|---|---|---|",
        ]
        for _, r in comparison.sort_values(["frequency_Hz", "amplitude_m"]).iterrows():
            lines.append(f"| {r['frequency_Hz']:g} | {r['amplitude_m'] * 1e3:g} | {r['n']:.3f} | "
                         f"{r['loss_real_J']:.3f} | {r['loss_anelastic_J']:.3f} | {100 * r['max_dF_fraction']:.2f} % |")
        lines.append("")
    lines += ["Figures: `polytropic_exponents.png` (Figure 3-13), `polytropic_loops.png` (Table 3-1); "
              "data: `polytropic_exponents.csv`, `polytropic_anelastic.csv`.", ""]
    return "\n".join(lines)


def study(out_dir: Path | str, frequencies=FREQUENCIES, amplitudes=AMPLITUDES, parameters: dict | None = None,
          progress: bool = False, settle: float | None = None, strut_fmu: Path | None = None):
    """Run :func:`exponent_table` and :func:`anelastic_comparison` (at the seed's 0.25, 1 and 4 Hz,
    those of ``frequencies``) and write ``polytropic_exponents.csv``, ``polytropic_anelastic.csv``,
    ``polytropic_exponents.png`` and ``polytropic_loops.png`` to ``out_dir``; returns the table,
    the comparison and the files written. ``parameters`` as for :func:`exponent_table`."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    strut_fmu = strut_fmu or _default_strut_fmu()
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


def write_polytropic_report(out_dir: Path | str, progress: bool = False, frequencies=FREQUENCIES,
                            amplitudes=AMPLITUDES, settle: float | None = None,
                            strut_fmu: Path | None = None) -> tuple[str, list[Path]]:
    """:func:`study` on the characterisation rig's charge; returns its Markdown section and files."""
    table, comparison, files = study(out_dir, frequencies, amplitudes, progress=progress, settle=settle,
                                     strut_fmu=strut_fmu)
    return polytropic_markdown(table, comparison), files


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cosim.seed.polytropic",
                                     description="The seed's polytropic exponent (Figure 3-13) and real-gas "
                                                 "against anelastic loops (Table 3-1) on the strut FMU.")
    parser.add_argument("--out", default="out", help="folder for the CSV, figures and polytropic_report.md")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    started = wallclock.perf_counter()
    markdown, files = write_polytropic_report(args.out, progress=not args.quiet and sys.stderr.isatty())
    report = Path(args.out) / "polytropic_report.md"
    report.write_text(markdown)
    print(markdown)
    print(f"wrote {', '.join(str(p) for p in [*files, report])} in {wallclock.perf_counter() - started:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
