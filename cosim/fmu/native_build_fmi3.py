"""Build the FMI 3.0 native FMUs: ``build/fmu/native-fmi3/<Model>.fmu``, beside the FMI 2.0 ones.

The same C core and binding as the FMI 2.0 build (:mod:`cosim.fmu.native_build`), with the FMI 3
ABI (``fmi3_abi.c``) in place of ``fmi2_abi.c``. Steps per FMU:

1. stage ``sources/`` as the FMI 2.0 build does, plus ``buildDescription.xml`` (FMI 3 lists the
   sources there);
2. compile into FMI 3's platform folders: ``binaries/x86_64-linux/`` (the system cc), with
   ``--platforms`` also ``x86_64-windows/`` and ``x86_64-darwin/`` + ``aarch64-darwin/`` (one thin
   image each: FMI 3 has no universal binaries) through ``ziglang``;
3. check every binary exports the 75 FMI 3.0 functions and nothing else (linux: only libc and libm);
4. write ``modelDescription.xml`` from the table (:mod:`cosim.fmu.model_description_fmi3`):
   Model Exchange where the FMU has continuous states, co-simulation always;
5. refuse the FMU if ``fmpy.validate_fmu`` or ``fmutool -check`` (its FMI 3.0 checks) reports a problem.

The bytes depend on the sources only (fixed zip dates and order, the date from the build epoch),
as the FMI 2.0 build's do. The GUID of the sources is the ``instantiationToken``.
"""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path

from cosim.fmu.model_description import BuildError, spec_metadata
from cosim.fmu.model_description_fmi3 import build_description_fmi3, model_description_fmi3
from cosim.fmu.native_build import (NATIVE_FMUS, PLATFORMS, RESOURCES_NOTE, BinaryReport, NativeBuild, NativeSpec,
                                    check_binary, compile_binary, fmi_include_dir, package_checked, stage_sources)

FMI3_FUNCTIONS = tuple("fmi3" + name for name in (
    "GetVersion SetDebugLogging InstantiateModelExchange InstantiateCoSimulation InstantiateScheduledExecution "
    "FreeInstance EnterInitializationMode ExitInitializationMode EnterEventMode Terminate Reset "
    "GetFloat32 GetFloat64 GetInt8 GetUInt8 GetInt16 GetUInt16 GetInt32 GetUInt32 GetInt64 GetUInt64 GetBoolean "
    "GetString GetBinary GetClock SetFloat32 SetFloat64 SetInt8 SetUInt8 SetInt16 SetUInt16 SetInt32 SetUInt32 "
    "SetInt64 SetUInt64 SetBoolean SetString SetBinary SetClock GetNumberOfVariableDependencies "
    "GetVariableDependencies GetFMUState SetFMUState FreeFMUState SerializedFMUStateSize SerializeFMUState "
    "DeserializeFMUState GetDirectionalDerivative GetAdjointDerivative EnterConfigurationMode "
    "ExitConfigurationMode GetIntervalDecimal GetIntervalFraction GetShiftDecimal GetShiftFraction "
    "SetIntervalDecimal SetIntervalFraction SetShiftDecimal SetShiftFraction EvaluateDiscreteStates "
    "UpdateDiscreteStates EnterContinuousTimeMode CompletedIntegratorStep SetTime SetContinuousStates "
    "GetContinuousStateDerivatives GetEventIndicators GetContinuousStates GetNominalsOfContinuousStates "
    "GetNumberOfEventIndicators GetNumberOfContinuousStates EnterStepMode GetOutputDerivatives DoStep "
    "ActivateModelPartition").split())
assert len(FMI3_FUNCTIONS) == 75

ABI = "fmi3_abi.c"
FOLDER = "native-fmi3"  # beside build/fmu/native/ (FMI 2.0)

# FMI 3 platform folders of each --platforms name: (folder, the FMI 2.0 build's platform, made thin).
FMI3_PLATFORMS = {
    "linux64": (("x86_64-linux", PLATFORMS["linux64"]),),
    "win64": (("x86_64-windows", PLATFORMS["win64"]),),
    "darwin64": tuple((folder, replace(PLATFORMS["darwin64"], zig_targets=(target,)))
                      for folder, target in zip(("x86_64-darwin", "aarch64-darwin"),
                                                PLATFORMS["darwin64"].zig_targets)),
}

