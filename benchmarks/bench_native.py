"""Speed of the native FMUs: the strut on the rig in a C host without Python, and in fmpy.

    python benchmarks/bench_native.py [--repeat 3] [--fmu-dir build/fmu]

The case of benchmarks/bench_fmu.py: the strut FMU (BWR gas, damper on, spring off) on the rig
FMU at a 1 ms communication step over the seed's Belgian paving (100 m, S(n) = 2e-5 n^-2) at
25 km/h, 14.4 s of simulated time, here on the native flavour. Two hosts:

- the C host of tests/native/c_host.c (dlopen, FMI calls through function pointers): the loop
  timed inside the host, and the strut's and the rig's doStep calls timed apart in it, which
  gives the physics' cost per step;
- the bare fmpy loop of cosim.fmu.hosting.run_sdof (value references batched), instantiation
  included.

Prints the best of the repeats with the machine. A benchmark, not a test: nothing passes or fails.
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
sys.path.insert(0, str(ROOT / "tests" / "native"))

from c_host_runner import compile_host, run_host  # noqa: E402

from cosim.common.machine import machine  # noqa: E402
from cosim.fmu.hosting import ensure_built, run_sdof  # noqa: E402
from cosim.inputs.signals import random_road  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    args = parser.parse_args()
    paths = ensure_built(args.fmu_dir, "native")
    road = random_road(25.0)
    t_end, h = road.duration, 1e-3
    steps = int(round(t_end / h))
    print(f"machine: {machine()}")
    print(f"native strut + rig FMUs, BWR, damper on, 1 ms steps, Belgian paving at 25 km/h: {t_end:g} s simulated, "
          f"best of {args.repeat}")
    with tempfile.TemporaryDirectory(prefix="bench_native_") as tmp:
        host = compile_host(Path(tmp))
        loop = min(run_host(host, paths, road, t_end, h, 0, 1, Path(tmp), record=False)[0]["loop_seconds"]
                   for _ in range(args.repeat))
        split = min((run_host(host, paths, road, t_end, h, 0, 1, Path(tmp), record=False, split=True)[0]
                     for _ in range(args.repeat)), key=lambda r: r["loop_seconds"])
    strut_us = 1e6 * split["strut_step_seconds"] / steps
    rig_us = 1e6 * split["rig_step_seconds"] / steps
    split_us = 1e6 * split["loop_seconds"] / steps
    print(f"  C host   {t_end / loop:8.0f} simulated s per wall-clock s ({1e6 * loop / steps:.2f} us per 1 ms step)")
    print(f"    with each doStep timed: {split_us:.2f} us per step: strut doStep {strut_us:.2f} us, rig doStep "
          f"{rig_us:.3f} us, the rest {split_us - strut_us - rig_us:.2f} us (sets, gets and the strut outputs "
          f"evaluated in them, the clock reads)")
    best_fmpy = float("inf")
    for _ in range(args.repeat):
        start = time.perf_counter()
        run_sdof(paths, road, t_end, h, spring_cmd=0, damper_cmd=1)
        best_fmpy = min(best_fmpy, time.perf_counter() - start)
    fmpy_us = 1e6 * best_fmpy / steps
    print(f"  fmpy     {t_end / best_fmpy:8.0f} simulated s per wall-clock s ({fmpy_us:.1f} us per step, of which "
          f"{fmpy_us - strut_us - rig_us:.1f} us are fmpy's calls and the Python loop)")
    print(f"  physics cost per step (strut + rig doStep in the C host): {strut_us + rig_us:.2f} us")


if __name__ == "__main__":
    main()
