"""The seed's test programme as trace files: one case per test and configuration it reports.

Each case of :data:`CASES` is one run of the seed's programme (docs/model.md, section 5): the
protocol (:mod:`cosim.inputs.protocols`), the valve settings of the seed's configuration tables
(Table 5-1, Tables D-1 to D-3, E-1 to E-5) and where the seed shows it. :func:`write_case`
turns one into a trace file of ``reference_data/``:

- the inputs, sampled at the case's ``dt``: ``z_road``, ``v_road`` (SDOF rig) or ``x``, ``v``
  (characterisation rig), and the valve signals ``spring_cmd``, ``damper_cmd``. For a control
  law the valve signals are those the law gave in a closed-loop run of the same input, sampled
  like the rest: the trace replays them, as the seed replayed the valve signals it recorded;
- reference outputs (``x``, ``a_body``, ``F``, ``p1``, ``p2`` on the SDOF rig; ``F``, ``p1``,
  ``p2``, ``T1``, ``T2`` on the characterisation rig), simulated by replaying exactly those
  inputs through the FMUs. They are *simulated*, never measured: the sidecar says so, with the
  package version, the FMUs' checksums and the script that regenerates them;
- the tolerances ``strut-cosim validate`` holds a replay to (:data:`REGRESSION_TOLERANCES`).

The stored sample rate is below the 1 kHz communication step (a sweep at 1 kHz would be 7 MB
a case): the runs replay the stored samples, linear in between, so the reference and a replay
see the same input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim import __version__
from cosim.harness.controllers import DAMPER_LAWS, PASSIVE, SPRING_LAWS, make_controller
from cosim.harness.case import run_setup
from cosim.harness.master import simulate
from cosim.harness.traces import Trace, write_trace
from cosim.inputs.motion import CommandSchedule, Mode
from cosim.inputs.protocols import protocol as named_protocol

SDOF_INPUTS = ("z_road", "v_road")
RIG_INPUTS = ("x", "v")
FLOAT_FORMAT = "%.7g"  # 7 digits: 1e-9 m, 0.01 N, 1 Pa, 1e-4 K; far inside the tolerances
REFERENCE_OUTPUTS = {Mode.SDOF: ("x", "a_body", "F", "p1", "p2"), Mode.RIG: ("F", "p1", "p2", "T1", "T2")}

# Regression tolerances: what a replay of a reference trace on another machine or after a change
# that should not alter the physics must meet. Float results of the same code agree to round-off;
# the floors and the 0.5 % tube leave room for libm and library versions, and the 2 ms time
# tolerance for a valve whose delayed switch moves by one internal step. A 1 % change of the
# strut force (or of the body's response) leaves the tube, so physics changes are caught.
REGRESSION_TOLERANCES = {
    "x": {"abs": 1e-4, "rel": 0.005, "time": 0.002},
    "a_body": {"abs": 0.02, "rel": 0.005, "time": 0.002},
    "F": {"abs": 20.0, "rel": 0.005, "time": 0.002},
    "p1": {"abs": 5e3, "rel": 0.005, "time": 0.002},
    "p2": {"abs": 5e3, "rel": 0.005, "time": 0.002},
    "T1": {"abs": 0.05, "rel": 0.0, "time": 0.002},
    "T2": {"abs": 0.05, "rel": 0.0, "time": 0.002},
}
REGRESSION_STATISTICS = {"rms_ratio": [0.99, 1.01], "nrmse_max": 0.01, "correlation_min": 0.999}


@dataclass(frozen=True)
class ProgrammeCase:
    name: str                 # file stem in reference_data/
    protocol: str             # cosim.inputs.protocols name
    spring: str               # "off", "on" or a spring law; "trace" = the protocol's own signal
    damper: str               # "off", "on" or a damper law
    source: str               # where the seed shows this test
    dt: float                 # stored sample interval [s]
    h: float = 1e-3           # communication step of the runs [s]
    configuration: int | None = None  # Table 5-1 number (random input tests)

    @property
    def mode(self) -> Mode:
        return named_protocol(self.protocol).mode


def _configuration_cases(protocol: str, rows, dt: float, prefix: str) -> list[ProgrammeCase]:
    cases = []
    for row in rows:
        number, spring, damper, source = row
        tag = "" if number is None else f"_c{number:02d}"  # Table 5-1's configuration number
        cases.append(ProgrammeCase(f"{prefix}{tag}_spring-{spring}_damper-{damper}", protocol, spring, damper,
                                   source, dt, configuration=number))
    return cases


_STEP_30 = [  # Table D-1 and Table E-2 (E-15 adds spring off with Hoelscher & Huang)
    (None, "off", "off", "Table D-1 Figure D-1; Table E-2 Figure E-8"),
    (None, "on", "off", "Table D-1 Figure D-2; Table E-2 Figure E-9"),
    (None, "off", "on", "Table D-1 Figure D-3; Table E-2 Figure E-10"),
    (None, "on", "on", "Table D-1 Figure D-4; Table E-2 Figure E-11"),
    (None, "on", "karnopp", "Table D-1 Figure D-5; Table E-2 Figure E-12"),
    (None, "off", "karnopp", "Table D-1 Figure D-6; Table E-2 Figure E-13"),
    (None, "on", "hoelscher-huang", "Table D-1 Figure D-7; Table E-2 Figure E-14"),
    (None, "off", "hoelscher-huang", "Table E-2 Figure E-15"),
]
_STEP_43 = [(None, s, d, "section 4.6.1 Figure 4-12") for s in ("off", "on") for d in ("off", "on")]
_STEP_60 = [(None, "off", "off", "Table E-2 Figure E-16")]
_RANDOM = [  # Table 5-1 (= Table E-3; Table D-2 for 1-8)
    (1, "off", "off", "Table 5-1 / E-3 Figure E-17; Table D-2 Figure D-12"),
    (2, "on", "off", "Table 5-1 / E-3 Figure E-18; Table D-2 Figure D-13"),
    (3, "off", "on", "Table 5-1 / E-3 Figure E-19; Table D-2 Figure D-14; Figures 4-13, 4-14"),
    (4, "on", "on", "Table 5-1 / E-3 Figure E-20; Table D-2 Figure D-15; Figure 4-13"),
    (5, "on", "karnopp", "Table 5-1 / E-3 Figure E-21; Table D-2 Figure D-16"),
    (6, "off", "karnopp", "Table 5-1 / E-3 Figure E-22; Table D-2 Figure D-17; Figure 4-14"),
    (7, "on", "hoelscher-huang", "Table 5-1 / E-3 Figure E-23; Table D-2 Figure D-18"),
    (8, "off", "hoelscher-huang", "Table 5-1 / E-3 Figure E-24; Table D-2 Figure D-19"),
    (9, "karnopp", "karnopp", "Table 5-1 / E-3 Figure E-25"),
    (10, "ride-height", "off", "Table 5-1 / E-3 Figure E-26"),
]
_SWEEP = [  # Table D-3 (files Sin15-1 .. Sin15-8), Tables E-4 and E-5
    (None, "off", "off", "Table D-3 Figure D-23 (Sin15-1); E-30; E-38"),
    (None, "on", "off", "Table D-3 Figure D-24 (Sin15-2, aborted on the rig); E-31; E-39"),
    (None, "off", "on", "Table D-3 Figure D-25 (Sin15-3); E-32; E-40; Figure 5-11"),
    (None, "on", "on", "Table D-3 Figure D-26 (Sin15-4); E-33; E-41"),
    (None, "on", "karnopp", "Table D-3 Figure D-27 (Sin15-5); E-34; E-42"),
    (None, "off", "karnopp", "Table D-3 Figure D-28 (Sin15-6); E-35; E-43"),
    (None, "on", "hoelscher-huang", "Table D-3 Figure D-29 (Sin15-7); E-36; E-44"),
    (None, "off", "hoelscher-huang", "Table D-3 Figure D-30 (Sin15-8); E-37; E-45"),
]

CASES: tuple[ProgrammeCase, ...] = (
    ProgrammeCase("spring-characteristic_spring-off", "sine-0.01", "off", "off",
                  "section 4.3 Figure 4-7; section 5.2.1 Figure 5-1", dt=0.05, h=0.005),
    ProgrammeCase("spring-characteristic_spring-on", "sine-0.01-50mm", "on", "off",
                  "section 4.3 Figure 4-7; section 5.2.1 Figure 5-1 (at 50 mm)", dt=0.05, h=0.005),
    ProgrammeCase("workspace-0.001", "workspace-0.001", "trace", "off",
                  "section 5.2.2 Figures 5-2 to 5-4; Table E-1 Figures E-2, E-3", dt=0.1, h=0.01),
    ProgrammeCase("workspace-0.01", "workspace-0.01", "trace", "off",
                  "Table E-1 Figures E-4, E-5", dt=0.05, h=0.005),
    ProgrammeCase("workspace-0.1", "workspace-0.1", "trace", "off", "Table E-1 Figures E-6, E-7", dt=0.01, h=0.001),
    *_configuration_cases("step-30", _STEP_30, 2e-3, "step-30"),
    *_configuration_cases("step-43", _STEP_43, 2e-3, "step-43"),
    *_configuration_cases("step-60", _STEP_60, 2e-3, "step-60"),
    *_configuration_cases("belgian-25", _RANDOM, 2e-3, "belgian-25"),
    ProgrammeCase("belgian-20_ride-height", "belgian-20", "ride-height", "off", "section 4.6.4 Figure 4-16",
                  dt=2e-3),
    *_configuration_cases("sweep", _SWEEP, 4e-3, "sweep"),
    ProgrammeCase("valve-timing", "valve-timing", "trace", "trace", "section 4.5.2 Figures 4-10, 4-11", dt=0.01),
    ProgrammeCase("damper-sine_damper-off", "damper-sine", "off", "off", "section 4.4.2 Figure 4-8", dt=0.005),
    ProgrammeCase("damper-sine_damper-on", "damper-sine", "off", "on", "section 4.4.2 Figure 4-8", dt=0.005),
)


def case(name: str) -> ProgrammeCase:
    for c in CASES:
        if c.name == name:
            return c
    raise ValueError(f"no programme case {name!r}; known: {[c.name for c in CASES]}")


def _sample_schedule(schedule: CommandSchedule, times: np.ndarray) -> np.ndarray:
    values = np.full(len(times), schedule.initial, dtype=int)
    for t, value in zip(schedule.times, schedule.values):
        values[times >= t - 1e-12] = value
    return values


def input_frame(spec: ProgrammeCase, fmus: dict[str, Path], progress: bool = False):
    """The case's inputs on its stored grid (a DataFrame), its protocol, and the closed-loop run
    that gave the valve signals of a control law (None for fixed valves)."""
    import pandas as pd  # noqa: PLC0415

    proto = named_protocol(spec.protocol)
    n = int(math.floor(proto.t_end / spec.dt + 1e-9))
    times = np.round(np.arange(n + 1) * spec.dt, 12)
    d, v = (np.asarray(a, dtype=float) for a in proto.motion.on_grid(times))
    names = SDOF_INPUTS if proto.mode is Mode.SDOF else RIG_INPUTS
    data = {"time": times, names[0]: d, names[1]: v}
    laws = spec.spring in SPRING_LAWS or spec.damper in DAMPER_LAWS
    closed_loop = None
    if laws:
        controller = make_controller(None if spec.spring == "trace" else spec.spring, spec.damper)
        closed_loop = simulate(fmus, run_setup(proto, h=spec.h, controller=controller,
                                               description=f"{spec.name}: closed loop for the valve signals"),
                               progress=progress)
        if not closed_loop.ok:
            raise RuntimeError(f"{spec.name}: the closed-loop run failed at t = {closed_loop.failure.time:.6g} s: "
                               f"{closed_loop.failure.message}")
        grid = closed_loop.frame["time"].to_numpy()
        index = np.searchsorted(grid, times - 1e-9)
    for valve, setting in (("spring_cmd", spec.spring), ("damper_cmd", spec.damper)):
        if setting in PASSIVE:
            data[valve] = np.full(len(times), PASSIVE[setting], dtype=int)
        elif setting == "trace":
            data[valve] = _sample_schedule(proto.commands[valve], times)
        else:
            data[valve] = closed_loop.frame[valve].to_numpy()[index].astype(int)
    return pd.DataFrame(data), proto, closed_loop


def replay(frame, sidecar: dict, fmus: dict[str, Path], h: float, progress: bool = False, description: str = ""):
    """Run a trace's inputs through the FMUs by the same path as ``strut-cosim validate``
    (:func:`cosim.harness.case.run_setup`), so the reference is what a replay gives."""
    setup = run_setup(Trace(None, frame, sidecar, ""), h=h, description=description)
    return simulate(fmus, setup, progress=progress)


def write_case(spec: ProgrammeCase, folder: Path, fmus: dict[str, Path], progress: bool = False) -> Path:
    """Generate the case's inputs, simulate its reference outputs, write ``<folder>/<name>.csv`` and sidecar."""
    inputs, proto, closed_loop = input_frame(spec, fmus, progress)
    rig = {"mode": proto.mode.value, "preset": proto.preset}
    result = replay(inputs, {"rig": rig}, fmus, spec.h, progress, f"{spec.name}: reference replay")
    if not result.ok:
        raise RuntimeError(f"{spec.name}: the reference run failed at t = {result.failure.time:.6g} s: "
                           f"{result.failure.message}")
    sim = result.frame
    index = np.searchsorted(sim["time"].to_numpy(), inputs["time"].to_numpy() - 1e-9)
    frame = inputs.copy()
    outputs = REFERENCE_OUTPUTS[proto.mode]
    for name in outputs:
        frame[name] = sim[name].to_numpy()[index]
    settings = {"spring": spec.spring if spec.spring != "trace" else "switched by the protocol",
                "damper": spec.damper}
    sidecar = {
        "provenance": {
            "kind": "reference",
            "note": ("reference outputs simulated by this project's FMUs for regression: NOT measured data; "
                     "the inputs are generated from the seed's protocol"),
            "version": __version__, "by": result.info.harness, "fmus": result.info.fmus,
            "script": "reference_data/regenerate.py", "regenerate": f"python reference_data/regenerate.py {spec.name}",
            "inputs": {"kind": "generated", "protocol": spec.protocol, "description": proto.description,
                       "valve_signals": ("recorded from a closed-loop run of the law at h = "
                                         f"{spec.h:g} s, sampled every {spec.dt:g} s") if closed_loop is not None
                       else "fixed settings" if spec.spring != "trace" else "the protocol's valve schedule"},
            "seed_source": spec.source,
        },
        "rig": {**rig, "h": spec.h, "configuration": {**settings, "number": spec.configuration},
                "description": "SDOF rig, 3186 kg" if proto.mode is Mode.SDOF else "characterisation rig (no damper)"},
        # The whole record is compared: the reference starts from the same static state as any replay.
        "tolerances": {"window": [float(frame["time"].iloc[0]), float(frame["time"].iloc[-1])],
                       "signals": {name: _criteria(name, frame[name].to_numpy()) for name in outputs}},
        "description": f"{proto.description}; spring {settings['spring']}, damper {spec.damper}",
    }
    return write_trace(Path(folder) / f"{spec.name}.csv.gz", frame, sidecar, float_format=FLOAT_FORMAT)


def _criteria(name: str, reference: np.ndarray) -> dict:
    """The tube for every reference output; the statistics only where they are defined: a channel
    that does not move (p2 behind a closed spring valve) has no correlation, and the tube holds it."""
    moves = float(np.ptp(reference)) > 1e-9 * max(1.0, float(np.max(np.abs(reference))))
    return {**REGRESSION_TOLERANCES[name], **(REGRESSION_STATISTICS if moves else {})}


def write_index(folder: Path) -> Path:
    """``programme.csv``: one row per case (file, protocol, mode, settings, the seed's place)."""
    import pandas as pd  # noqa: PLC0415

    rows = [{"file": f"{c.name}.csv.gz", "protocol": c.protocol, "mode": str(c.mode), "configuration": c.configuration,
             "spring": c.spring, "damper": c.damper, "stored_dt_s": c.dt, "h_s": c.h, "seed_source": c.source}
            for c in CASES]
    path = Path(folder) / "programme.csv"
    pd.DataFrame(rows).to_csv(path, index=False)
    return path
