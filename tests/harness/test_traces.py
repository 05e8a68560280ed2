"""Trace files: the contract of docs/interface.md (section 6), and a clear refusal of every malformed file."""

import json

import numpy as np
import pandas as pd
import pytest

from cosim.common.files import sha256_of
from cosim.harness.traces import KNOWN_COLUMNS, TraceError, load_trace, seconds, write_trace


def _write(tmp_path, text, sidecar=None, name="run.csv", sidecar_suffix=".json"):
    path = tmp_path / name
    path.write_text(text)
    if sidecar is not None:
        side = path.with_suffix(sidecar_suffix)
        side.write_text(json.dumps(sidecar) if sidecar_suffix == ".json" else sidecar)
    return path


GOOD = "time,z_road,spring_cmd,damper_cmd,a_body\n0.0,0.0,0,1,0.0\n0.001,1.5,0,1,0.1\n0.002,3.0,1,1,0.2\n"


def test_a_good_trace_loads_in_si_with_its_sidecar(tmp_path):
    path = _write(tmp_path, GOOD, {"provenance": {"kind": "measured", "rig": "SDOF"}, "units": {"z_road": "mm"}})
    trace = load_trace(path, required=("time", "z_road"))
    np.testing.assert_allclose(trace.frame["z_road"], [0.0, 1.5e-3, 3.0e-3])
    assert trace.frame["spring_cmd"].tolist() == [0, 0, 1]
    assert trace.frame["spring_cmd"].dtype.kind == "i"
    assert trace.provenance == "measured"
    assert len(trace.sha256) == 64


def test_toml_sidecar_and_unit_offsets(tmp_path):
    text = "time,T1,p1\n0,20,94.2\n1,21,95\n"
    path = _write(tmp_path, text, '[provenance]\nkind = "measured"\n[units]\nT1 = "degC"\np1 = "bar"\n',
                  sidecar_suffix=".toml")
    trace = load_trace(path)
    assert trace.frame["T1"].tolist() == pytest.approx([293.15, 294.15])
    assert trace.frame["p1"].tolist() == pytest.approx([94.2e5, 95e5])


def test_measured_channels_of_table_4_2_load(tmp_path):
    """Actuator displacement and force, relative displacement, body acceleration, two pressures."""
    text = ("time,z_road,F_actuator,x,a_body,p1,p2\n0,0,31000,0,0,9.4e6,9.4e6\n"
            "0.001,0.001,31100,-0.001,0.02,9.5e6,9.4e6\n")
    trace = load_trace(_write(tmp_path, text))
    assert trace.columns == ["time", "z_road", "F_actuator", "x", "a_body", "p1", "p2"]


@pytest.mark.parametrize("text, column, line, words", [
    ("t,z_road\n0,0\n1,1\n", "t", 1, "first column must be 'time'"),
    ("time,z_road,wheel_speed\n0,0,1\n1,1,1\n", "wheel_speed", 1, "unknown column"),
    ("time,x\n0,0\n1,1\n", "z_road", 1, "missing column 'z_road'"),
    ("time,z_road\n0,0\n0.1,1\n0.1,2\n", "time", 4, "time must increase"),
    ("time,z_road\n0,0\n0.2,1\n0.1,2\n", "time", 4, "time must increase"),
    ("time,z_road\n0,0\n0.1,\n0.2,2\n", "z_road", 3, "empty cell"),
    ("time,z_road\n0,0\n0.1,nan\n0.2,2\n", "z_road", 3, "not a finite number"),
    ("time,z_road\n0,0\n0.1,1.2.3\n0.2,2\n", "z_road", 3, "'1.2.3', not a finite number"),
    ("time,z_road,damper_cmd\n0,0,0\n0.1,1,0.5\n", "damper_cmd", 3, "0 or 1"),
    ("time,z_road,z_road\n0,0,0\n0.1,1,1\n", "z_road", 1, "named twice"),
])
def test_malformed_files_are_refused_naming_file_column_and_line(tmp_path, text, column, line, words):
    path = _write(tmp_path, text)
    with pytest.raises(TraceError) as info:
        load_trace(path, required=("time", "z_road"))
    error = info.value
    assert (error.column, error.line) == (column, line)
    assert words in str(error)
    assert str(path) in str(error)


