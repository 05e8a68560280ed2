"""Ctrl-C on ``strut-cosim run``: exit 130, a complete CSV and sidecar of what ran (or nothing if
nothing ran), never a crash, never a part of a file, and no configuration after the interrupted one.

Mid-run interrupts use the Python flavour of the FMUs: a Belgian-paving run takes seconds there,
long enough to land inside. The others use the native flavour, which reaches the same moments
sooner (the same file is written, under the same temporary name). The moments
are found from the child itself, not from a clock, so a loaded machine does not move them: start-up
is once the command has loaded pandas and before it loads an FMU's binary (read from
``/proc/<pid>/maps``), mid-run is a share of the run's measured length after the (n-th) strut FMU's
binary is mapped, writing is while a results file exists under its temporary name. SIGINT goes to the child
only, which gets the default SIGINT handler back first (a background shell starts its jobs with
SIGINT ignored).
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pandas as pd
import pytest

from cosim.common.interrupt import EXIT_CODE

BELGIAN_END = 14.4  # s, the protocol's length
CONFIGURATIONS = ("off", "on", "karnopp")


def _restore_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _command(fmu_dir: Path, out: Path, several: bool, flavour: str = "python") -> list[str]:
    command = [sys.executable, "-c", "from cosim.cli import entry_point; entry_point()", "run", "--protocol",
               "belgian-25", "--out", str(out), "--fmu-dir", str(fmu_dir), "--flavour", flavour, "--no-plot",
               "--quiet"]
    return command + (["--damper", ",".join(CONFIGURATIONS)] if several else [])


def _mapped(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return ""


def _strut_binaries(maps: str) -> set[str]:
    """The strut FMU binaries (one per instance's unzipped copy) the process has mapped now."""
    return {line.split()[-1] for line in maps.splitlines() if line.endswith("HydroPneumaticStrut.so")}


def _wait(child: subprocess.Popen, ready, timeout: float = 240.0) -> None:
    started = time.monotonic()
    while child.poll() is None and time.monotonic() - started < timeout and not ready():
        time.sleep(0.002)


def _interrupt(fmu_dir: Path, out: Path, moment: str, delay: float, several: bool) -> subprocess.CompletedProcess:
    # delay: for mid-run, the seconds after the strut binary of the run meant is mapped
    """Start a run, send SIGINT at the moment named, return the finished process."""
    flavour = "python" if moment == "mid-run" else "native"
    child = subprocess.Popen(_command(fmu_dir, out, several, flavour), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, preexec_fn=_restore_sigint)
    if moment == "start-up":  # the command is running (pandas loaded), no FMU loaded yet
        _wait(child, lambda: "pandas/_libs" in _mapped(child.pid))
        if _strut_binaries(_mapped(child.pid)):
            pytest.fail("start-up moment missed: an FMU was loaded already")
    elif moment == "mid-run":  # `delay` s after the strut FMU of the second configuration (or the only one) loads
        nth, seen = (2 if several else 1), set()

        def loaded() -> bool:
            seen.update(_strut_binaries(_mapped(child.pid)))  # an earlier run's copy may be unmapped by now
            return len(seen) >= nth

        _wait(child, loaded)
        time.sleep(delay)
    else:  # writing: the instant a results file exists under its temporary name
        _wait(child, lambda: any(out.glob(".*.part")))
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=300)
    return subprocess.CompletedProcess(child.args, child.returncode, stdout, stderr)


