"""The shipped sources/ of two native FMUs, built with FMI2_FUNCTION_PREFIX, link into one
executable and run there exactly as the two FMUs run when loaded from their binaries."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cosim.inputs.signals import actuator_step

sys.path.insert(0, str(Path(__file__).resolve().parent))

from c_host_runner import compile_host, compile_linked_host, run_host  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("cc") is None,
                                reason="no C compiler 'cc': the native FMUs cannot be built")


def test_two_prefixed_fmus_link_into_one_binary_and_run_as_loaded(native_fmus, tmp_path):
    linked = compile_linked_host(tmp_path / "linked", native_fmus["HydroPneumaticStrut"],
                                 native_fmus["SprungMassRig"])
    symbols = subprocess.run(["nm", "--defined-only", str(linked)], capture_output=True, text=True,
                             check=True).stdout
    assert " T Strut_fmi2DoStep" in symbols and " T Rig_fmi2DoStep" in symbols
    assert " T fmi2DoStep" not in symbols  # no unprefixed FMI function left to clash
    loaded = compile_host(tmp_path)
    road = actuator_step(0.03)
    _, from_binaries = run_host(loaded, native_fmus, road, 0.5, 1e-3, 1, 0, tmp_path / "loaded")
    _, from_sources = run_host(linked, native_fmus, road, 0.5, 1e-3, 1, 0, tmp_path / "sources")
    for name, column in from_binaries.items():
        assert np.array_equal(column, from_sources[name]), name
    assert np.ptp(from_sources["F"]) > 1e3  # the strut was loaded by the step


def test_two_fmi3_fmus_prefixed_link_into_one_binary_and_run_as_loaded(native_fmi3_fmus, tmp_path):
    """The same with the FMI 3.0 FMUs' sources/, FMI3_FUNCTION_PREFIX and the FMI 3.0 C host."""
    linked = compile_linked_host(tmp_path / "linked", native_fmi3_fmus["HydroPneumaticStrut"],
                                 native_fmi3_fmus["SprungMassRig"], fmi=3)
    symbols = subprocess.run(["nm", "--defined-only", str(linked)], capture_output=True, text=True,
                             check=True).stdout
    assert " T Strut_fmi3DoStep" in symbols and " T Rig_fmi3DoStep" in symbols
    assert " T fmi3DoStep" not in symbols
    loaded = compile_host(tmp_path, fmi=3)
    road = actuator_step(0.03)
    _, from_binaries = run_host(loaded, native_fmi3_fmus, road, 0.5, 1e-3, 1, 0, tmp_path / "loaded")
    _, from_sources = run_host(linked, native_fmi3_fmus, road, 0.5, 1e-3, 1, 0, tmp_path / "sources")
    for name, column in from_binaries.items():
        assert np.array_equal(column, from_sources[name]), name
    assert np.ptp(from_sources["F"]) > 1e3
