"""CPU cost of the native strut FMU's co-simulation step in a C host: CPU time and instructions.

    python benchmarks/bench_strut_step.py [--repeat 20] [--fmu-dir build/fmu] [--baseline DIR ...] [--callgrind]

The case of benchmarks/bench_native.py: the native strut FMU (BWR gas, damper on, spring off) on
the native rig FMU at a 1 ms communication step over 14.4 s of the seed's Belgian paving at
25 km/h. benchmarks/cpu_host.c (dlopen, FMI calls through function pointers, no Python) runs

- the coupled loop of cosim.fmu.hosting.run_sdof (both FMUs and the host's own calls), and
- the strut alone on the x and v the coupled loop recorded: per step setReal(x, v), getReal(F) and
  doStep, the calls a co-simulation master makes of it, checked to give the recorded force;

and prints the best CPU time of the repeats per 1 ms step (CPU time, not wall-clock time, so that
other processes on a shared machine do not count). ``--callgrind`` runs the host once more under
valgrind's callgrind and prints the instructions per step of each loop: a count that does not
depend on the machine's load. ``--baseline DIR`` (repeatable) times another build (say one of main, built with
``strut-cosim build --flavour native --out DIR`` in that checkout) in the same run, alternating with
this one; a baseline is never built here, so that this tree's sources cannot stand in for it.

A benchmark, not a test: nothing passes or fails.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "fmu_src"))

from cosim.common.machine import machine  # noqa: E402
from cosim.fmu.hosting import ensure_built, fmu_folder  # noqa: E402
from cosim.fmu.native_build import fmi_include_dir  # noqa: E402
from cosim.inputs.signals import random_road  # noqa: E402

HOST_SOURCE = Path(__file__).resolve().parent / "cpu_host.c"
H = 1e-3
MODELS = ("HydroPneumaticStrut", "SprungMassRig")


def compile_host(folder: Path) -> Path:
    exe = folder / "cpu_host"
    subprocess.run([shutil.which("cc") or "cc", "-std=c99", "-O2", "-g", "-Wall", "-Wextra", "-Werror",
                    f"-I{fmi_include_dir()}", str(HOST_SOURCE), "-o", str(exe), "-ldl"],
                   check=True, capture_output=True, text=True)
    return exe


def extract(fmu: Path, folder: Path) -> tuple[str, str]:
    """Unzip an FMU; returns its folder and GUID."""
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(folder)
        guid = re.search(r'guid="([^"]+)"', zf.read("modelDescription.xml").decode()).group(1)
    return str(folder.resolve()), guid


def host_arguments(fmu_dir: Path, work: Path, road_file: Path, steps: int, build: bool = True) -> list[str]:
    """The host's arguments but the repeat count, for the native FMUs under fmu_dir (built from
    this tree's sources if any is missing and ``build``; else a missing one is an error)."""
    if build:
        paths = ensure_built(fmu_dir, "native")
    else:
        paths = {model: fmu_folder(fmu_dir, "native") / f"{model}.fmu" for model in MODELS}
        missing = [str(path) for path in paths.values() if not path.exists()]
        if missing:
            raise FileNotFoundError(f"baseline FMUs {missing} not found: build that checkout's native FMUs there")
    folders = [part for model in MODELS for part in extract(paths[model], work / model)]
    return [*folders, str(road_file), repr(H), str(steps), "0", "1"]


def run_host(command: list[str], repeat: int) -> dict:
    run = subprocess.run([*command, str(repeat)], capture_output=True, text=True, timeout=600)
    if run.returncode != 0:
        raise RuntimeError(f"cpu_host failed ({run.returncode}): {run.stderr[-2000:]}")
    return json.loads(next(line for line in run.stdout.splitlines() if line.startswith("RESULT "))[7:])


def instructions(command: list[str], work: Path) -> dict[str, int]:
    """Inclusive instruction counts of the host's two loops, one repeat, under callgrind."""
    out = work / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *command, "1"],
                   check=True, capture_output=True, text=True, timeout=600)
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out)],
                          check=True, capture_output=True, text=True).stdout
    counts = {}
    for loop in ("coupled_loop", "strut_loop"):
        match = re.search(rf"^\s*([\d,]+) \([^)]*\)\s+\S*:{loop} ", text, re.MULTILINE)
        counts[loop] = int(match.group(1).replace(",", "")) if match else -1
    return counts


