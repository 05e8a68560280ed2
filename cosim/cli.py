"""``strut-cosim``: the command line. Each subcommand calls one library function."""

from __future__ import annotations

import argparse
import itertools
import os
import sys
from pathlib import Path

from strut_physics import StrutModelError

from cosim.common import interrupt
from cosim.common.files import sha256_of, writable_folder
from cosim.harness.controllers import DAMPER_SETTINGS, SPRING_SETTINGS
from cosim.inputs.protocols import PROTOCOLS


def _demo(args: argparse.Namespace) -> int:
    from cosim.seed.report import exit_status, run_demo, summary_line  # noqa: PLC0415 - keeps --help fast

    writable_folder(args.out)
    studies = None
    if args.studies:
        from cosim.studies.seed_questions import run_seed_studies  # noqa: PLC0415 - pandas, the sweep machinery

        def studies(out, progress, fmu_dir, flavour):
            return run_seed_studies(out, args.jobs, fmu_dir, flavour, progress)
    report, findings, errors = run_demo(Path(args.out), Path(args.fmu_dir),
                                        progress=not args.quiet and sys.stderr.isatty(), flavour=_flavour(args),
                                        studies=studies)
    print(f"{summary_line(findings, errors)}. Wrote {report}")
    if args.vehicle and not interrupt.requested():
        errors = errors + _demo_vehicle(args)
    if interrupt.requested():
        print("strut-cosim demo: interrupted: the report covers the stages that ran", file=sys.stderr)
        return interrupt.EXIT_CODE
    return exit_status(findings, errors, strict=args.strict)


def _demo_vehicle(args: argparse.Namespace) -> list[str]:
    """``demo --vehicle``: the vehicle studies under <out>/vehicle/; the error, if they fail to run."""
    from cosim.studies.vehicle_report import claim_line, run_vehicle_studies  # noqa: PLC0415 - scipy, fmpy

    print("vehicle studies: ride and handling of the Vehicle4x4 system, every valve setting ...")
    try:
        path, data = run_vehicle_studies(Path(args.out), Path(args.fmu_dir), _flavour(args), args.jobs,
                                         progress=not args.quiet and sys.stderr.isatty())
    except (StrutModelError, OSError, ValueError, RuntimeError) as exc:
        print(f"strut-cosim demo --vehicle: {type(exc).__name__}: {exc}", file=sys.stderr)
        return [f"vehicle studies: {exc}"]
    print(f"{claim_line(data)}. Wrote {path} ({data['wall_s']:.0f} s)")
    return []


def _polytropic(args: argparse.Namespace) -> int:
    from cosim.seed.report import write_polytropic_report  # noqa: PLC0415 - pandas, fmpy load here

    out = writable_folder(args.out)
    try:
        report, files = write_polytropic_report(out, progress=not args.quiet and sys.stderr.isatty(),
                                                fmu_dir=Path(args.fmu_dir), flavour=_flavour(args))
    except RuntimeError as exc:  # an FMU failed in a run: its case and message
        print(f"strut-cosim polytropic: error: {exc}", file=sys.stderr)
        return 1
    print(report.read_text(encoding="utf-8"))
    print("wrote " + ", ".join(str(p) for p in [*files, report]))
    return 0


