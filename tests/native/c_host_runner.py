"""Compile tests/native/c_host.c (a host without Python) and run the native FMUs in it."""

from __future__ import annotations

import json
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np

from cosim.fmu.native_build import fmi_include_dir

HOST_SOURCE = Path(__file__).resolve().parent / "c_host.c"
COLUMNS = ("time", "z_road", "z_body", "a_body", "x", "v", "F")


def _version(fmi: int) -> tuple[str, tuple[str, ...]]:
    """The executable's name and the define of c_host.c's FMI version (2, or 3: -DC_HOST_FMI3)."""
    if fmi not in (2, 3):
        raise ValueError(f"fmi = {fmi!r}: c_host.c runs FMI 2 or 3")
    return ("c_host_fmi3", ("-DC_HOST_FMI3",)) if fmi == 3 else ("c_host", ())


def compile_host(folder: Path, fmi: int = 2) -> Path:
    """c_host.c through FMI 2.0 co-simulation, or with ``fmi`` 3 the same loop through FMI 3.0's."""
    name, define = _version(fmi)
    exe = Path(folder) / name
    subprocess.run([shutil.which("cc"), "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", *define,
                    f"-I{fmi_include_dir()}", str(HOST_SOURCE), "-o", str(exe), "-ldl"],
                   check=True, capture_output=True, text=True)
    return exe


def extract(fmu: Path, folder: Path) -> tuple[Path, str]:
    """Unzip an FMU; returns the folder and its GUID."""
    from fmpy import read_model_description

    folder.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(folder)
    return folder.resolve(), read_model_description(str(fmu)).guid


def run_host(exe: Path, paths: dict[str, Path], road, t_end: float, h: float, spring: int, damper: int,
             work: Path, record: bool = True, split: bool = False) -> tuple[dict, dict[str, np.ndarray] | None]:
    """Run the host on the road signal sampled at t_k = k h; returns its RESULT and the rows."""
    n = int(round(t_end / h))
    strut_dir, strut_guid = extract(paths["HydroPneumaticStrut"], work / "strut")
    rig_dir, rig_guid = extract(paths["SprungMassRig"], work / "rig")
    road_file = work / "road.txt"
    with road_file.open("w") as f:
        for k in range(n + 1):
            z, v, _ = road(k * h)
            f.write(f"{z!r} {v!r}\n")
    out_file = work / "host_out.txt" if record else None
    run = subprocess.run([str(exe), str(strut_dir), strut_guid, str(rig_dir), rig_guid, str(road_file), repr(h),
                          str(n), str(spring), str(damper), str(out_file) if record else "-", "1" if split else "0"],
                         capture_output=True, text=True, timeout=300)
    if run.returncode != 0:
        raise RuntimeError(f"c_host failed ({run.returncode}): {run.stderr[-2000:]}")
    result = json.loads(next(line for line in run.stdout.splitlines() if line.startswith("RESULT "))[7:])
    if not record:
        return result, None
    data = np.loadtxt(out_file)
    return result, {name: data[:, i] for i, name in enumerate(COLUMNS)}


def compile_prefixed_objects(fmu: Path, prefix: str, folder: Path, macro: str = "FMI2_FUNCTION_PREFIX") -> list[Path]:
    """Compile the sources/ an FMU ships with FMI2_FUNCTION_PREFIX=prefix (an FMI 3.0 FMU's: macro
    FMI3_FUNCTION_PREFIX) and fmu_namespace.h, as a user linking it beside another FMU would
    (BUILD.txt); returns the object files."""
    sources = folder / "sources"
    with zipfile.ZipFile(fmu) as zf:
        for name in zf.namelist():
            if name.startswith("sources/"):
                zf.extract(name, folder)
    objects = folder / "objects"
    objects.mkdir()
    c_files = sorted(str(p) for p in sources.glob("*.c"))
    subprocess.run([shutil.which("cc"), "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off", "-c",
                    f"-D{macro}={prefix}", "-include", "fmu_namespace.h", f"-I{sources}",
                    f"-I{fmi_include_dir()}", *c_files], check=True, capture_output=True, text=True, cwd=objects)
    return sorted(objects.glob("*.o"))


def compile_linked_host(folder: Path, strut_fmu: Path, rig_fmu: Path, fmi: int = 2) -> Path:
    """c_host.c with both FMUs' sources linked in (FMI2_FUNCTION_PREFIX, with ``fmi`` 3
    FMI3_FUNCTION_PREFIX: Strut_ and Rig_) instead of loaded."""
    name, define = _version(fmi)
    macro = f"FMI{fmi}_FUNCTION_PREFIX"
    objects = (compile_prefixed_objects(strut_fmu, "Strut_", folder / "strut", macro)
               + compile_prefixed_objects(rig_fmu, "Rig_", folder / "rig", macro))
    exe = Path(folder) / f"{name}_linked"
    subprocess.run([shutil.which("cc"), "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-DC_HOST_LINKED", *define,
                    f"-I{fmi_include_dir()}", str(HOST_SOURCE), *map(str, objects), "-o", str(exe), "-lm", "-ldl"],
                   check=True, capture_output=True, text=True)
    return exe


SANITIZE = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g")


