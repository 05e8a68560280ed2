"""Build the native (C) flavour of the FMUs: ``build/fmu/native/<Model>.fmu``.

Steps per FMU:

1. stage ``sources/``: the physics (``fmu_src/strut_native/physics``), the generic FMI layer (the
   version-neutral core and the ABI file) and the FMU's binding (``fmu_src/strut_native/fmi``),
   its variable table generated from ``strut_fmi/table.py`` (:mod:`cosim.fmu.native_codegen`),
   ``fmu_namespace.h`` (the prefix for every external symbol, for linking two FMUs into one
   binary) and ``BUILD.txt`` on compiling them;
2. compile with the system ``cc`` (C99, -O2, -Wall -Wextra -Werror, -fvisibility=hidden; -lm)
   into ``binaries/linux64/<Model>.so``, and with ``--platforms`` cross-compile through the
   ``ziglang`` package: ``win64`` (a DLL) and ``darwin64`` (a Mach-O holding x86_64 and arm64);
3. check every binary: the 44 FMI 2.0 functions exported and nothing else; for linux64 also that
   it needs only libc and libm, and which GLIBC symbol version at most;
4. write ``modelDescription.xml`` from the same table and with the same functions as the Python
   flavour (:mod:`cosim.fmu.model_description`), listing ``sources/`` in ``<SourceFiles>``;
5. refuse the FMU if ``fmpy.validate_fmu`` or ``fmutool -check`` reports a problem.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import fmpy
import strut_native
from strut_fmi import registry

from cosim.fmu.compliance import check_and_copy
from cosim.fmu.model_description import (CONTINUOUS_STATES, EVENT_INDICATORS, BuildError, build_epoch,
                                         native_skeleton, rewrite_model_description, spec_metadata)
from cosim.fmu.native_codegen import table_digest_text, variables_c

NATIVE_SRC = strut_native.SOURCE_DIR
PHYSICS_DIR = NATIVE_SRC / "physics"
FMI_DIR = NATIVE_SRC / "fmi"

FMI2_FUNCTIONS = tuple("fmi2" + name for name in (
    "GetTypesPlatform GetVersion SetDebugLogging Instantiate FreeInstance SetupExperiment "
    "EnterInitializationMode ExitInitializationMode Terminate Reset GetReal GetInteger GetBoolean GetString "
    "SetReal SetInteger SetBoolean SetString GetFMUstate SetFMUstate FreeFMUstate SerializedFMUstateSize "
    "SerializeFMUstate DeSerializeFMUstate GetDirectionalDerivative "
    "EnterEventMode NewDiscreteStates EnterContinuousTimeMode CompletedIntegratorStep SetTime "
    "SetContinuousStates GetDerivatives GetEventIndicators GetContinuousStates GetNominalsOfContinuousStates "
    "SetRealInputDerivatives GetRealOutputDerivatives DoStep CancelStep GetStatus GetRealStatus "
    "GetIntegerStatus GetBooleanStatus GetStringStatus").split())
assert len(FMI2_FUNCTIONS) == 44

# The version-neutral core every FMU is built from (fmu_src/strut_native/fmi), beside its ABI file.
CORE_FILES = ("fmu_layer.h", "fmu_core.h", "fmu_instance.c", "fmu_state.c", "fmu_model_exchange.c",
              "body_binding.h", "body_binding.c")

CFLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off", "-fvisibility=hidden")
ALLOWED_NEEDED = ("libc.so.6", "libm.so.6")


# The native FMUs: one spec each in strut_fmi/registry.py (identifier, table, description, default
# experiment, binding, header, values type). A new FMU is a new spec there and its binding.
NATIVE_FMUS = registry.FMUS
NativeSpec = registry.FmuSpec


@dataclass(frozen=True)
class Platform:
    name: str            # FMI 2.0 platform folder under binaries/
    suffix: str
    zig_targets: tuple[str, ...] = ()  # empty: the system cc
    link: tuple[str, ...] = ("-lm",)
    pic: bool = True


PLATFORMS = {
    "linux64": Platform("linux64", ".so"),
    "win64": Platform("win64", ".dll", ("x86_64-windows-gnu",), link=(), pic=False),
    "darwin64": Platform("darwin64", ".dylib", ("x86_64-macos.11.0", "aarch64-macos.11.0")),  # macOS 11 and later
}


@dataclass
class BinaryReport:
    platform: str
    path: str
    exported: list[str]
    needed: list[str] = field(default_factory=list)
    glibc: str | None = None
    architectures: list[str] = field(default_factory=list)


@dataclass
class NativeBuild:
    fmu: Path
    binaries: list[BinaryReport]


def fmi_include_dir() -> Path:
    """The FMI 2.0 headers that fmpy ships (not part of this repository)."""
    path = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (path / "fmi2Functions.h").exists():
        raise BuildError(f"fmpy ships no FMI 2.0 headers at {path}")
    return path


def c_compiler() -> str | None:
    """The system C compiler (``$CC``, else ``cc``), or None."""
    return shutil.which(os.environ.get("CC", "cc"))


def zig_command() -> list[str] | None:
    try:
        import ziglang  # noqa: F401, PLC0415 - optional: cross-compiling only
    except ImportError:
        return None
    return [sys.executable, "-m", "ziglang"]


def sources_for(spec: NativeSpec, abi: str = "fmi2_abi.c") -> list[Path]:
    """The committed C sources and headers one FMU is compiled from (abi: its FMI version's ABI file)."""
    physics = sorted(PHYSICS_DIR.glob("*.c")) + sorted(PHYSICS_DIR.glob("*.h"))
    fmi = [FMI_DIR / name for name in CORE_FILES] + [FMI_DIR / abi, FMI_DIR / spec.binding,
                                                    FMI_DIR / spec.header]
    missing = [str(p) for p in fmi if not p.exists()]
    if missing:
        raise BuildError(f"{spec.model_identifier}: missing native sources {missing}")
    return physics + fmi


def guid_of(spec: NativeSpec, files: list[Path]) -> str:
    """A GUID that changes with the table or any source: same sources, same GUID."""
    digest = hashlib.sha256(table_digest_text(spec.variables).encode())
    for path in files:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return "{" + str(uuid.UUID(digest.hexdigest()[:32])) + "}"


BUILD_NOTE = """\
{model}: native (C99) sources of the FMI 2.0 co-simulation FMU.

Compile every .c file here into one shared library named {model} (no "lib" prefix), with the
FMI 2.0 headers (fmi2Functions.h, fmi2FunctionTypes.h, fmi2TypesPlatform.h from the FMI standard,
https://github.com/modelica/fmi-standard, tag v2.0.x) on the include path; link the C maths
library where there is one. Put the result in binaries/<platform>/ of the FMU.

  Linux:   cc -std=c99 -O2 -fPIC -shared -fvisibility=hidden -ffp-contract=off -I. -I<fmi-headers> \\
              *.c -o {model}.so -lm                               -> binaries/linux64/{model}.so
  macOS:   cc -std=c99 -O2 -shared -fvisibility=hidden -ffp-contract=off -I. -I<fmi-headers> \\
              *.c -o {model}.dylib                                -> binaries/darwin64/{model}.dylib
  Windows: cl /O2 /fp:precise /LD /I. /I<fmi-headers> *.c /Fe{model}.dll   -> binaries/win64/{model}.dll
           (or: gcc -std=c99 -O2 -shared -ffp-contract=off -I. -I<fmi-headers> *.c -o {model}.dll)
  Or let FMPy do it (it brings the headers and uses CMake): fmpy compile {model}.fmu

To link these sources into one binary beside another FMU's, give every function a prefix:
  cc ... -DFMI2_FUNCTION_PREFIX={model}_ -include fmu_namespace.h *.c ...   (MSVC: /D... /FIfmu_namespace.h)
The FMI functions then are {model}_fmi2DoStep and so on; fmu_namespace.h renames every other
external symbol the same way. Without the prefix, fmu_namespace.h does nothing.

Do not use -ffast-math. -ffp-contract=off (MSVC: /fp:precise, its default) keeps the results
equal to the Python flavour's to round-off: a fused multiply-add changes the last bits.
{model}_variables.c is generated from the variable table (cosim/fmu/native_codegen.py).
"""

RESOURCES_NOTE = """\
Resources of the native {model} FMU. A damper_table parameter given as a relative file name is
looked for in the current directory, then here: drop a CSV of the damper tables into this folder
and set damper_table to its name.
"""


def _run(command: list[str], what: str, cwd: str | None = None) -> subprocess.CompletedProcess:
    run = subprocess.run(command, capture_output=True, text=True, timeout=600, cwd=cwd)
    if run.returncode != 0:
        raise BuildError(f"{what} failed (exit {run.returncode}):\n  {' '.join(command)}\n{run.stdout}{run.stderr}")
    return run


def compile_binary(sources_dir: Path, include: Path, platform: Platform, target: Path,
                   model: str) -> None:
    c_files = sorted(str(p) for p in sources_dir.glob("*.c"))
    flags = [*CFLAGS, "-shared", *(["-fPIC"] if platform.pic else []), f"-I{sources_dir}", f"-I{include}"]
    if not platform.zig_targets:
        cc = c_compiler()
        if cc is None:
            raise BuildError("no C compiler: set CC or install cc (gcc or clang)")
        _run([cc, *flags, *c_files, "-o", str(target), *platform.link], f"{model}: cc for {platform.name}")
        return
    zig = zig_command()
    if zig is None:
        raise BuildError(f"{platform.name}: cross-compiling needs the ziglang package (pip install ziglang)")
    slices = []
    with tempfile.TemporaryDirectory(prefix=f"zig_{model}_") as tmp:
        for zig_target in platform.zig_targets:
            out = Path(tmp) / f"{zig_target}{platform.suffix}"
            # zig builds its C runtime for a target once and keeps it in this cache (minutes, cold).
            env = {"ZIG_GLOBAL_CACHE_DIR": str(Path(tempfile.gettempdir()) / "strut-zig-cache"), **os.environ}
            command = [*zig, "cc", "-target", zig_target, *flags, *c_files, "-o", str(out), *platform.link]
            run = subprocess.run(command, capture_output=True, text=True, timeout=900, env=env)
            if run.returncode != 0:
                raise BuildError(f"{model}: zig cc -target {zig_target} failed:\n{run.stdout}{run.stderr}")
            slices.append(out.read_bytes())
        target.write_bytes(slices[0] if len(slices) == 1 else fat_macho(slices))


# -- exported symbols ------------------------------------------------------------------------------------
def elf_exports(path: Path) -> list[str]:
    run = _run(["nm", "-D", "--defined-only", str(path)], "nm -D")
    return sorted(line.split()[-1] for line in run.stdout.splitlines() if line.strip())


def elf_needed_and_glibc(path: Path) -> tuple[list[str], str | None]:
    dynamic = _run(["readelf", "-d", "-W", str(path)], "readelf -d").stdout
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", dynamic)
    symbols = _run(["readelf", "--dyn-syms", "-W", str(path)], "readelf --dyn-syms").stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"@GLIBC_([0-9.]+)", symbols)}
    glibc = ".".join(map(str, max(versions))) if versions else None
    return needed, glibc


