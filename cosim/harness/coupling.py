"""Couplings: how the master wires the strut FMU to what drives it, one class per set-up.

The master (:func:`cosim.harness.master.simulate`) writes the loop, the valve schedules, the
controller and the run information once; a coupling supplies the set-up behind four calls:

- :meth:`Coupling.initialise` at the start time, with the parameters routed to each FMU;
- :meth:`Coupling.exchange` at a communication point: one row of the recording array in memory,
  whose motion columns the master has filled; the coupling sets the FMUs' inputs from the row and
  writes their outputs into it (``x, v``, the strut outputs, the body's), by address, so no value
  becomes a Python object on the way (:mod:`cosim.fmu.ports`);
- :meth:`Coupling.advance` over a step (or the part of one up to a valve switch);
- :attr:`Coupling.columns`, the recorded columns of the row after ``time``, in order.

:class:`StrutAlone` is the strut driven by its extension (rig mode); :class:`StrutOnBody` is the
strut under a body FMU driven by the road (the seed's ``SprungMassRig``: SDOF mode);
:class:`StrutInQuarterCar` is the strut between body and wheel of the ``QuarterCar`` FMU
(quarter-car mode). A body model
with the same wiring names (``F_strut``, ``z_road``, ``v_road`` in; ``x``, ``v``, ``z_body``,
``v_body``, ``a_body`` out) is a new :data:`COUPLINGS` entry, not a new branch.

Exchange order (Gauss-Seidel, as ``cosim.fmu.hosting.run_sdof``): road into the body; the body's
``x``, ``v`` (states: no feedthrough) into the strut; the strut's ``F`` into the body; the body's
acceleration, which depends on that force, read last.
"""

from __future__ import annotations

import math
from pathlib import Path

from strut_fmi import registry
from strut_fmi.table import QUARTER_CAR_VARIABLES, RIG_VARIABLES, STRUT_VARIABLES

from cosim.fmu import pool as instance_pool
from cosim.fmu.hosting import FmuInstance, open_instance
from cosim.fmu.model_exchange import DEFAULT_RTOL, MeInstance, open_me_instance
from cosim.fmu.ports import CallSequence, Port, stepper
from cosim.harness.parameters import ParameterSet, route_parameters
from cosim.inputs.motion import Mode

# The strut's recorded signals, from the variable table: its Real outputs that vary in time
# (m_added is a constant of the valve state), and the valve positions after their delays.
STRUT_SIGNALS = tuple(v.name for v in STRUT_VARIABLES
                      if v.causality == "output" and v.type == "Real" and v.name != "m_added")
STRUT_STATES = tuple(v.name for v in STRUT_VARIABLES if v.causality == "output" and v.type == "Integer")
VALVES = tuple(v.name for v in STRUT_VARIABLES if v.causality == "input" and v.type == "Integer")
# The body's recorded signals (z_actuator, the lagged road, is an output of the rig but not recorded).
BODY_SIGNALS = tuple(v.name for v in RIG_VARIABLES
                     if v.causality == "output" and v.name not in ("x", "v", "z_actuator"))
QUARTER_CAR_SIGNALS = tuple(v.name for v in QUARTER_CAR_VARIABLES
                            if v.causality == "output" and v.name not in ("x", "v"))

INTERFACES = ("cs", "me")  # FMI 2.0 co-simulation, Model Exchange (the strut's; a body runs co-simulation)

# A strut force this far from the body's static force (relative) moves the body off x = 0.
EQUILIBRIUM_TOLERANCE = 0.005


