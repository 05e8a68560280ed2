"""Throughput of ``strut-cosim sweep``: cases per second for a 200-case study, by executor and workers.

    python benchmarks/bench_sweep.py [--workers 1 2] [--cases 200] [--t-end 1.0]

The study: the 30 mm step for ``--t-end`` s at 1 ms on the native FMUs (strut on the rig), a grid
of ``--cases`` points over tau_thermal and F_coulomb, passive damper on. Each run starts from
empty results (no case reused), the figures off; the time includes starting the workers (and the
Dask cluster), writing one Parquet part per case and assembling them. A benchmark, not a test.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "fmu_src"))

from cosim.common.executors import ExecutorSpec  # noqa: E402
from cosim.common.machine import machine  # noqa: E402
from cosim.fmu.hosting import ensure_built  # noqa: E402
from cosim.studies.sweep import run_sweep  # noqa: E402

SPEC = """
[study]
name = "bench"
seed = 1
metrics = ["rms_a_body"]

[run]
protocol = "step-30"
t_end = {t_end}

[[configurations]]
damper = "on"

[vary.tau_thermal]
low = 2.0
high = 8.0
count = {n_tau}

[vary.F_coulomb]
low = 100.0
high = 300.0
count = {n_f}
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--t-end", type=float, default=1.0)
    parser.add_argument("--executors", nargs="+", default=["local", "dask"])
    parser.add_argument("--fmu-dir", default=str(ROOT / "build" / "fmu"))
    args = parser.parse_args()
    ensure_built(Path(args.fmu_dir), "native")
    n_f = 10
    n_tau = math.ceil(args.cases / n_f)
    print(f"machine: {machine()}")
    print(f"study: {n_tau * n_f} cases, 30 mm step, {args.t_end:g} s at 1 ms each, native FMUs")
    print(f"{'executor':>8s} {'workers':>7s} {'cases':>5s} {'wall [s]':>8s} {'cases/s':>8s} {'scaling':>7s}")
    for kind in args.executors:
        base = None
        for workers in args.workers:
            with tempfile.TemporaryDirectory() as out:
                spec = Path(out) / "bench.toml"
                spec.write_text(SPEC.format(t_end=args.t_end, n_tau=n_tau, n_f=n_f))
                started = time.perf_counter()
                outcome = run_sweep(spec, Path(out) / "results", ExecutorSpec(kind, workers), Path(args.fmu_dir),
                                    "native", plot=False)
                wall = time.perf_counter() - started
            rate = len(outcome.results) / wall
            base = base or rate
            print(f"{kind:>8s} {workers:7d} {len(outcome.results):5d} {wall:8.2f} {rate:8.1f} {rate / base:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