def pe_exports(data: bytes) -> list[str]:
    """Names in a PE image's export directory."""
    pe = struct.unpack_from("<I", data, 0x3C)[0]
    if data[pe:pe + 4] != b"PE\0\0":
        raise BuildError("not a PE image")
    sections = struct.unpack_from("<H", data, pe + 6)[0]
    optional_size = struct.unpack_from("<H", data, pe + 20)[0]
    optional = pe + 24
    magic = struct.unpack_from("<H", data, optional)[0]
    directories = optional + (112 if magic == 0x20B else 96)
    export_rva = struct.unpack_from("<I", data, directories)[0]
    table = optional + optional_size

    def offset(rva: int) -> int:
        for i in range(sections):
            _, vsize, vaddr, rsize, raw = struct.unpack_from("<8sIIII", data, table + 40 * i)
            if vaddr <= rva < vaddr + max(vsize, rsize):
                return rva - vaddr + raw
        raise BuildError(f"RVA {rva:#x} in no section")

    if export_rva == 0:
        return []
    directory = offset(export_rva)
    count = struct.unpack_from("<I", data, directory + 24)[0]  # NumberOfNames
    names_rva = struct.unpack_from("<I", data, directory + 32)[0]  # AddressOfNames
    names = []
    for i in range(count):
        at = offset(struct.unpack_from("<I", data, offset(names_rva) + 4 * i)[0])
        names.append(data[at:data.index(b"\0", at)].decode())
    return sorted(names)