def parse_parameter(text: str) -> tuple[str, object]:
    """NAME=VALUE on the command line: an integer, a number, true/false, or else a string."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"--param {text!r}: expected NAME=VALUE, e.g. T_ambient=300")
    if value.strip().lower() in ("true", "false"):
        return name.strip(), value.strip().lower() == "true"
    for kind in (int, float):
        try:
            return name.strip(), kind(value)
        except ValueError:
            pass
    return name.strip(), value


def _choices(text: str, known: list[str], option: str) -> list[str]:
    """A comma-separated list of valve settings, e.g. ``off,on,karnopp``."""
    values = [v.strip() for v in text.split(",") if v.strip()]
    unknown = [v for v in values if v not in known]
    if unknown or not values:
        raise argparse.ArgumentTypeError(f"{option} {text!r}: {unknown or 'nothing'} not in {known}")
    return values


def _run_system(args: argparse.Namespace) -> int:
    from cosim.fmu.ssp import SspError  # noqa: PLC0415 - lxml, fmpy
    from cosim.harness.system import run_system_case  # noqa: PLC0415

    if not args.protocol:
        print("strut-cosim run: --system FILE.ssp takes its roads from --protocol NAME", file=sys.stderr)
        return 1
    try:
        written = run_system_case(Path(args.system), args.protocol, writable_folder(args.out), args.t_end)
    except SspError as exc:
        print(f"strut-cosim run: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {written}")
    return 0


def _interface(args: argparse.Namespace) -> dict:
    """The hosting options of run and validate: --interface, --fmi, --rtol."""
    return {"interface": args.interface, "fmi": args.fmi, "rtol": args.rtol}


def _interfaces_said(info) -> str:
    """Which interface each FMU ran, when one is not co-simulation (nothing is silent)."""
    if set(info.interfaces.values()) <= {"cs"}:
        return ""
    said = [f"{role} Model Exchange (fmpy's CVode, rtol {info.rtol:g}, events at the valve switches)" if how == "me"
            else f"{role} co-simulation (a body FMU runs co-simulation under --interface me)"
            for role, how in info.interfaces.items()]
    return "; " + ", ".join(said)


def _run(args: argparse.Namespace) -> int:
    if args.system:  # before the runner's imports (pandas, plots), which a system run does not need
        return _run_system(args)
    from cosim.harness.runner import format_summary, run_case, run_configurations  # noqa: PLC0415 - pandas, fmpy

    writable_folder(args.out)
    settings = dict(mode=args.mode, h=args.step, t_end=args.t_end, parameters=[*_params_file(args), dict(args.param)],
                    fmt=args.format,
                    progress=not args.quiet and sys.stderr.isatty(), fmu_dir=Path(args.fmu_dir),
                    flavour=_flavour(args), **_interface(args))
    springs, dampers = args.spring or [None], args.damper or [None]
    if len(springs) * len(dampers) > 1:
        pairs = [(s or "off", d or "off") for s, d in itertools.product(springs, dampers)]
        outcomes = run_configurations(pairs, trace=args.trace, protocol=args.protocol, name=args.name,
                                      out=Path(args.out), plot=not args.no_plot, **settings)
    else:
        outcome = run_case(trace=args.trace, protocol=args.protocol, spring=springs[0], damper=dampers[0],
                           out=Path(args.out), name=args.name, plot=not args.no_plot, **settings)
        label = "" if springs[0] is None and dampers[0] is None else f"spring {springs[0] or 'off'}, " \
            f"damper {dampers[0] or 'off'}"
        outcomes = {label: outcome}
    failed = 0
    written: list[Path] = []
    for label, outcome in outcomes.items():
        result = outcome.result
        info = result.info
        print(f"{info.mode} run, {info.description}{': ' + label if label else ''}: {len(result.frame)} points "
              f"at h = {info.h:g} s" + _interfaces_said(info))
        for message in info.warnings:
            print(f"strut-cosim run: warning: {message}", file=sys.stderr)
        print(format_summary(outcome))
        written += [p for p in outcome.files if p not in written]
        if result.interrupted:
            kept = "results up to that time are written" if outcome.files else "nothing ran, nothing is written"
            print(f"strut-cosim run: {label + ': ' if label else ''}interrupted at t = {result.failure.time:.6g} s "
                  f"({kept})", file=sys.stderr)
        elif not result.ok:
            failed += 1
            f = result.failure
            print(f"strut-cosim run: error: {label + ': ' if label else ''}{f.instance} failed in {f.call} at "
                  f"t = {f.time:.6g} s: {f.message} (results up to that time are written)", file=sys.stderr)
    if written:
        print("wrote " + ", ".join(str(p) for p in written))
    if interrupt.requested():
        return interrupt.EXIT_CODE
    return 1 if failed else 0


def _params_file(args: argparse.Namespace) -> list[dict]:
    """``--params FILE`` as a parameter layer (below ``--param``, above a trace's sidecar)."""
    from cosim.harness.parameters import load_parameters_file  # noqa: PLC0415 - keeps --help fast

    return [load_parameters_file(args.params)] if args.params else []


def _executor(args: argparse.Namespace):
    from cosim.common.executors import ExecutorSpec  # noqa: PLC0415 - keeps --help fast

    spec = ExecutorSpec.from_options(args.executor, args.jobs, args.scheduler)
    if spec.kind == "dask":
        try:
            import distributed  # noqa: F401, PLC0415 - optional: only for --executor dask
        except ImportError:
            raise ValueError("--executor dask needs dask.distributed: pip install "
                             "'hydropneumatic-strut-fmu[cluster]'") from None
    return spec


def _validate(args: argparse.Namespace) -> int:
    from cosim.validation import validate  # noqa: PLC0415 - pandas, fmpy load here

    executor = _executor(args)
    params = _params_file(args)
    folder = Path(args.folder) if args.folder else validate.packaged_reference_data()
    out = writable_folder(args.out)
    results, found = validate.validate_folder(folder, Path(args.fmu_dir), out, jobs=args.jobs,
                                              progress=not args.quiet and sys.stderr.isatty(), keep=args.keep,
                                              include_simulated=args.include_simulated, flavour=_flavour(args),
                                              executor=executor, parameters=params, **_interface(args))
    simulated = [p for p, why in found.skipped if "simulated" in why]
    if simulated:
        print(f"strut-cosim validate: skipped {len(simulated)} trace(s) of simulated results (provenance.kind "
              f"simulated, e.g. {simulated[0]}); --include-simulated runs them", file=sys.stderr)
    if not results:
        if interrupt.requested():
            return interrupt.EXIT_CODE
        print(f"strut-cosim validate: error: no cases in {folder}: a case is a trace file (.csv, .csv.gz, "
              f".parquet) with a sidecar (.json or .toml) of the same stem", file=sys.stderr)
        return 1
    print(validate.format_table(results))
    junit = validate.write_junit(results, out / "junit.xml")
    summary = validate.write_markdown(results, out / "validation.md", folder, found.skipped)
    failing, absent = validate.failing_cases(results), validate.not_applicable(results)
    print(validate.met_summary(results))
    print(f"{len(results)} cases: {len(results) - failing - absent} pass, {failing} fail"
          + (f", {absent} not applicable" if absent else "") + f". Wrote {junit}, {summary}"
          + (f" and the failing cases' results in {out / 'runs'}" if failing else ""))
    if interrupt.requested():
        print(f"strut-cosim validate: interrupted after {len(results)} of {len(found.cases)} cases", file=sys.stderr)
        return interrupt.EXIT_CODE
    return validate.exit_code(results)


def _sweep(args: argparse.Namespace) -> int:
    from cosim.studies.spec import load_study  # noqa: PLC0415 - pandas, fmpy load here
    from cosim.studies.sweep import format_outcome, run_sweep  # noqa: PLC0415

    executor = _executor(args)
    load_study(args.spec)  # refused before anything else if it cannot run
    out = writable_folder(args.out)
    outcome = run_sweep(args.spec, out, executor, Path(args.fmu_dir), _flavour(args),
                        progress=not args.quiet and sys.stderr.isatty(), plot=not args.no_plot)
    print(format_outcome(outcome))
    print("wrote " + ", ".join(str(p) for p in outcome.files))
    if interrupt.requested():
        print(f"strut-cosim sweep: interrupted: {len(outcome.missing)} cases left; the same command finishes them",
              file=sys.stderr)
        return interrupt.EXIT_CODE
    return 1 if outcome.failed or outcome.missing else 0


def _calibrate(args: argparse.Namespace) -> int:
    from cosim.studies.calibrate import calibrate, format_calibration, parse_fit  # noqa: PLC0415 - scipy, fmpy

    executor = _executor(args)
    fits = [parse_fit(text) for text in args.fit]
    signals = [s.strip() for s in args.signals.split(",") if s.strip()]
    params = _params_file(args)
    out = writable_folder(args.out)
    if args.targets is not None:
        return _calibrate_targets(args, fits, params, out, executor)
    if not fits:
        raise ValueError("calibrate: give at least one --fit NAME (or --targets FILE.toml with a [fit] table)")
    result = calibrate(args.traces, fits, signals, out, executor=executor, fmu_dir=Path(args.fmu_dir),
                       flavour=_flavour(args), parameters=params, progress=not args.quiet and sys.stderr.isatty(),
                       max_runs=args.max_runs)
    print(format_calibration(result))
    print("wrote " + ", ".join(str(p) for p in result.files))
    if interrupt.requested():
        return interrupt.EXIT_CODE
    return 0 if result.success else 1


def _calibrate_targets(args: argparse.Namespace, fits, params, out, executor) -> int:
    from cosim.studies.calibrate import format_calibration  # noqa: PLC0415 - scipy, fmpy
    from cosim.studies.targets import calibrate_targets, format_targets  # noqa: PLC0415 - scipy, fmpy

    if args.traces:
        raise ValueError("calibrate: --targets fits to reported numbers; give trace files or --targets, not both")
    result = calibrate_targets(args.targets, out, fits, executor=executor, fmu_dir=Path(args.fmu_dir),
                               flavour=_flavour(args), parameters=params,
                               progress=not args.quiet and sys.stderr.isatty(), max_runs=args.max_runs)
    print(format_calibration(result))
    print(format_targets(out / "calibration.json"))
    print("wrote " + ", ".join(str(p) for p in result.files))
    if interrupt.requested():
        return interrupt.EXIT_CODE
    return 0 if result.success else 1


def _print_native(native, version: str, prefix: str, linux: str, checks: str) -> None:
    """A native FMU as built: its hash and checks, and what each binary exports (the build has
    checked that list against the standard's) and, on Linux, needs."""
    print(f"built {native.fmu}  ({version}sha256 {sha256_of(native.fmu)[:16]}; {checks}: no problems)")
    for binary in native.binaries:
        extra = f"; needs {', '.join(binary.needed)}, GLIBC {binary.glibc} at most" if binary.platform == linux else ""
        print(f"  {binary.platform}: exports the {len(binary.exported)} {prefix} functions and nothing else{extra}")


def _build(args: argparse.Namespace) -> int:
    from cosim.fmu import build  # noqa: PLC0415 - pythonfmu and fmpy load only when building
    from cosim.fmu.compliance import fmutool_path  # noqa: PLC0415

    checks = "fmpy validate" + (", fmutool -check" if fmutool_path() else "")
    if args.system:
        from cosim.fmu.ssp import build_system  # noqa: PLC0415 - lxml

        flavour = "python" if args.flavour == "python" else "native"
        # --fmi both (the default): the FMI 2.0 file, and the FMI 3.0 one beside it for the native flavour.
        if args.fmi == "both":
            versions = (2, 3) if flavour == "native" else (2,)
        else:
            versions = (int(args.fmi),)
        try:
            for fmi in versions:
                print(f"built {build_system(args.system, Path(args.out).parent, flavour, fmi)}  ({checks} on each FMU)")
        except (build.BuildError, ValueError) as exc:
            print(f"strut-cosim build: {exc}", file=sys.stderr)
            return 1
        return 0
    try:
        built = build.build_flavours(Path(args.out), args.flavour, build.parse_platforms(args.platforms), args.fmi)
    except build.BuildError as exc:
        print(f"strut-cosim build: {exc}", file=sys.stderr)
        return 1
    for path in built.python:
        print(f"built {path}  (sha256 {sha256_of(path)[:16]}; {checks}: no problems)")
    for native in built.native:
        _print_native(native, "", "fmi2", "linux64", checks)
    for native in built.native_fmi3:
        _print_native(native, "FMI 3.0; ", "fmi3", "x86_64-linux", checks)
    for note in built.notes:
        print(f"note: {note}", file=sys.stderr)
    if not fmutool_path():
        print("note: fmutool is not installed, so only fmpy validate ran (pip install fmu-manipulation-toolbox)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="strut-cosim",
        description="Semi-active hydro-pneumatic strut (Giliomee 2005): simulation and validation.")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (_add_build, _add_run, _add_validate, _add_demo, _add_polytropic, _add_sweep, _add_calibrate):
        add(sub)
    return parser


def _add_build(sub) -> None:
    build = sub.add_parser("build", help="build the HydroPneumaticStrut and SprungMassRig FMUs into build/fmu/")
    build.add_argument("--out", type=Path, default=Path("build") / "fmu",
                       help="FMU folder (default: build/fmu/); the FMUs go to <out>/native/ (FMI 2.0), "
                       "<out>/native-fmi3/ (FMI 3.0) and <out>/python/ (FMI 2.0 co-simulation only)")
    build.add_argument("--flavour", choices=("native", "python", "both"), default="both",
                       help="native (C, no Python at run time), python (pythonfmu; runs CoolProp) or both (default)")
    build.add_argument("--fmi", choices=("2", "3", "both"), default="both",
                       help="the native flavour's FMI versions: 2 (native/), 3 (native-fmi3/) or both (default); "
                       "the python flavour is FMI 2.0 co-simulation only")
    build.add_argument("--platforms", default="",
                       help="native binaries to cross-compile beside linux64 (ziglang package): win64,darwin64")
    build.add_argument("--system", help="a system of FMUs as SSP instead: rig, quarter-car or vehicle; writes "
                       "<out>/../ssp/<System>.ssp with FMI 2.0 FMUs and, under --fmi 3 or both, "
                       "<System>-fmi3.ssp with FMI 3.0 ones (build/ssp/ by default; libcosim runs the FMI 2.0 file "
                       "only)")
    build.set_defaults(func=_build)


def _add_fmu_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--fmu-dir", default=str(Path("build") / "fmu"),
                        help="FMU folder (default build/fmu/): <dir>/native/, <dir>/python/; built there if missing")
    parser.add_argument("--flavour", choices=["native", "python"],
                        help="the FMUs' flavour: native (C; default, the python flavour without a C compiler) or "
                             "python (pythonfmu; needed for gas_model=coolprop)")


