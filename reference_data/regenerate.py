"""Regenerate the reference traces of this folder: the seed's test programme, simulated.

    python reference_data/regenerate.py                 # every case (a few minutes)
    python reference_data/regenerate.py step-30_spring-off_damper-off sweep_spring-on_damper-on

Writes ``cases/<name>.csv.gz`` with its sidecar, ``programme.csv`` (the index of cases) and
``seed_results.csv`` (the seed's reported numbers). The outputs in the traces are SIMULATED by
this version of the FMUs, for regression; regenerate them only after a change that is meant to
alter the physics, and say so in the changelog.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from cosim.validation import programme
from cosim.fmu.hosting import RIG, STRUT, ensure_built
from cosim.seed.reported import seed_results_frame

HERE = Path(__file__).resolve().parent


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", help="case names (default: all); see programme.csv")
    parser.add_argument("--fmu-dir", default=str(Path("build") / "fmu"), help="FMU folder; built there if missing")
    args = parser.parse_args(argv)
    specs = [programme.case(name) for name in args.cases] if args.cases else list(programme.CASES)
    paths = ensure_built(Path(args.fmu_dir))
    for i, spec in enumerate(specs, 1):
        started = time.perf_counter()
        path = programme.write_case(spec, HERE / "cases", paths[STRUT], paths[RIG])
        print(f"[{i}/{len(specs)}] {path.relative_to(HERE)} ({time.perf_counter() - started:.1f} s)", flush=True)
    programme.write_index(HERE)
    seed_results_frame().to_csv(HERE / "seed_results.csv", index=False)
    print(f"wrote {HERE / 'programme.csv'}, {HERE / 'seed_results.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
