"""The compliance checks every built FMU must pass: ``fmpy validate`` and, where installed,
``fmutool -check`` (fmu-manipulation-toolbox); and the helper that rewrites one member of an FMU."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

from fmpy.validation import validate_fmu

from cosim.fmu.model_description import BuildError


def replace_in_zip(fmu: Path, member: str, data: bytes) -> None:
    """Rewrite one member of an FMU (a zip file) in place."""
    rebuilt = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(rebuilt, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            dst.writestr(item.filename, data if item.filename == member else src.read(item.filename))
    rebuilt.replace(fmu)


def validate(fmu: Path) -> list[str]:
    """The problems ``fmpy validate`` reports (empty: none)."""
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


def check_and_copy(built: Path, out_dir: Path, what: str) -> Path:
    """Check a built ``.fmu`` with fmpy validate and fmutool (a BuildError naming ``what`` and each
    finding), then copy it to ``out_dir/<its name>``; that path. Every build ends here."""
    problems = validate(built)
    if problems:
        raise BuildError(f"{what}: fmpy validate reports:\n  " + "\n  ".join(problems))
    errors = fmutool_check(built)
    if errors:
        raise BuildError(f"{what}: fmutool -check reports:\n  " + "\n  ".join(errors))
    target = Path(out_dir) / Path(built).name
    shutil.copy2(built, target)
    return target
