"""Trace files: one CSV (or gzip-compressed ``.csv.gz``, or Parquet) per run, with a JSON or TOML
sidecar of the same stem (``run.csv.gz`` -> ``run.json``).

The contract is in ``docs/interface.md``, section 6: the first column is ``time`` [s]; the other columns are
named as the FMU variables (``z_road``, ``x``, ``spring_cmd``, ``F``, ``a_body``, ``p1`` ...)
and are SI unless the sidecar's ``units`` table says otherwise, in which case they are
converted on loading. A file that breaks the contract is refused with a :class:`TraceError`
naming the file, the column and the first bad row (as a line number of the CSV: the header is
line 1), so a user can open the file at the right place.

CSV as lab software writes it is read too: a UTF-8 byte-order mark (Excel's "CSV UTF-8"), and
semicolons between the values with decimal commas (a spreadsheet in a locale that writes
``0,001``), told from the header line and the first rows.

Sidecar keys (all optional)::

    {"format": "strut-trace 1",
     "provenance": {"kind": "measured" | "generated" | "reference" | "simulated", ...free text...},
     "units": {"z_road": "mm", "p1": "bar"},
     "rig": {"mode": "sdof" | "rig",                # the test set-up
             "preset": "sdof_rig" | "characterisation_rig",   # the strut's charge (default sdof_rig)
             "parameters": {"m": 2500.0, ...},      # the body FMU's parameters (SDOF mode)
             "h": 0.001, "configuration": {...}, "description": "..."},
     "parameters": {"T_ambient": 293.15, ...},      # strut FMU parameters (rig.NAME for the body's)
     "tolerances": {...},                           # validation criteria (``strut-cosim validate``)
     "description": "...", "run": {...}}            # written by the harness

Unknown keys are refused (a typo such as ``"unit"`` would otherwise lose the conversion).
"""

from __future__ import annotations

import csv
import gzip
import io
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from strut_fmi.table import QUARTER_CAR_VARIABLES, RIG_VARIABLES, STRUT_VARIABLES

from cosim.common.checks import number
from cosim.common.files import atomic_path, sha256_of
from cosim.inputs.motion import Mode
from cosim.inputs.presets import PRESETS

FORMAT = "strut-trace 1"
SIDECAR_KEYS = ("format", "provenance", "units", "rig", "parameters", "tolerances", "description", "run")
# measured: from a rig; generated: inputs made by a program, no outputs; reference: outputs simulated
# for regression, with tolerances; simulated: a harness run's results (validate skips these unless asked).
PROVENANCE_KINDS = ("measured", "generated", "reference", "simulated", "unknown")
RIG_KEYS = ("mode", "preset", "parameters", "h", "configuration", "description")
COMMAND_COLUMNS = ("spring_cmd", "damper_cmd", "spring_state", "damper_state")


def _known_columns() -> dict[str, str]:
    """Column name -> SI unit: the FMUs' inputs and outputs, and the rig's other channels."""
    known = {"time": "s"}
    for var in (*STRUT_VARIABLES, *RIG_VARIABLES, *QUARTER_CAR_VARIABLES):
        if var.causality in ("input", "output"):
            known.setdefault(var.name, var.unit)
    # Channels of the seed's rig (Table 4-2) that are no FMU variable.
    known.update(F_actuator="N")  # the actuator's load cell
    return known


KNOWN_COLUMNS: dict[str, str] = _known_columns()

