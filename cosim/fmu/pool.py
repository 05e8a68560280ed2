"""A per-process pool of FMU instances, reused through fmi2Reset (fmi3Reset for FMI 3.0).

A worker that runs many short cases spends much of each one extracting the FMU's zip and loading
its library when every run instantiates afresh. With the pool active in a process
(:func:`enable`, or :func:`pooling` for a block), :class:`~cosim.harness.coupling.Coupling`
borrows its instances from it instead of creating them, and gives them back at the end of the
run: each FMU is extracted once per process, and an instance given back is reset with fmi2Reset
(back to the state after instantiation, every variable at its start value) before its next run.
An instance that fails to reset (after a fatal status, for example) is freed and dropped; the
next borrower gets a new one. Outside an active pool nothing changes: instances are created and
freed per run. The pool hands out each instance to one borrower at a time (a lock guards it), so
threads may share it.
"""

from __future__ import annotations

import shutil
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path

from fmpy import extract

from cosim.fmu.hosting import FmuInstance, open_instance


class InstancePool:
    """Idle instances by (FMU file, its size and time stamp, instance name); each FMU extracted once."""

    def __init__(self):
        self._lock = threading.Lock()
        self._idle: dict[tuple, list[FmuInstance]] = {}
        self._extracted: dict[tuple, Path] = {}
        self.created = 0  # instances made (for tests and benchmarks)
        self.reused = 0  # borrows served by a reset instance
        self.discarded = 0  # instances dropped because they did not reset

    @staticmethod
    def _file_key(path: Path) -> tuple:
        stat = path.stat()
        return str(path.resolve()), stat.st_size, stat.st_mtime_ns

    def borrow(self, path: Path | str, name: str) -> FmuInstance:
        """An instance of the FMU at ``path`` named ``name``: an idle one if there is, else a new one."""
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"FMU {path} not found: build it with `strut-cosim build`")
        file_key = self._file_key(path)
        with self._lock:
            idle = self._idle.get((*file_key, name))
            if idle:
                self.reused += 1
                instance = idle.pop()
                instance.messages.clear()
                return instance
            folder = self._extracted.get(file_key)
            if folder is None:
                folder = Path(extract(str(path), unzipdir=tempfile.mkdtemp(prefix="cosim-pool-")))
                self._extracted[file_key] = folder
            self.created += 1
        return open_instance(path, name, extracted=folder)

    def give_back(self, instance: FmuInstance) -> None:
        """Reset the instance and keep it for the next borrower; free it if it does not reset."""
        try:
            instance.reset()
        except Exception:  # noqa: BLE001 - an instance that cannot reset is dropped, whatever the FMU raised
            self.discarded += 1
            _free_quietly(instance)
            return
        key = (*self._file_key(instance.path), instance.name)
        with self._lock:
            self._idle.setdefault(key, []).append(instance)

    def clear(self) -> None:
        """Free every idle instance and remove the extracted FMUs."""
        with self._lock:
            idle, self._idle = self._idle, {}
            folders, self._extracted = self._extracted, {}
        for instances in idle.values():
            for instance in instances:
                _free_quietly(instance)
        for folder in folders.values():
            shutil.rmtree(folder, ignore_errors=True)


def _free_quietly(instance: FmuInstance) -> None:
    try:
        instance.free()
    except Exception:  # noqa: BLE001 - a failed FMU may refuse to terminate; it is dropped either way
        pass


_ACTIVE: InstancePool | None = None


def active() -> InstancePool | None:
    """The pool of this process, if one is enabled."""
    return _ACTIVE


def enable() -> InstancePool:
    """Enable this process's pool (idempotent): what a worker process calls before its first case."""
    global _ACTIVE
    if _ACTIVE is None:
        _ACTIVE = InstancePool()
    return _ACTIVE


def disable() -> None:
    global _ACTIVE
    pool, _ACTIVE = _ACTIVE, None
    if pool is not None:
        pool.clear()


@contextmanager
def pooling():
    """A pool for the block (the one already enabled, if any, which then stays enabled)."""
    if _ACTIVE is not None:
        yield _ACTIVE
        return
    pool = enable()
    try:
        yield pool
    finally:
        disable()
