"""An FMU hosted through FMI 3.0 co-simulation, behind the calls the master makes on an FMI 2.0
instance (:class:`~cosim.fmu.hosting.FmuInstance`): set, get, initialize, do_step, the FMU state.

The native FMUs declare the tables' variables as ``Float64``, ``Int32``, ``Boolean`` and ``String``
at the value references of FMI 2.0 (docs/interface.md, "FMI 3.0"); the instance speaks of them in
the harness's kinds (``Real``, ``Integer``, ...) and calls the FMI 3.0 function of each type.
It is instantiated without event mode and without early return, so ``fmi3DoStep``'s out-arguments
must come back false: an FMU that asks for event handling, returns early or asks to terminate
ends the run with an :class:`~cosim.fmu.hosting.FmuError` that says which, at the step's time.
"""

from __future__ import annotations

from fmpy.fmi3 import FMU3Slave

from cosim.fmu.hosting import FmuError, FmuInstance, check_version

# The FMI 3.0 type of each of the harness's kinds, as the function names spell it.
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}


def step_flags(instance: FmuInstance, t: float, event: bool, terminate: bool, early: bool, last: float) -> None:
    """fmi3DoStep's out-arguments checked: any of them true is an error that names it."""
    said = []
    if event:
        said.append("eventHandlingNeeded is true, but the harness instantiates it without event mode")
    if early:
        said.append(f"earlyReturn is true (lastSuccessfulTime = {last:.9g} s), but the harness allows no early "
                    f"return")
    if terminate:
        said.append("terminateSimulation is true: the FMU asks to end the simulation")
    if said:
        instance.t = t
        raise FmuError(instance.name, "doStep", t, [*instance.messages, "fmi3DoStep: " + "; ".join(said)], fmi=3)


class Fmi3Instance(FmuInstance):
    """One instance of an FMI 3.0 co-simulation FMU, addressed by variable name."""

    fmi = 3
    # fmi3InstantiateCoSimulation's choices (Model Exchange, cosim.fmu.model_exchange.Fmi3MeInstance: none).
    instantiate_options = {"eventModeUsed": False, "earlyReturnAllowed": False}

    def _slave(self):
        check_version(self.path, self.md.fmiVersion, self.fmi)
        return FMU3Slave(guid=self.md.guid, unzipDirectory=str(self.unzip_dir),
                         modelIdentifier=self._model_identifier(), instanceName=self.name)

    def _instantiate(self) -> None:
        def log(_env, status, _category, message):
            # An FMI 3.0 log message is the text itself, not a format.
            self.messages.append(message.decode("utf-8", "replace"))

        # fmpy keeps the callback on the slave for the instance's life.
        self.fmu.instantiate(loggingOn=True, logMessage=log, **self.instantiate_options)

    def _accessors(self) -> tuple[dict, dict]:
        fmu = self.fmu
        return ({"Real": fmu.setFloat64, "Integer": fmu.setInt32, "Boolean": fmu.setBoolean, "String": fmu.setString},
                {"Real": fmu.getFloat64, "Integer": fmu.getInt32, "Boolean": fmu.getBoolean, "String": fmu.getString})

    def type_name(self, kind: str) -> str:
        return FMI3_TYPES.get(kind, kind)

    def initialize(self, start_time: float = 0.0, **values) -> None:
        self._call("enterInitializationMode", self.fmu.enterInitializationMode, None, start_time)
        self.set(**values)
        self._call("exitInitializationMode", self.fmu.exitInitializationMode)
        self.t = start_time

    def do_step(self, t: float, h: float) -> None:
        self.t = t
        event, terminate, early, last = self._call("doStep", self.fmu.doStep, t, h)
        step_flags(self, t, event, terminate, early, last)

    # -- FMU state (canGetAndSetFMUState, canSerializeFMUState) ------------------------------------
    def get_state(self):
        return self._call("getFMUState", self.fmu.getFMUState)

    def set_state(self, state) -> None:
        self._call("setFMUState", self.fmu.setFMUState, state)

    def free_state(self, state) -> None:
        self._call("freeFMUState", self.fmu.freeFMUState, state)

    def serialize_state(self, state) -> bytes:
        return bytes(self._call("serializeFMUState", self.fmu.serializeFMUState, state))

    def deserialize_state(self, data: bytes):
        return self._call("deserializeFMUState", self.fmu.deserializeFMUState, data)

    def reset(self) -> None:
        """fmi3Reset: back to the state after instantiation."""
        self._call("reset", self.fmu.reset)
        self.t = None