BUILD_NOTE_FMI3 = """\
{model}: native (C99) sources of the FMI 3.0 FMU (buildDescription.xml lists them).

Compile every .c file here into one shared library named {model} (no "lib" prefix), with the
FMI 3.0 headers (fmi3Functions.h, fmi3FunctionTypes.h, fmi3PlatformTypes.h from the FMI standard,
https://github.com/modelica/fmi-standard, tag v3.0.x) on the include path; link the C maths
library where there is one. Put the result in binaries/<arch>-<os>/ of the FMU.

  Linux:   cc -std=c99 -O2 -fPIC -shared -fvisibility=hidden -ffp-contract=off -I. -I<fmi-headers> \\
              *.c -o {model}.so -lm                     -> binaries/x86_64-linux/{model}.so
  macOS:   cc -std=c99 -O2 -shared -fvisibility=hidden -ffp-contract=off -I. -I<fmi-headers> \\
              *.c -o {model}.dylib      -> binaries/x86_64-darwin/ or binaries/aarch64-darwin/{model}.dylib
  Windows: cl /O2 /fp:precise /LD /I. /I<fmi-headers> *.c /Fe{model}.dll   -> binaries/x86_64-windows/{model}.dll
  Or let FMPy do it: fmpy compile {model}.fmu

To link these sources into one binary beside another FMU's, give every function a prefix:
  cc ... -DFMI3_FUNCTION_PREFIX={model}_ -include fmu_namespace.h *.c ...   (MSVC: /D... /FIfmu_namespace.h)
The FMI functions then are {model}_fmi3DoStep and so on; fmu_namespace.h renames every other
external symbol the same way. Without the prefix, fmu_namespace.h does nothing.

Do not use -ffast-math. -ffp-contract=off (MSVC: /fp:precise, its default) keeps the results
equal to the FMI 2.0 FMU's and the Python flavour's to the bit.
{model}_variables.c is generated from the variable table (cosim/fmu/native_codegen.py).
"""


def build_native_fmi3_one(spec: NativeSpec, out_dir: Path, platforms: tuple[str, ...] = ("linux64",)) -> NativeBuild:
    """One FMI 3.0 FMU into ``out_dir/<Model>.fmu``; BuildError if it fails a check."""
    unknown = [p for p in platforms if p not in FMI3_PLATFORMS]
    if unknown:
        raise BuildError(f"unknown platform(s) {unknown}; known: {sorted(FMI3_PLATFORMS)}")
    include = fmi_include_dir()
    out_dir.mkdir(parents=True, exist_ok=True)
    model = spec.model_identifier
    reports: list[BinaryReport] = []
    with tempfile.TemporaryDirectory(prefix=f"native3_{model}_") as tmp:
        root = Path(tmp) / "fmu"
        token, c_files = stage_sources(spec, root / "sources", ABI, BUILD_NOTE_FMI3)
        (root / "sources" / "buildDescription.xml").write_bytes(build_description_fmi3(model, c_files))
        for name in platforms:
            for folder, platform in FMI3_PLATFORMS[name]:
                binary = root / "binaries" / folder / f"{model}{platform.suffix}"
                binary.parent.mkdir(parents=True)
                compile_binary(root / "sources", include, platform, binary, model)
                report = check_binary(platform, binary, model, FMI3_FUNCTIONS)
                report.platform = folder
                reports.append(report)
        (root / "resources").mkdir()
        (root / "resources" / "README.txt").write_text(RESOURCES_NOTE.format(model=model))
        (root / "modelDescription.xml").write_bytes(model_description_fmi3(
            model, token, spec.variables, spec_metadata(spec),
            "hydropneumatic-strut-fmu native build (cosim/fmu/native_build_fmi3.py)"))
        return package_checked(root, out_dir, model, "native, FMI 3.0", reports)


def build_native_fmi3_all(out_dir: Path, platforms: tuple[str, ...] = ("linux64",)) -> list[NativeBuild]:
    """Every native FMU as FMI 3.0 into out_dir (x86_64-linux always: the build checks what it built)."""
    platforms = ("linux64",) + tuple(p for p in platforms if p != "linux64")
    return [build_native_fmi3_one(spec, Path(out_dir), platforms) for spec in NATIVE_FMUS]