class Coupling:
    """The strut FMU and whatever drives it; subclasses fill in the set-up."""

    mode: Mode
    roles: tuple[str, ...] = ("strut",)
    leading: tuple[str, ...] = ()  # recorded columns before x, v (after time)
    drives: tuple[str, str] = ("x", "v")  # the row's columns the motion fills: value and rate
    # The FMU (model identifier, strut_fmi/registry.py) of each role.
    models: dict[str, str] = {"strut": registry.STRUT.model_identifier, "rig": registry.RIG.model_identifier}

    def __init__(self, fmus: dict[str, Path], interface: str = "cs", rtol: float = DEFAULT_RTOL):
        """``interface``: the strut's, ``cs`` or ``me`` (Model Exchange, integrated by fmpy's CVode to
        ``rtol`` between communication points); a body FMU runs co-simulation either way."""
        if interface not in INTERFACES:
            raise ValueError(f"interface = {interface!r}: choose one of {', '.join(INTERFACES)}")
        self.paths = {role: Path(fmus[self.model_of(role)]) for role in self.roles}
        self.interface, self.rtol = interface, rtol
        self.instances: dict[str, FmuInstance] = {}
        self._pool: instance_pool.InstancePool | None = None

    @property
    def interfaces(self) -> dict[str, str]:
        """The FMI interface each role runs: the strut's as asked, a body's co-simulation."""
        return {role: self.interface if role == "strut" else "cs" for role in self.roles}

    @classmethod
    def model_of(cls, role: str) -> str:
        return cls.models[role]

    @property
    def columns(self) -> tuple[str, ...]:
        """Recorded columns after ``time`` and before the valve commands and states."""
        return (*self.leading, "x", "v", *STRUT_SIGNALS)

    def offset(self, column: str) -> int:
        """Byte offset of a column in a row of float64 ``time, *columns``."""
        return 8 * (1 + self.columns.index(column))

    @property
    def measured(self) -> frozenset[str]:
        """The signals a controller can see in this set-up (a subset of controllers.MEASURED)."""
        return frozenset({"x", "p1", "p2"})

    # -- life cycle ------------------------------------------------------------------------------
    def open(self) -> None:
        # In a process with an instance pool (a study's worker), borrow reset instances from it.
        self._pool = instance_pool.active()
        for role in self.roles:
            if self.interfaces[role] == "me":  # not pooled: a pool holds co-simulation instances
                self.instances[role] = open_me_instance(self.paths[role], role, hold=(("x", "v"),), rtol=self.rtol)
            elif self._pool is not None:
                self.instances[role] = self._pool.borrow(self.paths[role], role)
            else:
                self.instances[role] = open_instance(self.paths[role], role)  # FMI 2.0 or 3.0, as the file says

    def close(self) -> None:
        for instance in self.instances.values():
            if self._pool is not None and instance.interface == "cs":
                self._pool.give_back(instance)  # reset for the next run, or dropped if it will not
                continue
            try:
                instance.free()
            except Exception:  # noqa: BLE001 - a failed FMU may refuse to terminate; the results stand
                pass

    def __enter__(self):
        self.open()
        return self

    def __exit__(self, *exc):
        self.close()

    def route(self, parameters: dict | list[dict]) -> ParameterSet:
        """``--param`` values to the FMU that has each (``strut.NAME``/``rig.NAME`` to choose)."""
        return route_parameters(parameters, {role: self.instances[role] for role in self.roles})

    def _ports(self) -> None:
        strut = self.instances["strut"]
        self.strut_xv = Port(strut, ("x", "v"))
        self.strut_out = Port(strut, STRUT_SIGNALS)
        self.strut_states = Port(strut, STRUT_STATES, "Integer")
        self.strut_cmd = {name: Port(strut, (name,), "Integer") for name in VALVES}
        self.steppers = [instance.advance if isinstance(instance, MeInstance) else stepper(instance)
                         for instance in (self.instances[role] for role in self.roles)]

    def set_command(self, name: str, value: int) -> None:
        strut = self.instances["strut"]
        if isinstance(strut, MeInstance):  # a discrete input: changed in event mode
            strut.switch(self.strut_cmd[name], value)
        else:
            self.strut_cmd[name].set(value)

    def states_into(self, address: int) -> None:
        """The valve states (int32, spring then damper) into memory at ``address``."""
        self.strut_states.get_at(address)

    def advance(self, t: float, dt: float) -> None:
        for step in self.steppers:
            step(t, dt)

    def parameters_used(self) -> dict[str, dict]:
        """Every parameter value each FMU holds, read back after initialisation."""
        used = {}
        for role, instance in self.instances.items():
            used[role] = {name: bool(instance.get(name)) if instance.kinds[name] == "Boolean" else instance.get(name)
                          for name, var in instance.variables.items() if var.causality == "parameter"}
        return used

    def start_check(self, used: dict[str, dict]) -> tuple[dict, list[str]]:
        """Numbers worth recording about the start, and warnings about it (none by default)."""
        return {}, []

    def _sequence(self, calls: list[tuple[Port, str, int]]):
        """The exchange's calls as one :class:`~cosim.fmu.ports.CallSequence`. With the strut in
        Model Exchange, the first step of its jump event
        (:meth:`~cosim.fmu.model_exchange.MeInstance.settle`) comes between setting its ``x, v``
        and reading its outputs, the rest (the switches the jump made due) when the strut next
        advances: the row of a jump reads what a co-simulation strut gives there, the gas of
        accumulator 1 moved with the new ``x`` and the valves as they were."""
        strut = self.instances["strut"]
        if not isinstance(strut, MeInstance):
            return CallSequence(calls)
        cut = 1 + next(i for i, (port, direction, _) in enumerate(calls)
                       if port is self.strut_xv and direction == "set")
        before, after = CallSequence(calls[:cut]), CallSequence(calls[cut:])

        def exchange(row: int) -> None:
            before(row)
            strut.settle()
            after(row)
        return exchange

    # -- the set-up ------------------------------------------------------------------------------
    def initialise(self, t0: float, d0: float, rate0: float, parameters: ParameterSet) -> None:
        raise NotImplementedError

    def exchange(self, row: int) -> None:
        """One communication point, on the row of the recording array at address ``row`` (set in
        :meth:`initialise` to a :class:`~cosim.fmu.ports.CallSequence`)."""
        raise NotImplementedError