def _add_interface_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--interface", choices=["cs", "me"], default="cs",
                        help="the strut FMU's FMI interface: cs (co-simulation, its RK4; default) or me (Model "
                        "Exchange, integrated by fmpy's CVode; valve commands switched in event mode). A body FMU "
                        "(SDOF, quarter car) runs co-simulation either way, and the run says so")
    parser.add_argument("--fmi", type=int, choices=[2, 3], default=2,
                        help="FMI version of the FMU files: 2 (default, <fmu-dir>/native/) or 3 "
                        "(<fmu-dir>/native-fmi3/; build them with strut-cosim build)")
    parser.add_argument("--rtol", type=float, help="CVode's relative tolerance under --interface me (default 1e-8; "
                        "the absolute one is rtol times each state's nominal)")


def _flavour(args: argparse.Namespace) -> str:
    from cosim.fmu.hosting import resolve_flavour  # noqa: PLC0415 - fmpy loads only for a command that runs

    return resolve_flavour(args.flavour)


def _add_run(sub) -> None:
    run = sub.add_parser("run", help="one co-simulation from a trace file or a named protocol",
                         description="Drive the strut FMU from a trace file (rig mode: strut displacement x; "
                         "SDOF mode: actuator displacement z_road under the rig FMU) or a protocol of the seed's "
                         "test programme, with recorded valve signals, a passive setting or a control law.")
    source = run.add_mutually_exclusive_group(required=True)
    source.add_argument("trace", nargs="?", type=Path, help="trace file (CSV or Parquet, with its sidecar)")
    source.add_argument("--protocol", choices=list(PROTOCOLS), help="a protocol of the seed's test programme")
    run.add_argument("--mode", choices=["sdof", "rig", "quarter-car"],
                     help="default: from the sidecar, else sdof if the trace has z_road, else rig; quarter-car: the "
                     "strut between body and wheel of the QuarterCar FMU, its tyre on the road (an SDOF protocol's "
                     "road, or a trace's z_road)")
    spring_known, damper_known = SPRING_SETTINGS, DAMPER_SETTINGS
    run.add_argument("--spring", type=lambda text: _choices(text, spring_known, "--spring"),
                     help=f"spring valve: {', '.join(spring_known)}; a comma-separated list runs each and compares "
                     "them; default: the trace's spring_cmd, else off")
    run.add_argument("--damper", type=lambda text: _choices(text, damper_known, "--damper"),
                     help=f"damper valve: {', '.join(damper_known)}; a list as for --spring; default: the trace's "
                     "damper_cmd, else off")
    run.add_argument("--system", metavar="FILE.ssp", help="run a system of FMUs from its .ssp (wiring from the "
                     "SSD), its roads from --protocol")
    run.add_argument("--step", type=float, default=1e-3, help="communication step [s] (default 0.001)")
    run.add_argument("--t-end", type=float, help="simulated time [s] (default: the whole trace or protocol)")
    run.add_argument("--param", type=parse_parameter, action="append", default=[], metavar="NAME=VALUE",
                     help="a parameter of whichever FMU has it, repeatable (e.g. --param gas_model=polytropic, "
                     "--param m=2500); strut.NAME or rig.NAME where both have it")
    _add_params_file(run)
    run.add_argument("--out", default="out", help="results folder (default: out/)")
    run.add_argument("--name", help="file stem of the results (default: the protocol or the trace's stem + _sim)")
    run.add_argument("--format", choices=["csv", "parquet"], default="csv", help="results file format")
    _add_fmu_options(run)
    _add_interface_options(run)
    run.add_argument("--no-plot", action="store_true", help="skip the figure")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=_run)


