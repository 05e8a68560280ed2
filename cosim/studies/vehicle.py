"""The studies at vehicle scale: ride and handling of the Vehicle4x4 system on its four struts, for
each valve setting, and the seed's claim checked as numbers (``strut-cosim demo --vehicle``).

- **Ride** (:class:`RideCase`): the seed's Belgian paving and ISO 8608 class C and D roads at a few
  speeds, a left and a right track (:func:`cosim.inputs.roads.two_tracks`), each rear wheel on its
  front wheel's track. Metrics at the driver seat (the vehicle's ``seat_x``, ``seat_y``): the ISO
  2631-1 Wk-weighted RMS and the VDV of the vertical acceleration, and the RMS pitch and roll rates,
  over the record after a lead-in (:data:`RIDE_LEAD_IN`, the Wk filter's start from rest).
- **Handling** (:class:`HandlingCase`): the ISO 3888-1 double lane change at increasing speed,
  steered open loop by the inverse of the vehicle's linear single-track model
  (:mod:`cosim.inputs.manoeuvres`): the harness's system runner drives inputs from time signals,
  so a driver that closes the loop on the vehicle's outputs is not possible there; every setting
  gets the same steer at a given speed. Metrics: peak roll angle, peak lateral load transfer ratio
  ``|ltr|``, whether a wheel lifts off (a tyre force reaches 0), and how far the vehicle runs off
  the centre line; per setting the highest speed of the grid without lift-off.
- **Settings** (:data:`SETTINGS`): the four fixed valve states, ride-mode control (spring soft,
  Karnopp on the dampers) and the combined strategy, all through the StrutController's ``law``.

Numbers only; :mod:`cosim.studies.vehicle_report` renders them.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from strut_physics.vehicle import CORNERS, VehicleParameters, constants

from cosim.analysis.metrics import rms, vdv, wk_weighted
from cosim.common.executors import ExecutorSpec, Lost, run_tasks
from cosim.harness.system import Drive, run_system
from cosim.inputs.manoeuvres import LaneChangePath, SingleTrack, path_steer
from cosim.inputs.roads import four_wheel_roads, two_tracks

# setting -> the controller's parameters (law passive: the valves held at spring_passive, damper_passive)
SETTINGS: dict[str, dict] = {
    "soft/soft": {"law": "passive", "spring_passive": 0, "damper_passive": 0},
    "soft/hard": {"law": "passive", "spring_passive": 0, "damper_passive": 1},
    "stiff/soft": {"law": "passive", "spring_passive": 1, "damper_passive": 0},
    "stiff/hard": {"law": "passive", "spring_passive": 1, "damper_passive": 1},
    "ride mode": {"law": "karnopp", "spring_passive": 0},
    "combined": {"law": "combined"},
}
FIXED = ("soft/soft", "soft/hard", "stiff/soft", "stiff/hard")
RIDE_LEAD_IN = 1.0  # [s] left out of the ride metrics: the Wk filter's and the road's start from rest
LIFT_OFF_N = 0.0    # [N] a tyre force at or below this: the wheel is off the ground
VEHICLE_WIDTH = 2.5  # [m] assumed overall width (track 2.0 m plus tyres), for the ISO 3888-1 lane widths
VEHICLE = VehicleParameters()  # the system's vehicle: the FMU's defaults (its .ssv sets none)
DLC = LaneChangePath()  # the ISO 3888-1 layout's centre line


@dataclass(frozen=True)
class Grid:
    """What is run: roads x speeds for ride, speeds for the lane change, each for every setting."""

    ride_roads: tuple[str, ...] = ("belgian", "C", "D")
    ride_speeds_kmh: tuple[float, ...] = (25.0, 40.0, 60.0)
    ride_duration: float = 8.0          # [s] simulated per ride run
    dlc_speeds_kmh: tuple[float, ...] = (30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0)
    settings: tuple[str, ...] = tuple(SETTINGS)
    seed: int = 0                       # road realisation (two_tracks: seeds 2 seed, 2 seed + 1)

    def __post_init__(self):
        unknown = [s for s in self.settings if s not in SETTINGS]
        if unknown:
            raise ValueError(f"Grid: settings {unknown!r}: choose from {', '.join(SETTINGS)}")
        bad = [r for r in self.ride_roads if r != "belgian" and r not in "ABCDEFGH"]
        if bad:
            raise ValueError(f"Grid: ride_roads {bad!r}: 'belgian' or an ISO 8608 class A-H")
        if not self.ride_duration > RIDE_LEAD_IN:
            raise ValueError(f"Grid: ride_duration = {self.ride_duration!r} s must exceed the {RIDE_LEAD_IN} s lead-in")


GRID = Grid()


@dataclass(frozen=True)
class RideCase:
    ssp: str
    road: str
    speed_kmh: float
    setting: str
    duration: float
    seed: int = 0


@dataclass(frozen=True)
class HandlingCase:
    ssp: str
    speed_kmh: float
    setting: str
    duration: float | None = None  # [s] None: the whole layout (dlc_duration)


@dataclass
class CaseResult:
    kind: str                 # "ride" or "handling"
    case: dict
    metrics: dict = field(default_factory=dict)
    error: str = ""


def _parameters(setting: str, speed: float) -> dict:
    values = {f"controller.{k}": v for k, v in SETTINGS[setting].items()}
    values["vehicle.speed"] = speed
    return values


def ride_drive(case: RideCase, vehicle: VehicleParameters = VEHICLE) -> Drive:
    """The roads under the four wheels for a ride case, and the setting's parameters."""
    speed = case.speed_kmh / 3.6
    length = speed * case.duration + vehicle.wheelbase + 5.0
    spectrum = {} if case.road == "belgian" else {"road_class": case.road}
    left, right = two_tracks(case.speed_kmh, length, case.seed, **spectrum)
    return Drive(four_wheel_roads(left, right, vehicle.wheelbase, speed), parameters=_parameters(case.setting, speed))