@pytest.mark.parametrize("sidecar, words", [
    ({"units": {"z_road": "furlong"}}, "unknown unit 'furlong'"),
    ({"units": {"z_road": "bar"}}, "'bar' is a Pa unit, but z_road is in m"),
    ({"units": {"p2": "bar"}}, "names a column the trace does not have"),
    ({"units": {"damper_cmd": "mm"}}, "valve signals have no unit"),
    ({"unit": {"z_road": "mm"}}, "unknown sidecar key(s) ['unit']"),
    ({"provenance": {"kind": "guessed"}}, "provenance kind 'guessed'"),
    ({"format": "strut-trace 7"}, "format 'strut-trace 7'"),
])
def test_bad_sidecars_are_refused(tmp_path, sidecar, words):
    path = _write(tmp_path, "time,z_road,damper_cmd\n0,0,0\n0.1,1,1\n", sidecar)
    with pytest.raises(TraceError) as info:
        load_trace(path)
    assert words in str(info.value)
    assert "run.json" in str(info.value)


def test_unreadable_sidecar_and_missing_file(tmp_path):
    path = _write(tmp_path, GOOD)
    path.with_suffix(".json").write_text("{not json")
    with pytest.raises(TraceError, match="unreadable sidecar"):
        load_trace(path)
    with pytest.raises(TraceError, match="no such file"):
        load_trace(tmp_path / "absent.csv")


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_written_results_load_back_as_a_trace(tmp_path, suffix):
    frame = pd.DataFrame({"time": [0.0, 0.001, 0.002], "x": [0.0, -1e-3, -2e-3], "F": [3.1e4, 3.2e4, 3.3e4],
                          "spring_cmd": [0, 1, 1]})
    path = write_trace(tmp_path / f"out{suffix}", frame, {"provenance": {"kind": "simulated", "by": "test"},
                                                          "run": {"h": 1e-3, "nan": float("nan")}})
    side = json.loads(path.with_suffix(".json").read_text())
    assert side["provenance"]["kind"] == "simulated"
    assert side["run"]["nan"] is None  # NaN is no JSON
    trace = load_trace(path)
    assert trace.sha256 == side["provenance"]["sha256"]
    pd.testing.assert_frame_equal(trace.frame, frame, check_dtype=False)


def test_write_refuses_columns_outside_the_contract(tmp_path):
    with pytest.raises(ValueError, match="not trace columns"):
        write_trace(tmp_path / "a.csv", pd.DataFrame({"time": [0.0], "speed": [1.0]}), {})
    with pytest.raises(ValueError, match="must end in .csv, .csv.gz, .parquet"):
        write_trace(tmp_path / "a.txt", pd.DataFrame({"time": [0.0]}), {})


def test_every_fmu_input_and_output_is_a_trace_column():
    for name in ("z_road", "v_road", "x", "v", "spring_cmd", "damper_cmd", "F", "a_body", "p1", "p2", "T1",
                 "spring_state", "F_strut", "z_body"):
        assert name in KNOWN_COLUMNS
    assert KNOWN_COLUMNS["p1"] == "Pa" and KNOWN_COLUMNS["a_body"] == "m/s2"


def test_gzip_csv_round_trip_with_its_sidecar_and_stable_bytes(tmp_path):
    """``.csv.gz`` traces load like CSV; the sidecar is ``<stem>.json``; the same data gives the
    same bytes (gzip's header time is fixed), so the recorded SHA-256 identifies the data."""
    frame = pd.DataFrame({"time": [0.0, 0.5, 1.0], "x": [0.0, -0.01, 0.002], "spring_cmd": [0, 1, 1]})
    first = write_trace(tmp_path / "run.csv.gz", frame, {"provenance": {"kind": "generated"}}, float_format="%.7g")
    assert (tmp_path / "run.json").exists() and not (tmp_path / "run.csv.json").exists()
    trace = load_trace(first)
    assert trace.provenance == "generated"
    assert trace.frame["x"].tolist() == [0.0, -0.01, 0.002] and trace.frame["spring_cmd"].dtype.kind == "i"
    digest = sha256_of(first)
    write_trace(tmp_path / "run.csv.gz", frame, {"provenance": {"kind": "generated"}}, float_format="%.7g")
    assert sha256_of(first) == digest