def _add_validate(sub) -> None:
    check = sub.add_parser("validate", help="run a folder of traces against their tolerances (exit code: the "
                           "number of failing cases, capped at 100)",
                           description="Run every trace with a sidecar under FOLDER through the FMUs, compare the "
                           "measured (or reference) channels in tolerance tubes and by statistics, print a table, "
                           "write junit.xml and validation.md. See docs/validation.md.")
    check.add_argument("folder", nargs="?", help="folder or single trace (default: the reference cases shipped "
                       "with the package, the clone's reference_data/)")
    check.add_argument("--out", default=str(Path("out") / "validate"), help="report folder (default: out/validate/)")
    _add_executor_options(check)
    _add_params_file(check)
    _add_fmu_options(check)
    _add_interface_options(check)
    check.add_argument("--keep", action="store_true", help="write every case's simulated results, not only the "
                       "failing ones'")
    check.add_argument("--include-simulated", action="store_true", help="also run traces whose sidecar says "
                       "provenance.kind simulated (a harness run's results); skipped by default")
    check.add_argument("--quiet", action="store_true", help="no progress bar")
    check.set_defaults(func=_validate)


def _add_params_file(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--params", type=Path, metavar="FILE",
                        help="a JSON or TOML table of parameters (NAME = VALUE, as for --param; what `strut-cosim "
                        "calibrate` writes): above a trace's sidecar, below --param")