def compile_sanitized_host(folder: Path, fmi: int = 2) -> Path:
    """c_host.c (FMI 2.0 or 3.0) with AddressSanitizer and UBSan (the FMUs it loads must be built
    with them too)."""
    name, define = _version(fmi)
    exe = Path(folder) / f"{name}_sanitized"
    subprocess.run([shutil.which("cc"), "-std=c99", "-O1", "-Wall", "-Wextra", "-Werror", *SANITIZE, *define,
                    f"-I{fmi_include_dir()}", str(HOST_SOURCE), "-o", str(exe), "-ldl"],
                   check=True, capture_output=True, text=True)
    return exe


def sanitized_fmu(fmu: Path, folder: Path, platform: str = "linux64") -> Path:
    """A copy of a native FMU whose linux64 binary (an FMI 3.0 FMU's: platform x86_64-linux) is
    rebuilt from its own sources/ with the sanitizers (-Wall -Wextra -Werror as the build)."""
    from cosim.fmu.compliance import replace_in_zip

    model = fmu.stem
    work = Path(folder) / model
    with zipfile.ZipFile(fmu) as zf:
        for name in zf.namelist():
            if name.startswith("sources/"):
                zf.extract(name, work)
    sources = work / "sources"
    binary = work / f"{model}.so"
    subprocess.run([shutil.which("cc"), "-std=c99", "-O1", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off",
                    "-fPIC", "-shared", *SANITIZE, f"-I{sources}", f"-I{fmi_include_dir()}",
                    *sorted(str(p) for p in sources.glob("*.c")), "-o", str(binary), "-lm"],
                   check=True, capture_output=True, text=True)
    copy = Path(folder) / f"{model}.fmu"
    shutil.copy2(fmu, copy)
    replace_in_zip(copy, f"binaries/{platform}/{model}.so", binary.read_bytes())
    return copy


ME_HOST_SOURCE = Path(__file__).resolve().parent / "me_host.c"


def compile_me_host(folder: Path, sanitize: bool = False, fmi: int = 2) -> Path:
    """me_host.c: a Model Exchange master of its own (RK4 and event handling), optionally with the
    sanitizers; ``fmi`` 3: the same loop on FMI 3.0's calls (-DME_HOST_FMI3, me_host_fmi.h)."""
    exe = Path(folder) / ("me_host" + ("_fmi3" if fmi == 3 else "") + ("_sanitized" if sanitize else ""))
    flags = ("-O1", *SANITIZE) if sanitize else ("-O2",)
    version = ("-DME_HOST_FMI3",) if fmi == 3 else ()
    subprocess.run([shutil.which("cc"), "-std=c99", *flags, *version, "-Wall", "-Wextra", "-Werror",
                    f"-I{fmi_include_dir()}", str(ME_HOST_SOURCE), "-o", str(exe), "-ldl", "-lm"], check=True,
                   capture_output=True, text=True)
    return exe


def run_me_host(exe: Path, fmu: Path, reals: dict[str, np.ndarray], integers: dict[str, np.ndarray],
                outputs: list[str], h: float, substeps: int, work: Path, rates: dict[str, str] | None = None
                ) -> tuple[dict, dict[str, np.ndarray]]:
    """Run the ME host on input columns sampled at t_k = k h (``rates``: input -> the column that is its
    rate, carried over each step); returns its RESULT and the output columns at t_k. An FMI 3.0 FMU
    needs the host compiled for it (``compile_me_host(..., fmi=3)``)."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    rates = rates or {}
    names = list(reals)
    n = len(next(iter(reals.values()))) - 1
    folder, guid = extract(fmu, work / fmu.stem)
    types = {v.name: v.type for v in md.modelVariables}
    real_out = [o for o in outputs if types[o] in ("Real", "Float64")]  # FMI 2.0's name, FMI 3.0's
    int_out = [o for o in outputs if o not in real_out]
    lines = ["reals %d %s" % (len(names), " ".join(f"{vr[r]} {names.index(rates[r]) if r in rates else -1}"
                                                   for r in names)),
             "integers %d %s" % (len(integers), " ".join(str(vr[i]) for i in integers)),
             "outputs %d %s" % (len(real_out), " ".join(str(vr[o]) for o in real_out)),
             "int_outputs %d %s" % (len(int_out), " ".join(str(vr[o]) for o in int_out))]
    for k in range(n + 1):
        lines.append(" ".join([repr(float(reals[r][k])) for r in names] + [str(int(integers[i][k])) for i in integers]))
    input_file, out_file = work / "me_input.txt", work / "me_out.txt"
    input_file.write_text("\n".join(lines) + "\n")
    run = subprocess.run([str(exe), str(folder), md.modelExchange.modelIdentifier, guid, str(input_file), str(out_file),
                          repr(h), str(n), str(substeps), str(md.numberOfContinuousStates),
                          str(md.numberOfEventIndicators)], capture_output=True, text=True, timeout=600)
    if run.returncode != 0:
        raise RuntimeError(f"me_host failed ({run.returncode}): {run.stderr[-2000:]}")
    result = json.loads(next(line for line in run.stdout.splitlines() if line.startswith("RESULT "))[7:])
    data = np.loadtxt(out_file, ndmin=2)
    return result, {name: data[:, i] for i, name in enumerate(["time", *real_out, *int_out])}