def single_track(vehicle: VehicleParameters = VEHICLE) -> SingleTrack:
    """The linear single-track model of the vehicle: its whole mass and yaw inertia, two tyres an axle."""
    c = constants(vehicle)
    return SingleTrack(c.m_total, c.I_zz, c.a, c.b, 2.0 * vehicle.C_alpha, 2.0 * vehicle.C_alpha)


def dlc_duration(speed_kmh: float, path: LaneChangePath = DLC) -> float:
    """The time to cover the whole layout at the speed, along its centre line."""
    return path.arc_length / (speed_kmh / 3.6)


def handling_drive(case: HandlingCase, vehicle: VehicleParameters = VEHICLE) -> Drive:
    """Level roads and the lane change's steer at the case's speed."""
    speed = case.speed_kmh / 3.6
    flat = lambda t: (0.0, 0.0, 0.0)  # noqa: E731 - a level road
    steer = path_steer(DLC, single_track(vehicle), speed, dlc_duration(case.speed_kmh))
    return Drive({c: flat for c in CORNERS}, steer=steer, parameters=_parameters(case.setting, speed))


# -- metrics ------------------------------------------------------------------------------------------
def ride_metrics(time: np.ndarray, channels: dict, lead_in: float = RIDE_LEAD_IN) -> dict:
    """ISO 2631-1 a_w and VDV at the seat, RMS pitch and roll rates, after the lead-in; SI (rad/s)."""
    h = float(time[1] - time[0])
    fs = 1.0 / h
    keep = time >= lead_in - 0.5 * h
    a_w = wk_weighted(channels["vehicle.a_seat"], fs)[keep]
    tyres = np.array([channels[f"vehicle.F_tyre_{c}"][keep] for c in CORNERS])
    return {"a_w": rms(a_w), "vdv": vdv(a_w, fs, weighting=False), "duration": float(time[keep][-1] - time[keep][0]),
            "pitch_rate_rms": rms(channels["vehicle.theta_rate"][keep]),
            "roll_rate_rms": rms(channels["vehicle.phi_rate"][keep]),
            "stroke_max": float(max(np.max(np.abs(channels[f"vehicle.x_{c}"][keep])) for c in CORNERS)),
            "lift_off": bool(np.any(tyres <= LIFT_OFF_N)), "handling_share": _handling_share(channels, keep)}


