"""FMU SprungMassRig: the seed's single-degree-of-freedom rig (a 3186 kg sprung mass on the
strut, over an actuator) as an FMI 2.0 co-simulation slave.

Wiring: SprungMassRig.x -> HydroPneumaticStrut.x, .v -> .v, HydroPneumaticStrut.F ->
SprungMassRig.F_strut. The embedded packages are imported under private names (see
``strut_fmi/private_import.py``).
"""

import ctypes
import runpy
from pathlib import Path

from pythonfmu.default_experiment import DefaultExperiment

# pythonfmu 0.7 runs this script again at every instantiation and then releases a reference to
# the module's namespace that it never took (findClass decrefs the borrowed PyModule_GetDict).
# Unbalanced, that frees the namespace and the next instantiation fails. So each run gives it that
# reference: a bare incref that nobody owns. (Keeping it in a container, as 0.1 did, left the count
# one short per run; releasing the container at interpreter exit then freed the namespace while in
# use: the rare "corrupted double-linked list" abort at exit.)
ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))

if "_fmi" not in globals():  # the first run only: later runs reuse the module's packages
    _resources = Path(__file__).resolve().parent
    _import_private = runpy.run_path(str(_resources / "strut_fmi" / "private_import.py"))["import_private"]
    _fmi = _import_private(("strut_physics", "strut_fmi"), _resources, "SprungMassRig")["strut_fmi"]
    # pythonfmu's loader looks for the literal base name "Fmi2Slave": this is pythonfmu's
    # Fmi2Slave with the table-driven values, modes, state and errors both FMUs share.
    Fmi2Slave = _fmi.runtime.TableDrivenSlave


class SprungMassRig(Fmi2Slave):
    """Inputs F_strut, z_road, v_road; outputs z_body, v_body, a_body, x, v."""

    description = "Single-degree-of-freedom rig of Giliomee (2005): sprung mass over an actuator"
    author = "hydropneumatic-strut-fmu developers"
    license = "MIT"
    version = _fmi.physics_version()
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=2.0, step_size=1e-3)
    variables = _fmi.table.RIG_VARIABLES
    adapter = _fmi.rig_adapter.RigAdapter
