"""FMU StrutController: the semi-active control unit of a vehicle on four struts, as an FMI 2.0
co-simulation slave (switching laws per corner; the seed's combined ride/handling strategy).

Wiring: Vehicle4x4.a_body_c, x_c, v_c, steer, a_y -> StrutController; StrutController.spring_cmd_c,
damper_cmd_c -> the strut at corner c. The embedded packages are imported under private names
(``strut_fmi/private_import.py``).
"""

import runpy
from pathlib import Path

# pythonfmu runs this script again at each instantiation, in the namespace of the first run, whose
# __file__ may be gone by then (another copy of the FMU, since freed): load the bootstrap once.
if "_bootstrap" not in globals():
    _resources = Path(__file__).resolve().parent
    _bootstrap = runpy.run_path(str(_resources / "strut_fmi" / "private_import.py"))["bootstrap"]
_fmi = _bootstrap(globals(), "StrutController", _resources)
# pythonfmu's loader looks for the literal base name "Fmi2Slave": this is pythonfmu's Fmi2Slave
# with the table-driven values, modes, state and errors the FMUs share.
Fmi2Slave = _fmi.runtime.TableDrivenSlave


class StrutController(Fmi2Slave):
    """Inputs a_body_c, x_c, v_c (c = fl, fr, rl, rr), steer, a_y; outputs spring_cmd_c, damper_cmd_c, mode."""

    spec = _fmi.registry.CONTROLLER  # its description, version, experiment, variables
    adapter = _fmi.controller_adapter.ControllerAdapter