def _handling_share(channels: dict, keep=slice(None)) -> float:
    """The share of the time the controller spent in handling mode (0 without a mode output)."""
    mode = channels.get("controller.mode")
    return 0.0 if mode is None else float(np.mean(mode[keep]))


def path_offsets(time: np.ndarray, a_y: np.ndarray, yaw_rate: np.ndarray, speed: float,
                 path: LaneChangePath = DLC) -> tuple[np.ndarray, np.ndarray]:
    """Where the vehicle went: the distance ``x`` [m] along the layout and the offset [m] from the
    centre line there, from the body-frame lateral acceleration ``a_y = dv_y/dt + U r`` and the yaw
    rate, integrated (trapezoidal) from the line's start."""
    def integral(y):
        return np.concatenate(([0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(time))))

    heading = integral(yaw_rate)
    v_y = integral(a_y - speed * yaw_rate)
    x = integral(speed * np.cos(heading) - v_y * np.sin(heading))
    y = integral(speed * np.sin(heading) + v_y * np.cos(heading))
    return x, y - path.shape(x)[0]


def path_deviation(time: np.ndarray, a_y: np.ndarray, yaw_rate: np.ndarray, speed: float,
                   path: LaneChangePath = DLC) -> float:
    """Largest distance [m] across the centre line over the run (:func:`path_offsets`)."""
    return float(np.max(np.abs(path_offsets(time, a_y, yaw_rate, speed, path)[1])))


def rollover_index(ltr: np.ndarray) -> int:
    """The first sample at which both wheels of one side are off (``|ltr| = 1``): the end of what the
    model describes (past it the small-angle body rolls on); the last sample if that never happens."""
    over = np.abs(ltr) >= 1.0 - 1e-12
    return int(np.argmax(over)) if np.any(over) else len(ltr) - 1


def _path_metrics(time: np.ndarray, channels: dict, speed: float) -> dict:
    """The largest offset from the centre line, and whether the vehicle (``VEHICLE_WIDTH``) stayed in the lanes."""
    x, offset = path_offsets(time, channels["vehicle.a_y"], channels["vehicle.yaw_rate"], speed)
    return {"deviation": float(np.max(np.abs(offset))),
            "in_lanes": bool(np.all(np.abs(offset) <= DLC.gate_margin(x, VEHICLE_WIDTH)))}


def handling_metrics(time: np.ndarray, channels: dict, speed: float) -> dict:
    """Peak roll [rad], peak |ltr|, peak |a_y|, lift-off and the deviation from the centre line, up to
    a rollover (:func:`rollover_index`)."""
    end = rollover_index(channels["vehicle.ltr"]) + 1
    ch = {k: v[:end] for k, v in channels.items()}
    lifted = np.any(np.array([ch[f"vehicle.F_tyre_{c}"] for c in CORNERS]) <= LIFT_OFF_N, axis=0)
    return {"roll_peak": float(np.max(np.abs(ch["vehicle.phi"]))),
            "ltr_peak": float(np.max(np.abs(ch["vehicle.ltr"]))),
            "a_y_peak": float(np.max(np.abs(ch["vehicle.a_y"]))),
            "lift_off": bool(np.any(lifted)),
            "lift_off_time": float(time[np.argmax(lifted)]) if np.any(lifted) else None,
            "rollover": bool(end < len(time)),
            **_path_metrics(time[:end], ch, speed),
            "handling_share": _handling_share(ch)}


