"""Figures (matplotlib, PNG) of the kinds the seed shows in Figures 4-12 to 4-16 and 5-9 to 5-12:
time-history overlays, force-displacement loops, transmissibility with coherence, and summary
bars across configurations. SI in the data; engineering units (mm, kN, bar) only on the axes.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from cosim.common.files import atomic_path

# Column -> (axis label, factor from SI).
DISPLAY = {
    "z_road": ("actuator displacement [mm]", 1e3), "z_body": ("body displacement [mm]", 1e3),
    "x": ("strut extension [mm]", 1e3), "v": ("strut rate [m/s]", 1.0), "v_body": ("body velocity [m/s]", 1.0),
    "a_body": ("body acceleration [m/s²]", 1.0), "F": ("strut force [kN]", 1e-3),
    "F_gas": ("gas force [kN]", 1e-3), "F_damper": ("damper force [kN]", 1e-3),
    "p1": ("pressure, accumulator 1 [bar]", 1e-5), "p2": ("pressure, accumulator 2 [bar]", 1e-5),
    "T1": ("gas temperature 1 [K]", 1.0), "T2": ("gas temperature 2 [K]", 1.0),
    "spring_state": ("spring valve (1 = stiff)", 1.0), "damper_state": ("damper valve (1 = hard)", 1.0),
    "spring_cmd": ("spring command", 1.0), "damper_cmd": ("damper command", 1.0),
}


def pyplot():
    """matplotlib's pyplot on the file-only Agg backend (matplotlib loads on the first figure)."""
    import matplotlib  # noqa: PLC0415 - heavy: only when a figure is drawn

    matplotlib.use("Agg")  # files only: no screen on CI machines
    import matplotlib.pyplot as plt  # noqa: PLC0415 - after the backend is chosen

    return plt


def _label(column: str) -> tuple[str, float]:
    return DISPLAY.get(column, (column, 1.0))


def _title(text: str, inches: float) -> str:
    """A title wrapped to the figure's width (about 13 characters an inch at 10 pt), not cut off."""
    return textwrap.fill(text, max(30, int(13 * inches)))


def time_history(frames: dict, path: Path | str, columns=("z_road", "x", "a_body", "F"), measured=None,
                 title: str = "", window: tuple[float, float] | None = None,
                 references: dict | None = None) -> Path:
    """One panel per column, one line per run (``frames``: label -> DataFrame with ``time``).

    ``measured`` (a DataFrame) is drawn in black underneath, as in the seed's correlation plots.
    ``window`` crops the time axis; ``references`` (column -> [(value in SI, label)]) draws dashed
    horizontal lines, such as a target. A column that is all zero in every run (a valve never
    switched) gets no panel.
    """
    plt = pyplot()
    columns = [c for c in columns if any(c in f for f in frames.values()) or (measured is not None and c in measured)]
    columns = [c for c in columns if c in ("z_road", "x", "a_body", "F") or measured is not None
               or any(c in f and np.any(np.asarray(f[c]) != 0) for f in frames.values())]
    if not columns:
        raise ValueError(f"time_history: none of the columns {columns} is in the results")
    fig, axes = plt.subplots(len(columns), 1, sharex=True, figsize=(9, 1.9 * len(columns) + 0.8), squeeze=False)
    for ax, column in zip(axes[:, 0], columns):
        label, factor = _label(column)
        if measured is not None and column in measured:
            ax.plot(measured["time"], measured[column] * factor, color="black", lw=1.4, label="measured")
        for name, frame in frames.items():
            if column in frame:
                ax.plot(frame["time"], frame[column] * factor, lw=0.9, label=name)
        for value, text in (references or {}).get(column, []):
            ax.axhline(value * factor, color="black", ls="--", lw=0.9, label=text)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        if references and column in references:
            ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("time [s]")
    if window is not None:
        axes[-1, 0].set_xlim(*window)
    axes[0, 0].legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(_title(title, 9), fontsize=10)
    return save(fig, path)


