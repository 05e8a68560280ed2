"""The native (C99) strut physics against its Python reference, strut_physics, on the same inputs.

A test-only C driver (physics_driver.c) reads a scenario on stdin and prints its results; a small
interpreter here runs the same scenario through strut_physics. Both print the same records:
``ok``, ``err <kind> <message>``, ``out``/``sdof``/``rig`` rows of numbers. The contract: the
same records in the same order, the same error kinds and messages, equal valve states, and for
every number column ``max |c - py| <= 1e-9 max |py|`` over the scenario (the equations, the
integrator and the order of the floating-point operations are the same, so the two agree to
round-off on one libm).

Set ``PHYSICS_DRIVER_EXTRA_FLAGS`` to add compiler flags to the driver's build (sanitizers), and
``PHYSICS_EQUIVALENCE_REPORT=<file>`` to append each scenario's largest relative differences
to that file as JSON lines.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from strut_physics import (RigParameters, SprungMass, Strut, StrutModelError, StrutParameters,
                           characterisation_rig)
from strut_physics.vehicle import CORNERS, Vehicle4x4, VehicleParameters
from strut_fmi.table import VEHICLE_VARIABLES

ROOT = Path(__file__).resolve().parents[2]
PHYSICS = ROOT / "fmu_src" / "strut_native" / "physics"
DRIVER = Path(__file__).resolve().parent / "physics_driver.c"
CC = shutil.which("cc")
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
# Fused multiply-adds would change the last bits; the FMI build must use the same flag (API_NOTES.md).
# PHYSICS_DRIVER_EXTRA_FLAGS (e.g. "-fsanitize=address,undefined") is appended, for checking runs.
FLAGS = STRICT + ["-O2", "-ffp-contract=off"] + os.environ.get("PHYSICS_DRIVER_EXTRA_FLAGS", "").split()

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler 'cc' on PATH: the native physics cannot be built")

TOLERANCE = 1e-9
OUT_COLUMNS = ("F", "F_gas", "F_damper", "F_friction", "F_stop", "p1", "p2", "p_junction", "T1", "T2", "V1", "V2",
               "Q1", "Q2", "spring_state", "damper_state", "m_added")
SDOF_COLUMNS = OUT_COLUMNS + ("z_body", "v_body", "a_body")
RIG_COLUMNS = ("z_body", "v_body", "a_body", "x", "v", "step_taken", "F_end", "h_prev", "z_actuator")
EXACT_COLUMNS = ("spring_state", "damper_state", "step_taken")
FIELD_TYPES = {f.name: f.type for f in fields(StrutParameters)}


# ---- the two runners ---------------------------------------------------------------------------

def build_driver(folder: Path, flags: list[str]) -> Path:
    exe = folder / "physics_driver"
    sources = sorted(str(path) for path in PHYSICS.glob("*.c"))
    result = subprocess.run([CC, *flags, "-I", str(PHYSICS), str(DRIVER), *sources, "-lm", "-o", str(exe)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return exe


@pytest.fixture(scope="module")
def driver(tmp_path_factory):
    return build_driver(tmp_path_factory.mktemp("native"), FLAGS)


def run_c(exe: Path, lines: list[str], cwd: Path | None = None) -> list[tuple]:
    result = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True, text=True,
                            cwd=cwd, timeout=120)
    assert result.returncode == 0, result.stderr
    records = []
    for line in result.stdout.splitlines():
        tag, _, rest = line.partition(" ")
        if tag == "err":
            kind, _, message = rest.partition(" ")
            records.append(("err", kind, message))
        elif tag in ("out", "sdof", "rig"):
            records.append((tag, tuple(float(token) for token in rest.split())))
        elif tag == "xend":
            has, value = rest.split()
            records.append(("xend", int(has), float(value)))
        else:
            records.append((line,))
    return records


def _parameter_value(name: str, token: str):
    kind = FIELD_TYPES[name]
    if kind == "float":
        return float(token)
    if kind == "int":
        return int(token)
    if kind == "bool":
        value = int(token)
        return bool(value) if value in (0, 1) else value
    return token


def _strut_row(o) -> tuple:
    return tuple(float(getattr(o, name)) for name in OUT_COLUMNS)


class PythonRunner:
    """The driver's command language on strut_physics."""

    def __init__(self):
        self.preset = "sdof_rig"
        self.overrides: dict = {}
        self.strut: Strut | None = None
        self.rig_values: dict = {}
        self.rig: SprungMass | None = None
        self.slots: dict = {}
        self.records: list[tuple] = []

    def _error(self, exc: StrutModelError) -> None:
        self.records.append(("err", type(exc).__name__, str(exc)))

    def run(self, lines: list[str]) -> list[tuple]:
        rows = iter(lines)
        for line in rows:
            cmd, _, rest = line.partition(" ")
            try:
                self._command(cmd, rest, rows)
            except StrutModelError as exc:
                self._error(exc)
        return self.records

    def _command(self, cmd: str, rest: str, rows) -> None:
        if self.strut is None and cmd in ("reset", "step", "out", "xend", "save", "load", "trace", "sdof"):
            if cmd in ("trace", "sdof"):
                for _ in range(int(rest.split()[0]) + (cmd == "sdof")):
                    next(rows)
            self.records.append(("err", "driver", "no strut"))
            if cmd in ("trace", "sdof"):
                self.records.append(("end",))
            return
        if cmd == "preset":
            self.preset, self.overrides = rest, {}
        elif cmd == "param":
            name, _, token = rest.partition(" ")
            self.overrides[name] = _parameter_value(name, token)
        elif cmd == "create":
            self.strut = None
            base = characterisation_rig() if self.preset == "characterisation_rig" else StrutParameters()
            self.strut = Strut(StrutParameters.from_mapping(self.overrides, base=base))
            self.records.append(("ok",))
        elif cmd == "reset":
            self.strut.reset(*map(float, rest.split()))
            self.records.append(("ok",))
        elif cmd == "step":
            t, h, x, v, s, d = rest.split()
            self.strut.step(float(t), float(h), float(x), float(v), int(s), int(d))
            self.records.append(("ok",))
        elif cmd == "out":
            x, v = map(float, rest.split())
            self.records.append(("out", _strut_row(self.strut.outputs(x, v))))
        elif cmd == "xend":
            x_end = self.strut.x_end
            self.records.append(("xend", 0 if x_end is None else 1, 0.0 if x_end is None else x_end))
        elif cmd == "trace":
            self._trace([next(rows) for _ in range(int(rest))])
        elif cmd == "sdof":
            n, h = rest.split()
            self._sdof([next(rows) for _ in range(int(n) + 1)], float(h))
        elif cmd == "rig_param":
            name, token = rest.split()
            self.rig_values[name] = float(token)
        elif cmd == "rig_create":
            self.rig = SprungMass(RigParameters(**self.rig_values), extrapolate_force=bool(int(rest)))
            self.records.append(("ok",))
        elif cmd == "rig_reset":
            self.rig.reset(*map(float, rest.split()))
            self.records.append(("ok",))
        elif cmd == "rig_step":
            t, h, F = map(float, rest.split())
            self.rig.step(t, h, F)
            self.records.append(("ok",))
        elif cmd == "rig_out":
            F, z, v = map(float, rest.split())
            o = self.rig.outputs(F, z, v)
            r = self.rig
            self.records.append(("rig", (o["z_body"], o["v_body"], o["a_body"], o["x"], o["v"],
                                         float(r.F_end is not None), r.F_end or 0.0, r.h_prev, o["z_actuator"])))
        elif cmd == "rig_act":
            h, z, v = map(float, rest.split())
            self.rig.step_actuator(h, z, v)
        elif cmd == "save":
            self.slots[int(rest)] = self.strut.get_state()
            self.records.append(("ok",))
        elif cmd == "load":
            self.strut.set_state(self.slots[int(rest)])
            self.records.append(("ok",))
        else:
            raise AssertionError(f"the Python runner has no command {cmd!r}")

    def _trace(self, rows: list[str]) -> None:
        try:
            for row in rows:
                t, h, x, v, s, d = row.split()
                self.records.append(("out", _strut_row(self.strut.outputs(float(x), float(v)))))
                self.strut.step(float(t), float(h), float(x), float(v), int(s), int(d))
        except StrutModelError as exc:
            self._error(exc)
        self.records.append(("end",))

    def _sdof(self, rows: list[str], h: float) -> None:
        """strut_physics.sdof.simulate_cosim's loop on given road samples."""
        strut, rig = self.strut, self.rig
        try:
            for k, row in enumerate(rows):
                t, z_road, v_road, s, d = row.split()
                t, z_road, v_road = float(t), float(z_road), float(v_road)
                x = rig.z - z_road
                v = rig.vz - v_road
                so = strut.outputs(x, v)
                a_body = rig.acceleration(so.F, rig.vz)
                self.records.append(("sdof", _strut_row(so) + (rig.z, rig.vz, a_body)))
                if k == len(rows) - 1:
                    break
                rig.step(t, h, so.F)
                strut.step(t, h, x, v, int(s), int(d))
        except StrutModelError as exc:
            self._error(exc)
        self.records.append(("end",))


