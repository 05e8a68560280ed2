"""AddressSanitizer and UBSan see nothing wrong while the suite's C host (no Python in the loop)
runs the native FMUs rebuilt from their shipped sources with the sanitizers.

Marked ``sanitize`` (a few minutes: every FMU compiled again): ``pytest -m sanitize``."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from cosim.inputs.signals import actuator_step, sine

sys.path.insert(0, str(Path(__file__).resolve().parent))

from c_host_runner import compile_sanitized_host, run_host, sanitized_fmu  # noqa: E402

pytestmark = [pytest.mark.sanitize,
              pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler 'cc'")]


@pytest.fixture(scope="module")
def sanitized(native_fmus, tmp_path_factory):
    folder = tmp_path_factory.mktemp("sanitized")
    fmus = {name: sanitized_fmu(path, folder) for name, path in native_fmus.items()
            if name in ("HydroPneumaticStrut", "SprungMassRig")}
    return compile_sanitized_host(folder), fmus


@pytest.mark.parametrize("road, spring, damper", [(actuator_step(0.03), 0, 1), (sine(0.02, 1.5, 15), 1, 0)],
                         ids=["step", "sine"])
def test_the_c_host_over_the_co_simulation_interface_is_clean(sanitized, tmp_path, monkeypatch, road, spring,
                                                             damper):
    exe, fmus = sanitized
    monkeypatch.setenv("ASAN_OPTIONS", "detect_leaks=1:halt_on_error=1")
    monkeypatch.setenv("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
    # run_host raises on a non-zero exit, which a sanitizer report causes (halt_on_error, no recover)
    result, rows = run_host(exe, fmus, road, 1.0, 1e-3, spring, damper, tmp_path)
    assert result["steps"] == 1000 and abs(rows["F"]).max() > 1e4
