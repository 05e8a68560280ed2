"""``strut-cosim``: the command line. Each subcommand calls one library function.

Only what works is exposed: ``run`` and ``validate`` arrive with the harness (issues 4-5).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path


def _demo(args: argparse.Namespace) -> int:
    from .step_demo import run_step_programme  # noqa: PLC0415 - keeps --help fast

    out = Path(args.out)
    summaries = run_step_programme(out, plot=not args.no_plot)
    print(f"{'configuration':26s} {'overshoot':>10s} {'extrema':>8s} {'f_damped':>9s} {'F_peak':>8s}")
    for s in summaries:
        f = "   -   " if math.isnan(s.damped_frequency_Hz) else f"{s.damped_frequency_Hz:6.2f} Hz"
        print(f"{s.configuration:26s} {s.peak_overshoot_mm:7.1f} mm {s.extrema_after_step:8d} {f:>9s} "
              f"{s.peak_force_kN:5.1f} kN")
    print(f"wrote {out / 'step_response.csv'}, {out / 'step_summary.md'}"
          + ("" if args.no_plot else f", {out / 'step_response.png'}"))
    return 0


def _build(args: argparse.Namespace) -> int:
    from . import build  # noqa: PLC0415 - pythonfmu and fmpy load only when building

    return build.run(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="strut-cosim",
        description="Semi-active hydro-pneumatic strut (Giliomee 2005): simulation and validation.")
    sub = parser.add_subparsers(dest="command", required=True)
    build = sub.add_parser("build", help="build the HydroPneumaticStrut and SprungMassRig FMUs into build/fmu/")
    build.add_argument("--out", type=Path, default=Path("build") / "fmu", help="FMU folder (default: build/fmu/)")
    build.set_defaults(func=_build)
    demo = sub.add_parser("demo", help="the seed's 30 mm step on the SDOF rig in its four passive states")
    demo.add_argument("--out", default="out", help="results folder (default: out/)")
    demo.add_argument("--no-plot", action="store_true", help="skip the figure")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except Exception as exc:  # report, never a traceback for a user error
        from strut_physics import StrutModelError  # noqa: PLC0415

        if isinstance(exc, (StrutModelError, OSError)):
            print(f"strut-cosim {args.command}: error: {exc}", file=sys.stderr)
            return 1
        raise


if __name__ == "__main__":
    sys.exit(main())