def _add_executor_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1: this process; the "
                        "machine's cores at most make sense)")
    parser.add_argument("--executor", choices=["local", "dask"], help="local processes (default) or a local Dask "
                        "cluster of --jobs workers (pip install 'hydropneumatic-strut-fmu[cluster]')")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786 "
                        "(implies --executor dask)")


def _add_sweep(sub) -> None:
    sweep = sub.add_parser("sweep", help="a study: grid, Latin hypercube or Monte Carlo over parameters, controllers, "
                           "road realisations and speeds; a Parquet dataset of results, resumable",
                           description="Run the cases of a study spec (TOML, see docs/studies.md) and write "
                           "<out>/<name>/results.parquet, one row per case, with figures and a sensitivity ranking. "
                           "A re-run skips the cases already done.")
    sweep.add_argument("spec", type=Path, help="the study spec (TOML)")
    sweep.add_argument("--out", default="out", help="results folder (default: out/); the study's go to <out>/<name>/")
    _add_executor_options(sweep)
    _add_fmu_options(sweep)
    sweep.add_argument("--no-plot", action="store_true", help="skip the figures")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.set_defaults(func=_sweep)


def _add_calibrate(sub) -> None:
    cal = sub.add_parser("calibrate", help="least-squares fit of parameters to measured traces; calibration.json and "
                         "a parameters file for run and validate (--params)",
                         description="Fit the named parameters to one or more traces by least squares on the chosen "
                         "channels (residuals weighted by the sidecar's tolerances, else by the channel's RMS), with "
                         "the Jacobian's columns run in parallel. See docs/studies.md.")
    cal.add_argument("traces", nargs="*", type=Path, help="trace files (CSV or Parquet, with their sidecars)")
    cal.add_argument("--targets", type=Path, metavar="FILE.toml",
                     help="fit to reported numbers instead of traces: cases, metrics and values (docs/studies.md)")
    cal.add_argument("--fit", action="append", default=[], metavar="NAME[=LOW:HIGH]",
                     help="a parameter to fit, repeatable, with optional bounds (e.g. --fit p_static=8e6:11e6)")
    cal.add_argument("--signals", default="F", help="channels to fit, comma-separated (default F)")
    cal.add_argument("--max-runs", type=int, default=200,
                     help="most FMU runs per trace, or per target with --targets (default 200)")
    cal.add_argument("--out", default=str(Path("out") / "calibrate"), help="results folder (default out/calibrate/)")
    _add_params_file(cal)
    _add_executor_options(cal)
    _add_fmu_options(cal)
    cal.add_argument("--quiet", action="store_true", help="no progress bar")
    cal.set_defaults(func=_calibrate)


