"""FMU QuarterCar: a body on the strut and a wheel on a tyre over the road, as an FMI 2.0
co-simulation slave (the seed recommends adding the tyre and the unsprung mass, section 6.3).

Wiring: QuarterCar.x -> HydroPneumaticStrut.x, .v -> .v, HydroPneumaticStrut.F ->
QuarterCar.F_strut. The embedded packages are imported under private names
(``strut_fmi/private_import.py``).
"""

import runpy
from pathlib import Path

# pythonfmu runs this script again at each instantiation, in the namespace of the first run, whose
# __file__ may be gone by then (another copy of the FMU, since freed): load the bootstrap once.
if "_bootstrap" not in globals():
    _resources = Path(__file__).resolve().parent
    _bootstrap = runpy.run_path(str(_resources / "strut_fmi" / "private_import.py"))["bootstrap"]
_fmi = _bootstrap(globals(), "QuarterCar", _resources)
# pythonfmu's loader looks for the literal base name "Fmi2Slave": this is pythonfmu's Fmi2Slave
# with the table-driven values, modes, state and errors the FMUs share.
Fmi2Slave = _fmi.runtime.TableDrivenSlave


class QuarterCar(Fmi2Slave):
    """Inputs F_strut, z_road, v_road; outputs z_body, v_body, a_body, z_wheel, v_wheel, x, v, F_tyre."""

    spec = _fmi.registry.QUARTER_CAR  # its description, version, experiment, variables
    adapter = _fmi.quarter_car_adapter.QuarterCarAdapter
