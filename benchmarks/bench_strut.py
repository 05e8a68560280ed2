"""Speed of the bare strut model: simulated seconds per wall-clock second.

    python benchmarks/bench_strut.py [--seconds 60] [--gas-model bwr] [--repeat 3]

Drives the strut (SDOF-rig parameters, damper fitted) with a two-tone motion and both valves
switching, at 1 ms communication steps, and prints the best of the repeats with the machine.
This is a benchmark, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fmu_src"))

from cosim.common.machine import machine  # noqa: E402
from strut_physics import GAS_MODELS, Strut, StrutParameters  # noqa: E402


def run(seconds: float, gas_model: str, h: float = 1e-3) -> float:
    strut = Strut(StrutParameters(gas_model=gas_model))
    w1, w2 = 2 * math.pi * 1.3, 2 * math.pi * 7.9
    n = int(round(seconds / h))
    start = time.perf_counter()
    for k in range(n):
        t = k * h
        x = 0.03 * math.sin(w1 * t) + 0.005 * math.sin(w2 * t)
        v = 0.03 * w1 * math.cos(w1 * t) + 0.005 * w2 * math.cos(w2 * t)
        strut.outputs(x, v)
        strut.step(t, h, x, v, (k // 2000) % 2, (k // 700) % 2)
    return seconds / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated time per repeat [s]")
    parser.add_argument("--gas-model", choices=GAS_MODELS, action="append",
                        help="gas model(s) to time (default: bwr)")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"bare strut, 1 ms steps, {args.seconds:g} s simulated, best of {args.repeat}")
    for gas in args.gas_model or ["bwr"]:
        ratio = max(run(args.seconds, gas) for _ in range(args.repeat))
        print(f"  {gas:12s} {ratio:8.1f} simulated s per wall-clock s")


if __name__ == "__main__":
    main()
