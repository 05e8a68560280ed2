"""The same sources give the same .fmu, byte for byte; the description states the package's
version and a date from SOURCE_DATE_EPOCH; the C log categories come from the one Python list."""

from __future__ import annotations

import hashlib
import shutil
import zipfile

import pytest
import strut_physics
from fmpy import read_model_description

from cosim.fmu.model_description import LOG_CATEGORIES
from cosim.fmu.native_build import build_native_one
from strut_fmi import registry

pytestmark = pytest.mark.skipif(shutil.which("cc") is None,
                                reason="no C compiler 'cc': the native FMUs cannot be built")


def test_two_builds_of_the_same_sources_are_byte_identical(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    first = build_native_one(registry.RIG, tmp_path / "a").fmu
    second = build_native_one(registry.RIG, tmp_path / "b").fmu
    assert hashlib.sha256(first.read_bytes()).digest() == hashlib.sha256(second.read_bytes()).digest()
    md = read_model_description(str(first))
    assert md.version == strut_physics.__version__
    assert md.generationDateAndTime == "2023-11-14T22:13:20Z"
    with zipfile.ZipFile(first) as zf:
        names = zf.namelist()
        assert names == sorted(names)
        assert {info.date_time for info in zf.infolist()} == {(2023, 11, 14, 22, 13, 20)}
        table = zf.read("sources/SprungMassRig_variables.c").decode()
    # the C core's categories, generated from the list the model description is written from
    assert [c.name for c in md.logCategories] == [name for name, _ in LOG_CATEGORIES]
    assert "FMU_LOG_CATEGORIES[] = {" + ", ".join(f'"{n}"' for n, _ in LOG_CATEGORIES) + "};" in table
