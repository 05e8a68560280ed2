"""Speed of the two FMUs coupled: simulated seconds per wall-clock second, fmpy and libcosim.

    python benchmarks/bench_fmu.py [--repeat 3] [--profile] [--fmu-dir build/fmu] [--flavour python|native]

The strut FMU (BWR gas, damper on, spring off) on the rig FMU at a 1 ms communication step,
over the seed's Belgian paving (100 m, S(n) = 2e-5 n^-2) at 25 km/h: 14.4 s of simulated
time. Times the bare master loops of cosim.fmu.hosting.run_sdof (fmpy) and
cosim.fmu.libcosim.run_sdof_libcosim (libcosim), instantiation included, and prints the
best of the repeats with the machine. ``--profile`` adds where the fmpy run spends its time.

The split of the fmpy loop's CPU time per step is measured on the flavour run:

- python: the same loop on the Python physics library (strut_physics.sdof.simulate_cosim, no
  FMI) is the physics; the rest is FMI calls, pythonfmu's wrappers and fmpy's;
- native: the same FMUs in the C host of benchmarks/cpu_host.c (no Python) are the physics and
  the FMUs' own FMI layer; the rest is fmpy's calls and the Python loop.

This is a benchmark, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "fmu_src"))

from bench_strut_step import c_host_cost  # noqa: E402

from cosim.common.machine import machine  # noqa: E402

from cosim.fmu.hosting import ensure_built, run_sdof  # noqa: E402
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


def physics_split(flavour: str, fmu_dir: Path, road, t_end: float, h: float, repeat: int) -> tuple[float, str, str]:
    """CPU us per step of the flavour's physics, what that figure is, and what the rest of the fmpy loop is."""
    if flavour == "native":
        cost = c_host_cost(fmu_dir, repeat)["coupled"]
        return (cost, "the native FMUs in the C host of benchmarks/cpu_host.c (physics and the FMUs' FMI layer)",
                "fmpy's calls and the Python loop")
    _, cpu = best_times(lambda: simulate_cosim(Strut(), SprungMass(RigParameters()), road, t_end, h, 0, 1), repeat)
    return (1e6 * h * cpu / t_end, "the same loop on the Python physics library, no FMI",
            "FMI calls, pythonfmu's and fmpy's wrappers")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    parser.add_argument("--flavour", choices=("python", "native"), default="python",
                        help="FMU flavour (default python; benchmarks/bench_strut_step.py times the native FMUs in C)")
    parser.add_argument("--profile", action="store_true", help="print the top of a cProfile of the fmpy run")
    parser.add_argument("--no-libcosim", action="store_true")
    args = parser.parse_args()
    paths = ensure_built(args.fmu_dir, args.flavour)
    road = random_road(25.0)
    t_end, h = road.duration, 1e-3
    print(f"machine: {machine()}")
    print(f"strut + rig FMUs ({args.flavour}), BWR, damper on, 1 ms steps, Belgian paving at 25 km/h: {t_end:g} s "
          f"simulated, best of {args.repeat}")
    fmpy_run = lambda: run_sdof(paths, road, t_end, h, spring_cmd=0, damper_cmd=1)  # noqa: E731
    fmpy_wall, fmpy_cpu = best_times(fmpy_run, args.repeat)
    fmpy_us = 1e6 * h * fmpy_cpu / t_end
    physics_us, physics_is, rest_is = physics_split(args.flavour, args.fmu_dir, road, t_end, h, args.repeat)
    print(f"  fmpy     {t_end / fmpy_wall:6.1f} simulated s per wall-clock s ({fmpy_us:.1f} us of CPU per 1 ms step)")
    print(f"    of its CPU per step: {physics_us:.1f} us measured on {physics_is}, so {fmpy_us - physics_us:.1f} us "
          f"of {rest_is}")
    if not args.no_libcosim:
        try:
            from cosim.fmu.libcosim import run_sdof_libcosim  # noqa: PLC0415 - libcosimpy is optional
        except ImportError:
            print("  libcosim not installed (pip install libcosimpy)")
        else:
            cosim_run = lambda: run_sdof_libcosim(paths, road, t_end, h, spring_cmd=0, damper_cmd=1)  # noqa: E731
            print(f"  libcosim {t_end / best_times(cosim_run, args.repeat)[0]:6.1f} simulated s per wall-clock s")
    if args.profile:
        profile = cProfile.Profile()
        profile.runcall(fmpy_run)
        text = io.StringIO()
        pstats.Stats(profile, stream=text).sort_stats("tottime").print_stats(15)
        print(text.getvalue())


if __name__ == "__main__":
    main()
