"""Belgian-paving runs over many road realisations, on local worker processes.

The seed ran one track; a random road read from its roughness is one realisation among many, so
each Belgian-paving result here is the median and range over :data:`REALISATIONS` roads (the
phases of seeds 0, 1, ...; seed 0 is the ``belgian-*`` protocols' road). :func:`run_cases` maps
:func:`run_one` over :class:`RoadCase` items with :func:`cosim.common.executors.run_tasks` (two
spawned processes by default) and returns one :class:`RoadResult` per case: numbers only, and the
results frame where a case asks to keep it (for figures).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from cosim.common.executors import ExecutorSpec, Lost, run_tasks
from cosim.fmu import pool as instance_pool
from cosim.harness.case import run_setup
from cosim.harness.controllers import make_controller
from cosim.harness.master import simulate
from cosim.inputs.protocols import belgian

REALISATIONS = 8
JOBS = 2
# The realisations' communication step: the validation programme's for random roads (2 ms). On
# the seed-0 road it moves the RMS body acceleration by well under 1 % from 1 ms (the strut FMU
# integrates inside at 1 ms either way) and halves the runs' time.
H = 2e-3
WINDOW_S = 5.0  # the ride height is the mean extension over the run's last 5 s
KEPT = ("time", "z_road", "x", "a_body", "F", "p1", "p2", "V2", "spring_state", "damper_state")


@dataclass(frozen=True)
class Spread:
    """A result over road realisations: the median, the range and how many. Reads as its median
    where a number is wanted (a :class:`cosim.seed.reproduce.Criterion` judges the median)."""

    median: float
    low: float
    high: float
    n: int

    @classmethod
    def of(cls, values) -> "Spread":
        finite = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
        if not len(finite):
            return cls(math.nan, math.nan, math.nan, 0)
        return cls(float(np.median(finite)), float(finite.min()), float(finite.max()), len(finite))

    def __float__(self) -> float:
        return self.median


@dataclass(frozen=True)
class RoadCase:
    """One run: a road (speed, seed, roughness unit), valve settings and strut parameters."""

    speed_kmh: float
    seed: int
    spring: str
    damper: str
    fmus: dict
    roughness_unit: str = "cycles/m"
    parameters: dict = field(default_factory=dict)
    h: float = H
    keep_frame: bool = False
    mode: str | None = None  # None: the protocol's (SDOF); "quarter-car": the same road under a tyre and wheel


@dataclass
class RoadResult:
    case: RoadCase
    rms_a_body: float = math.nan
    mean_x_end: float = math.nan   # m, mean extension over the last WINDOW_S
    settled_end: float = math.nan  # m, the height the oil moved would settle at, at the end
    closed_fraction: float = math.nan
    error: str = ""
    frame: object = None


@lru_cache(maxsize=4)
def _road(speed_kmh: float, seed: int, roughness_unit: str):
    # Drawing a road (a sum of 200 cosines on 7-14 thousand points) costs as much as a run: the
    # settings that share one road are run together and draw it once.
    return belgian(speed_kmh, seed, roughness_unit=roughness_unit)


def run_road(cases: tuple[RoadCase, ...]) -> list[RoadResult]:
    """The cases of one road (one speed, seed and reading), one after the other."""
    return [run_one(case) for case in cases]


def run_one(case: RoadCase) -> RoadResult:
    """Run one case in this process; a case that fails is a result that says why."""
    from strut_physics.parameters import StrutParameters  # noqa: PLC0415 - only the defaults' V2, A

    result = RoadResult(case)
    try:
        road = _road(case.speed_kmh, case.seed, case.roughness_unit)
        run = simulate(case.fmus, run_setup(road, mode=case.mode, h=case.h, layers=case.parameters,
                                            controller=make_controller(case.spring, case.damper)))
        frame = run.frame
        if not run.ok:
            result.error = f"stopped at t = {run.failure.time:.6g} s: {run.failure.message}"
            return result
        t, x, a = frame["time"].to_numpy(), frame["x"].to_numpy(), frame["a_body"].to_numpy()
        p = StrutParameters()
        stiff = frame["spring_state"].to_numpy() == 1
        result.rms_a_body = float(np.sqrt(np.mean(a * a)))
        result.mean_x_end = float(np.mean(x[t >= t[-1] - WINDOW_S]))
        if "V2" in frame:
            result.settled_end = float((frame["V2"].iloc[-1] - p.V2_static) / p.A_piston) if stiff[-1] else 0.0
        result.closed_fraction = float(np.mean(stiff))
        if case.keep_frame:
            result.frame = frame[[c for c in KEPT if c in frame]].copy()
    except Exception as exc:  # noqa: BLE001 - a case that cannot run is reported, the others go on
        result.error = f"{type(exc).__name__}: {exc}"
    return result


def run_cases(cases: list[RoadCase], jobs: int = JOBS, progress: bool = False) -> list[RoadResult]:
    """Every case's result, in the order given, run a road at a time on ``jobs`` local processes; a
    case lost by the executor is a result with its reason."""
    groups: dict[tuple, list[int]] = {}
    for index, case in enumerate(cases):
        groups.setdefault((case.speed_kmh, case.seed, case.roughness_unit), []).append(index)
    batches = list(groups.values())
    results: list[RoadResult | None] = [None] * len(cases)
    spec = ExecutorSpec("local", max(1, min(jobs, len(batches))))
    # Each worker reuses its FMU instances from road to road; run here (one job), the pool lasts
    # only as long as this call.
    with instance_pool.pooling():
        for b, outcome in run_tasks(run_road, [tuple(cases[i] for i in batch) for batch in batches], spec,
                                    progress, "roads", worker_setup=instance_pool.enable):
            for i, index in enumerate(batches[b]):
                results[index] = RoadResult(cases[index], error=outcome.reason) if isinstance(outcome, Lost) \
                    else outcome[i]
    return [r if r is not None else RoadResult(c, error="no result") for r, c in zip(results, cases)]
