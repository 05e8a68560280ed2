"""Global sensitivity of a study's metrics to its varied quantities, from the cases themselves.

Two measures per (quantity, metric), both on the cases that ran:

- **SRC**, standardised regression coefficients: the least-squares fit of the metric on all
  quantities at once, each standardised (zero mean, unit standard deviation), so a coefficient is
  the metric's change in its standard deviations per standard deviation of the quantity, the
  others held. Valid as a ranking where the fit's R² is high (reported; SRC² sum to about R² for
  independent inputs, as on a grid or a Latin hypercube).
- **Spearman's rank correlation** of the metric with each quantity alone: monotonic, not only
  linear, effects, and no assumption of a fit.

The ranking is by |SRC|. A quantity that does not vary (one value) gets neither.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Sensitivity:
    quantity: str
    metric: str
    src: float
    spearman: float
    r_squared: float  # of the linear fit behind the SRC
    cases: int


def _ranks(x: np.ndarray) -> np.ndarray:
    order = np.argsort(x, kind="mergesort")
    ranks = np.empty(len(x))
    ranks[order] = np.arange(len(x))
    # ties share their mean rank
    values, inverse = np.unique(x, return_inverse=True)
    sums = np.bincount(inverse, ranks)
    counts = np.bincount(inverse)
    return (sums / counts)[inverse] if len(values) < len(x) else ranks


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    if np.std(a) == 0.0 or np.std(b) == 0.0:
        return math.nan
    return float(np.corrcoef(a, b)[0, 1])


def sensitivities(inputs: dict[str, np.ndarray], metric: str, y) -> list[Sensitivity]:
    """SRC and Spearman of ``y`` (one metric over the cases) on each of ``inputs`` (quantity ->
    values over the same cases), ranked by |SRC|; cases with a non-finite metric are left out."""
    y = np.asarray(y, dtype=float)
    keep = np.isfinite(y)
    if keep.sum() < 3:  # too few cases with the metric (a step fit that found no oscillation, say)
        return []
    columns = {name: np.asarray(v, dtype=float)[keep] for name, v in inputs.items()}
    columns = {name: v for name, v in columns.items() if np.isfinite(v).all() and np.std(v) > 0.0}
    y = y[keep]
    if len(y) < 3 or not columns or np.std(y) == 0.0:
        return []
    names = list(columns)
    X = np.column_stack([(columns[n] - columns[n].mean()) / columns[n].std() for n in names])
    z = (y - y.mean()) / y.std()
    coef, *_ = np.linalg.lstsq(X, z, rcond=None)
    r2 = 1.0 - float(np.sum((z - X @ coef) ** 2) / np.sum(z ** 2))
    ry = _ranks(y)
    rows = [Sensitivity(n, metric, float(c), _corr(_ranks(columns[n]), ry), r2, len(y)) for n, c in zip(names, coef)]
    return sorted(rows, key=lambda s: -abs(s.src))
