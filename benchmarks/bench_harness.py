"""The harness's cost per step, beside a bare fmpy loop over the same FMUs and the FMUs' own cost.

    python benchmarks/bench_harness.py [--repeat 3] [--fmu-dir build/fmu] [--flavour python|native]

Same case as bench_fmu.py: strut + rig FMUs, BWR gas, damper on, 1 ms steps, 14.4 s of the
Belgian paving at 25 km/h. Timed, best of the repeats, instantiation included (simulated seconds
per wall-clock second; microseconds of CPU per step, which other processes on the machine do not
change):

- bare, F only: ``cosim.fmu.hosting.run_sdof`` recording the strut force alone (the minimal loop);
- bare, all outputs: the same loop recording every Real strut output the harness records;
- harness, passive: ``cosim.harness.master.simulate`` (exact grid, event handling, rows, DataFrame);
- harness, Karnopp: the same with the damper law and the velocity estimator in the loop.

Each row's CPU per step splits into the FMUs' own cost, measured on the flavour run (native: the
FMUs in the C host of benchmarks/cpu_host.c, physics and their FMI layer; python: the same loop
on the Python physics library, no FMI), and the rest: the master, its FMI calls and recording.
The bare loop is no lower bound of the harness: it calls the FMUs through fmpy's wrappers, which
build ctypes arrays on every call, while the harness calls them through cffi ports
(``cosim.fmu.ports``), so the harness is printed beside it, not as an overhead over it.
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

from bench_strut_step import c_host_cost  # noqa: E402

from cosim.common.machine import machine  # noqa: E402

from cosim.harness.controllers import make_controller  # noqa: E402
from cosim.fmu.hosting import ensure_built, run_sdof  # noqa: E402
from cosim.harness.coupling import STRUT_SIGNALS  # noqa: E402
from cosim.harness.master import simulate  # noqa: E402
from cosim.inputs.motion import SignalMotion  # noqa: E402
from cosim.inputs.signals import random_road  # noqa: E402
from strut_physics import RigParameters, SprungMass, Strut  # noqa: E402
from strut_physics.sdof import simulate_cosim  # noqa: E402


def best_times(run, repeat: int) -> tuple[float, float]:
    """Best wall-clock and best CPU seconds (this process) of ``repeat`` runs."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        run()
        wall = min(wall, time.perf_counter() - start)
        cpu = min(cpu, time.process_time() - start_cpu)
    return wall, cpu


def fmu_cost(flavour: str, fmu_dir: Path, road, t_end: float, h: float, repeat: int) -> tuple[float, str]:
    """CPU us per step of the FMUs themselves in the flavour run, and what that figure is."""
    if flavour == "native":
        return c_host_cost(fmu_dir, repeat)["coupled"], "the native FMUs in a C host (benchmarks/cpu_host.c)"
    _, cpu = best_times(lambda: simulate_cosim(Strut(), SprungMass(RigParameters()), road, t_end, h, 0, 1), repeat)
    return 1e6 * h * cpu / t_end, "the Python physics library without FMI (strut_physics.sdof.simulate_cosim)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    parser.add_argument("--flavour", choices=("python", "native"), default="python",
                        help="FMU flavour (default python; benchmarks/bench_strut_step.py times the native FMUs in C)")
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
    times = {name: best_times(run, args.repeat) for name, run in cases.items()}
    own_us, own_is = fmu_cost(args.flavour, args.fmu_dir, road, t_end, h, args.repeat)
    print(f"  the FMUs' own cost: {own_us:.1f} us of CPU per step, measured on {own_is}")
    bare_us = times["bare fmpy loop, all outputs"][1] / steps * 1e6
    for name, (wall, cpu) in times.items():
        cpu_us = cpu / steps * 1e6
        delta = cpu_us - bare_us
        beside = (f", {abs(delta):.1f} us {'more' if delta > 0 else 'less'} than the bare loop, all outputs"
                  if name.startswith("harness") else "")
        print(f"  {name:28s} {t_end / wall:6.1f} simulated s per s   {cpu_us:6.1f} us of CPU per step: "
              f"{cpu_us - own_us:5.1f} us beyond the FMUs' own cost{beside}")

if __name__ == "__main__":
    main()
