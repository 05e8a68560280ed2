"""FMU SprungMassRig: the seed's single-degree-of-freedom rig (a 3186 kg sprung mass on the
strut, over an actuator) as an FMI 2.0 co-simulation slave.

Wiring: SprungMassRig.x -> HydroPneumaticStrut.x, .v -> .v, HydroPneumaticStrut.F ->
SprungMassRig.F_strut. The embedded packages are imported under private names
(``strut_fmi/private_import.py``).
"""

import runpy
from pathlib import Path

# pythonfmu runs this script again at each instantiation, in the namespace of the first run, whose
# __file__ may be gone by then (another copy of the FMU, since freed): load the bootstrap once.
if "_bootstrap" not in globals():
    _resources = Path(__file__).resolve().parent
    _bootstrap = runpy.run_path(str(_resources / "strut_fmi" / "private_import.py"))["bootstrap"]
_fmi = _bootstrap(globals(), "SprungMassRig", _resources)
# pythonfmu's loader looks for the literal base name "Fmi2Slave": this is pythonfmu's Fmi2Slave
# with the table-driven values, modes, state and errors the FMUs share.
Fmi2Slave = _fmi.runtime.TableDrivenSlave


class SprungMassRig(Fmi2Slave):
    """Inputs F_strut, z_road, v_road; outputs z_body, v_body, a_body, x, v."""

    spec = _fmi.registry.RIG  # its description, version, experiment, variables
    adapter = _fmi.rig_adapter.RigAdapter