class StrutAlone(Coupling):
    """Rig mode: the strut driven by its extension, the motion being ``x`` itself."""

    mode = Mode.RIG

    def initialise(self, t0: float, d0: float, rate0: float, parameters: ParameterSet) -> None:
        self.instances["strut"].initialize(t0, x=d0, v=rate0, **parameters.strut)
        self._ports()
        self.exchange = self._sequence([(self.strut_xv, "set", self.offset("x")),
                                        (self.strut_out, "get", self.offset("F"))])


class StrutOnBody(Coupling):
    """SDOF mode: the strut under a body FMU on an actuator, the motion being the road ``z_road``."""

    mode = Mode.SDOF
    roles = ("strut", "rig")
    body_signals = BODY_SIGNALS
    leading = ("z_road", "v_road", *BODY_SIGNALS)
    drives = ("z_road", "v_road")
    mass_parameter = "m"  # the body FMU's sprung mass

    def strut_start(self, d0: float, rate0: float) -> tuple[float, float]:
        """The strut's x, v at the start: the body at rest at z = 0 over the actuator at d0."""
        return -d0, -rate0

    @property
    def measured(self) -> frozenset[str]:
        return frozenset({"a_body", "x", "p1", "p2"})

    def initialise(self, t0: float, d0: float, rate0: float, parameters: ParameterSet) -> None:
        x0, v0 = self.strut_start(d0, rate0)
        self.instances["strut"].initialize(t0, x=x0, v=v0, **parameters.strut)
        self.instances["rig"].initialize(t0, z_road=d0, v_road=rate0, **parameters.rig)
        self._ports()
        body = self.instances["rig"]
        self.road = Port(body, ("z_road", "v_road"))
        self.body_xv = Port(body, ("x", "v"))
        self.body_force = Port(body, ("F_strut",))
        self.body_out = Port(body, self.body_signals)
        self.body_accel = Port(body, ("a_body",))
        if STRUT_SIGNALS[0] != "F":  # the strut's F is read into the row and set on the body from there
            raise AssertionError("F must be the first strut signal")
        at_x, at_F = self.offset("x"), self.offset("F")
        self.exchange = self._sequence([
            (self.road, "set", self.offset("z_road")),       # road into the body
            (self.body_xv, "get", at_x),                     # its x, v (states: no feedthrough)
            (self.strut_xv, "set", at_x),                    # into the strut
            (self.strut_out, "get", at_F),                   # the strut's outputs, F first
            (self.body_force, "set", at_F),                  # F into the body
            (self.body_out, "get", self.offset(self.body_signals[0])),  # its motion, a_body from that F
        ])

    def start_check(self, used: dict[str, dict]) -> tuple[dict, list[str]]:
        """The static forces at the start, and a warning if the strut's charge does not carry the
        body: ``p_static A`` against the body's static force, measured by the body's acceleration
        under that force (``F_static`` follows ``m g`` unless set, so it is not read back as is)."""
        strut, body = used["strut"], used["rig"]
        A = math.pi / 4.0 * strut["d_piston"] ** 2
        F_charge = strut["p_static"] * A
        self.body_force.set(F_charge)
        a0 = self.body_accel.get()[0]
        m, g = body[self.mass_parameter], body["g"]
        F_static = F_charge - m * a0
        forces = {"strut_charge_N": F_charge, "rig_static_N": F_static}
        imbalance = F_charge - F_static
        if abs(imbalance) <= EQUILIBRIUM_TOLERANCE * abs(F_static):
            return forces, []
        stiff = strut["spring_cmd_start"] == 1
        volume = strut["V1_static"] + (0.0 if stiff else strut["V2_static"])
        # Gas stiffness n p A^2 / V: adiabatic at first (n = 1.4), isothermal once the gas has cooled.
        k_isothermal = strut["p_static"] * A * A / volume
        settled, first = imbalance / k_isothermal, imbalance / (1.4 * k_isothermal)  # + = extends
        direction = "sag" if settled < 0 else "rise"
        return forces, [
            f"the strut's static force p_static A = {F_charge:.6g} N is out of equilibrium with the rig's static "
            f"force {F_static:.6g} N ({imbalance:+.4g} N, {100 * imbalance / F_static:+.2g} %): the body will "
            f"{direction} from x = 0 by about {abs(first) * 1e3:.2g} mm at first and {abs(settled) * 1e3:.2g} mm "
            f"once the gas has cooled (linear estimate). To start in equilibrium set rig.F_static={F_charge:.6g} (the "
            f"load this charge carries), or strut.p_static={F_static / A:.6g} (the charge that carries the rig; "
            f"m = {m:g} kg, g = {g:g} m/s2)"]


class StrutInQuarterCar(StrutOnBody):
    """Quarter-car mode: the strut between the body and the wheel of the ``QuarterCar`` FMU, whose
    tyre the road ``z_road`` drives (role ``rig``, so ``--param rig.NAME`` reaches it)."""

    mode = Mode.QUARTER_CAR
    models = {"strut": registry.STRUT.model_identifier, "rig": registry.QUARTER_CAR.model_identifier}
    body_signals = QUARTER_CAR_SIGNALS
    leading = ("z_road", "v_road", *QUARTER_CAR_SIGNALS)
    mass_parameter = "m_body"

    def strut_start(self, d0: float, rate0: float) -> tuple[float, float]:
        """Body and wheel start at rest in their static equilibrium: x = 0 whatever the road."""
        return 0.0, 0.0


COUPLINGS: dict[Mode, type[Coupling]] = {Mode.RIG: StrutAlone, Mode.SDOF: StrutOnBody,
                                         Mode.QUARTER_CAR: StrutInQuarterCar}


def coupling_for(mode: Mode | str, fmus: dict[str, Path], interface: str = "cs",
                 rtol: float = DEFAULT_RTOL) -> Coupling:
    return COUPLINGS[Mode.parse(mode)](fmus, interface, rtol)
