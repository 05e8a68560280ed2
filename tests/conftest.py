"""Shared fixtures: the FMUs of both flavours, built once per test run into a temporary folder
laid out as ``build/fmu/`` is (``<folder>/python/``, ``<folder>/native/``, ``<folder>/native-fmi3/``);
and, under ``STRUT_REQUIRE_TEST_DEPS=1`` (CI), a skip for a missing dependency turned into a
failure (tests/dependencies.py).

Under pytest-xdist (``-n auto``) the workers share one such folder: the first worker that needs
a set builds it while holding that set's lock, the others wait on the lock and find it built. A
set is built once per run, not once per worker (each costs tens of seconds of CPU on two cores)."""

import contextlib
import os
from pathlib import Path

import pytest
from dependencies import SWITCH, is_missing_dependency, required

try:
    import fcntl
except ImportError:  # not on Windows: there each worker builds into its own folder
    fcntl = None


def _fail_if_missing(report) -> None:
    """A skip for a missing dependency, made a failure that says why (the switch is on)."""
    if not (report.skipped and required() and isinstance(report.longrepr, tuple)):
        return
    reason = report.longrepr[2].removeprefix("Skipped: ")
    if is_missing_dependency(reason):
        report.outcome = "failed"
        report.longrepr = f"{reason}\n({SWITCH}=1: a missing [test] dependency fails the run, it is not a skip)"


def pytest_collection_modifyitems(config, items):
    """The tests marked slow first, the rest in their order: under xdist each worker then starts on
    its share of them while the others run the rest, rather than one of them running alone at the
    end of the run with the other workers idle."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    _fail_if_missing(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    _fail_if_missing(outcome.get_result())


def _shared() -> bool:
    """Whether this process is one of several xdist workers that can share a build folder."""
    return fcntl is not None and "PYTEST_XDIST_WORKER" in os.environ


@pytest.fixture(scope="session")
def fmu_root(tmp_path_factory):
    if _shared():  # the workers' base folders sit side by side in the run's folder
        root = tmp_path_factory.getbasetemp().parent / "fmu-shared"
        root.mkdir(exist_ok=True)
        return root
    return tmp_path_factory.mktemp("fmu")


@contextlib.contextmanager
def _building(folder: Path):
    """Yields True if the caller is to build ``folder`` (then it must finish for the set to count as
    built), False if it is built already; across xdist workers, under an exclusive lock."""
    marker = folder.parent / f".{folder.name}.built"
    with contextlib.ExitStack() as stack:
        if _shared():
            lock = stack.enter_context(open(folder.parent / f".{folder.name}.lock", "w"))
            fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes, also if the build raises
        yield not marker.exists()
        marker.touch()


def _skip_without_compiler() -> None:
    from cosim.fmu.native_build import c_compiler

    if c_compiler() is None:
        pytest.skip("no C compiler (cc or $CC): the native FMUs cannot be built")  # fails under the switch


@pytest.fixture(scope="session")
def built_fmus(fmu_root):
    """The Python flavour (pythonfmu)."""
    from cosim.fmu.build import build_all
    from cosim.fmu.hosting import fmu_paths

    with _building(fmu_root / "python") as build:
        if build:
            build_all(fmu_root / "python")
    return fmu_paths(fmu_root, "python")


@pytest.fixture(scope="session")
def native_fmus(fmu_root):
    """The native flavour (C), linux64; skipped without a C compiler."""
    from cosim.fmu.hosting import fmu_paths
    from cosim.fmu.native_build import build_native_all

    _skip_without_compiler()
    with _building(fmu_root / "native") as build:
        if build:
            build_native_all(fmu_root / "native")
    return fmu_paths(fmu_root, "native")


@pytest.fixture(scope="session")
def native_fmi3_fmus(fmu_root):
    """The native flavour as FMI 3.0 (``<folder>/native-fmi3/``), x86_64-linux; skipped without a C compiler."""
    from cosim.fmu.hosting import fmu_paths
    from cosim.fmu.native_build_fmi3 import FOLDER, build_native_fmi3_all

    _skip_without_compiler()
    with _building(fmu_root / FOLDER) as build:
        if build:
            build_native_fmi3_all(fmu_root / FOLDER)
    return fmu_paths(fmu_root, "native", 3)


@pytest.fixture(scope="session")
def fmu_dir(built_fmus, fmu_root, request):
    """The folder of the session's FMUs, for the functions that take an FMU folder: the Python
    flavour, and the native one where a C compiler is (built once for the session by its fixture,
    not a second time by a command that finds it missing)."""
    from cosim.fmu.native_build import c_compiler

    if c_compiler() is not None:
        request.getfixturevalue("native_fmus")
    return fmu_root


@pytest.fixture(params=["python", "native"])
def either_fmus(request):
    """The FMUs of each flavour in turn, for a behaviour both must show alike."""
    return request.getfixturevalue("built_fmus" if request.param == "python" else "native_fmus")


@pytest.fixture
def either_flavour(request, either_fmus):
    """The flavour ``either_fmus`` holds this time, "python" or "native", for where the two differ by design."""
    return request.node.callspec.params["either_fmus"]
