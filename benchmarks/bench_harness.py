"""The harness's own cost per step, against a bare fmpy loop over the same FMUs.

    python benchmarks/bench_harness.py [--repeat 3] [--fmu-dir build/fmu] [--flavour python|native]

Same case as bench_fmu.py: strut + rig FMUs, BWR gas, damper on, 1 ms steps, 14.4 s of the
Belgian paving at 25 km/h. Timed, best of the repeats, instantiation included:

- bare, F only: ``cosim.fmu.hosting.run_sdof`` recording the strut force alone (the minimal loop);
- bare, all outputs: the same loop recording every Real strut output the harness records;
- harness, passive: ``cosim.harness.master.simulate`` (exact grid, event handling, rows, DataFrame);
- harness, Karnopp: the same with the damper law and the velocity estimator in the loop.

The harness overhead is the difference per step to the bare loop that records as much.
This is a benchmark, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "fmu_src"))

from cosim.common.machine import machine  # noqa: E402

from cosim.harness.controllers import make_controller  # noqa: E402
from cosim.fmu.hosting import ensure_built, run_sdof  # noqa: E402
from cosim.harness.coupling import STRUT_SIGNALS  # noqa: E402
from cosim.harness.master import simulate  # noqa: E402
from cosim.inputs.motion import SignalMotion  # noqa: E402
from cosim.inputs.signals import random_road  # noqa: E402


def best_time(run, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    parser.add_argument("--flavour", choices=("python", "native"), default="python",
                        help="FMU flavour (default python; benchmarks/bench_native.py times the native FMUs in C)")
    args = parser.parse_args()
    paths = ensure_built(args.fmu_dir, args.flavour)
    road = random_road(25.0)
    t_end, h = road.duration, 1e-3
    steps = round(t_end / h)
    start = {"damper_cmd_start": 1}
    cases = {
        "bare fmpy loop, F only": lambda: run_sdof(paths, road, t_end, h, 0, 1, strut_parameters=start),
        "bare fmpy loop, all outputs": lambda: run_sdof(paths, road, t_end, h, 0, 1, strut_parameters=start,
                                                        record=STRUT_SIGNALS),
        "harness, passive": lambda: simulate(paths, SignalMotion(road), t_end, h, mode="sdof",
                                             controller=make_controller("off", "on")),
        "harness, Karnopp damper": lambda: simulate(paths, SignalMotion(road), t_end, h, mode="sdof",
                                                    controller=make_controller("off", "karnopp")),
    }
    print(f"machine: {machine()}")
    print(f"strut + rig FMUs, BWR, 1 ms steps, Belgian paving at 25 km/h: {t_end:g} s simulated, {steps} steps, "
          f"best of {args.repeat}")
    times = {name: best_time(run, args.repeat) for name, run in cases.items()}
    reference = times["bare fmpy loop, all outputs"]
    for name, wall in times.items():
        overhead = (wall - reference) / steps * 1e6
        print(f"  {name:28s} {t_end / wall:6.1f} simulated s per s   {wall / steps * 1e6:6.1f} us/step"
              + (f"   harness overhead {overhead:+5.1f} us/step" if name.startswith("harness") else ""))


if __name__ == "__main__":
    main()
