"""Build the HydroPneumaticStrut and SprungMassRig FMUs (``strut-cosim build``, ``build_fmu.py``).

Two flavours: ``<out>/python/`` (this module) and ``<out>/native/`` (:mod:`cosim.fmu.native_build`).
Steps per FMU of the Python flavour:

1. stage the slave script with copies of :mod:`strut_physics` and :mod:`strut_fmi` beside it;
2. let pythonfmu (pinned 0.7.0) build the FMU from the staged script;
3. rewrite ``modelDescription.xml`` from the variable table: units and ``UnitDefinitions``,
   descriptions, min/max, variability, ``initial``, output dependencies, ``InitialUnknowns``
   (pythonfmu 0.7 writes none of these), then check the value references against the table;
4. refuse the FMU if ``fmpy.validate_fmu`` reports any problem, or if ``fmutool -check``
   (fmu-manipulation-toolbox, installed with the ``test`` extra) reports an error.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import strut_fmi
import strut_physics
from strut_fmi import table as tables

from cosim.fmu.model_description import BuildError, rewrite_model_description  # noqa: F401 - re-exported

DEFAULT_OUT = Path("build") / "fmu"
FLAVOURS = ("native", "python")


@dataclass(frozen=True)
class FmuSpec:
    model_identifier: str
    script: str  # file name in strut_fmi/slaves
    variables: tuple


FMUS = (
    FmuSpec("HydroPneumaticStrut", "hydropneumatic_strut_slave.py", tables.STRUT_VARIABLES),
    FmuSpec("SprungMassRig", "sprung_mass_rig_slave.py", tables.RIG_VARIABLES),
)


def _copy_package(package, dest: Path) -> None:
    src = Path(package.__file__).resolve().parent
    shutil.copytree(src, dest / src.name,
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "slaves"))


def stage(spec: FmuSpec, staging: Path) -> Path:
    """Lay out what goes into the FMU's resources: the script and the two packages.

    The script's name carries a digest of everything staged. pythonfmu imports it under that
    name into the host's interpreter, where the first FMU of a name wins: with the digest,
    two different builds never share a module, and copies of one build share identical code.
    """
    _copy_package(strut_physics, staging)
    _copy_package(strut_fmi, staging)
    source = Path(strut_fmi.__file__).resolve().parent / "slaves" / spec.script
    digest = hashlib.sha256(source.read_bytes())
    for path in sorted(staging.rglob("*.py")):
        digest.update(path.relative_to(staging).as_posix().encode())
        digest.update(path.read_bytes())
    script = staging / f"{source.stem}_{digest.hexdigest()[:12]}.py"
    shutil.copy2(source, script)
    return script


def _replace_in_zip(fmu: Path, member: str, data: bytes) -> None:
    rebuilt = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(rebuilt, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            dst.writestr(item.filename, data if item.filename == member else src.read(item.filename))
    rebuilt.replace(fmu)


def validate(fmu: Path) -> list[str]:
    from fmpy.validation import validate_fmu

    return validate_fmu(str(fmu))


def fmutool_path() -> str | None:
    """fmutool beside this Python (a venv's bin/) or on PATH; None if not installed."""
    return shutil.which("fmutool", path=os.pathsep.join([str(Path(sys.executable).parent),
                                                         os.environ.get("PATH", "")]))


def fmutool_check(fmu: Path) -> list[str] | None:
    """The errors ``fmutool -check`` reports (schema and semantic checks); None if not installed."""
    fmutool = fmutool_path()
    if fmutool is None:
        return None
    run = subprocess.run([fmutool, "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=300)
    errors = [line.split("|", 1)[-1].strip() for line in (run.stdout + run.stderr).splitlines() if "ERROR" in line]
    if run.returncode != 0 and not errors:
        errors = [f"fmutool exited with {run.returncode}"]
    return errors


def build_one(spec: FmuSpec, out_dir: Path) -> Path:
    from pythonfmu.builder import FmuBuilder

    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"build_{spec.model_identifier}_") as tmp:
        staging = Path(tmp) / "staging"
        staging.mkdir()
        script = stage(spec, staging)
        try:
            built = FmuBuilder.build_FMU(
                script, dest=Path(tmp), project_files=[staging / "strut_physics", staging / "strut_fmi"],
                canGetAndSetFMUstate=True, canSerializeFMUstate=True)
        finally:
            # pythonfmu imports the script to read its variables and leaves it behind.
            sys.modules.pop(script.stem, None)
            while str(staging) in sys.path:
                sys.path.remove(str(staging))
        with zipfile.ZipFile(built) as zf:
            xml_text = zf.read("modelDescription.xml")
        _replace_in_zip(built, "modelDescription.xml", rewrite_model_description(xml_text, spec.variables))
        problems = validate(built)
        if problems:
            raise BuildError(f"{spec.model_identifier}: fmpy validate reports:\n  " + "\n  ".join(problems))
        errors = fmutool_check(built)
        if errors:
            raise BuildError(f"{spec.model_identifier}: fmutool -check reports:\n  " + "\n  ".join(errors))
        target = out_dir / f"{spec.model_identifier}.fmu"
        shutil.copy2(built, target)
    return target


def build_all(out_dir: Path = DEFAULT_OUT) -> list[Path]:
    return [build_one(spec, Path(out_dir)) for spec in FMUS]



def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def parse_platforms(text: str | None) -> tuple[str, ...]:
    """``--platforms win64,darwin64``: the native binaries beside linux64 (which is always built)."""
    from cosim.fmu.native_build import PLATFORMS

    names = tuple(p.strip() for p in (text or "").split(",") if p.strip())
    unknown = [p for p in names if p not in PLATFORMS]
    if unknown:
        raise BuildError(f"--platforms {text!r}: {unknown} not in {sorted(PLATFORMS)}")
    return names


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``strut-cosim build`` and ``build_fmu.py``."""
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help="FMU folder (default: build/fmu/); the FMUs go to <out>/native/ and <out>/python/")
    parser.add_argument("--flavour", choices=(*FLAVOURS, "both"), default="both",
                        help="native (C, no Python at run time), python (pythonfmu; runs CoolProp) or both "
                             "(default; without a C compiler only python, with a note)")
    parser.add_argument("--platforms", default="",
                        help="native binaries to cross-compile beside linux64 with the ziglang package, "
                             "comma-separated: win64, darwin64 (x86_64 and arm64 in one file)")


def run(args: argparse.Namespace) -> int:
    flavours = FLAVOURS if args.flavour == "both" else (args.flavour,)
    out = Path(args.out)
    have_fmutool = fmutool_path() is not None
    checks = "fmpy validate" + (", fmutool -check" if have_fmutool else "")
    try:
        platforms = parse_platforms(args.platforms)
        for flavour in flavours:
            if flavour == "python":
                for path in build_all(out / "python"):
                    print(f"built {path}  (sha256 {sha256(path)[:16]}; {checks}: no problems)")
                continue
            from cosim.fmu.native_build import build_native_all, c_compiler

            if c_compiler() is None and args.flavour == "both":
                print("note: no C compiler found (cc or $CC): the native FMUs are not built", file=sys.stderr)
                continue
            for built in build_native_all(out / "native", platforms):
                print(f"built {built.fmu}  (sha256 {sha256(built.fmu)[:16]}; {checks}: no problems)")
                for binary in built.binaries:
                    extra = (f"; needs {', '.join(binary.needed)}, GLIBC {binary.glibc} at most"
                             if binary.platform == "linux64" else "")
                    print(f"  {binary.platform}: exports the 44 fmi2 functions and nothing else{extra}")
    except BuildError as exc:
        print(f"strut-cosim build: {exc}", file=sys.stderr)
        return 1
    if not have_fmutool:
        print("note: fmutool is not installed, so only fmpy validate ran (pip install fmu-manipulation-toolbox)")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="build_fmu.py", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))
