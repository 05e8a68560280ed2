"""Speed of the two FMUs coupled: simulated seconds per wall-clock second, fmpy and libcosim.

    python benchmarks/bench_fmu.py [--repeat 3] [--profile] [--fmu-dir build/fmu] [--flavour python|native]

The strut FMU (BWR gas, damper on, spring off) on the rig FMU at a 1 ms communication step,
over the seed's Belgian paving (100 m, S(n) = 2e-5 n^-2) at 25 km/h: 14.4 s of simulated
time. Times the bare master loops of cosim.fmu.hosting.run_sdof (fmpy) and
cosim.fmu.libcosim.run_sdof_libcosim (libcosim), instantiation included, and prints the
best of the repeats with the machine. ``--profile`` adds where the fmpy run spends its time.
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

from cosim.common.machine import machine  # noqa: E402

from cosim.fmu.hosting import ensure_built, run_sdof  # noqa: E402
from cosim.inputs.signals import random_road  # noqa: E402
from strut_physics import RigParameters, SprungMass, Strut  # noqa: E402
from strut_physics.sdof import simulate_cosim  # noqa: E402


def best_ratio(run, simulated: float, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return simulated / best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    parser.add_argument("--flavour", choices=("python", "native"), default="python",
                        help="FMU flavour (default python; benchmarks/bench_native.py times the native FMUs in C)")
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
    library_run = lambda: simulate_cosim(Strut(), SprungMass(RigParameters()), road, t_end, h, 0, 1)  # noqa: E731
    fmpy_ratio = best_ratio(fmpy_run, t_end, args.repeat)
    library_ratio = best_ratio(library_run, t_end, args.repeat)
    physics_us = 1e6 * h / library_ratio
    fmi_us = 1e6 * h * (1.0 / fmpy_ratio - 1.0 / library_ratio)
    print(f"  fmpy     {fmpy_ratio:6.1f} simulated s per wall-clock s")
    print(f"  (the same loop on the physics library, no FMI: {library_ratio:.1f}; so per 1 ms step "
          f"{physics_us:.0f} us of physics and {fmi_us:.0f} us of FMI calls and wrappers)")
    if not args.no_libcosim:
        try:
            from cosim.fmu.libcosim import run_sdof_libcosim  # noqa: PLC0415 - libcosimpy is optional
        except ImportError:
            print("  libcosim not installed (pip install libcosimpy)")
        else:
            cosim_run = lambda: run_sdof_libcosim(paths, road, t_end, h, spring_cmd=0, damper_cmd=1)  # noqa: E731
            print(f"  libcosim {best_ratio(cosim_run, t_end, args.repeat):6.1f} simulated s per wall-clock s")
    if args.profile:
        profile = cProfile.Profile()
        profile.runcall(fmpy_run)
        text = io.StringIO()
        pstats.Stats(profile, stream=text).sort_stats("tottime").print_stats(15)
        print(text.getvalue())


if __name__ == "__main__":
    main()
