"""Cross-compiled native FMUs, FMI 2.0 and FMI 3.0, through ziglang: win64 (PE) and darwin64
(x86_64 and arm64 Mach-O), each binary checked by the build for its exports.

One test builds both FMI versions: zig builds a target's C runtime once into its cache (for
win64 over two minutes of CPU when the cache is cold, as on a fresh CI machine) and holds a lock
while it does, so two such tests on two xdist workers would keep both waiting. It is marked
slow, which the suite starts first (conftest.py), so the other worker runs the rest meanwhile."""

import zipfile

import pytest
from fmpy.validation import validate_fmu

from strut_fmi import registry


@pytest.mark.slow
def test_cross_compiled_binaries_export_only_the_functions_of_their_fmi_version(tmp_path):
    pytest.importorskip("ziglang")  # cross-compiling needs it (the [test] extra); CI fails without
    from cosim.fmu.native_build import FMI2_FUNCTIONS, build_native_one
    from cosim.fmu.native_build_fmi3 import FMI3_FUNCTIONS, build_native_fmi3_one

    platforms = ("linux64", "win64", "darwin64")
    # FMI 2.0: a darwin64 binary is one Mach-O holding both architectures
    fmi2 = build_native_one(registry.RIG, tmp_path / "fmi2", platforms)
    reports = {r.platform: r for r in fmi2.binaries}
    assert set(reports) == {"linux64", "win64", "darwin64"}
    assert reports["darwin64"].architectures == ["darwin64/arm64", "darwin64/x86_64"]
    assert all(r.exported == sorted(FMI2_FUNCTIONS) for r in reports.values())
    with zipfile.ZipFile(fmi2.fmu) as zf:
        assert {"binaries/win64/SprungMassRig.dll", "binaries/darwin64/SprungMassRig.dylib"} <= set(zf.namelist())
    # FMI 3.0: one folder per platform and architecture, one thin binary each
    fmi3 = build_native_fmi3_one(registry.RIG, tmp_path / "fmi3", platforms)
    reports = {r.platform: r for r in fmi3.binaries}
    assert set(reports) == {"x86_64-linux", "x86_64-windows", "x86_64-darwin", "aarch64-darwin"}
    assert reports["x86_64-darwin"].architectures == ["darwin64/x86_64"]
    assert reports["aarch64-darwin"].architectures == ["darwin64/arm64"]
    assert all(r.exported == sorted(FMI3_FUNCTIONS) for r in reports.values())
    with zipfile.ZipFile(fmi3.fmu) as zf:
        assert {"binaries/x86_64-windows/SprungMassRig.dll", "binaries/x86_64-darwin/SprungMassRig.dylib",
                "binaries/aarch64-darwin/SprungMassRig.dylib"} <= set(zf.namelist())
    assert validate_fmu(str(fmi3.fmu)) == []
