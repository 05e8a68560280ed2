"""The figures are written as PNG files a reader can open, and refuse data they cannot show."""

import numpy as np
import pandas as pd
import pytest

from cosim.analysis import metrics, plots

PNG = b"\x89PNG\r\n\x1a\n"


def _frame(gain=1.0):
    t = np.arange(0, 30, 0.01)
    z_road = 0.01 * np.sin(2 * np.pi * 1.0 * t)
    return pd.DataFrame({"time": t, "z_road": z_road, "x": -gain * z_road, "a_body": gain * np.cos(t),
                         "F": 3.1e4 + 1e4 * gain * z_road, "z_body": gain * z_road})


def _png_size(path):
    from PIL import Image

    data = path.read_bytes()
    assert data[:8] == PNG
    with Image.open(path) as image:
        return image.size


def test_time_history_overlays_runs_and_a_measured_trace(tmp_path):
    path = plots.time_history({"a": _frame(), "b": _frame(1.2)}, tmp_path / "th.png", measured=_frame(0.9),
                              title="two runs")
    width, height = _png_size(path)
    assert width > 600 and height > 4 * 150  # four panels
    with pytest.raises(ValueError, match="none of the columns"):
        plots.time_history({"a": _frame()}, tmp_path / "none.png", columns=("p9",))


def test_force_displacement_summary_bars_and_transmissibility(tmp_path):
    frame = _frame()
    assert _png_size(plots.force_displacement({"run": frame}, tmp_path / "loop.png", measured=frame))[0] > 500
    bars = plots.summary_bars({"off": 0.72, "on": 1.36}, tmp_path / "bars.png", "RMS [m/s²]",
                              reference={"off": 0.72, "on": 1.36})
    assert _png_size(bars)[0] > 500
    rng = np.random.default_rng(0)
    u = rng.standard_normal(20000)
    y = np.convolve(u, [0.5, 0.3, 0.2])[: len(u)]
    result = metrics.transmissibility(100.0, u, y)
    assert _png_size(plots.transmissibility({"fir": result}, tmp_path / "tr.png"))[0] > 500
