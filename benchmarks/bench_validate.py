"""Throughput of ``strut-cosim validate`` on the reference data, by number of worker processes.

    python benchmarks/bench_validate.py [--jobs 1 2] [--folder reference_data]

Every case of the folder (37 for reference_data/: 1640 s simulated, SDOF and rig mode, 1-10 ms
steps), FMU loading, trace reading, comparison and reports included. Reported as simulated
seconds per wall-clock second, summed over the cases. A benchmark, not a test.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "fmu_src"))

from cosim.common.machine import machine  # noqa: E402

from cosim.validation import validate  # noqa: E402
from cosim.fmu.hosting import ensure_built  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--folder", default=str(ROOT / "reference_data"))
    parser.add_argument("--fmu-dir", default=str(ROOT / "build" / "fmu"))
    args = parser.parse_args()
    ensure_built(Path(args.fmu_dir))
    print(f"machine: {machine()}")
    print(f"{'jobs':>4s} {'cases':>5s} {'failing':>7s} {'simulated [s]':>13s} {'wall [s]':>8s} {'sim s / s':>9s}")
    for jobs in args.jobs:
        with tempfile.TemporaryDirectory() as out:
            started = time.perf_counter()
            results, _ = validate.validate_folder(Path(args.folder), Path(args.fmu_dir), Path(out), jobs=jobs)
            wall = time.perf_counter() - started
        simulated = sum(r.simulated_s for r in results)
        print(f"{jobs:4d} {len(results):5d} {validate.failing_cases(results):7d} {simulated:13.0f} {wall:8.1f} "
              f"{simulated / wall:9.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