def _uleb(data: bytes, at: int) -> tuple[int, int]:
    value, shift = 0, 0
    while True:
        byte = data[at]
        at += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, at


def _macho_exports(data: bytes) -> list[str]:
    """The symbols a thin 64-bit Mach-O image exports to the dynamic loader (its export trie,
    LC_DYLD_INFO_ONLY or LC_DYLD_EXPORTS_TRIE), without the leading underscore."""
    magic, _, _, _, ncmds = struct.unpack_from("<IiiII", data, 0)
    if magic != 0xFEEDFACF:
        raise BuildError(f"not a 64-bit Mach-O image (magic {magic:#x})")
    at, trie = 32, None
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<II", data, at)
        if cmd == 0x80000022:  # LC_DYLD_INFO_ONLY: export_off, export_size are its last two fields
            offset, length = struct.unpack_from("<II", data, at + 40)
            trie = data[offset:offset + length]
        elif cmd == 0x80000033:  # LC_DYLD_EXPORTS_TRIE
            offset, length = struct.unpack_from("<II", data, at + 8)
            trie = data[offset:offset + length]
        at += size
    if trie is None:
        raise BuildError("Mach-O image without an export trie")
    names: list[str] = []

    def walk_trie(node: int, prefix: bytes) -> None:
        terminal, at = _uleb(trie, node)
        if terminal:
            names.append(prefix.decode())
        at += terminal
        children = trie[at]
        at += 1
        for _ in range(children):
            end = trie.index(b"\0", at)
            edge = trie[at:end]
            child, at = _uleb(trie, end + 1)
            walk_trie(child, prefix + edge)

    if trie:
        walk_trie(0, b"")
    return sorted(name[1:] if name.startswith("_") else name for name in names)


