"""The strut through FMI 2.0 Model Exchange on fmpy's CVode, beside its co-simulation, on the
Belgian paving.

    python benchmarks/bench_model_exchange.py [--repeat 1] [--rtol 1e-8] [--fmu-dir build/fmu]

The common case of benchmarks/README.md: 14.4 s of the seed's Belgian paving at 25 km/h, strut
(BWR gas, damper on, spring off), 1 ms communication steps, native FMUs, through the harness
(``cosim.harness.master.simulate``):

- SDOF, co-simulation: strut and rig FMUs, both co-simulation (the harness's default);
- SDOF, strut ME: the strut through Model Exchange (``--interface me``), the rig co-simulation;
- strut alone, co-simulation / ME: the strut on the x, v and valve signals the SDOF co-simulation
  recorded (rig mode, a trace-driven run);
- strut alone on x only: the same without the recorded v, so the master holds each step at the
  secant's rate and x lands on the next sample: no jump of x at the communication points, so no
  event there (with v recorded, ``x_k + v_k h`` misses ``x_k+1`` by the curvature, and the ME strut
  takes each such jump as an event, as the co-simulation step corrects for it: a CVode restart per
  step).

Each row: simulated seconds per wall-clock second and per CPU second of this process (the CPU
figure is the one the machine's load does not change), CVode's calls into the FMU (derivatives
and event indicators) and the events, and the strut force's largest deviation from the same
set-up in co-simulation (the row above it), as a share of its range. Best of the repeats, instantiation included.
This is a benchmark, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "fmu_src"))

from cosim.common.machine import machine  # noqa: E402
from cosim.fmu.hosting import ensure_built  # noqa: E402
from cosim.fmu.model_exchange import DEFAULT_RTOL  # noqa: E402
from cosim.harness.case import RunSetup  # noqa: E402
from cosim.harness.master import simulate  # noqa: E402
from cosim.inputs.motion import CommandSchedule, SampledMotion, SignalMotion  # noqa: E402
from cosim.inputs.signals import random_road  # noqa: E402


def timed(paths, setup: RunSetup, repeat: int):
    """The last result and the best wall-clock and CPU seconds of ``repeat`` runs."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = simulate(paths, setup)
        wall = min(wall, time.perf_counter() - start)
        cpu = min(cpu, time.process_time() - start_cpu)
    return result, wall, cpu


def strut_alone(frame, h: float, rates: bool = True) -> RunSetup:
    """The strut on the x (and v, with ``rates``) and valve commands a coupled run recorded (rig mode)."""
    t = frame["time"].to_numpy()
    motion = SampledMotion(t, frame["x"].to_numpy(), frame["v"].to_numpy() if rates else None,
                           "the SDOF co-simulation's x, v")
    commands = {name: CommandSchedule.from_samples(t, frame[name].to_numpy()) for name in ("spring_cmd", "damper_cmd")}
    return RunSetup("rig", motion, float(t[-1]), h, float(t[0]), commands, description="strut alone")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--rtol", type=float, default=DEFAULT_RTOL,
                        help=f"CVode's relative tolerance (default {DEFAULT_RTOL:g}, the harness's)")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    args = parser.parse_args()
    paths = ensure_built(args.fmu_dir, "native")
    road = random_road(25.0)
    h = 1e-3
    sdof = RunSetup("sdof", SignalMotion(road), road.duration, h, commands={"damper_cmd": CommandSchedule.constant(1)})
    print(f"machine: {machine()}")
    print(f"Belgian paving at 25 km/h, {road.duration:g} s simulated, 1 ms steps, BWR, damper on, native FMUs, "
          f"CVode rtol {args.rtol:g}, best of {args.repeat}")
    reference, *cs_times = timed(paths, sdof, args.repeat)
    alone = strut_alone(reference.frame, h)
    rows = {"SDOF, co-simulation": (sdof, reference, cs_times)}
    rows["SDOF, strut ME, rig co-simulation"] = (sdof.but(interface="me", rtol=args.rtol), reference, None)
    alone_cs, *alone_times = timed(paths, alone, args.repeat)
    rows["strut alone, co-simulation"] = (alone, alone_cs, alone_times)
    rows["strut alone, ME"] = (alone.but(interface="me", rtol=args.rtol), alone_cs, None)
    secant = strut_alone(reference.frame, h, rates=False)
    secant_cs, *secant_times = timed(paths, secant, args.repeat)
    rows["strut alone on x only, co-simulation"] = (secant, secant_cs, secant_times)
    rows["strut alone on x only, ME"] = (secant.but(interface="me", rtol=args.rtol), secant_cs, None)
    for name, (setup, against, times) in rows.items():
        result, wall, cpu = (against, *times) if times is not None else timed(paths, setup, args.repeat)
        F, F_cs = result.frame["F"].to_numpy(), against.frame["F"].to_numpy()
        n = min(len(F), len(F_cs))
        deviation = np.abs(F[:n] - F_cs[:n]).max() / np.ptp(F_cs)
        beside = "the reference" if times is not None else f"F within {100 * deviation:.3g} % of its range of it"
        print(f"  {name:36s} {road.duration / wall:6.2f} simulated s per wall s, {road.duration / cpu:6.2f} per CPU s"
              f" ({cpu:6.2f} s CPU); {result.info.me_evaluations:7d} FMU evaluations, {result.info.me_events:6d} "
              f"events; {beside}"
              + ("" if result.ok else f"; FAILED at t = {result.failure.time:g} s: {result.failure.message}"))


if __name__ == "__main__":
    main()
