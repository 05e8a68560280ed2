"""Two-state damper as look-up tables (seed section 3.2.2).

``D_on(v)`` and ``D_off(v)`` are the resisting forces [N] at extension rate v [m/s], with the
same sign as v; the strut force gets ``-D(v)``. Interpolation is linear; outside the table the
last segment is extended linearly (a damper keeps getting stiffer, it does not saturate at the
edge of a test). Both tables share one speed column.

The measured tables (``dempkar``) are not in the seed. :func:`default_tables` gives tables
**shaped as the seed describes, with illustrative values**: "off" is about half of "on" in
compression above 0.25 m/s, rebound flattens at high speed and exceeds compression at the
speeds of the sine sweep, "on" damps the SDOF rig's step within a cycle, "off" leaves it
underdamped. Load measured tables with :meth:`DamperTables.from_csv`.
"""

from __future__ import annotations

import bisect
import csv
import math
from dataclasses import dataclass
from pathlib import Path

from .errors import DamperTableError

#: Columns of a damper CSV file: speed [m/s], force with the valve on (hard) and off (soft) [N].
CSV_COLUMNS = ("v", "D_on", "D_off")


@dataclass(frozen=True)
class DamperTables:
    """Damper forces at the speeds ``v`` (strictly increasing, m/s), for both valve states."""

    v: tuple[float, ...]
    D_on: tuple[float, ...]
    D_off: tuple[float, ...]
    source: str = "built-in illustrative tables"

    def __post_init__(self):
        validate_tables(self.v, self.D_on, self.D_off, self.source)

    @property
    def valid_range(self) -> tuple[float, float]:
        """Speed range [m/s] covered by data; outside it the end segments are extrapolated."""
        return self.v[0], self.v[-1]

    def force(self, v: float, hard: bool) -> float:
        """Resisting force D(v) [N] of the table picked by the valve state."""
        table = self.D_on if hard else self.D_off
        speeds = self.v
        i = bisect.bisect_right(speeds, v) - 1
        if i < 0:
            i = 0
        elif i > len(speeds) - 2:
            i = len(speeds) - 2
        v0 = speeds[i]
        return table[i] + (table[i + 1] - table[i]) * (v - v0) / (speeds[i + 1] - v0)

    @classmethod
    def from_csv(cls, path: str | Path) -> "DamperTables":
        """Read a CSV with a header ``v,D_on,D_off`` (SI: m/s and N); ``#`` lines are comments."""
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as exc:
            raise DamperTableError(f"damper_table = {str(path)!r} cannot be read: {exc}") from exc
        rows = [(number, row) for number, row in enumerate(csv.reader(text.splitlines()), start=1)
                if row and not row[0].lstrip().startswith("#")]
        if not rows:
            raise DamperTableError(f"{path}: no header and no data")
        header = tuple(name.strip() for name in rows[0][1])
        if sorted(header) != sorted(CSV_COLUMNS):
            raise DamperTableError(f"{path}: columns {header} do not match the expected {CSV_COLUMNS}")
        index = {name: header.index(name) for name in CSV_COLUMNS}
        columns = {name: [] for name in CSV_COLUMNS}
        for number, row in rows[1:]:
            for name in CSV_COLUMNS:
                raw = row[index[name]] if index[name] < len(row) else ""
                try:
                    columns[name].append(float(raw))
                except ValueError:
                    raise DamperTableError(
                        f"{path}: line {number}, column {name!r}: {raw!r} is not a number"
                    ) from None
        return cls(tuple(columns["v"]), tuple(columns["D_on"]), tuple(columns["D_off"]), str(path))

    def to_csv(self, path: str | Path) -> None:
        with Path(path).open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(CSV_COLUMNS)
            for row in zip(self.v, self.D_on, self.D_off):
                writer.writerow(f"{value:.9g}" for value in row)


def validate_tables(v, D_on, D_off, source: str = "damper table") -> None:
    """Refuse tables with too few rows, non-increasing speeds, non-finite forces or a wrong sign."""
    if not (len(v) == len(D_on) == len(D_off)):
        raise DamperTableError(
            f"{source}: columns differ in length (v {len(v)}, D_on {len(D_on)}, D_off {len(D_off)})"
        )
    if len(v) < 2:
        raise DamperTableError(f"{source}: needs at least two rows, has {len(v)}")
    for i, speed in enumerate(v):
        if not math.isfinite(speed):
            raise DamperTableError(f"{source}: v[{i}] = {speed!r} is not finite")
        if i and not speed > v[i - 1]:
            raise DamperTableError(
                f"{source}: speeds must increase strictly, but v[{i}] = {speed!r} follows "
                f"v[{i - 1}] = {v[i - 1]!r}"
            )
    for name, forces in (("D_on", D_on), ("D_off", D_off)):
        for i, (speed, force) in enumerate(zip(v, forces)):
            if not math.isfinite(force):
                raise DamperTableError(f"{source}: {name}[{i}] = {force!r} is not finite")
            if force * speed < 0.0 or (speed == 0.0 and force != 0.0):
                raise DamperTableError(
                    f"{source}: {name}[{i}] = {force!r} N at v = {speed!r} m/s: a damper resists "
                    "motion, so its force must have the sign of the speed"
                )


def default_tables() -> DamperTables:
    """Illustrative two-state tables shaped after the seed's description (see module doc)."""
    v = (-2.0, -1.0, -0.5, -0.25, -0.1, -0.05, 0.0, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0)
    D_on = (-9400.0, -8200.0, -6200.0, -4600.0, -2800.0, -1600.0, 0.0,
            2400.0, 4200.0, 7000.0, 8600.0, 9400.0, 9800.0)
    D_off = (-4600.0, -4100.0, -3100.0, -2300.0, -900.0, -500.0, 0.0,
             800.0, 1500.0, 3000.0, 3800.0, 4400.0, 4700.0)
    return DamperTables(v, D_on, D_off)