def force_displacement(frames: dict, path: Path | str, x: str = "x", force: str = "F", measured=None,
                       title: str = "") -> Path:
    """Force against displacement: the loop whose area is the energy dissipated per cycle."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 5))
    xl, xf = _label(x)
    fl, ff = _label(force)
    if measured is not None:
        ax.plot(measured[x] * xf, measured[force] * ff, color="black", lw=1.4, label="measured")
    for name, frame in frames.items():
        ax.plot(frame[x] * xf, frame[force] * ff, lw=0.9, label=name)
    ax.set_xlabel(xl)
    ax.set_ylabel(fl)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    if title:
        ax.set_title(_title(title, 6.5), fontsize=10)
    return save(fig, path)


def transmissibility(results: dict, path: Path | str, f_range: tuple[float, float] = (0.3, 15.0),
                     title: str = "", min_coherence: float = 0.5, band: tuple[float, float] | None = None,
                     scale_from: float = 0.5) -> Path:
    """|H1| (log) above, coherence below, on a log frequency axis; ``results``: label -> object
    with ``frequency_Hz``, ``magnitude`` and ``coherence`` arrays
    (:func:`cosim.analysis.metrics.transmissibility`).

    |H1| is drawn only where the coherence reaches ``min_coherence``: elsewhere the estimate
    says more about the input's lack of power (a sweep's first seconds) than about the system.
    The |H1| axis is scaled to the lines above ``scale_from`` Hz, so a slow drift below it does not
    squash the rest; ``band`` (Hz) is shaded, such as the seed's resonance band.
    """
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6), gridspec_kw={"height_ratios": [3, 1]})
    scaled = []
    for name, result in results.items():
        keep = (result.frequency_Hz >= f_range[0]) & (result.frequency_Hz <= f_range[1])
        shown = np.where(result.coherence >= min_coherence, result.magnitude, np.nan)
        top.loglog(result.frequency_Hz[keep], shown[keep], lw=1.0, label=name)
        bottom.semilogx(result.frequency_Hz[keep], result.coherence[keep], lw=0.8)
        upper = shown[keep & (result.frequency_Hz >= scale_from)]
        scaled.extend(upper[np.isfinite(upper) & (upper > 0)].tolist())
    if scaled:
        top.set_ylim(0.5 * min(scaled), 2.0 * max(scaled))
    if band is not None:
        for ax in (top, bottom):
            ax.axvspan(*band, color="grey", alpha=0.15, lw=0)
        top.text(np.sqrt(band[0] * band[1]), 0.97, f"{band[0]:g}-{band[1]:g} Hz", transform=top.get_xaxis_transform(),
                 ha="center", va="top", fontsize=7)
    top.set_xlim(*f_range)
    top.set_ylabel(f"transmissibility |H1| [-]\n(where coherence ≥ {min_coherence:g})")
    top.grid(True, which="both", alpha=0.3)
    top.legend(fontsize=7)
    bottom.set_ylabel("coherence [-]")
    bottom.set_ylim(0.0, 1.05)
    bottom.set_xlabel("frequency [Hz]")
    bottom.grid(True, which="both", alpha=0.3)
    if title:
        fig.suptitle(_title(title, 8), fontsize=10)
    return save(fig, path)


def summary_bars(values: dict[str, float], path: Path | str, ylabel: str, reference: dict[str, float] | None = None,
                 title: str = "") -> Path:
    """One bar per configuration; ``reference`` (e.g. the seed's numbers) as hatched bars beside."""
    plt = pyplot()
    labels = list(values)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(labels) + 2), 4.5))
    positions = range(len(labels))
    width = 0.4 if reference else 0.7
    ax.bar([p - (width / 2 if reference else 0) for p in positions], [values[k] for k in labels], width,
           label="simulated")
    if reference:
        ref = [reference.get(k, float("nan")) for k in labels]
        ax.bar([p + width / 2 for p in positions], ref, width, hatch="//", fill=False, label="seed")
        ax.legend(fontsize=8)
    ax.set_xticks(list(positions))
    ax.set_xticklabels(labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(ylabel)
    ax.grid(True, axis="y", alpha=0.3)
    if title:
        ax.set_title(_title(title, max(6.0, 0.9 * len(labels) + 2)), fontsize=10)
    return save(fig, path)


def save(fig, path: Path | str) -> Path:
    """Write a figure as PNG (under a temporary name, then renamed) and close it."""
    path = Path(path)
    fig.tight_layout()
    with atomic_path(path) as partial:
        fig.savefig(partial, dpi=110, format="png")
    pyplot().close(fig)
    return path


def metric_against(frame, quantity: str, metric: str, path: Path | str, group: str = "configuration",
                   title: str = "") -> Path:
    """A study's metric against one varied quantity: every case as a dot, and per group (a
    configuration) the mean over the cases at each value with the band of their spread
    (minimum to maximum: the road's realisations and whatever else varied). Continuous draws (a
    Latin hypercube, Monte Carlo) are binned into ten bins of the quantity first."""
    plt = pyplot()
    ylabel, yk = _label(metric)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, part in frame.groupby(group, sort=False):
        x = part[quantity].to_numpy(dtype=float)
        y = part[metric].to_numpy(dtype=float) * yk
        ok = np.isfinite(x) & np.isfinite(y)
        x, y = x[ok], y[ok]
        if not len(x):
            continue
        dots = ax.plot(x, y, ".", alpha=0.35)
        values = np.unique(x)
        if len(values) > 12:  # draws, not a grid: bin them
            edges = np.linspace(x.min(), x.max(), 11)
            where = np.clip(np.digitize(x, edges) - 1, 0, 9)
            centres = [float(np.mean(x[where == b])) for b in range(10) if np.any(where == b)]
            groups = [y[where == b] for b in range(10) if np.any(where == b)]
        else:
            centres = list(values)
            groups = [y[x == v] for v in values]
        means = [float(np.mean(g)) for g in groups]
        ax.plot(centres, means, "-", color=dots[0].get_color(), label=str(label))
        ax.fill_between(centres, [float(np.min(g)) for g in groups], [float(np.max(g)) for g in groups],
                        color=dots[0].get_color(), alpha=0.15)
    ax.set_xlabel(quantity)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or f"{metric} against {quantity} (mean, min-max band)", fontsize=10)
    return save(fig, path)