def _add_demo(sub) -> None:
    demo = sub.add_parser("demo", help="the main job: the seed's test programme on the FMUs, and out/report.md "
                          "with each result beside the seed's", description="Build the FMUs if needed, run the "
                          "seed's steps, Belgian paving, sine sweep, ride-height and polytropic programme, and write "
                          "out/report.md with the figures. Exit code 1 if a stage fails to run (with --strict, "
                          "also if a result does not reproduce).")
    demo.add_argument("--out", default="out", help="results folder (default: out/)")
    _add_fmu_options(demo)
    demo.add_argument("--strict", action="store_true", help="exit 1 when a result does not reproduce")
    demo.add_argument("--quiet", action="store_true", help="no progress bars")
    demo.add_argument("--studies", action="store_true",
                      help="also the seed's questions at scale (several minutes): the ride-height raise over 50 roads, "
                           "the Karnopp gain against the damper contrast, the step frequency against tau_thermal; "
                           "results under <out>/studies/ (a re-run reuses finished cases)")
    demo.add_argument("--vehicle", action="store_true",
                      help="also the vehicle studies (96 runs, about 2 minutes of CPU): ride on Belgian paving and ISO "
                           "8608 C and D roads, the ISO 3888-1 double lane change at 30-60 km/h, for the four valve "
                           "states, ride-mode control and the combined strategy; the seed's claim checked; results "
                           "under <out>/vehicle/")
    demo.add_argument("--jobs", type=int, default=2, help="worker processes for --studies and --vehicle (default 2)")
    demo.set_defaults(func=_demo)