def run_py(lines: list[str]) -> list[tuple]:
    return PythonRunner().run(lines)


# ---- comparison --------------------------------------------------------------------------------

def compare(name: str, c: list[tuple], py: list[tuple]) -> dict[str, float]:
    """Assert the contract; return the largest relative difference per number column."""
    kinds_c, kinds_py = [r[0] for r in c], [r[0] for r in py]
    for i, (a, b) in enumerate(zip(c, py)):
        if a[0] != b[0] or (a[0] == "err" and a != b) or (a[0] == "xend" and a != b) or a[0] in ("ok", "end"):
            assert a == b, f"{name}: record {i} differs: C {a!r} vs Python {b!r}"
    assert kinds_c == kinds_py, f"{name}: {len(c)} C records vs {len(py)} Python records"
    worst: dict[str, float] = {}
    for tag, columns in (("out", OUT_COLUMNS), ("sdof", SDOF_COLUMNS), ("rig", RIG_COLUMNS)):
        rows_c = np.array([r[1] for r in c if r[0] == tag])
        rows_py = np.array([r[1] for r in py if r[0] == tag])
        if rows_py.size == 0:
            continue
        assert rows_c.shape == rows_py.shape
        for j, column in enumerate(columns):
            diff = np.max(np.abs(rows_c[:, j] - rows_py[:, j]))
            scale = np.max(np.abs(rows_py[:, j]))
            if column in EXACT_COLUMNS:
                assert diff == 0.0, f"{name}: {column} differs"
                continue
            rel = float(diff / scale) if scale > 0.0 else (0.0 if diff == 0.0 else math.inf)
            worst[column] = max(worst.get(column, 0.0), rel)
    for column, rel in worst.items():
        assert rel <= TOLERANCE, f"{name}: max |C - Python| of {column} is {rel:.3g} of its largest value"
    report(name, worst)
    return worst


def report(name: str, worst: dict[str, float]) -> None:
    checked = {k: worst[k] for k in ("F", "p1", "T1", "V2", "Q2", "z_body") if k in worst}
    print(f"{name}: max relative difference " + ", ".join(f"{k} {v:.3g}" for k, v in checked.items())
          + f"; all columns {max(worst.values(), default=0.0):.3g}")
    target = os.environ.get("PHYSICS_EQUIVALENCE_REPORT")
    if target:
        with open(target, "a") as handle:
            handle.write(json.dumps({"scenario": name, "max_rel": worst}) + "\n")


def check(exe: Path, name: str, lines: list[str]) -> list[tuple]:
    """A scenario that must run without errors; returns the Python records."""
    c, py = run_c(exe, lines), run_py(lines)
    assert [r for r in py if r[0] == "err"] == []
    assert sum(r[0] in ("out", "sdof") for r in py) > 100
    compare(name, c, py)
    return py


def states(records: list[tuple], column: str) -> set:
    j = OUT_COLUMNS.index(column)
    return {r[1][j] for r in records if r[0] in ("out", "sdof")}


# ---- scenarios ---------------------------------------------------------------------------------

def setup(params: dict | None = None, preset: str = "sdof_rig") -> list[str]:
    lines = [f"preset {preset}"]
    for name, value in (params or {}).items():
        token = repr(float(value)) if FIELD_TYPES[name] == "float" else (
            str(int(value)) if FIELD_TYPES[name] in ("int", "bool") else str(value))
        lines.append(f"param {name} {token}")
    return lines + ["create"]


def toggles(times, start: int = 0):
    """A command that toggles at each of the given times."""
    times = sorted(times)

    def command(t: float) -> int:
        return (start + sum(1 for s in times if t >= s - 1e-12)) % 2

    return command


def constant(value: int):
    return lambda t: value


def sdof(road, t_end: float, h: float, spring=None, damper=None, rig: dict | None = None,
         extrapolate: int = 1) -> list[str]:
    spring, damper = spring or constant(0), damper or constant(0)
    n = int(round(t_end / h))
    lines = [f"rig_param {k} {float(v)!r}" for k, v in (rig or {}).items()]
    lines += [f"rig_create {extrapolate}", f"sdof {n} {h!r}"]
    for k in range(n + 1):
        t = k * h
        z, v = road(t)
        lines.append(f"{t!r} {z!r} {v!r} {spring(t)} {damper(t)}")
    return lines