def sensitivity_bars(rows, path: Path | str, title: str = "") -> Path:
    """Standardised regression coefficients per metric and quantity (``rows``: Sensitivity records),
    one panel per metric, quantities ranked by |SRC|, the fit's R² in the panel's title."""
    plt = pyplot()
    metrics = list(dict.fromkeys(r.metric for r in rows))
    fig, axes = plt.subplots(len(metrics), 1, figsize=(7, 1.2 + 1.6 * max(1, len(metrics))), squeeze=False)
    for ax, metric in zip(axes[:, 0], metrics):
        mine = [r for r in rows if r.metric == metric]
        ax.barh([r.quantity for r in mine][::-1], [r.src for r in mine][::-1], color="tab:blue")
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlim(-1.05, 1.05)
        ax.set_title(f"{metric} (R² = {mine[0].r_squared:.2f}, {mine[0].cases} cases)", fontsize=9)
        ax.grid(True, axis="x", alpha=0.3)
    axes[-1, 0].set_xlabel("standardised regression coefficient")
    if title:
        fig.suptitle(title, fontsize=10)
    return save(fig, path)


def tradeoff(points: dict[str, tuple[float, float]], path: Path | str, xlabel: str, ylabel: str,
             title: str = "", groups: dict[str, str] | None = None) -> Path:
    """One labelled point per setting (``points``: label -> (x, y)), lower-left best on both axes;
    ``groups`` (label -> group name) gives points of one group one marker and a legend entry."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 5.0))
    markers = dict(zip(dict.fromkeys((groups or {}).values()), "osD^v<>"))
    shown = set()
    for label, (x, y) in points.items():
        group = (groups or {}).get(label, "")
        ax.plot([x], [y], markers.get(group, "o"), ms=8, label=group if group and group not in shown else None)
        shown.add(group)
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if shown - {""}:
        ax.legend(fontsize=8)
    if title:
        ax.set_title(_title(title, 6.5), fontsize=10)
    return save(fig, path)