# Zig's Mach-O linker exports the two symbols every image has (its own Mach-O header, the DSO
# handle); they carry no code and no host looks them up. Everything else must be fmi2*.
MACHO_LINKER_SYMBOLS = ("__dso_handle", "_mh_dylib_header")

FAT_MAGIC = 0xCAFEBABE
CPU_TYPES = {0x01000007: "x86_64", 0x0100000C: "arm64"}


def fat_macho(slices: list[bytes]) -> bytes:
    """A universal Mach-O file of thin 64-bit images (what lipo -create writes)."""
    align = 14  # 16 KiB, the arm64 page
    page = 1 << align
    first = -(-(8 + 20 * len(slices)) // page) * page
    entries, body, offset = [], bytearray(), first
    for image in slices:
        cputype, cpusubtype = struct.unpack_from("<ii", image, 4)
        entries.append(struct.pack(">iiIII", cputype, cpusubtype, offset, len(image), align))
        padded = -(-len(image) // page) * page
        body += image + b"\0" * (padded - len(image))
        offset += padded
    head = struct.pack(">II", FAT_MAGIC, len(slices)) + b"".join(entries)
    return head + b"\0" * (first - len(head)) + bytes(body)


def macho_exports(data: bytes) -> dict[str, list[str]]:
    """Exports per architecture of a thin or universal Mach-O file."""
    if struct.unpack_from(">I", data, 0)[0] != FAT_MAGIC:
        cputype = struct.unpack_from("<i", data, 4)[0]
        return {CPU_TYPES.get(cputype, hex(cputype)): _macho_exports(data)}
    count = struct.unpack_from(">I", data, 4)[0]
    out = {}
    for i in range(count):
        cputype, _, offset, size, _ = struct.unpack_from(">iiIII", data, 8 + 20 * i)
        out[CPU_TYPES.get(cputype, hex(cputype))] = _macho_exports(data[offset:offset + size])
    return out


def check_binary(platform: Platform, path: Path, model: str,
                 functions: tuple[str, ...] = FMI2_FUNCTIONS) -> BinaryReport:
    """The binary's exports (exactly ``functions``) and, for linux64, NEEDED and GLIBC; BuildError if
    they are not right."""
    if platform.name == "linux64":
        exports = {"linux64": elf_exports(path)}
    elif platform.name == "win64":
        exports = {"win64": pe_exports(path.read_bytes())}
    else:
        exports = {f"darwin64/{arch}": names for arch, names in macho_exports(path.read_bytes()).items()}
    for where, names in exports.items():
        missing = sorted(set(functions) - set(names))
        extra = sorted(set(names) - set(functions) - (set(MACHO_LINKER_SYMBOLS) if "darwin" in where else set()))
        if missing or extra:
            raise BuildError(f"{model} {where}: exports missing {missing}, extra {extra}")
    report = BinaryReport(platform.name, str(path), sorted(set(next(iter(exports.values()))) & set(functions)))
    report.architectures = sorted(exports)
    if platform.name == "linux64":
        report.needed, report.glibc = elf_needed_and_glibc(path)
        unexpected = [lib for lib in report.needed if lib not in ALLOWED_NEEDED]
        if unexpected:
            raise BuildError(f"{model} linux64: depends on {unexpected}; only {list(ALLOWED_NEEDED)} are allowed")
    return report


# -- the FMU -------------------------------------------------------------------------------------------
NAMESPACE_HEADER = "fmu_namespace.h"


def external_symbols(sources_dir: Path, include: Path) -> list[str]:
    """Every external symbol the sources define other than the fmi2/fmi3 functions (from the
    system cc and nm: the objects of an unoptimised compile)."""
    cc = c_compiler()
    if cc is None:
        raise BuildError("no C compiler: set CC or install cc (gcc or clang)")
    c_files = sorted(str(p) for p in sources_dir.glob("*.c"))
    with tempfile.TemporaryDirectory(prefix="namespace_") as tmp:
        _run([cc, "-std=c99", "-O0", "-c", f"-I{sources_dir}", f"-I{include}", *c_files], "cc -c (symbols)",
             cwd=tmp)
        objects = sorted(str(p) for p in Path(tmp).glob("*.o"))
        listing = _run(["nm", "-g", "--defined-only", *objects], "nm -g").stdout
    names = {line.split()[-1] for line in listing.splitlines() if len(line.split()) == 3}
    return sorted(n for n in names if not n.startswith(("fmi2", "fmi3")))


def namespace_header(symbols: list[str]) -> str:
    """fmu_namespace.h: with FMI2_FUNCTION_PREFIX or FMI3_FUNCTION_PREFIX defined, every other
    external symbol of the sources gets the same prefix, so two FMUs' sources link into one binary."""
    lines = [
        "/* Generated by cosim/fmu/native_build.py from the symbols these sources define; do not edit.",
        " * Compile every file with it included first (cc: -include fmu_namespace.h, MSVC: /FI) and",
        " * FMI2_FUNCTION_PREFIX (or FMI3_FUNCTION_PREFIX) defined: the fmi functions take the prefix through",
        " * the FMI headers, every other external symbol through these macros. Without a prefix it does nothing. */",
        "#ifndef STRUT_FMU_NAMESPACE_H",
        "#define STRUT_FMU_NAMESPACE_H",
        "#if defined(FMI2_FUNCTION_PREFIX) || defined(FMI3_FUNCTION_PREFIX)",
        "#ifdef FMI2_FUNCTION_PREFIX",
        "#define FMU_NS_PREFIX FMI2_FUNCTION_PREFIX",
        "#else",
        "#define FMU_NS_PREFIX FMI3_FUNCTION_PREFIX",
        "#endif",
        "#define FMU_NS_PASTE(a, b) a##b",
        "#define FMU_NS_NAME(a, b) FMU_NS_PASTE(a, b)",
        *(f"#define {name} FMU_NS_NAME(FMU_NS_PREFIX, {name})" for name in symbols),
        "#endif",
        "#endif",
        "",
    ]
    return "\n".join(lines)


def stage_sources(spec: NativeSpec, sources_dir: Path, abi: str = "fmi2_abi.c",
                  note: str = BUILD_NOTE) -> tuple[str, list[str]]:
    """Copy the sources (with the ABI file abi) and write the generated table and the build note
    into sources_dir; returns the GUID and the .c files."""
    files = sources_for(spec, abi)
    guid = guid_of(spec, files)
    sources_dir.mkdir(parents=True)
    for path in files:
        shutil.copy2(path, sources_dir / path.name)
    generated = f"{spec.model_identifier}_variables.c"
    (sources_dir / generated).write_text(
        variables_c(spec.model_identifier, guid, spec.variables, spec.header, spec.values_type))
    (sources_dir / "BUILD.txt").write_text(note.format(model=spec.model_identifier))
    (sources_dir / NAMESPACE_HEADER).write_text(namespace_header(external_symbols(sources_dir, fmi_include_dir())))
    return guid, sorted(p.name for p in sources_dir.glob("*.c"))


def write_zip(target: Path, root: Path) -> None:
    """The files under root as a zip whose bytes depend on their names and contents only: sorted,
    each dated at the build epoch (:func:`cosim.fmu.model_description.build_epoch`), mode 644."""
    stamp = time.gmtime(max(build_epoch(), 315532800))[:6]  # zip dates start in 1980
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zf:
        for path in sorted(p for p in root.rglob("*") if p.is_file()):
            info = zipfile.ZipInfo(path.relative_to(root).as_posix(), date_time=stamp)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            info.create_system = 3  # Unix, whatever the build machine
            zf.writestr(info, path.read_bytes())


def build_native_one(spec: NativeSpec, out_dir: Path, platforms: tuple[str, ...] = ("linux64",)) -> NativeBuild:
    unknown = [p for p in platforms if p not in PLATFORMS]
    if unknown:
        raise BuildError(f"unknown platform(s) {unknown}; known: {sorted(PLATFORMS)}")
    include = fmi_include_dir()
    out_dir.mkdir(parents=True, exist_ok=True)
    reports = []
    with tempfile.TemporaryDirectory(prefix=f"native_{spec.model_identifier}_") as tmp:
        root = Path(tmp) / "fmu"
        guid, c_files = stage_sources(spec, root / "sources")
        for name in platforms:
            platform = PLATFORMS[name]
            binary = root / "binaries" / platform.name / f"{spec.model_identifier}{platform.suffix}"
            binary.parent.mkdir(parents=True)
            compile_binary(root / "sources", include, platform, binary, spec.model_identifier)
            reports.append(check_binary(platform, binary, spec.model_identifier))
        (root / "resources").mkdir()
        (root / "resources" / "README.txt").write_text(RESOURCES_NOTE.format(model=spec.model_identifier))
        states = CONTINUOUS_STATES.get(spec.model_identifier, ())
        skeleton = native_skeleton(spec.model_identifier, guid, spec.variables, spec_metadata(spec), c_files,
                                   "hydropneumatic-strut-fmu native build (cosim/fmu/native_build.py)", states,
                                   EVENT_INDICATORS.get(spec.model_identifier, 0))
        (root / "modelDescription.xml").write_bytes(rewrite_model_description(skeleton, spec.variables, states))
        return package_checked(root, out_dir, spec.model_identifier, "native", reports)


def package_checked(root: Path, out_dir: Path, model: str, label: str, reports: list) -> NativeBuild:
    """Zip the staged FMU folder ``root`` (beside it), check the file with fmpy validate and fmutool
    (BuildError naming ``model (label)`` on a finding), copy it to ``out_dir/<model>.fmu``; the
    binaries' reports then name their place in it. Shared by the FMI 2.0 and FMI 3.0 builds."""
    built = root.parent / f"{model}.fmu"
    write_zip(built, root)
    target = check_and_copy(built, out_dir, f"{model} ({label})")
    for report in reports:
        report.path = f"{target}!/binaries/{report.platform}/{Path(report.path).name}"
    return NativeBuild(target, reports)


def build_native_all(out_dir: Path, platforms: tuple[str, ...] = ("linux64",)) -> list[NativeBuild]:
    """Both native FMUs into out_dir (linux64 always: the build checks what it built)."""
    platforms = ("linux64",) + tuple(p for p in platforms if p != "linux64")
    return [build_native_one(spec, Path(out_dir), platforms) for spec in NATIVE_FMUS]