def trace(motion, t_end: float, h: float, spring=None, damper=None) -> list[str]:
    spring, damper = spring or constant(0), damper or constant(0)
    n = int(round(t_end / h))
    rows = [f"trace {n}"]
    for k in range(n):
        t = k * h
        x, v = motion(t)
        rows.append(f"{t!r} {h!r} {x!r} {v!r} {spring(t)} {damper(t)}")
    return rows


def servo_step(amplitude: float, t0: float = 0.1, f_n: float = 6.0, zeta: float = 0.5):
    """Road of a servo actuator stepping by amplitude at t0 (second order, overshooting)."""
    w = 2.0 * math.pi * f_n
    wd = w * math.sqrt(1.0 - zeta * zeta)

    def road(t: float):
        tau = t - t0
        if tau <= 0.0:
            return 0.0, 0.0
        e = math.exp(-zeta * w * tau)
        z = amplitude * (1.0 - e * (math.cos(wd * tau) + zeta / math.sqrt(1.0 - zeta * zeta) * math.sin(wd * tau)))
        return z, amplitude * w / math.sqrt(1.0 - zeta * zeta) * e * math.sin(wd * tau)

    return road


def chirp(amplitude: float, f0: float, f1: float, duration: float):
    """The seed's sine sweep: a linear chirp of constant amplitude."""
    rate = (f1 - f0) / duration

    def road(t: float):
        t = min(t, duration)
        phase = 2.0 * math.pi * (f0 * t + 0.5 * rate * t * t)
        return amplitude * math.sin(phase), amplitude * 2.0 * math.pi * (f0 + rate * t) * math.cos(phase)

    return road


def belgian_paving(speed_kmh: float = 25.0, length: float = 100.0, C: float = 2.0e-5, n_max: float = 2.0,
                   seed: int = 0):
    """Road PSD S(n) = C n^-2 as a sum of cosines at n_k = k / length (the seed's Belgian paving)."""
    k = np.arange(1, int(n_max * length) + 1)
    n = k / length
    amplitude = np.sqrt(2.0 * C * n ** -2.0 / length)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, len(k))
    omega = 2.0 * np.pi * n * speed_kmh / 3.6
    z0 = float(np.cos(phase) @ amplitude)

    def road(t: float):
        arg = omega * t + phase
        return float(np.cos(arg) @ amplitude) - z0, float(-np.sin(arg) @ (amplitude * omega))

    return road, length / (speed_kmh / 3.6)


def sine_motion(amplitude: float, frequency: float):
    w = 2.0 * math.pi * frequency
    return lambda t: (-amplitude * math.sin(w * t), -amplitude * w * math.cos(w * t))


def random_toggles(t_end: float, low: float, high: float, seed: int) -> list[float]:
    rng = np.random.default_rng(seed)
    times, t = [], 0.0
    while True:
        t += float(rng.uniform(low, high))
        if t >= t_end:
            return times
        times.append(round(t, 3))


def workspace_rows(speed: float, stroke: float = 0.1, segments: int = 4, rest: float = 1.0, dt: float = 0.01):
    """The seed's workspace test (as cosim's workspace_test reads it): quarter strokes with the
    spring valve closed, rests with it open."""
    n_ramp, n_rest = round(stroke / (segments * speed) / dt), round(rest / dt)
    rows, level = [], 0
    for d in [-1] * segments + [1] * (2 * segments) + [-1] * segments:
        for i in range(n_ramp):
            rows.append((stroke * (level + d * (i / n_ramp)) / segments, d * speed, 1))
        for _ in range(n_rest):
            rows.append((stroke * (level + d) / segments, 0.0, 0))
        level += d
    lines = [f"trace {len(rows)}"]
    for k, (x, v, cmd) in enumerate(rows):
        lines.append(f"{k * dt!r} {dt!r} {x!r} {v!r} {cmd} 0")
    return lines


# ---- the tests ---------------------------------------------------------------------------------

def test_physics_compiles_strictly_one_file_at_a_time(tmp_path):
    """Each physics file compiles on its own with -std=c99 -Wall -Wextra -Werror -pedantic."""
    for source in sorted(PHYSICS.glob("*.c")):
        result = subprocess.run([CC, *STRICT, "-O0", "-c", str(source), "-o", str(tmp_path / "unit.o")],
                                capture_output=True, text=True)
        assert result.returncode == 0, f"{source.name}: {result.stderr}"


@pytest.mark.parametrize("amplitude, spring, damper", [(0.03, 0, 1), (0.06, 1, 0), (0.03, 1, 1)])
def test_sdof_steps(driver, amplitude, spring, damper):
    lines = setup() + sdof(servo_step(amplitude), 3.0, 1e-3, constant(spring), constant(damper))
    check(driver, f"step {amplitude * 1e3:.0f} mm spring {spring} damper {damper}", lines)


def test_sdof_belgian_paving_with_switching_valves(driver):
    road, duration = belgian_paving()
    spring = toggles(random_toggles(duration, 0.3, 1.5, seed=1))
    damper = toggles(random_toggles(duration, 0.02, 0.4, seed=2))
    lines = setup() + sdof(road, duration, 1e-3, spring, damper)
    py = check(driver, "Belgian paving, 25 km/h, valves switching", lines)
    assert states(py, "spring_state") == states(py, "damper_state") == {0.0, 1.0}


def test_sdof_sine_sweep(driver):
    lines = setup() + sdof(chirp(0.015, 0.1, 15.0, 30.0), 30.0, 1e-3, constant(0), constant(1))
    check(driver, "sine sweep 0.1-15 Hz in 30 s", lines)


def test_slow_workspace_test(driver):
    """0.001 m/s quarter strokes (the seed's slowest), spring closed on strokes, open at rest."""
    lines = setup({"max_step": 0.005}, preset="characterisation_rig") + workspace_rows(0.001)
    check(driver, "workspace test 0.001 m/s", lines)


