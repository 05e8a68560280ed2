"""The test suite's optional dependencies: the ``[test]`` extra (CoolProp, libcosimpy, dask.distributed,
ziglang, fmu-manipulation-toolbox) and a C compiler.

On a developer's machine a test that needs one that is missing is skipped. In CI (``.ci/run`` sets
``STRUT_REQUIRE_TEST_DEPS=1``) such a skip fails the run instead: ``tests/conftest.py`` turns every
skip whose reason starts with one of ``MISSING`` into a failure, so a dependency that fell out of
the ``[test]`` extra cannot hide the tests that need it. ``pytest.importorskip`` gives the first
reason; ``skip_missing`` the second, for what is not a module (a program, the compiler).
"""

from __future__ import annotations

import os

import pytest

SWITCH = "STRUT_REQUIRE_TEST_DEPS"
MISSING = ("could not import", "missing test dependency: ", "no C compiler")


def required() -> bool:
    """True in CI: a missing dependency fails the test that needs it."""
    return os.environ.get(SWITCH) == "1"


def is_missing_dependency(reason: str) -> bool:
    return reason.startswith(MISSING)


def skip_missing(what: str):
    """Skip (or, under the switch, fail) a test for a missing dependency, ``what`` naming it."""
    pytest.skip(f"missing test dependency: {what}")