def _check(out: Path, run: subprocess.CompletedProcess, several: bool) -> list[str]:
    """The contract after an interrupt; returns the stems written."""
    assert run.returncode == EXIT_CODE, (run.returncode, run.stderr[-2000:])
    assert "interrupted" in run.stderr
    assert not list(out.glob(".*.part")), "a temporary file was left behind"
    stems = sorted(p.name[: -len(".csv")] for p in out.glob("*.csv"))
    for stem in stems:
        frame = pd.read_csv(out / f"{stem}.csv")
        side = json.loads((out / f"{stem}.json").read_text())
        assert side["provenance"]["sha256"]  # the sidecar was written after the complete data
        assert len(frame) == side["run"]["steps"] + 1 or side["provenance"]["interrupted"]
        assert frame["time"].iloc[-1] <= BELGIAN_END + 1e-9 and frame.notna().all().all()
        if side["provenance"]["interrupted"]:
            assert side["run"]["failure"]["message"].startswith("interrupted by the user")
            assert frame["time"].iloc[-1] == pytest.approx(side["run"]["failure"]["time"])
    if several:  # configurations run in order; none after the interrupted one
        ran = [c for c in CONFIGURATIONS if f"belgian-25_spring-off_damper-{c}" in stems]
        assert ran == list(CONFIGURATIONS[: len(ran)])
        assert len(ran) < len(CONFIGURATIONS)
    return stems


# 20 interrupts: (moment, when for mid-run, several configurations?). A mid-run moment is a fraction
# of the time one configuration takes from its strut binary's mapping to its results file (measured
# on this machine, two runs at a time, before the interrupts): the first step comes after the FMUs
# are instantiated, a share of that time, and a loaded machine stretches both alike. With several
# configurations the moment follows the second one's mapping, and the first one's results are there
# already: early is safe, late can reach the third, as a later configuration runs faster than the first.
MOMENTS = ([("start-up", 0.0, False)] * 3 + [("mid-run", f, False) for f in (0.45, 0.55, 0.65, 0.8)]
           + [("writing", 0.0, False)] * 3
           + [("start-up", 0.0, True)] * 2 + [("mid-run", f, True) for f in (0.02, 0.05, 0.1, 0.15, 0.2)]
           + [("writing", 0.0, True)] * 3)


def _run_length(fmu_dir: Path, out: Path) -> float:
    """Seconds from the strut binary's mapping to the results file, for one configuration run
    uninterrupted beside another (as the interrupts run, two at a time)."""
    def one(index: int) -> float:
        folder = out / f"length-{index}"
        folder.mkdir()
        child = subprocess.Popen(_command(fmu_dir, folder, False), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True, preexec_fn=_restore_sigint)
        _wait(child, lambda: bool(_strut_binaries(_mapped(child.pid))))
        mapped = time.monotonic()
        _wait(child, lambda: any(folder.glob(".*.part")) or any(folder.glob("*.csv")))
        length = time.monotonic() - mapped
        child.communicate(timeout=300)
        assert child.returncode == 0, child.returncode
        return length

    with ThreadPoolExecutor(max_workers=2) as pool:
        return min(pool.map(one, range(2)))


@pytest.mark.slow
def test_ctrl_c_at_twenty_moments_keeps_complete_files_and_exits_130(built_fmus, native_fmus, fmu_root, tmp_path):
    fmu_dir = fmu_root  # <root>/python/ and <root>/native/ hold the flavours the runs use
    length = _run_length(fmu_dir, tmp_path)

    def one(index: int):
        moment, fraction, several = MOMENTS[index]
        out = tmp_path / f"{index:02d}-{moment}"
        out.mkdir()
        return index, out, _interrupt(fmu_dir, out, moment, fraction * length, several)

    outcomes = {}
    with ThreadPoolExecutor(max_workers=2) as pool:  # two cores: two runs at a time
        for index, out, run in pool.map(one, range(len(MOMENTS))):
            moment, _, several = MOMENTS[index]
            assert run.returncode >= 0, f"{moment}: killed by signal {-run.returncode}: {run.stderr[-2000:]}"
            outcomes[index] = (moment, _check(out, run, several))
    assert len(outcomes) == 20
    # The moments were hit: nothing written after a start-up interrupt, something after the others.
    assert all(not stems for moment, stems in outcomes.values() if moment == "start-up")
    assert all(stems for moment, stems in outcomes.values() if moment in ("mid-run", "writing"))