def test_gzip_csv_bad_cell_is_named_with_its_line(tmp_path):
    import gzip

    path = tmp_path / "bad.csv.gz"
    with gzip.open(path, "wt") as f:
        f.write("time,x\n0,0\n0.1,oops\n")
    with pytest.raises(TraceError, match=r"line 3.*|.*'oops'") as info:
        load_trace(path)
    assert info.value.column == "x" and info.value.line == 3


# -- CSV as lab software writes it ---------------------------------------------------------------------
def test_a_utf8_byte_order_mark_is_read_as_excel_writes_it(tmp_path):
    """Excel's "CSV UTF-8" starts the file with a byte-order mark, and ends lines with CRLF."""
    path = tmp_path / "excel.csv"
    path.write_bytes(b"\xef\xbb\xbftime,z_road,damper_cmd\r\n0,0,0\r\n0.001,1.5,1\r\n")
    trace = load_trace(path, required=("time", "z_road"))
    assert trace.columns == ["time", "z_road", "damper_cmd"]
    assert trace.frame["z_road"].tolist() == [0.0, 1.5]


def test_semicolons_with_decimal_commas_are_read_as_a_spreadsheet_writes_them(tmp_path):
    path = tmp_path / "locale.csv"
    path.write_bytes(b"\xef\xbb\xbftime;z_road;damper_cmd\r\n0;0;0\r\n0,001;1,5;1\r\n0,002;-2,25e-3;1\r\n")
    trace = load_trace(path)
    assert trace.columns == ["time", "z_road", "damper_cmd"]
    assert trace.frame["time"].tolist() == [0.0, 0.001, 0.002]
    assert trace.frame["z_road"].tolist() == [0.0, 1.5, -2.25e-3]
    assert trace.frame["damper_cmd"].tolist() == [0, 1, 1]


def test_semicolons_with_decimal_points_are_read_too(tmp_path):
    trace = load_trace(_write(tmp_path, "time;x\n0;0\n0.5;-0.01\n"))
    assert trace.frame["x"].tolist() == [0.0, -0.01]


@pytest.mark.parametrize("text, line, words", [
    ("time;z_road\n0;0\n0,5;1,5\n1;1.5\n", 4, "'1.5': a decimal point in a file of semicolons and decimal commas; "
                                               "write '1,5'"),
    ("time;z_road\n0;0\n0,5;\n1;1\n", 3, "an empty cell"),
    ("time;z_road\n0;0\n0,5;abc\n", 3, "'abc', not a finite number"),
])
def test_a_bad_cell_among_decimal_commas_is_named_with_the_fix(tmp_path, text, line, words):
    with pytest.raises(TraceError) as info:
        load_trace(_write(tmp_path, text))
    assert (info.value.column, info.value.line) == ("z_road", line)
    assert words in str(info.value)


def test_times_in_messages_read_as_written_not_as_the_arithmetic_left_them(tmp_path):
    """0.9 ms in SI is 0.0009000000000000001 s: the message says 0.0009 s."""
    path = _write(tmp_path, "time,z_road\n0,0\n0.9,1\n0.9,2\n", {"units": {"time": "ms"}})
    with pytest.raises(TraceError, match=r"time must increase: 0\.0009 s follows 0\.0009 s$"):
        load_trace(path)
    assert seconds(0.0010000000000000009) == "0.001 s" and seconds(1.25e-7) == "1.25e-07 s"
    assert float(seconds(0.1 + 0.2)[:-2]) == 0.3  # what a person wrote comes back as written


def test_an_unreadable_table_says_how_it_was_read(tmp_path):
    path = tmp_path / "broken.csv"
    path.write_text('time;x\n0;0\n0,5;"1\n')  # an unterminated quote
    with pytest.raises(TraceError, match=r"unreadable table \(read as semicolon-separated, decimal commas\)"):
        load_trace(path)
    parquet = tmp_path / "broken.parquet"
    parquet.write_bytes(b"not parquet")
    with pytest.raises(TraceError, match=r"unreadable table: "):
        load_trace(parquet)