def report(name: str, result: dict, counts: dict[str, int] | None, t_end: float, steps: int) -> None:
    strut_us = 1e6 * result["strut_cpu_seconds"] / steps
    coupled_us = 1e6 * result["coupled_cpu_seconds"] / steps
    print(f"  {name}:")
    print(f"    strut step alone (setReal x, v; getReal F; doStep): {strut_us:.3f} us of CPU per 1 ms step, "
          f"{t_end / result['strut_cpu_seconds']:.0f} simulated s per CPU s")
    print(f"    coupled strut + rig loop:                           {coupled_us:.3f} us of CPU per 1 ms step, "
          f"{t_end / result['coupled_cpu_seconds']:.0f} simulated s per CPU s")
    if counts is not None:
        print(f"    callgrind: strut step {counts['strut_loop'] / (steps + 1):.0f} instructions per step, "
              f"coupled loop {counts['coupled_loop'] / (steps + 1):.0f}")


def c_host_cost(fmu_dir: Path, repeat: int = 10) -> dict[str, float]:
    """CPU microseconds per 1 ms step of the native FMUs under fmu_dir in the C host, best of
    ``repeat``: ``coupled`` (strut + rig loop) and ``strut`` (the strut's calls alone)."""
    road = random_road(25.0)
    steps = int(round(road.duration / H))
    with tempfile.TemporaryDirectory(prefix="c_host_cost_") as tmp:
        work = Path(tmp)
        road_file = work / "road.txt"
        road_file.write_text("".join(f"{z!r} {v!r}\n" for z, v, _ in (road(k * H) for k in range(steps + 1))))
        result = run_host([str(compile_host(work)), *host_arguments(fmu_dir, work / "fmu", road_file, steps)], repeat)
    return {"coupled": 1e6 * result["coupled_cpu_seconds"] / steps, "strut": 1e6 * result["strut_cpu_seconds"] / steps}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20, help="runs of each loop per host call (best taken)")
    parser.add_argument("--rounds", type=int, default=3, help="host calls per build, alternating between builds")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    parser.add_argument("--baseline", type=Path, action="append", default=[],
                        help="an FMU folder (with native/) to time beside --fmu-dir (repeatable)")
    parser.add_argument("--callgrind", action="store_true", help="count instructions under valgrind's callgrind")
    args = parser.parse_args()
    road = random_road(25.0)
    t_end = road.duration
    steps = int(round(t_end / H))
    builds = {"this build": args.fmu_dir, **{f"baseline {i + 1}": folder for i, folder in enumerate(args.baseline)}}
    print(f"machine: {machine()}")
    print(f"native strut + rig FMUs, BWR, damper on, 1 ms steps, Belgian paving at 25 km/h: {t_end:g} s simulated, "
          f"{steps} steps; best of {args.rounds} x {args.repeat} runs, CPU time")
    with tempfile.TemporaryDirectory(prefix="bench_strut_step_") as tmp:
        work = Path(tmp)
        road_file = work / "road.txt"
        road_file.write_text("".join(f"{z!r} {v!r}\n" for z, v, _ in (road(k * H) for k in range(steps + 1))))
        exe = str(compile_host(work))
        commands = {name: [exe, *host_arguments(folder, work / f"fmu{i}", road_file, steps, build=i == 0)]
                    for i, (name, folder) in enumerate(builds.items())}
        results = {name: [] for name in builds}
        for _ in range(args.rounds):
            for name, command in commands.items():
                results[name].append(run_host(command, args.repeat))
        for name, command in commands.items():
            best = {key: min(r[key] for r in results[name]) for key in ("coupled_cpu_seconds", "strut_cpu_seconds")}
            report(f"{name} ({builds[name]})", best, instructions(command, work) if args.callgrind else None,
                   t_end, steps)


if __name__ == "__main__":
    main()
