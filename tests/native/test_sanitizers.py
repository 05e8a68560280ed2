"""AddressSanitizer and UBSan see nothing wrong while the suite's C hosts (no Python in the loop:
c_host.c over co-simulation, me_host.c over Model Exchange, each through FMI 2.0 and FMI 3.0) run
the native FMUs rebuilt from their shipped sources with the sanitizers.

Marked ``sanitize`` (a few minutes: every FMU compiled again): ``pytest -m sanitize``."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from cosim.inputs.signals import actuator_step, sine

sys.path.insert(0, str(Path(__file__).resolve().parent))

from c_host_runner import (compile_me_host, compile_sanitized_host, run_host,  # noqa: E402
                           run_me_host, sanitized_fmu)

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


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_me_host_over_the_model_exchange_interface_is_clean(sanitized, native_fmi3_fmus, tmp_path, monkeypatch,
                                                               fmi):
    """State events (the end stops, the delayed valve switches: the strut has no time events) and
    step events, sanitized; FMI 3.0: the same host on fmi3 calls (-DME_HOST_FMI3) and the FMI 3.0 strut."""
    import numpy as np

    strut = "HydroPneumaticStrut"
    fmus = (sanitized[1] if fmi == 2 else
            {strut: sanitized_fmu(native_fmi3_fmus[strut], tmp_path / "fmus", "x86_64-linux")})
    exe = compile_me_host(tmp_path, sanitize=True, fmi=fmi)
    monkeypatch.setenv("ASAN_OPTIONS", "detect_leaks=1:halt_on_error=1")
    monkeypatch.setenv("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
    t = np.arange(0.0, 1.0 + 5e-4, 1e-3)
    w = 2 * np.pi * 1.5
    reals = {"x": 0.101 * np.sin(w * t), "v": 0.101 * w * np.cos(w * t)}
    integers = {"spring_cmd": (t >= 0.9).astype(int), "damper_cmd": (t >= 0.5).astype(int)}  # stiff late: T < 600 K
    # run_me_host raises on a non-zero exit, which a sanitizer report causes (halt_on_error, no recover)
    result, rows = run_me_host(exe, fmus["HydroPneumaticStrut"], reals, integers, ["F"], 1e-3, 1, tmp_path,
                               rates={"x": "v"})
    assert result["state_events"] > 0 and result["time_events"] == 0 and abs(rows["F"]).max() > 1e4


def test_the_fmi3_c_host_over_the_co_simulation_interface_is_clean(native_fmi3_fmus, tmp_path, monkeypatch):
    """The same through the FMI 3.0 ABI: tests/native/c_host.c built for FMI 3.0 on the FMI 3.0 FMUs."""
    fmus = {name: sanitized_fmu(native_fmi3_fmus[name], tmp_path / "fmus", "x86_64-linux")
            for name in ("HydroPneumaticStrut", "SprungMassRig")}
    exe = compile_sanitized_host(tmp_path, fmi=3)
    monkeypatch.setenv("ASAN_OPTIONS", "detect_leaks=1:halt_on_error=1")
    monkeypatch.setenv("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
    result, rows = run_host(exe, fmus, sine(0.02, 1.5, 15), 1.0, 1e-3, 1, 0, tmp_path / "run")
    assert result["steps"] == 1000 and abs(rows["F"]).max() > 1e4