# -- running ------------------------------------------------------------------------------------------
def run_case(case: RideCase | HandlingCase) -> CaseResult:
    """One run of the system file and its metrics; a run that fails comes back with its error."""
    ride = isinstance(case, RideCase)
    kind = "ride" if ride else "handling"
    try:
        if ride:
            run = run_system(Path(case.ssp), ride_drive(case), case.duration)
            return CaseResult(kind, asdict(case), ride_metrics(run.time, run.channels))
        run = run_system(Path(case.ssp), handling_drive(case), case.duration or dlc_duration(case.speed_kmh))
        return CaseResult(kind, asdict(case), handling_metrics(run.time, run.channels, case.speed_kmh / 3.6))
    except Exception as exc:  # noqa: BLE001 - a failed run is a result of the study, kept with its reason
        return CaseResult(kind, asdict(case), error=f"{type(exc).__name__}: {exc}")


def cases(ssp: Path | str, grid: Grid) -> list:
    ssp = str(Path(ssp).resolve())
    ride = [RideCase(ssp, road, v, s, grid.ride_duration, grid.seed)
            for road in grid.ride_roads for v in grid.ride_speeds_kmh for s in grid.settings]
    return ride + [HandlingCase(ssp, v, s) for v in grid.dlc_speeds_kmh for s in grid.settings]


def run_studies(ssp: Path | str, grid: Grid = GRID, jobs: int = 1, progress: bool = False) -> list[CaseResult]:
    """Every case of the grid on ``jobs`` local processes, in the grid's order."""
    items = cases(ssp, grid)
    results: list = [None] * len(items)
    for index, result in run_tasks(run_case, items, ExecutorSpec("local", jobs), progress, label="vehicle runs"):
        if isinstance(result, Lost):
            kind = "ride" if isinstance(items[index], RideCase) else "handling"
            result = CaseResult(kind, asdict(items[index]), error=f"lost: {result.reason}")
        results[index] = result
    return results


# -- the summary and the seed's claim -------------------------------------------------------------------
NEAR = 0.25  # the combined strategy is "near" the best when within this share of the settings' range


def _geomean(values: list[float]) -> float:
    return float(np.exp(np.mean(np.log(values)))) if values else math.nan


def lift_off_speed(rows: list[CaseResult]) -> tuple[float | None, float | None]:
    """The highest speed [km/h] of the grid up to which no wheel lifted (None: already at the lowest)
    and the first speed at which one did or the run failed (None: none up to the top)."""
    ok = None
    for row in sorted(rows, key=lambda r: r.case["speed_kmh"]):
        if row.error or row.metrics["lift_off"]:
            return ok, row.case["speed_kmh"]
        ok = row.case["speed_kmh"]
    return ok, None


def _setting_summary(results: list[CaseResult], setting: str) -> dict:
    ride = [r for r in results if r.kind == "ride" and r.case["setting"] == setting]
    dlc = [r for r in results if r.kind == "handling" and r.case["setting"] == setting]
    ran = [r.metrics for r in ride if not r.error]
    without, first = lift_off_speed(dlc)
    return {"a_w": _geomean([m["a_w"] for m in ran]), "vdv": _geomean([m["vdv"] for m in ran]),
            "pitch_rate_rms": _geomean([m["pitch_rate_rms"] for m in ran]),
            "roll_rate_rms": _geomean([m["roll_rate_rms"] for m in ran]),
            # a failed lane change counts as a full load transfer
            "ltr_mean": float(np.mean([1.0 if r.error else min(r.metrics["ltr_peak"], 1.0) for r in dlc])) if dlc
            else math.nan,
            "lift_off_free_kmh": without, "lift_off_kmh": first, "handling_ran": sum(not r.error for r in dlc),
            "failed": [f"{setting}, {r.kind} {r.case.get('road', '')} {r.case['speed_kmh']:g} km/h: {r.error}"
                       .replace("  ", " ") for r in ride + dlc if r.error]}