@pytest.mark.parametrize("h, extra", [
    (1e-3, {}),
    (2.5e-3, {"valve_delay_fraction": 1.0, "spring_t_response_slope": 4e-6}),
    (1e-3, {"valve_delay_fraction": 0.0}),
    (1e-3, {"spring_close_t_response_0": 0.03, "spring_close_t_response_min": 0.01,
            "spring_close_t_response_max": 0.03, "damper_open_t_response_fast": 0.25,
            "damper_open_t_response_min": 0.1, "damper_open_t_response_max": 0.3}),
])
def test_valve_switching_both_delay_laws(driver, h, extra):
    """Switches queued while another is pending, under the linear (spring) and parabolic (damper)
    laws; h = 2.5 ms gives 3 internal steps, switches landing between communication points; the
    last case gives each direction of each valve a law of its own."""
    spring = toggles([0.1, 0.12, 0.14, 0.30, 0.31, 0.6, 0.9, 0.905, 0.91])
    damper = toggles([0.05, 0.07, 0.09, 0.11, 0.4, 0.41, 0.42, 0.8, 0.81])
    lines = setup(extra) + trace(sine_motion(0.04, 1.3), 1.5, h, spring, damper)
    py = check(driver, f"valves h {h} {extra}", lines)
    assert states(py, "spring_state") == states(py, "damper_state") == {0.0, 1.0}
    if extra.get("valve_delay_fraction", 0.5) > 0.0:  # switches were queued behind pending ones
        strut = Strut(StrutParameters(**extra))
        motion, most = sine_motion(0.04, 1.3), [0, 0]
        for k in range(int(round(1.5 / h))):
            x, v = motion(k * h)
            strut.step(k * h, h, x, v, spring(k * h), damper(k * h))
            most = [max(most[0], len(strut.spring_valve.pending)), max(most[1], len(strut.damper_valve.pending))]
        assert min(most) >= 2


@pytest.mark.parametrize("extra", [{"spring_valve_dp_rated": 5.0e7, "damper_annulus_area": 4.0e-4},
                                   {"spring_valve_dp_rated": 0.0, "damper_annulus_area": 0.0}])
def test_valve_drop_and_rebound_cavitation(driver, extra):
    """A hundredfold spring valve drop and a cavitation cap that binds (both off in the second)."""
    lines = setup({"damper_cmd_start": 1, **extra}) + trace(sine_motion(0.05, 2.5), 1.0, 1e-3, lambda t: 0,
                                                            lambda t: 1)
    py = check(driver, f"valve drop and cavitation {extra}", lines)
    if extra["damper_annulus_area"] > 0.0:
        cap = (9.42e6 - 1.0e3) * extra["damper_annulus_area"]
        F_damper = [r[1][OUT_COLUMNS.index("F_damper")] for r in py if r[0] == "out"]
        assert min(F_damper) == pytest.approx(-cap, rel=1e-12)


@pytest.mark.parametrize("gas_model", ["bwr", "bwr_seed_cv", "ideal", "polytropic", "anelastic"])
def test_gas_models(driver, gas_model):
    spring = toggles([1.0, 1.6])
    lines = setup({"gas_model": gas_model}) + sdof(servo_step(0.03), 2.5, 1e-3, spring, constant(1))
    check(driver, f"gas model {gas_model}", lines)


@pytest.mark.parametrize("spring, offset, amplitude", [(0, 0.0, 0.105), (1, 0.03, 0.075)])
def test_characterisation_rig_into_the_end_stops(driver, spring, offset, amplitude):
    """Slow sines into the end stops (spring closed: only into the rebound stop, compressing the
    0.33 l alone 105 mm would heat the gas past the BWR's 600 K)."""
    sine = sine_motion(amplitude, 0.2)
    lines = setup(preset="characterisation_rig") + trace(lambda t: (offset + sine(t)[0], sine(t)[1]), 5.0, 2e-3,
                                                         constant(spring))
    py = check(driver, f"characterisation rig, sine to {offset + amplitude:.3f} m, spring {spring}", lines)
    assert max(abs(r[1][OUT_COLUMNS.index("F_stop")]) for r in py if r[0] == "out") > 1e3


def test_damper_table_from_csv(driver, tmp_path):
    table = tmp_path / "damper.csv"
    table.write_text(
        "# measured-like damper, columns in another order\n"
        "\n"
        "D_off, v ,D_on\n"
        "-5000,-2.5,-10000\n"
        "-3100.5,-0.5,\"-6200\"\n"
        "# a comment between rows\n"
        "0, 0.0 ,0\n"
        " 1_500 ,0.125,+4.2e3\n"
        "4700,2.5,9800\n")
    spring = toggles([1.2])
    damper = toggles([0.5, 1.0, 1.5])
    lines = setup({"damper_table": str(table)}) + sdof(servo_step(0.04), 2.5, 1e-3, spring, damper)
    check(driver, "damper table from CSV", lines)


def test_damper_table_found_in_resource_dir(driver, tmp_path):
    """A relative damper_table not in the current directory is read from resource_dir."""
    resources = tmp_path / "resources"
    resources.mkdir()
    (resources / "tables.csv").write_text("v,D_on,D_off\n-1,-5000,-2000\n0,0,0\n1,6000,3000\n")
    road = servo_step(0.03)
    body = sdof(road, 1.0, 1e-3, constant(0), constant(1))
    c = run_c(driver, ["preset sdof_rig", "param damper_table tables.csv", f"resource_dir {resources}", "create"]
              + body, cwd=tmp_path)
    py = run_py(setup({"damper_table": str(resources / "tables.csv")}) + body)
    compare("damper table from resource_dir", c, py)


def test_damper_table_errors(driver, tmp_path):
    cases = {
        "header.csv": "v,D_on\n0,0\n1,1\n",
        "number.csv": "v,D_on,D_off\n0,0,0\n1,abc,1\n",
        "short.csv": "v,D_on,D_off\n0,0,0\n1,1\n",
        "order.csv": "v,D_on,D_off\n0,0,0\n1,1,1\n0.5,1,1\n",
        "sign.csv": "v,D_on,D_off\n-1,-1,-1\n0,0,0\n1,1,-1\n",
        "zero.csv": "v,D_on,D_off\n-1,-1,-1\n0,5,0\n1,1,1\n",
        "one_row.csv": "v,D_on,D_off\n0,0,0\n",
        "comments.csv": "# nothing\n\n#else\n",
        "infinite.csv": "v,D_on,D_off\n0,0,0\n1,inf,1\n",
        "nan_speed.csv": "v,D_on,D_off\n0,0,0\nnan,1,1\n",
        "hex.csv": "v,D_on,D_off\n0,0,0\n0x1p0,1,1\n",
    }
    lines = []
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        lines += setup({"damper_table": str(tmp_path / name)})
    (tmp_path / "crlf.csv").write_bytes(b"v,D_on,D_off\r\n0,0,0\r\n1,abc,1\r\n")
    (tmp_path / "cr.csv").write_bytes(b"v,D_on,D_off\r0,0,0\r\r1,abc,1\r")
    lines += setup({"damper_table": str(tmp_path / "crlf.csv")}) + setup({"damper_table": str(tmp_path / "cr.csv")})
    lines += setup({"damper_table": f"{tmp_path}//./sign.csv"})  # shown as str(Path(...)) shows it
    lines += setup({"damper_table": str(tmp_path / "missing.csv")})
    lines += setup({"damper_table": str(tmp_path)})  # a directory
    c, py = run_c(driver, lines), run_py(lines)
    assert [r[0] for r in py] == ["err"] * (len(cases) + 5)
    assert {r[1] for r in py} == {"DamperTableError"}
    compare("damper table errors", c, py)