# Non-SI unit -> (SI unit, factor, offset): value_SI = factor * value + offset.
_UNITS: dict[str, tuple[str, float, float]] = {
    "s": ("s", 1.0, 0.0), "ms": ("s", 1e-3, 0.0),
    "m": ("m", 1.0, 0.0), "mm": ("m", 1e-3, 0.0), "cm": ("m", 1e-2, 0.0),
    "m/s": ("m/s", 1.0, 0.0), "mm/s": ("m/s", 1e-3, 0.0),
    "m/s2": ("m/s2", 1.0, 0.0), "m/s^2": ("m/s2", 1.0, 0.0), "mm/s2": ("m/s2", 1e-3, 0.0),
    "g": ("m/s2", 9.80665, 0.0),  # standard gravity, as accelerometers are calibrated
    "N": ("N", 1.0, 0.0), "kN": ("N", 1e3, 0.0),
    "Pa": ("Pa", 1.0, 0.0), "kPa": ("Pa", 1e3, 0.0), "MPa": ("Pa", 1e6, 0.0), "bar": ("Pa", 1e5, 0.0),
    "K": ("K", 1.0, 0.0), "degC": ("K", 1.0, 273.15),
    "m3": ("m3", 1.0, 0.0), "l": ("m3", 1e-3, 0.0), "cm3": ("m3", 1e-6, 0.0),
    "m3/s": ("m3/s", 1.0, 0.0), "l/s": ("m3/s", 1e-3, 0.0), "l/min": ("m3/s", 1e-3 / 60.0, 0.0),
}


def seconds(value: float) -> str:
    """A time as a person writes it: ``0.001 s``, not ``0.0010000000000000009 s``. Fifteen
    significant digits are what a double holds of any decimal: a time written with up to fifteen
    comes back as written, and the noise of the arithmetic that made it is left out."""
    return f"{float(value):.15g} s"


@dataclass(frozen=True)
class Dialect:
    """How a CSV trace is written: the separator between values and the decimal mark."""

    sep: str = ","
    decimal: str = "."

    @property
    def name(self) -> str:
        return "comma-separated" if self.sep == "," else "semicolon-separated, decimal " + (
            "commas" if self.decimal == "," else "points")


_SNIFF_LINES = 20  # data lines looked at to tell a decimal comma from a decimal point


def csv_dialect(path: Path) -> Dialect:
    """Semicolons (a header with ``;`` and no ``,``) and, then, decimal commas if the first rows
    hold a comma; otherwise commas and decimal points."""
    with _open_text(path) as f:
        header = f.readline()
        if ";" not in header or "," in header:
            return Dialect()
        rows = [line for _, line in zip(range(_SNIFF_LINES), f)]
    return Dialect(";", "," if any("," in row for row in rows) else ".")


class TraceError(ValueError):
    """A trace file or its sidecar breaks the contract."""

    def __init__(self, path: Path | str, message: str, column: str | None = None, line: int | None = None):
        self.path, self.column, self.line = Path(path), column, line
        where = "".join((f", column {column!r}" if column else "", f", line {line}" if line else ""))
        super().__init__(f"{path}{where}: {message}")


@dataclass
class Trace:
    """A loaded trace: the data in SI, its sidecar, and the checksum of the file."""

    path: Path | None
    frame: Any  # pandas.DataFrame, time first
    sidecar: dict = field(default_factory=dict)
    sha256: str = ""

    @property
    def columns(self) -> list[str]:
        return list(self.frame.columns)

    @property
    def provenance(self) -> str:
        return self.sidecar.get("provenance", {}).get("kind", "unknown")

    def has(self, name: str) -> bool:
        return name in self.frame.columns


TRACE_SUFFIXES = (".csv", ".csv.gz", ".parquet")


def trace_suffix(path: Path | str) -> str | None:
    """The trace-file suffix of ``path`` (``.csv``, ``.csv.gz`` gzip-compressed CSV, ``.parquet``), or None."""
    name = Path(path).name.lower()
    return next((s for s in sorted(TRACE_SUFFIXES, key=len, reverse=True) if name.endswith(s)), None)


def stem_of(path: Path | str) -> str:
    """A trace file's name without its suffix (``run.csv.gz`` -> ``run``)."""
    path = Path(path)
    suffix = trace_suffix(path)
    return path.name[: -len(suffix)] if suffix else path.stem


def sidecar_path(path: Path) -> Path | None:
    """The sidecar next to a trace file (``.json`` first, then ``.toml``), or None."""
    for suffix in (".json", ".toml"):
        candidate = Path(path).with_name(stem_of(path) + suffix)
        if candidate.exists():
            return candidate
    return None


