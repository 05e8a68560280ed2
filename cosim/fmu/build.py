"""Build the FMUs of ``strut_fmi/registry.py`` (``strut-cosim build``, ``build_fmu.py``).

Two flavours: ``<out>/python/`` (this module, FMI 2.0 co-simulation only: pythonfmu offers
neither Model Exchange nor FMI 3.0) and the native one, as FMI 2.0 in ``<out>/native/``
(:mod:`cosim.fmu.native_build`) and as FMI 3.0 in ``<out>/native-fmi3/`` (:mod:`cosim.fmu.native_build_fmi3`).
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

import hashlib
import shutil
import sys
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import strut_fmi
import strut_physics
from strut_fmi.registry import FMUS, FmuSpec

from cosim.fmu.compliance import check_and_copy, replace_in_zip
from cosim.fmu.model_description import BuildError, rewrite_model_description
from cosim.fmu.native_build import PLATFORMS, NativeBuild, build_native_all, c_compiler
from cosim.fmu.native_build_fmi3 import FOLDER as FMI3_FOLDER
from cosim.fmu.native_build_fmi3 import build_native_fmi3_all

DEFAULT_OUT = Path("build") / "fmu"
FLAVOURS = ("native", "python")
FMI_VERSIONS = ("2", "3", "both")  # of the native flavour; the python one is FMI 2.0 only
# The FMUs built are those of strut_fmi/registry.py (FMUS), each from its spec's slave script.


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
    source = Path(strut_fmi.__file__).resolve().parent / "slaves" / spec.slave_script
    digest = hashlib.sha256(source.read_bytes())
    for path in sorted(staging.rglob("*.py")):
        digest.update(path.relative_to(staging).as_posix().encode())
        digest.update(path.read_bytes())
    script = staging / f"{source.stem}_{digest.hexdigest()[:12]}.py"
    shutil.copy2(source, script)
    return script


def build_one(spec: FmuSpec, out_dir: Path) -> Path:
    from pythonfmu.builder import FmuBuilder  # noqa: PLC0415 - pythonfmu loads only to build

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
        replace_in_zip(built, "modelDescription.xml", rewrite_model_description(xml_text, spec.variables))
        target = check_and_copy(built, out_dir, spec.model_identifier)
    return target


def build_all(out_dir: Path = DEFAULT_OUT) -> list[Path]:
    return [build_one(spec, Path(out_dir)) for spec in FMUS]


def parse_platforms(text: str | None) -> tuple[str, ...]:
    """``--platforms win64,darwin64``: the native binaries beside linux64 (which is always built)."""
    names = tuple(p.strip() for p in (text or "").split(",") if p.strip())
    unknown = [p for p in names if p not in PLATFORMS]
    if unknown:
        raise BuildError(f"--platforms {text!r}: {unknown} not in {sorted(PLATFORMS)}")
    return names


@dataclass
class Built:
    """The FMUs one build wrote, by flavour, and what it could not build."""

    python: list[Path]
    native: list[NativeBuild]
    notes: list[str]
    native_fmi3: list[NativeBuild] = field(default_factory=list)


def build_flavours(out: Path = DEFAULT_OUT, flavour: str = "both", platforms: tuple[str, ...] = (),
                   fmi: str = "both") -> Built:
    """Build ``<out>/python/`` and/or the native FMUs (``flavour``: native, python or both; with
    both and no C compiler, only python, with a note): FMI 2.0 into ``<out>/native/`` and FMI 3.0
    into ``<out>/native-fmi3/`` (``fmi``: 2, 3 or both). Raises :class:`BuildError`."""
    if flavour not in (*FLAVOURS, "both"):
        raise BuildError(f"--flavour {flavour!r}: choose native, python or both")
    if fmi not in FMI_VERSIONS:
        raise BuildError(f"--fmi {fmi!r}: choose 2, 3 or both (the native flavour's FMI versions)")
    built = Built([], [], [])
    if flavour in ("python", "both"):
        built.python = build_all(Path(out) / "python")
    if flavour in ("native", "both"):
        if c_compiler() is None and flavour == "both":
            built.notes.append("no C compiler found (cc or $CC): the native FMUs are not built")
        else:
            if fmi in ("2", "both"):
                built.native = build_native_all(Path(out) / "native", platforms)
            if fmi in ("3", "both"):
                built.native_fmi3 = build_native_fmi3_all(Path(out) / FMI3_FOLDER, platforms)
    return built