def _add_polytropic(sub) -> None:
    poly = sub.add_parser("polytropic", help="the polytropic-exponent study alone: Figure 3-13 and Table 3-1 on the "
                          "strut FMU", description="Run the strut FMU alone on the characterisation rig's charge "
                          "through sines of 0.25-4 Hz and 10-30 mm, fit the polytropic exponent, compare the real gas "
                          "with the anelastic model, and write the tables, figures and polytropic_report.md. See "
                          "docs/polytropic.md.")
    poly.add_argument("--out", default="out", help="results folder (default: out/)")
    _add_fmu_options(poly)
    poly.add_argument("--quiet", action="store_true", help="no progress bars")
    poly.set_defaults(func=_polytropic)


def main(argv: list[str] | None = None) -> int:
    """Run one subcommand; Ctrl-C while it runs stops it at a safe point (exit code 130)."""
    args = build_parser().parse_args(argv)
    interrupt.clear()
    with interrupt.deferred():
        try:
            return args.func(args)
        except interrupt.Interrupted:
            print(f"strut-cosim {args.command}: interrupted before anything ran", file=sys.stderr)
            return interrupt.EXIT_CODE
        except Exception as exc:  # report, never a traceback for a user error
            if isinstance(exc, (StrutModelError, OSError, ValueError)):
                print(f"strut-cosim {args.command}: error: {exc}", file=sys.stderr)
                return 1
            raise


def entry_point() -> None:
    """The ``strut-cosim`` console script: :func:`main`, then leave without interpreter teardown.

    Everything is written and flushed by then. Skipping teardown guards against a rare abort in
    it ("corrupted double-linked list", about 1 in 8 demo runs here) that comes from native state
    the pythonfmu FMUs leave in the host (upstream pythonfmu #228 reports the same after fmpy
    simulations); its cause is not known, and without this a finished run could end with exit
    code 134.
    """
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    entry_point()
