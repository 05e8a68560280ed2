"""Shared fixtures: the FMUs of both flavours, built once per test session into a temporary
folder laid out as ``build/fmu/`` is (``<folder>/python/``, ``<folder>/native/``,
``<folder>/native-fmi3/``); and, under ``STRUT_REQUIRE_TEST_DEPS=1`` (CI), a skip for a missing
dependency turned into a failure (tests/dependencies.py)."""

import pytest
from dependencies import SWITCH, is_missing_dependency, required


def _fail_if_missing(report) -> None:
    """A skip for a missing dependency, made a failure that says why (the switch is on)."""
    if not (report.skipped and required() and isinstance(report.longrepr, tuple)):
        return
    reason = report.longrepr[2].removeprefix("Skipped: ")
    if is_missing_dependency(reason):
        report.outcome = "failed"
        report.longrepr = f"{reason}\n({SWITCH}=1: a missing [test] dependency fails the run, it is not a skip)"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    _fail_if_missing(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    _fail_if_missing(outcome.get_result())


@pytest.fixture(scope="session")
def fmu_root(tmp_path_factory):
    return tmp_path_factory.mktemp("fmu")


@pytest.fixture(scope="session")
def built_fmus(fmu_root):
    """The Python flavour (pythonfmu)."""
    from cosim.fmu.build import build_all
    from cosim.fmu.hosting import fmu_paths

    build_all(fmu_root / "python")
    return fmu_paths(fmu_root, "python")


@pytest.fixture(scope="session")
def native_fmus(fmu_root):
    """The native flavour (C), linux64; skipped without a C compiler."""
    from cosim.fmu.hosting import fmu_paths
    from cosim.fmu.native_build import build_native_all, c_compiler

    if c_compiler() is None:
        pytest.skip("no C compiler (cc or $CC): the native FMUs cannot be built")  # fails under the switch
    build_native_all(fmu_root / "native")
    return fmu_paths(fmu_root, "native")


@pytest.fixture(scope="session")
def native_fmi3_fmus(fmu_root):
    """The native flavour as FMI 3.0 (``<folder>/native-fmi3/``), x86_64-linux; skipped without a C compiler."""
    from cosim.fmu.native_build import c_compiler
    from cosim.fmu.native_build_fmi3 import FOLDER, build_native_fmi3_all

    if c_compiler() is None:
        pytest.skip("no C compiler (cc or $CC): the native FMUs cannot be built")  # fails under the switch
    return {build.fmu.stem: build.fmu for build in build_native_fmi3_all(fmu_root / FOLDER)}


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