def _share(values: dict, setting: str, key: str) -> float:
    """Where a setting lies between the best (0) and the worst (1) of the others on one metric
    (below 0: better than all of them)."""
    column = [v[key] for s, v in values.items() if s != setting and math.isfinite(v[key])]
    if not column:
        return math.nan
    low, high = min(column), max(column)
    return 0.0 if high == low else (values[setting][key] - low) / (high - low)


def _lift_rank(summary: dict, setting: str) -> float:
    """The lift-off-free speed for ranking: below the grid counts as 0, none up to the top as infinite."""
    s = summary[setting]
    return math.inf if s["lift_off_kmh"] is None else (s["lift_off_free_kmh"] or 0.0)


def claims(summary: dict) -> dict:
    """The seed's claim as numbers and verdicts, among the fixed states and the ride mode (the combined
    strategy is judged on how near it comes): the ride mode (spring soft, damper semi-active) has the
    lowest a_w; both hard the lowest mean peak |ltr| and no lower lift-off-free speed than any other;
    the combined strategy within :data:`NEAR` of the candidates' range of the best on both. Beside the
    verdicts, the seed's own comparisons: the ride mode against the hard damper (spring soft), and the
    soft spring against the stiff (damper hard)."""
    candidates = {s: v for s, v in summary.items() if s in (*FIXED, "ride mode")}
    if not candidates:
        raise ValueError(f"claims: settings {sorted(summary)!r} hold none of the fixed states or the ride mode")
    ride_best = min(candidates, key=lambda s: candidates[s]["a_w"])
    handling_best = min(candidates, key=lambda s: candidates[s]["ltr_mean"])
    out = {"ride": {"best": ride_best, "holds": ride_best == "ride mode"},
           "handling": {"best": handling_best, "holds": handling_best == "stiff/hard" and all(
               _lift_rank(candidates, handling_best) >= _lift_rank(candidates, s) for s in candidates)}}
    # not judged (None) on settings whose runs failed: no a_w, or no lane change that ran
    if not all(math.isfinite(v["a_w"]) for v in candidates.values()):
        out["ride"]["holds"] = None
    if not all(v.get("handling_ran", 1) for v in candidates.values()):
        out["handling"]["holds"] = None
    if {"ride mode", "soft/hard", "stiff/hard"} <= set(summary):
        a_w = {s: summary[s]["a_w"] for s in ("ride mode", "soft/hard", "stiff/hard")}
        out["ride"]["semi_active_gain"] = 1.0 - a_w["ride mode"] / a_w["soft/hard"]
        out["ride"]["soft_spring_gain"] = 1.0 - a_w["soft/hard"] / a_w["stiff/hard"]
    if "combined" in summary:
        both = {**candidates, "combined": summary["combined"]}
        ride_share, handling_share = _share(both, "combined", "a_w"), _share(both, "combined", "ltr_mean")
        out["combined"] = {"ride_share": ride_share, "handling_share": handling_share,
                           "holds": ride_share <= NEAR and handling_share <= NEAR}
        if None in (out["ride"]["holds"], out["handling"]["holds"]) or not math.isfinite(ride_share):
            out["combined"]["holds"] = None
        if {"ride mode", "stiff/hard"} <= set(summary):  # against the two settings it switches between
            out["combined"]["a_w_over_ride_mode"] = summary["combined"]["a_w"] / summary["ride mode"]["a_w"] - 1.0
            out["combined"]["ltr_over_stiff_hard"] = (summary["combined"]["ltr_mean"]
                                                      / summary["stiff/hard"]["ltr_mean"] - 1.0)
    return out


def summarise(results: list[CaseResult]) -> dict:
    """Per setting the ride and handling numbers over the grid, and the claims judged on them."""
    settings = list(dict.fromkeys(r.case["setting"] for r in results))
    summary = {s: _setting_summary(results, s) for s in settings}
    return {"settings": summary, "claims": claims(summary)}