NUMBER_TOKENS = ("1e3", "1E+3", ".5", "5.", "1_000", "1__0", "_1", "1_", "1_.5", "0x10", "1e", "e5", "infinity",
                 "+Infinity", "nan(1)", " 7 ", "\t8\t", "1.2.3", "", "1 2", "--1", "+-1", "+1", "1e5_0", "1e_5",
                 "inF", "0.1e-2", "3e400", '"9"', '"9"9', ' "9"', '9"9')


def test_damper_table_numbers_read_as_python_float_reads_them(driver, tmp_path):
    lines = []
    for i, token in enumerate(NUMBER_TOKENS):
        path = tmp_path / f"number_{i}.csv"
        path.write_text(f"v,D_on,D_off\n0,0,0\n1,{token},1\n2,9e3,2\n")
        lines += setup({"damper_table": str(path)}) + ["out 0.0 1.5"]
    c, py = run_c(driver, lines), run_py(lines)
    assert {r[0] for r in py} == {"ok", "out", "err"}
    compare("damper table numbers", c, py)


@pytest.mark.parametrize("spring_start", [0, 1])
def test_reset_off_static(driver, spring_start):
    """strut_reset(t0, x0, v0) as the FMU starts it: off the static length, moving, late."""
    motion = sine_motion(0.02, 0.9)
    rows = trace(lambda t: (0.015 + motion(t)[0], motion(t)[1] + 0.05), 1.0, 1e-3, constant(spring_start),
                 toggles([0.3, 0.6]))
    rows = [rows[0]] + [f"{2.5 + k * 1e-3!r} " + row.split(" ", 1)[1] for k, row in enumerate(rows[1:])]
    lines = setup({"spring_cmd_start": spring_start}) + ["reset 2.5 0.015 0.05", "xend", "out 0.015 0.05"] + rows
    check(driver, f"reset at x0 = 15 mm, t0 = 2.5 s, spring {spring_start}", lines)


def test_state_round_trip(driver):
    """save, run on, load, run the same rows again: the same results, in C and in Python."""
    spring = toggles([0.45, 0.47, 0.49])
    damper = toggles([0.46, 0.48])
    first = trace(sine_motion(0.03, 1.1), 0.5, 1e-3, spring, damper)
    second = trace(lambda t: sine_motion(0.03, 1.1)(t + 0.5), 0.3, 1e-3)
    second = [second[0]] + [f"{0.5 + k * 1e-3!r} " + row.split(" ", 1)[1] for k, row in enumerate(second[1:])]
    lines = (setup() + ["xend", "save 1"] + first + ["save 0", "xend"] + second + ["xend", "load 0", "xend"]
             + second + ["load 1", "xend", "out 0.0 0.0"])
    c, py = run_c(driver, lines), run_py(lines)
    compare("state round trip", c, py)
    runs = [i for i, r in enumerate(c) if r[0] == "end"]
    assert len(runs) == 3
    n = len(second) - 1
    assert c[runs[1] - n:runs[1]] == c[runs[2] - n:runs[2]]  # replay after load: bit for bit


def test_state_blob_refused_when_malformed(driver):
    lines = setup() + trace(sine_motion(0.02, 1.0), 0.05, 1e-3, toggles([0.01, 0.02])) + ["state_size", "save 0"]
    size = int(next(r[0] for r in run_c(driver, lines) if r[0].startswith("state_size")).split()[1])
    valve_offset = 16 + 8 * 9  # header, then t, 5 states, v_prev, has_x_end + reserved, x_end
    for corrupt in ("corrupt 0 0 7", "corrupt 0 8 99", f"corrupt 0 {valve_offset} 5",
                    f"corrupt 0 {valve_offset + 9} 255", f"corrupt 0 {valve_offset + 12} 3"):
        records = run_c(driver, lines + [corrupt, "load 0", "out 0.0 0.0"])
        err = records[-2]
        assert err[0] == "err" and err[1] == "InvalidInputError" and err[2].startswith("state blob"), err
        assert records[-1][0] == "out"
    assert size > valve_offset


def test_valve_queue_overflow_is_an_error_naming_the_valve(driver):
    """The native queue holds VALVE_QUEUE_CAPACITY pending switches: one more is refused, the state kept."""
    capacity = int(re.search(r"#define VALVE_QUEUE_CAPACITY (\d+)", (PHYSICS / "valves.h").read_text()).group(1))
    params = {"valve_delay_fraction": 1.0, "spring_t_response_0": 10.0, "spring_t_response_min": 5.0,
              "spring_t_response_max": 10.0}
    h = 1e-4
    lines = setup(params)
    for k in range(capacity + 1):
        lines += ["out 0.0 0.0", f"step {k * h!r} {h!r} 0.0 0.0 {(k + 1) % 2} 0"]
    last = capacity % 2  # the command of the last accepted step
    lines += ["out 0.0 0.0", f"step {(capacity + 1) * h!r} {h!r} 0.0 0.0 {last} 0", "out 0.0 0.0"]
    records = run_c(driver, lines)
    assert all(r[0] in ("ok", "out") for r in records[:-5])
    err = records[-4]
    assert err[:2] == ("err", "InvalidInputError") and "spring valve" in err[2] and str(capacity) in err[2], err
    assert records[-5] == records[-3]  # outputs unchanged by the refused step
    assert records[-2] == ("ok",)  # the same command as the last one queues nothing


def test_failed_steps_leave_the_state_blob_unchanged(driver):
    """Errors before and in the middle of the integration: the blob after equals the blob before."""
    lines = setup({"V_floor_fraction": 0.9, "spring_cmd_start": 1})
    lines += ["step 0.0 0.01 0.0 -0.5 1 1", "step 0.01 0.01 -0.005 -0.5 0 1", "save 0"]
    failing = ["step 0.02 0.01 -0.01 -0.5 1 0",  # bottoms out within the step, after the commands queued
               "step 0.02 0.01 0.2 0.0 1 0", "step 0.02 0.01 nan 0.0 1 0", "step 0.02 0.0 0.0 0.0 1 0"]
    for command in failing:
        lines += [command, "save 1", "same 0 1"]
    records = run_c(driver, lines)
    assert [r[0] for r in records[-3 * len(failing):]] == ["err", "ok", "same 1"] * len(failing)
    assert records[-3 * len(failing)][1] == "BottomingError"