def read_sidecar(path: Path) -> dict:
    path = Path(path)
    try:
        if path.suffix == ".toml":
            with open(path, "rb") as f:
                data = tomllib.load(f)
        else:
            with open(path, encoding="utf-8") as f:
                data = json.load(f)
    except (OSError, ValueError) as exc:  # JSONDecodeError and TOMLDecodeError are ValueErrors
        raise TraceError(path, f"unreadable sidecar: {exc}") from exc
    if not isinstance(data, dict):
        raise TraceError(path, f"the sidecar must be a table of keys, not {type(data).__name__}")
    unknown = sorted(set(data) - set(SIDECAR_KEYS))
    if unknown:
        raise TraceError(path, f"unknown sidecar key(s) {unknown}; known: {list(SIDECAR_KEYS)}")
    if "format" in data and data["format"] != FORMAT:
        raise TraceError(path, f"format {data['format']!r} is not {FORMAT!r}")
    kind = data.get("provenance", {}).get("kind", "unknown")
    if kind not in PROVENANCE_KINDS:
        raise TraceError(path, f"provenance kind {kind!r} is not one of {list(PROVENANCE_KINDS)}")
    units = data.get("units", {})
    if not isinstance(units, dict):
        raise TraceError(path, "'units' must map column names to unit strings")
    _check_rig_table(path, data.get("rig", {}))
    if not isinstance(data.get("parameters", {}), dict):
        raise TraceError(path, "'parameters' must map parameter names to values")
    return data


def _check_rig_table(path: Path, rig) -> None:
    """The sidecar's ``rig`` table: the set-up (mode, strut preset, the body FMU's parameters)."""
    if not isinstance(rig, dict):
        raise TraceError(path, "'rig' must be a table (mode, preset, parameters, ...)")
    unknown = sorted(set(rig) - set(RIG_KEYS))
    if unknown:
        raise TraceError(path, f"unknown key(s) {unknown} in 'rig'; known: {list(RIG_KEYS)}")
    if "mode" in rig and rig["mode"] not in [m.value for m in Mode]:
        raise TraceError(path, f"rig.mode {rig['mode']!r} is not one of {[m.value for m in Mode]}")
    if "preset" in rig and rig["preset"] not in PRESETS:
        raise TraceError(path, f"rig.preset {rig['preset']!r} is not one of {list(PRESETS)}")
    if not isinstance(rig.get("parameters", {}), dict):
        raise TraceError(path, "'rig.parameters' must map the body FMU's parameter names to values")


def load_trace(path: Path | str, required: tuple[str, ...] = ("time",)) -> Trace:
    """Read and check a trace file and its sidecar; columns come back in SI.

    ``required`` names columns the caller needs (``time`` always); ``z_road`` for an SDOF run,
    ``x`` for a rig run. Raises :class:`TraceError` on the first problem found.
    """
    import pandas as pd  # noqa: PLC0415 - heavy; the module stays light for the CLI

    path = Path(path)
    if not path.exists():
        raise TraceError(path, "no such file")
    side = sidecar_path(path)
    sidecar = read_sidecar(side) if side else {}
    dialect = csv_dialect(path) if trace_suffix(path) != ".parquet" else Dialect()
    frame = _read_table(path, pd, dialect)
    columns = list(frame.columns)
    _check_columns(path, columns, required, len(frame))
    units = sidecar.get("units", {})
    for name in units:
        if name not in columns:
            raise TraceError(side, f"'units' names a column the trace does not have (columns are {columns})",
                             column=name)
    data = {}
    for index, name in enumerate(columns):
        values = frame.iloc[:, index]
        numeric = values.to_numpy(dtype=float) if pd.api.types.is_numeric_dtype(values) else None
        if numeric is None or not np.isfinite(numeric).all():
            _raise_first_bad_cell(path, frame, index, name, dialect)
        data[name] = _to_si(path if side is None else side, name, numeric, units.get(name))
    _check_time_and_valves(path, data)
    return Trace(path, pd.DataFrame(data, columns=columns), sidecar, sha256_of(path))


