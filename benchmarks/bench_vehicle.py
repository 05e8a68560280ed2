"""The whole vehicle system (``strut-cosim build --system vehicle``: six FMUs) in the harness and in libcosim.

    python benchmarks/bench_vehicle.py [--repeat 3] [--t-end 10] [--protocol belgian-25] [--flavour native]
                                       [--no-libcosim] [--no-cli]

Four HydroPneumaticStrut, one Vehicle4x4 and one StrutController from ``build/ssp/Vehicle4x4.ssp``
(built if missing), 1 ms communication steps, the protocol's roads under the four wheels (Belgian
paving at 25 km/h by default: two tracks, the rear wheels delayed). Best of the repeats, each row
as simulated seconds per wall-clock second, simulated seconds per CPU second and CPU microseconds
per step (CPU: this process's, or the child's for the command line; other processes on a shared
machine stretch wall-clock time but hardly CPU time):

- harness, stepping: ``cosim.harness.system.run_system`` from its first step to its tables
  (``SystemRun.wall_time``/``cpu_time``): the loop the speed target is about;
- harness, the call: the same call whole (the file read and extracted, six instances, the run);
- command line: ``strut-cosim run --system FILE --protocol NAME --t-end T`` in a fresh process
  (imports, the roads made, the run, the CSV written);
- libcosim, stepped: ``run_system_libcosim``, stepped from Python with the road through its
  override manipulator and every Real output observed at every step;
- libcosim alone: the same file in libcosim's own loop (``simulate_until``), no road (the
  vehicle at rest) and nothing read: what libcosim costs without a Python driver.

This is a benchmark, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "fmu_src"))

from cosim.common.machine import machine  # noqa: E402
from cosim.fmu.ssp import build_system, read_ssp  # noqa: E402
from cosim.harness.system import protocol_drive, run_system, run_system_libcosim  # noqa: E402


def best(run, repeat: int) -> tuple[float, float]:
    """Best wall-clock and best CPU seconds of ``repeat`` calls; ``run`` returns (wall, cpu)."""
    times = [run() for _ in range(repeat)]
    return min(w for w, _ in times), min(c for _, c in times)


def timed(call) -> tuple[float, float]:
    start, start_cpu = time.perf_counter(), time.process_time()
    call()
    return time.perf_counter() - start, time.process_time() - start_cpu


def command_line(ssp: Path, protocol: str, t_end: float) -> tuple[float, float]:
    """Wall-clock and CPU seconds (user + system, of the child) of one ``strut-cosim run --system``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory(prefix="bench_vehicle_") as out:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "cosim.cli", "run", "--system", str(ssp), "--protocol", protocol,
                        "--t-end", repr(t_end), "--out", out], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def libcosim_alone(ssp: Path, t_end: float) -> tuple[float, float]:
    """libcosim's own loop over the file: load, then ``simulate_until`` (no drive, nothing observed)."""
    from libcosimpy.CosimExecution import CosimExecution  # noqa: PLC0415 - optional
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: PLC0415 - optional

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(ssp.resolve()))
    wall, cpu = timed(lambda: execution.simulate_until(int(round(t_end * 1e9))))
    return wall, cpu


def rows(ssp: Path, args) -> dict[str, tuple[float, float]]:
    with tempfile.TemporaryDirectory() as tmp:
        drive, _ = protocol_drive(read_ssp(ssp, Path(tmp)), args.protocol)
    stepping = []

    def harness():
        wall, cpu = timed(lambda: stepping.append(run_system(ssp, drive, args.t_end)))
        return wall, cpu

    found = {"harness, the call": best(harness, args.repeat)}
    found["harness, stepping"] = (min(r.wall_time for r in stepping), min(r.cpu_time for r in stepping))
    if not args.no_cli:
        found["command line"] = best(lambda: command_line(ssp, args.protocol, args.t_end), args.repeat)
    if not args.no_libcosim:
        try:
            import libcosimpy  # noqa: F401, PLC0415 - optional
        except ImportError:
            print("  (libcosimpy is not installed: no libcosim rows)")
            return found
        stepped = []
        best(lambda: timed(lambda: stepped.append(run_system_libcosim(ssp, drive, args.t_end))), args.repeat)
        found["libcosim, stepped"] = (min(r.wall_time for r in stepped), min(r.cpu_time for r in stepped))
        found["libcosim alone, at rest"] = best(lambda: libcosim_alone(ssp, args.t_end), args.repeat)
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--t-end", type=float, default=10.0, help="simulated time [s] (default 10)")
    parser.add_argument("--protocol", default="belgian-25")
    parser.add_argument("--flavour", choices=("python", "native"), default="native")
    parser.add_argument("--no-libcosim", action="store_true")
    parser.add_argument("--no-cli", action="store_true", help="leave out the command line in a fresh process")
    args = parser.parse_args()
    ssp = ROOT / "build" / "ssp" / "Vehicle4x4.ssp"
    if args.flavour != "native" or not ssp.exists():
        ssp = build_system("vehicle", ROOT / "build" / "bench_vehicle" / args.flavour, args.flavour)
    with tempfile.TemporaryDirectory() as tmp:
        loaded = read_ssp(ssp, Path(tmp))
    h, fmus = loaded.system.step_size, len(loaded.system.components)
    steps = round(args.t_end / h)
    print(f"machine: {machine()}; load average {os.getloadavg()[0]:.1f} at the start")
    print(f"{ssp.name}: {fmus} FMUs ({args.flavour}: {', '.join(c.model for c in loaded.system.components)}), "
          f"{h * 1e3:g} ms communication step, {args.t_end:g} s simulated ({steps} steps) of {args.protocol}, "
          f"best of {args.repeat}")
    for name, (wall, cpu) in rows(ssp, args).items():
        print(f"  {name:26s} {args.t_end / wall:6.1f} simulated s per wall-clock s  {args.t_end / cpu:6.1f} per CPU s  "
              f"{cpu / args.t_end:6.3f} CPU s per simulated s  {cpu / steps * 1e6:7.1f} us of CPU per step")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