def test_coolprop_is_refused(driver):
    records = run_c(driver, setup({"gas_model": "coolprop"}))
    assert records[-1][:2] == ("err", "InvalidParameterError")
    assert "gas_model coolprop needs the Python flavour of the FMU" in records[-1][2]


def test_input_and_state_errors(driver):
    lines = setup()
    lines += ["step 0.0 0.001 0.2 0.0 0 0", "step 0.0 0.001 0.1 100.0 0 0", "out -0.2 0.0",
              "step 0.0 0.001 nan 0.0 0 0", "step 0.0 0.001 0.0 inf 0 0", "step 0.0 1e10 0.0 1e300 0 0",
              "out nan 0.0", "step 0.0 0.0 0.0 0.0 0 0", "step 0.0 -1.0 0.0 0.0 0 0", "step 0.0 nan 0.0 0.0 0 0",
              "step 0.0 0.001 0.0 0.0 2 0", "step 0.0 0.001 0.0 0.0 0 -1", "reset 0.0 0.5 0.0",
              "reset 0.0 0.0 nan", "out 0.0 0.0"]
    # bottoming mid-step with the spring valve closed; the failed step leaves the state as it was
    lines += setup({"V_floor_fraction": 0.9, "spring_cmd_start": 1})
    lines += trace(lambda t: (-0.5 * t, -0.5), 0.1, 2e-3, constant(1)) + ["out -0.01 -0.5"]
    # the gas leaves the BWR's range under a deep compression
    lines += setup({"V_floor_fraction": 0.01, "spring_cmd_start": 1})
    lines += trace(lambda t: (-0.5 * t, -0.5), 0.25, 1e-3, constant(1)) + ["out -0.05 -0.5"]
    # gas states refused at the charge
    for params in ({"T_static": 700.0}, {"p_static": 9.0e7}, {"p_static": 9.0e7, "gas_model": "ideal"},
                   {"T_static": 99.0, "gas_model": "ideal"}):
        lines += setup(params)
    c, py = run_c(driver, lines), run_py(lines)
    kinds = {r[1] for r in py if r[0] == "err"}
    assert {"StrokeLimitError", "InvalidInputError", "BottomingError", "GasStateError"} <= kinds
    compare("input and state errors", c, py)


def _bad_values(name: str) -> list:
    meta = next(f.metadata for f in fields(StrutParameters) if f.name == name)
    if FIELD_TYPES[name] == "str":
        return ["no_such_model"] if name == "gas_model" else []
    if FIELD_TYPES[name] == "bool":
        return [2]
    if FIELD_TYPES[name] == "int":
        return [meta["min"] - 1, meta["max"] + 1]
    low, high = meta["min"], meta["max"]
    values = [math.nan, math.inf]
    if math.isfinite(low):
        values.append(low if meta.get("low_open") else low - 0.5 * (abs(low) or 1.0))
    if math.isfinite(high):
        values.append(high * 1.5 + 1.0)
    return values


def test_invalid_parameters(driver):
    lines, expected = [], 0
    for name in FIELD_TYPES:
        for value in _bad_values(name):
            lines += setup({name: value})
            expected += 1
    for params in ({"x_min": 0.0, "x_max": 0.0}, {"spring_t_response_min": 0.2},
                   {"damper_t_response_min": 0.2}, {"gas_model": "polytropic", "polytropic_n": 2.5}):
        lines += setup(params)
        expected += 1
    c, py = run_c(driver, lines), run_py(lines)
    assert [r[:2] for r in py] == [("err", "InvalidParameterError")] * expected
    compare("invalid parameters", c, py)


def test_rig(driver):
    lines = ["rig_create 1", "rig_out 31000.0 0.0 0.0", "rig_step 0.0 0.001 31258.0", "rig_out 31258.0 0.01 0.1",
             "rig_step 0.001 0.002 31000.0", "rig_out 31000.0 0.0 0.0", "rig_step 0.0 0.001 nan",
             "rig_step 0.0 0.0 31000.0", "rig_reset 0.01 -0.2", "rig_out 30000.0 0.0 0.0",
             "rig_param F_bearing 150.0", "rig_param F_static 30000.0", "rig_create 0", "rig_step 0.0 0.001 30500.0",
             "rig_step 0.001 0.001 30600.0", "rig_out 30600.0 0.0 0.0"]
    # the actuator's lag and its force limit
    lines += ["rig_param F_actuator_max 40000.0", "rig_param tau_actuator 0.02", "rig_create 1",
              "rig_out 30000.0 0.01 0.5"]
    for k in range(5):
        lines += [f"rig_step {k * 0.003!r} 0.003 {30000.0 + 2000.0 * k!r}", f"rig_act 0.003 {0.01 + 0.0015 * k!r} 0.5",
                  f"rig_out 30000.0 {0.01 + 0.0015 * (k + 1)!r} 0.5"]
    lines += ["rig_step 0.015 0.003 -40000.5", "rig_out 30000.0 0.02 0.5", "rig_param tau_actuator 0.0",
              "rig_param F_actuator_max 160000.0"]
    for name, value in (("m", 0.0), ("g", math.nan), ("v_bearing", -1.0), ("F_bearing", -1.0),
                        ("tau_actuator", -1.0), ("F_actuator_max", math.nan), ("F_static", math.inf)):
        lines += [f"rig_param {name} {value!r}", "rig_create 1", f"rig_param {name} 1.0"]
    c, py = run_c(driver, lines), run_py(lines)
    assert sum(r[0] == "err" for r in py) == 10
    assert ("err", "ActuatorLimitError") in [r[:2] for r in py]
    compare("rig", c, py)


def test_contract_holds_with_fused_multiply_adds(tmp_path):
    """Built the way a careless FMU build might (-O3 -march=native -ffp-contract=fast), the C is no
    longer bit-equal to Python where the CPU fuses multiply-adds, but it must stay in the contract."""
    flags = STRICT + ["-O3", "-march=native", "-ffp-contract=fast"]
    probe = subprocess.run([CC, *flags, "-x", "c", "-c", "-o", str(tmp_path / "probe.o"), "-"], input="int x;\n",
                           capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"{CC} does not take {' '.join(flags)}: {probe.stderr.strip()}")
    exe = build_driver(tmp_path, flags)
    road, _ = belgian_paving()
    lines = setup() + sdof(road, 5.0, 1e-3, toggles([1.0, 2.0, 3.0]), toggles([0.5, 1.5, 2.5, 3.5]))
    c, py = run_c(exe, lines), run_py(lines)
    compare("Belgian paving 5 s, built with -O3 -march=native -ffp-contract=fast", c, py)