def _read_table(path: Path, pd, dialect: Dialect):
    """The file as a DataFrame with its header as written (pandas renames a repeated one)."""
    parquet = trace_suffix(path) == ".parquet"
    try:
        if parquet:
            frame = pd.read_parquet(path)
        else:  # .csv or .csv.gz (pandas infers the compression from the name); a byte-order mark is skipped
            # A fast numeric parse; the text is read again only to explain a bad cell.
            frame = pd.read_csv(path, skipinitialspace=True, sep=dialect.sep, decimal=dialect.decimal,
                                encoding=_ENCODING)
    except Exception as exc:  # noqa: BLE001 - pandas raises many types (ParserError, EmptyDataError, ArrowInvalid)
        read_as = "" if parquet else f" (read as {dialect.name})"
        raise TraceError(path, f"unreadable table{read_as}: {exc}") from exc
    columns = [str(c).strip() for c in frame.columns]
    if not parquet:
        with _open_text(path) as f:
            header = [c.strip() for c in next(csv.reader(f, delimiter=dialect.sep), [])]
        if len(header) == len(columns):
            columns = header
    frame.columns = columns
    return frame


def _check_columns(path: Path, columns: list[str], required: tuple[str, ...], rows: int) -> None:
    if not columns or columns[0] != "time":
        raise TraceError(path, f"the first column must be 'time' [s], not {columns[0] if columns else None!r}",
                         column=columns[0] if columns else None, line=1)
    duplicated = sorted({c for c in columns if columns.count(c) > 1})
    if duplicated:
        raise TraceError(path, "column named twice", column=duplicated[0], line=1)
    for name in columns:
        if name not in KNOWN_COLUMNS:
            raise TraceError(path, f"unknown column; known columns: {', '.join(KNOWN_COLUMNS)}", column=name,
                             line=1)
    for name in required:
        if name not in columns:
            raise TraceError(path, f"missing column {name!r} (columns are {columns})", column=name, line=1)
    if rows < 2:
        raise TraceError(path, f"needs at least two rows, has {rows}")


def _check_time_and_valves(path: Path, data: dict) -> None:
    """Time strictly increasing; valve signals 0 or 1 (made integers)."""
    time = data["time"]
    bad = np.flatnonzero(np.diff(time) <= 0.0)
    if len(bad):
        i = int(bad[0]) + 1
        raise TraceError(path, f"time must increase: {seconds(time[i])} follows {seconds(time[i - 1])}",
                         column="time", line=i + 2)
    for name in COMMAND_COLUMNS:
        if name in data:
            bad = np.flatnonzero((data[name] != 0.0) & (data[name] != 1.0))
            if len(bad):
                raise TraceError(path, f"a valve signal is 0 or 1, not {number(data[name][bad[0]])}", column=name,
                                 line=int(bad[0]) + 2)
            data[name] = data[name].astype(int)


_ENCODING = "utf-8-sig"  # UTF-8, without the byte-order mark Excel writes first in "CSV UTF-8"


def _open_text(path: Path):
    if trace_suffix(path) == ".csv.gz":
        return gzip.open(path, "rt", encoding=_ENCODING, errors="replace")
    return open(path, encoding=_ENCODING, errors="replace")


