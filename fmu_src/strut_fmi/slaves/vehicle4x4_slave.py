"""FMU Vehicle4x4: a four-corner vehicle for ride and handling on four struts, as an FMI 2.0
co-simulation slave (the seed's abstract: the strut model "can be incorporated into a full 3D
vehicle model in order to predict the ride and handling of a vehicle fitted with such a system").

Wiring per corner c (fl, fr, rl, rr): Vehicle4x4.x_c -> HydroPneumaticStrut.x, .v_c -> .v,
HydroPneumaticStrut.F -> Vehicle4x4.F_strut_c. The embedded packages are imported under private
names (``strut_fmi/private_import.py``).
"""

import runpy
from pathlib import Path

# pythonfmu runs this script again at each instantiation, in the namespace of the first run, whose
# __file__ may be gone by then (another copy of the FMU, since freed): load the bootstrap once.
if "_bootstrap" not in globals():
    _resources = Path(__file__).resolve().parent
    _bootstrap = runpy.run_path(str(_resources / "strut_fmi" / "private_import.py"))["bootstrap"]
_fmi = _bootstrap(globals(), "Vehicle4x4", _resources)
# pythonfmu's loader looks for the literal base name "Fmi2Slave": this is pythonfmu's Fmi2Slave
# with the table-driven values, modes, state and errors the FMUs share.
Fmi2Slave = _fmi.runtime.TableDrivenSlave


class Vehicle4x4(Fmi2Slave):
    """Inputs F_strut_c, z_road_c, v_road_c, steer; outputs x_c, v_c, a_body_c, a_seat, z_cg, phi, theta,
    the body rates, a_y, F_tyre_c and ltr."""

    spec = _fmi.registry.VEHICLE  # its description, version, experiment, variables
    adapter = _fmi.vehicle_adapter.VehicleAdapter