def test_messages_print_numbers_as_python_repr_does(driver):
    rng = np.random.default_rng(3)
    values = [0.0, -0.0, math.nan, math.inf, -math.inf, 1e-5, 1e-4, 0.0001234, 1e16, 1e15, 9.42e6, 123456789.0,
              5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 0.1, 1 / 3, -2.5, 1e22, 100.0]
    values += (rng.standard_normal(300) * 10.0 ** rng.integers(-30, 30, 300)).tolist()
    records = run_c(driver, [f"repr {v!r}" for v in values])
    assert [r[0].split(" ", 1)[1] for r in records] == [repr(v) for v in values]


def test_pow_is_pythons_pow(driver):
    """Python's x ** 2 calls libm pow, which differs from x * x (what compilers fold pow(x, 2.0)
    into) in the last bit for some x; model_pow must give Python's result for those too."""
    rng = np.random.default_rng(0)
    xs = (rng.uniform(-3.0, 3.0, 20000) * 10.0 ** rng.integers(-8, 8, 20000)).tolist()
    squares = [x for x in xs if x ** 2 != x * x][:20]
    assert squares  # such x exist on this libm
    cases = [(x, 2.0) for x in squares] + [(293.1234, 3.0), (1.7e-3, 1.6), (0.9, 0.6)]
    records = run_c(driver, [f"pow {x!r} {y!r}" for x, y in cases])
    assert [float(r[0].split()[1]) for r in records] == [x ** y for x, y in cases]


def test_cost_per_step(driver):
    """The native cost of one 1 ms step of strut (BWR) and rig in SDOF coupling; Python: about 31 us."""
    records = run_c(driver, setup() + ["timing 100000"])
    line = records[-1][0]
    match = re.match(r"timing (\S+) ns_per_step", line)
    assert match, line
    ns = float(match.group(1))
    print(f"native cost per 1 ms SDOF step (BWR): {ns / 1e3:.3g} us")
    report("timing", {"us_per_step": ns / 1e3})
    assert ns < 31e3


@pytest.mark.parametrize("damper", [0, 1])
def test_damper_table_scales(driver, damper):
    """The four calibration factors on the damper tables, each different, in both valve states:
    C and Python agree, and the force on each side is the table's times its own factor."""
    scales = {"damper_scale_hard_compression": 1.7, "damper_scale_hard_rebound": 0.6,
              "damper_scale_soft_compression": 2.3, "damper_scale_soft_rebound": 0.45}
    base = check(driver, f"damper scales 1, damper {damper}",
                 setup({"damper_cmd_start": damper, "damper_annulus_area": 0.0})
                 + trace(sine_motion(0.05, 1.5), 1.0, 1e-3, lambda t: 0, lambda t: damper))
    py = check(driver, f"damper scales, damper {damper}",
               setup({"damper_cmd_start": damper, "damper_annulus_area": 0.0, **scales})
               + trace(sine_motion(0.05, 1.5), 1.0, 1e-3, lambda t: 0, lambda t: damper))
    which = "hard" if damper else "soft"
    column = OUT_COLUMNS.index("F_damper")
    scaled = [r[1][column] for r in py if r[0] == "out"]
    plain = [r[1][column] for r in base if r[0] == "out"]
    rebound = [(s, p) for s, p in zip(scaled, plain) if p < -1.0]  # resisting extension: F_damper < 0
    compression = [(s, p) for s, p in zip(scaled, plain) if p > 1.0]
    assert rebound and compression
    # The motion differs little between the runs (the rig is displacement-driven): compare the peaks.
    assert min(s for s, _ in rebound) == pytest.approx(scales[f"damper_scale_{which}_rebound"]
                                                       * min(p for _, p in rebound), rel=0.02)
    assert max(s for s, _ in compression) == pytest.approx(scales[f"damper_scale_{which}_compression"]
                                                           * max(p for _, p in compression), rel=0.02)


# ---- the vehicle (strut_physics/vehicle.py against physics/vehicle.c): bit for bit ------------

VEHICLE_OUTPUTS = tuple(v.name for v in VEHICLE_VARIABLES if v.causality == "output")  # the C struct's order


def run_vehicle_c(exe: Path, lines: list[str]) -> list[tuple]:
    result = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    records = []
    for line in result.stdout.splitlines():
        tag, _, rest = line.partition(" ")
        if tag == "err":
            kind, _, message = rest.partition(" ")
            records.append(("err", kind, message))
        elif tag in ("veh", "vstate"):
            records.append((tag, tuple(float(token) for token in rest.split())))
        else:
            records.append((line,))
    return records


def _vehicle_inputs(tokens: list[str], with_forces: bool):
    numbers = [float(token) for token in tokens]
    F = numbers[:4] if with_forces else None
    rest = numbers[4:] if with_forces else numbers
    return F, rest[0:4], rest[4:8], rest[8]


class VehicleRunner:
    """The driver's veh_* commands on strut_physics.vehicle."""

    def __init__(self):
        self.values: dict = {}
        self.car: Vehicle4x4 | None = None
        self.records: list[tuple] = []

    def run(self, lines: list[str]) -> list[tuple]:
        rows = iter(lines)
        for line in rows:
            cmd, _, rest = line.partition(" ")
            try:
                self._command(cmd, rest.split(), rows)
            except StrutModelError as exc:
                self.records.append(("err", type(exc).__name__, str(exc)))
        return self.records

    def _row(self, F, z, v, steer) -> tuple:
        out = self.car.outputs(F, z, v, steer)
        return ("veh", tuple(out[name] for name in VEHICLE_OUTPUTS))

    def _command(self, cmd: str, args: list[str], rows) -> None:
        if cmd == "veh_param":
            self.values[args[0]] = float(args[1])
        elif cmd == "veh_create":
            self.car = None
            self.car = Vehicle4x4(VehicleParameters(**self.values), extrapolate_force=bool(int(args[0])))
            self.records.append(("ok",))
        elif self.car is None:
            self.records.append(("err", "driver", "no vehicle"))
        elif cmd == "veh_state":
            self.records.append(("vstate", (self.car.t, *self.car.state)))
        elif cmd == "veh_step":
            self.car.step(float(args[0]), float(args[1]), *_vehicle_inputs(args[2:], True))
            self.records.append(("ok",))
        elif cmd == "veh_out":
            self.records.append(self._row(*_vehicle_inputs(args, True)))
        elif cmd == "veh_loop":
            self._loop([next(rows) for _ in range(int(args[0]))], *(float(a) for a in args[1:4]))

    def _loop(self, rows: list[str], h: float, k: float, c: float) -> None:
        F_body = self.car.const.F_body
        F = [F_body] * 4
        failed = False
        for i, row in enumerate(rows):
            if failed:
                continue
            _, z, v, steer = _vehicle_inputs(row.split(), False)
            record = self._row(F, z, v, steer)
            self.records.append(record)
            out = dict(zip(VEHICLE_OUTPUTS, record[1]))
            F = [F_body - k * out[f"x_{n}"] - c * out[f"v_{n}"] for n in CORNERS]
            try:
                self.car.step(i * h, h, F, z, v, steer)
            except StrutModelError as exc:
                self.records.append(("err", type(exc).__name__, str(exc)))
                failed = True
        self.records.append(("end",))


