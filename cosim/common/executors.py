"""Where the cases of a study run: in this process, in local worker processes, or on Dask.

:func:`run_tasks` maps a module-level function over a list of items and yields ``(index,
result)`` as each finishes, in the order they finish, with a progress bar:

- ``local`` (the default): ``jobs`` worker processes of the spawn context (the FMUs' native
  libraries are not fork-safe); with ``jobs`` = 1, in this process. Workers ignore SIGINT, so a
  Ctrl-C reaches only the parent, which stops submitting; the cases running finish. A worker that
  dies breaks a process pool: the pool is started again and the unfinished items resubmitted.
- ``dask``: a local Dask cluster of ``jobs`` worker processes (one thread each), or, with a
  ``scheduler`` address, an existing cluster. A worker lost mid-task has its tasks rescheduled by
  the scheduler on the others.

Items travel to the workers pickled, so they carry paths and numbers, never FMU objects. At most
a few items per worker are in flight at once, so that a Ctrl-C stops the submitting promptly; the
ones not finished come back as :class:`Lost` (what a re-run picks up). An exception raised by the
function itself is the caller's business: a case function should catch its own failures and
return them as results, so that an exception here means lost work (a dead worker, a closed
connection), not a failed case.
"""

from __future__ import annotations

import multiprocessing
import signal as os_signal
import uuid
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Callable, Iterator

from cosim.common import interrupt
from cosim.common.progress import Progress

EXECUTORS = ("local", "dask")
IN_FLIGHT_PER_WORKER = 2  # items submitted ahead per worker: enough to keep it busy
_POOL_RESTARTS = 3  # a local pool broken by a dead worker is started again this often


@dataclass(frozen=True)
class ExecutorSpec:
    """``--executor``, ``--jobs`` and ``--scheduler``, checked."""

    kind: str = "local"
    jobs: int = 1
    scheduler: str | None = None

    def __post_init__(self):
        if self.kind not in EXECUTORS:
            raise ValueError(f"--executor {self.kind!r}: choose one of {', '.join(EXECUTORS)}")
        if isinstance(self.jobs, bool) or not isinstance(self.jobs, int) or self.jobs < 1:
            raise ValueError(f"--jobs {self.jobs!r} must be an integer >= 1")
        if self.scheduler is not None and self.kind != "dask":
            raise ValueError(f"--scheduler {self.scheduler}: only with --executor dask (or without --executor)")

    @classmethod
    def from_options(cls, executor: str | None, jobs: int, scheduler: str | None) -> "ExecutorSpec":
        """From the command line: ``--scheduler`` alone means Dask."""
        return cls(executor or ("dask" if scheduler else "local"), jobs, scheduler)

    def describe(self) -> str:
        if self.kind == "dask":
            return f"dask scheduler {self.scheduler}" if self.scheduler else f"local dask cluster, {self.jobs} workers"
        return f"{self.jobs} local processes" if self.jobs > 1 else "this process"


@dataclass(frozen=True)
class Lost:
    """An item whose result never came back (a dead worker, a closed connection, Ctrl-C first)."""

    reason: str


def run_tasks(fn: Callable, items: list, spec: ExecutorSpec | None = None, progress: bool = False,
              label: str = "cases", worker_setup: Callable[[], None] | None = None) -> Iterator[tuple[int, object]]:
    """Yield ``(index, fn(items[index]))`` as each finishes; ``Lost`` for an item whose result did
    not come back. After Ctrl-C (the interrupt flag) no new item is submitted, and the ones not
    started come back as ``Lost``. ``worker_setup`` runs once in each local worker process (Dask
    workers run what ``fn`` itself sets up)."""
    spec = spec or ExecutorSpec()
    if not items:
        return
    with interrupt.deferred(), Progress(len(items), progress, label, unit="case") as bar:
        done = 0
        if spec.kind == "local" and (spec.jobs == 1 or len(items) == 1):
            if worker_setup is not None:
                worker_setup()
            for index, item in enumerate(items):
                if interrupt.requested():
                    yield index, Lost("interrupted before it started")
                    continue
                yield index, fn(item)
                done += 1
                bar.update(done)
            return
        runner = _local if spec.kind == "local" else _dask
        for index, result in runner(fn, items, spec, worker_setup):
            yield index, result
            done += 1
            bar.update(done)


def _ignore_sigint(setup: Callable[[], None] | None) -> None:
    # Ctrl-C reaches the whole process group; the parent decides, a worker finishes its case.
    os_signal.signal(os_signal.SIGINT, os_signal.SIG_IGN)
    if setup is not None:
        setup()


def _local(fn, items, spec: ExecutorSpec, setup) -> Iterator[tuple[int, object]]:
    todo = list(range(len(items)))
    restarts = 0
    while todo:
        broken = False
        with ProcessPoolExecutor(max_workers=spec.jobs, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_ignore_sigint, initargs=(setup,)) as pool:
            queue = list(todo)
            pending: dict = {}
            while (queue or pending) and not broken:
                while queue and len(pending) < IN_FLIGHT_PER_WORKER * spec.jobs and not interrupt.requested():
                    index = queue.pop(0)
                    pending[pool.submit(fn, items[index])] = index
                if not pending:
                    break  # interrupted with nothing running
                finished, _ = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                for future in finished:
                    index = pending.pop(future)
                    try:
                        result = future.result()
                    except BrokenProcessPool:
                        broken = True
                        queue.insert(0, index)
                        continue
                    todo.remove(index)
                    yield index, result
            if broken:
                for future, index in pending.items():
                    future.cancel()
                    queue.insert(0, index)
        if interrupt.requested():
            for index in todo:
                yield index, Lost("interrupted before it started")
            return
        if broken:
            restarts += 1
            if restarts > _POOL_RESTARTS:
                for index in todo:
                    yield index, Lost(f"worker processes died {restarts} times")
                return


def _dask(fn, items, spec: ExecutorSpec, setup) -> Iterator[tuple[int, object]]:
    from distributed import Client, LocalCluster, as_completed  # noqa: PLC0415 - optional: the cluster extra

    cluster = None
    if spec.scheduler is None:
        cluster = LocalCluster(n_workers=spec.jobs, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(spec.scheduler, timeout=30)
    try:
        threads = max(1, sum(client.nthreads().values()))
        window = IN_FLIGHT_PER_WORKER * threads
        queue = list(range(len(items)))
        index_of: dict = {}
        running = as_completed()

        def submit() -> None:
            while queue and running.count() < window and not interrupt.requested():
                index = queue.pop(0)
                # A fresh key per submission: never a result cached on the scheduler from another call.
                future = client.submit(fn, items[index], pure=False, key=f"case-{index}-{uuid.uuid4().hex}")
                index_of[future.key] = index
                running.add(future)

        submit()
        while running.count():
            future = next(running)
            index = index_of.pop(future.key)
            try:
                result = future.result()
            except Exception as exc:  # noqa: BLE001 - a dead worker or connection: the item is lost, not failed
                result = Lost(f"{type(exc).__name__}: {exc}")
            yield index, result
            if interrupt.requested():
                for left in list(running.futures):
                    left.cancel()
                for left in [*index_of.values(), *queue]:
                    yield left, Lost("interrupted before it finished")
                return
            submit()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
