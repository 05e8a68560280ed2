"""Systems of FMUs as SSP 1.0 files (``.ssp``): writing them, and reading them back checked.

An ``.ssp`` is a zip of ``SystemStructure.ssd`` (the components, their connectors and every
connection), the FMUs under ``resources/`` and a parameter set (``.ssv``). The SSD carries the
Open Simulation Platform's ``FixedStepAlgorithm`` annotation, so libcosim's
``CosimExecution.from_ssp_file`` runs the file as it is.
"""

from __future__ import annotations

from pathlib import Path

from strut_fmi import registry

from cosim.fmu.build import FmuSpec as PythonBuildSpec
from cosim.fmu.build import build_one
from cosim.fmu.model_description import BuildError
from cosim.fmu.native_build import NativeSpec, build_native_one


def build_fmus(identifiers: tuple[str, ...], out: Path, flavour: str = "native") -> dict[str, Path]:
    """Build the FMUs of the registry named ``identifiers`` into ``out`` (one flavour); their paths."""
    if flavour not in ("native", "python"):
        raise BuildError(f"flavour {flavour!r}: choose native or python")
    paths = {}
    for identifier in dict.fromkeys(identifiers):
        spec = registry.spec(identifier)
        if flavour == "native":
            native = NativeSpec(spec.model_identifier, spec.slave_script, spec.variables, spec.binding, spec.header,
                                spec.values_type)
            paths[identifier] = build_native_one(native, Path(out)).fmu
        else:
            paths[identifier] = build_one(PythonBuildSpec(spec.model_identifier, spec.slave_script, spec.variables),
                                          Path(out))
    return paths