def check_vehicle(exe: Path, name: str, lines: list[str]) -> list[tuple]:
    """The same records from C and Python, every number equal to the last bit."""
    c, py = run_vehicle_c(exe, lines), VehicleRunner().run(lines)
    assert len(c) == len(py), f"{name}: {len(c)} C records vs {len(py)} Python records"
    for i, (a, b) in enumerate(zip(c, py)):
        assert a == b, f"{name}: record {i} differs: C {a!r} vs Python {b!r}"
    print(f"{name}: {sum(r[0] == 'veh' for r in py)} output rows equal to the last bit")
    return py


def vehicle_setup(params: dict | None = None, extrapolate: int = 1) -> list[str]:
    return [f"veh_param {name} {float(value)!r}" for name, value in (params or {}).items()] + [
        f"veh_create {extrapolate}"]


def vehicle_loop(t_end: float, h: float, k: float, c: float, road, steer) -> list[str]:
    """veh_loop rows: road(t) gives the four heights and rates, steer(t) the angle."""
    n = round(t_end / h)
    lines = [f"veh_loop {n} {h!r} {k!r} {c!r}"]
    for i in range(n):
        z, v = road(i * h)
        lines.append(" ".join(repr(float(x)) for x in (*z, *v, steer(i * h))))
    return lines


def two_tracks(amplitude: float, speed: float, wheelbase: float = 3.6):
    """Sums of sines on a left and a right track; each rear wheel on its front wheel's track, delayed."""
    waves = ((0.7, 0.0, 0.3), (2.3, 1.1, 0.5), (5.1, 2.0, 0.2), (11.0, 0.4, 0.1))  # Hz, phase, weight

    def track(t: float, shift: float):
        z = sum(w * math.sin(2 * math.pi * f * t + ph + shift) for f, ph, w in waves)
        v = sum(w * 2 * math.pi * f * math.cos(2 * math.pi * f * t + ph + shift) for f, ph, w in waves)
        return amplitude * z, amplitude * v

    def road(t: float):
        delay = wheelbase / speed
        (zl, vl), (zr, vr) = track(t, 0.0), track(t, 1.7)
        (zrl, vrl), (zrr, vrr) = track(t - delay, 0.0), track(t - delay, 1.7)
        return (zl, zr, zrl, zrr), (vl, vr, vrl, vrr)

    return road


def _flat(t: float):
    return (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)


def test_vehicle_at_rest_and_on_a_rough_road(driver):
    k, c = 1.74e5, 2.0e4  # about the strut's soft-spring stiffness, a ride damper
    lines = vehicle_setup() + vehicle_loop(0.2, 1e-3, k, c, _flat, lambda t: 0.0) + ["veh_state"]
    lines += vehicle_setup({"speed": 12.0}) + vehicle_loop(2.0, 1e-3, k, c, two_tracks(0.03, 12.0),
                                                           lambda t: 0.02 * math.sin(t))
    lines += ["veh_state"]
    py = check_vehicle(driver, "vehicle rough road", lines)
    assert [r[1] for r in py if r[0] == "vstate"][0] == (0.2,) + (0.0,) * 16  # rest is exactly rest


def test_vehicle_lane_change_with_saturation_and_lift_off(driver):
    """A stiff-spring slalom hard enough to saturate the tyres and lift the inner wheels."""
    lines = vehicle_setup({"mu": 1.2, "speed": 20.0, "max_step": 1e-3}) + vehicle_loop(
        3.0, 5e-3, 4.7e5, 4.0e4, _flat, lambda t: 0.12 * math.sin(2 * math.pi * 0.4 * t))
    py = check_vehicle(driver, "vehicle lane change", lines)
    tyres = [VEHICLE_OUTPUTS.index(f"F_tyre_{n}") for n in CORNERS]
    assert any(r[1][j] == 0.0 for r in py if r[0] == "veh" for j in tyres)  # a wheel lifted off
    assert min(r[1][VEHICLE_OUTPUTS.index("ltr")] for r in py if r[0] == "veh") < -0.99


def test_vehicle_other_parameters_held_force_and_errors(driver):
    """Non-default parameters, no extrapolation, single steps; refused parameters and inputs
    give the same errors, and the state after a refused step is the state before it."""
    F = "31000.0 32000.0 30500.0 31500.5"
    roads = "0.01 -0.005 0.0 0.002 0.1 0.0 -0.2 0.05"
    lines = vehicle_setup({"speed": 0.0}) + vehicle_setup({"speed": 20.0, "n_load": 1.5})
    lines += vehicle_setup({"n_load": 0.7, "F_static": 30000.0, "seat_x": -0.4, "track": 2.2, "c_tyre": 0.0,
                            "max_step": 4e-4}, extrapolate=0)
    for i in range(50):
        lines += [f"veh_step {i * 1e-3!r} 0.001 {F} {roads} 0.05", "veh_state"]
    lines += [f"veh_step 0.05 0.001 {F} 0.0 nan 0.0 0.0 0.0 0.0 0.0 0.0 0.0", "veh_state",
              f"veh_step 0.05 0.001 nan {F[8:]} {roads} 0.0", f"veh_step 0.05 0.001 {F} {roads} inf",
              f"veh_step 0.05 0.0 {F} {roads} 0.0", f"veh_out {F} {roads} 0.3", "veh_state"]
    py = check_vehicle(driver, "vehicle parameters and errors", lines)
    errors = [r for r in py if r[0] == "err"]
    assert len(errors) == 6 and "z_road_fr = nan m" in errors[2][2]
    saved = [r[1] for r in py if r[0] == "vstate"]
    assert saved[-3] == saved[-2] == saved[-1] and saved[-1][0] == 0.05  # refused steps changed nothing
