"""Shared fixtures: the two FMUs, built once per test session into a temporary folder."""

import pytest


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory):
    from cosim.fmu.build import build_all
    from cosim.fmu.hosting import fmu_paths

    folder = tmp_path_factory.mktemp("fmu")
    build_all(folder)
    return fmu_paths(folder)


@pytest.fixture(scope="session")
def fmu_dir(built_fmus):
    """The folder of the session's FMUs, for the functions that take an FMU folder."""
    return next(iter(built_fmus.values())).parent
