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


def compile_host(folder: Path) -> Path:
    cc = shutil.which("cc")
    exe = Path(folder) / "c_host"
    subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{fmi_include_dir()}",
                    str(HOST_SOURCE), "-o", str(exe), "-ldl"], check=True, capture_output=True, text=True)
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