def _raise_first_bad_cell(path: Path, frame, index: int, name: str, dialect: Dialect) -> None:
    """Name the first cell of a column that is empty, not a number, or not finite."""
    import pandas as pd  # noqa: PLC0415 - heavy; the module stays light for the CLI

    if trace_suffix(path) == ".parquet":
        text = frame.iloc[:, index].astype(str)
    else:  # read the column again as written, to quote the cell
        text = pd.read_csv(path, usecols=[index], dtype=str, keep_default_na=False, skipinitialspace=True,
                           sep=dialect.sep, encoding=_ENCODING).iloc[:, 0]
    text = text.astype(str).str.strip()
    as_read = text
    if dialect.decimal == ",":  # a decimal point among decimal commas is what pandas refused
        as_read = text.where(~text.str.contains(".", regex=False), "").str.replace(",", ".", regex=False)
    numeric = pd.to_numeric(as_read, errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(numeric))
    row = int(bad[0]) if len(bad) else 0
    cell = text.iloc[row]
    what = "an empty cell" if cell == "" else f"{cell!r}, not a finite number"
    if dialect.decimal == "," and "." in cell:
        what = (f"{cell!r}: a decimal point in a file of semicolons and decimal commas; write "
                f"{cell.replace('.', ',')!r}, or separate the values by commas with decimal points throughout")
    raise TraceError(path, what, column=name, line=row + 2)


def _to_si(where: Path, name: str, values, unit: str | None):
    if unit is None:
        return values
    si = KNOWN_COLUMNS[name]
    if name in COMMAND_COLUMNS:
        raise TraceError(where, f"valve signals have no unit, not {unit!r}", column=name)
    if unit not in _UNITS:
        raise TraceError(where, f"unknown unit {unit!r}; known: {', '.join(_UNITS)}", column=name)
    target, factor, offset = _UNITS[unit]
    if target != si:
        raise TraceError(where, f"unit {unit!r} is a {target} unit, but {name} is in {si}", column=name)
    return values * factor + offset


def write_trace(path: Path | str, frame, sidecar: dict, float_format: str = "%.10g") -> Path:
    """Write ``frame`` (SI, time first) as CSV or Parquet by suffix, and its JSON sidecar.

    The sidecar records the data file's SHA-256, so a reader can tell a file from its copy.
    ``float_format`` sets the CSV's digits (the default keeps results to 1e-10 relative).
    """
    path = Path(path)
    if list(frame.columns[:1]) != ["time"]:
        raise ValueError(f"write_trace: the first column must be 'time', not {list(frame.columns[:1])}")
    unknown = [c for c in frame.columns if c not in KNOWN_COLUMNS]
    if unknown:
        raise ValueError(f"write_trace: columns {unknown} are not trace columns (docs/interface.md, section 6)")
    suffix = trace_suffix(path)
    if suffix is None:
        raise ValueError(f"write_trace: {path} must end in {', '.join(TRACE_SUFFIXES)}")
    # Each file goes to a temporary name and is renamed when complete: no reader ever sees part of one.
    with atomic_path(path) as partial:
        if suffix == ".parquet":
            frame.to_parquet(partial, index=False)
        elif suffix == ".csv":
            frame.to_csv(partial, index=False, float_format=float_format)
        else:  # .csv.gz: the same data gives the same bytes, so the SHA-256 means something
            _write_csv_gz(frame, partial, path.name, float_format)
        digest = sha256_of(partial)
    data = {"format": FORMAT, **sidecar}
    data.setdefault("provenance", {"kind": "unknown"})
    data["provenance"] = {**data["provenance"], "file": path.name, "sha256": digest}
    with atomic_path(path.with_name(stem_of(path) + ".json")) as partial:
        with open(partial, "w", encoding="utf-8") as f:
            json.dump(_json_safe(data), f, indent=2)
            f.write("\n")
    return path


def _write_csv_gz(frame, partial: Path, name: str, float_format: str) -> None:
    """gzip with mtime 0 and the final file's name in its header (not the temporary one's)."""
    with open(partial, "wb") as raw, gzip.GzipFile(filename=name, mode="wb", compresslevel=9, fileobj=raw,
                                                    mtime=0) as zipped:
        with io.TextIOWrapper(zipped, encoding="utf-8", newline="") as text:
            frame.to_csv(text, index=False, float_format=float_format)


def _json_safe(value):
    """NaN and infinities are not JSON: write them as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "item"):  # numpy scalars
        return _json_safe(value.item())
    return value
