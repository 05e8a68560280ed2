"""A real Dask scheduler and two workers on localhost: a sweep and a validate through --scheduler
give what the local executor gives, and a worker killed mid-sweep loses no case."""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("distributed")

from cosim.cli import main
from cosim.common.executors import ExecutorSpec
from cosim.studies.sweep import run_sweep

BIN = Path(sys.executable).parent
SPEC = """
[study]
name = "cluster"
seed = 3
metrics = ["rms_a_body", "peak_F_N"]

[run]
protocol = "step-30"
t_end = 0.5

[[configurations]]
label = "passive"
damper = "on"

[[configurations]]
label = "karnopp"
damper = "karnopp"

[vary.tau_thermal]
values = [2.0, 4.0, 6.0]

[vary.F_coulomb]
values = [100.0, 200.0, 300.0]
"""
METRICS = ["rms_a_body", "peak_F_N", "rms_x_m", "peak_abs_x_m"]


def _start(command, log):
    return subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def _stop(process):
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=10)


@pytest.fixture
def cluster(tmp_path):
    """A scheduler on a free port and two single-thread workers, each its own process (group)."""
    log_path = tmp_path / "scheduler.log"
    with open(log_path, "w") as log:
        scheduler = _start([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
                            "--no-dashboard"], log)
    workers = []
    try:
        address = None
        deadline = time.monotonic() + 30
        while address is None and time.monotonic() < deadline:
            found = re.search(r"Scheduler at:\s+(tcp://[\d.]+:\d+)", log_path.read_text())
            address = found.group(1) if found else None
            time.sleep(0.2)
        assert address, log_path.read_text()
        for i in range(2):
            with open(tmp_path / f"worker{i}.log", "w") as log:
                workers.append(_start([str(BIN / "dask"), "worker", address, "--nthreads", "1",
                                       "--no-dashboard", "--name", f"w{i}", "--no-nanny"], log))
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=30)
        yield address, workers
    finally:
        for process in [*workers, scheduler]:
            _stop(process)


def _frame(results):
    return results.sort_values("case").reset_index(drop=True)[["case", "key", "status", *METRICS]]


def test_sweep_and_validate_on_a_scheduler_match_the_local_executor(native_fmus, fmu_root, tmp_path, cluster):
    address, workers = cluster
    spec = tmp_path / "cluster.toml"
    spec.write_text(SPEC)
    local = run_sweep(spec, tmp_path / "local", ExecutorSpec("local", 2), fmu_root, "native", plot=False)
    assert len(local.results) == 18 and (local.results["status"] == "ok").all()
    assert main(["sweep", str(spec), "--out", str(tmp_path / "dask"), "--scheduler", address, "--fmu-dir",
                 str(fmu_root), "--flavour", "native", "--quiet", "--no-plot"]) == 0
    remote = pd.read_parquet(tmp_path / "dask" / "cluster" / "results.parquet")
    pd.testing.assert_frame_equal(_frame(remote), _frame(local.results))

    # validate through --scheduler: the same table as the local run
    cases = Path(__file__).parents[2] / "reference_data" / "cases"
    chosen = tmp_path / "cases"
    chosen.mkdir()
    for stem in ("step-30_spring-off_damper-on", "workspace-0.1"):
        for source in cases.glob(f"{stem}.*"):
            (chosen / source.name).write_bytes(source.read_bytes())
    args = [str(chosen), "--fmu-dir", str(fmu_root), "--flavour", "native", "--quiet"]
    assert main(["validate", *args, "--out", str(tmp_path / "v-local")]) == 0
    assert main(["validate", *args, "--out", str(tmp_path / "v-dask"), "--scheduler", address]) == 0
    assert (tmp_path / "v-local" / "junit.xml").exists()
    table = lambda folder: [line for line in (folder / "validation.md").read_text().splitlines()
                            if line.startswith("| ") and "wall" not in line and "[s]" not in line]
    rows = lambda folder: [line.rsplit("|", 3)[0] for line in table(folder)]  # without the times
    assert rows(tmp_path / "v-dask") == rows(tmp_path / "v-local")


def test_a_worker_killed_mid_sweep_loses_no_case(native_fmus, fmu_root, tmp_path, cluster):
    address, workers = cluster
    spec = tmp_path / "cluster.toml"
    spec.write_text(SPEC.replace("t_end = 0.5", "t_end = 1.5"))
    reference = run_sweep(spec, tmp_path / "local", ExecutorSpec("local", 2), fmu_root, "native", plot=False)

    from cosim.studies import sweep as sweep_module

    killed = []
    real = sweep_module.run_tasks

    def kill_after_three(*args, **kwargs):
        for n, item in enumerate(real(*args, **kwargs)):
            if n == 3 and not killed:
                _stop(workers[0])
                killed.append(n)
            yield item

    sweep_module.run_tasks = kill_after_three
    try:
        first = run_sweep(spec, tmp_path / "dask", ExecutorSpec("dask", 1, address), fmu_root, "native", plot=False)
    finally:
        sweep_module.run_tasks = real
    assert killed
    if first.missing:  # whatever did not come back runs on the re-run
        first = run_sweep(spec, tmp_path / "dask", ExecutorSpec("dask", 1, address), fmu_root, "native", plot=False)
    assert not first.missing
    pd.testing.assert_frame_equal(_frame(first.results), _frame(reference.results))
