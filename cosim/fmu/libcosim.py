"""The strut and rig FMUs coupled in a second FMI master: libcosim (libcosimpy, times in ns).

libcosim owns the connections (rig x, v -> strut x, v; strut F -> rig F_strut) and its own
fixed-step algorithm. The road is not an FMU here, so it enters through libcosim's override
manipulator before each step. This is an independent check of the FMUs, not the harness's
master: it shows the FMUs behave the same in a master that is not fmpy.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosim.fmu.hosting import RIG, STRUT
from cosim.inputs.signals import Signal

NS_PER_S = 1_000_000_000


class LibcosimError(RuntimeError):
    pass


def _variable_references(execution, slave: int) -> dict[str, int]:
    return {v.name.decode(): v.reference for v in execution.slave_variables(slave)}


def run_sdof_libcosim(paths: dict[str, Path], road: Signal,
                      t_end: float, h: float = 1e-3, spring_cmd: int = 0, damper_cmd: int = 0,
                      record: tuple[str, ...] = ("F",)) -> dict[str, np.ndarray]:
    """The 30 mm step and friends in libcosim: returns time, z_road, z_body, x and ``record``.

    Samples are taken at the communication points t_k = k h, as in :func:`cosim.fmu.hosting.run_sdof`.
    libcosim initialises the slaves in its first step, so at t = 0 the body is at its start
    (rest at static equilibrium) and the recorded strut outputs are NaN.
    """
    step_ns = int(round(h * NS_PER_S))
    if abs(step_ns - h * NS_PER_S) > 1e-6 * NS_PER_S * h:
        raise ValueError(f"communication step h = {h!r} s is not a whole number of nanoseconds")
    execution, strut, rig, svr, rvr = _sdof_execution(paths, step_ns, spring_cmd, damper_cmd)
    manipulator, observer = _manipulator_and_observer(execution)
    n = int(round(t_end / h))
    out = {name: np.empty(n + 1) for name in ("z_road", "z_body", "x", *record)}
    out["time"] = h * np.arange(n + 1)
    road_vrs, body_vrs = [rvr["z_road"], rvr["v_road"]], [rvr["z_body"], rvr["x"]]
    record_vrs = [svr[name] for name in record]
    for k in range(n + 1):
        t = k * h
        z_road, v_road, _ = road(t)
        manipulator.slave_real_values(rig, road_vrs, [z_road, v_road])
        if k > 0:
            z_body, x = observer.last_real_values(rig, body_vrs)
            recorded = observer.last_real_values(strut, record_vrs)
        else:
            z_body, x, recorded = 0.0, -z_road, [np.nan] * len(record)
        out["z_road"][k], out["z_body"][k], out["x"][k] = z_road, z_body, x
        for name, value in zip(record, recorded):
            out[name][k] = value
        if k == n:
            break
        if not execution.step():
            raise LibcosimError(f"libcosim step from t = {t:.6g} s failed")
    return out


def _sdof_execution(paths: dict[str, Path], step_ns: int, spring_cmd: int, damper_cmd: int):
    """A libcosim execution with the strut and the rig loaded and wired (rig x, v -> strut; F -> rig)."""
    # libcosimpy is optional (the test extra): imported only when a libcosim run is asked for.
    from libcosimpy.CosimExecution import CosimExecution  # noqa: PLC0415
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: PLC0415
    from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: PLC0415

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(step_ns)
    strut = execution.add_local_slave(CosimLocalSlave(fmu_path=str(Path(paths[STRUT]).resolve()),
                                                      instance_name="strut"))
    rig = execution.add_local_slave(CosimLocalSlave(fmu_path=str(Path(paths[RIG]).resolve()), instance_name="rig"))
    if strut < 0 or rig < 0:
        raise LibcosimError("libcosim could not load the FMUs")
    svr, rvr = _variable_references(execution, strut), _variable_references(execution, rig)
    for out_name, in_name in (("x", "x"), ("v", "v")):
        if execution.connect_real_variables(rig, rvr[out_name], strut, svr[in_name]) != 0:
            raise LibcosimError(f"cannot connect rig.{out_name} -> strut.{in_name}")
    if execution.connect_real_variables(strut, svr["F"], rig, rvr["F_strut"]) != 0:
        raise LibcosimError("cannot connect strut.F -> rig.F_strut")
    execution.integer_initial_value(strut, svr["spring_cmd"], spring_cmd)
    execution.integer_initial_value(strut, svr["damper_cmd"], damper_cmd)
    return execution, strut, rig, svr, rvr


def _manipulator_and_observer(execution):
    """An override manipulator (the road goes in through it) and a last-value observer."""
    from libcosimpy.CosimManipulator import CosimManipulator  # noqa: PLC0415 - optional libcosimpy
    from libcosimpy.CosimObserver import CosimObserver  # noqa: PLC0415 - optional libcosimpy

    manipulator, observer = CosimManipulator.create_override(), CosimObserver.create_last_value()
    execution.add_manipulator(manipulator)
    execution.add_observer(observer)
    return manipulator, observer
