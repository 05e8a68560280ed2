"""Damper tables: interpolation, extrapolation, files, validation and the default shape."""


import numpy as np
import pytest

from strut_physics import DamperTableError, DamperTables, default_tables


def test_interpolation_is_exact_at_nodes_and_linear_between():
    t = DamperTables((-1.0, 0.0, 1.0, 2.0), (-4000.0, 0.0, 3000.0, 3500.0), (-2000.0, 0.0, 1000.0, 1200.0))
    assert t.force(1.0, True) == 3000.0
    assert t.force(0.5, True) == pytest.approx(1500.0)
    assert t.force(1.5, False) == pytest.approx(1100.0)
    assert t.force(-0.25, False) == pytest.approx(-500.0)


def test_extrapolation_continues_the_end_segments():
    t = DamperTables((-1.0, 0.0, 1.0, 2.0), (-4000.0, 0.0, 3000.0, 3500.0), (-2000.0, 0.0, 1000.0, 1200.0))
    assert t.force(3.0, True) == pytest.approx(4000.0)
    assert t.force(-2.0, True) == pytest.approx(-8000.0)
    assert t.valid_range == (-1.0, 2.0)


def test_csv_round_trip(tmp_path):
    path = tmp_path / "tables.csv"
    default_tables().to_csv(path)
    loaded = DamperTables.from_csv(path)
    assert loaded.v == default_tables().v and loaded.D_on == default_tables().D_on
    assert loaded.source == str(path)


def test_csv_with_comments_and_other_column_order(tmp_path):
    path = tmp_path / "tables.csv"
    path.write_text("# measured 2026-12-01\nD_off, v, D_on\n-1000,-0.5,-2000\n0,0,0\n800,0.5,2500\n")
    t = DamperTables.from_csv(path)
    assert t.force(0.25, True) == pytest.approx(1250.0)
    assert t.force(-0.25, False) == pytest.approx(-500.0)


@pytest.mark.parametrize("text, match", [
    ("v,D_on\n0,0\n1,1\n", "columns"),
    ("v,D_on,D_off\n0,0,0\n1,abc,10\n", r"line 3, column 'D_on'"),
    ("v,D_on,D_off\n0,0,0\n", "at least two rows"),
    ("v,D_on,D_off\n0,0,0\n1,nan,10\n", r"D_on\[1\] = nan"),
    ("v,D_on,D_off\n-1,100,-10\n0,0,0\n", "sign of the speed"),
    ("v,D_on,D_off\n0,0,0\n0,10,10\n", "increase strictly"),
])
def test_malformed_files_are_refused_with_the_place_named(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(DamperTableError, match=match):
        DamperTables.from_csv(path)


def test_missing_file_is_refused_by_name(tmp_path):
    with pytest.raises(DamperTableError, match="nope.csv"):
        DamperTables.from_csv(tmp_path / "nope.csv")


def test_default_tables_have_the_shape_the_seed_describes():
    t = default_tables()
    # "off" about half of "on" in compression above 0.25 m/s
    for v in (-0.25, -0.5, -1.0, -2.0):
        assert t.force(v, False) / t.force(v, True) == pytest.approx(0.5, abs=0.05)
    # rebound exceeds compression at the sine sweep's speeds (15 mm up to 15 Hz: 1.4 m/s)
    for v in np.linspace(0.05, 1.5, 30):
        assert t.force(v, True) > -t.force(-v, True)
        assert t.force(v, False) > -t.force(-v, False)
    # rebound flattens: the slope at high speed is a small fraction of the low-speed slope
    low = t.force(0.05, True) / 0.05
    high = (t.force(2.0, True) - t.force(1.0, True)) / 1.0
    assert high < 0.05 * low
    assert "illustrative" in t.source
