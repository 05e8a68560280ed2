"""FMU HydroPneumaticStrut: the seed's four-state switchable strut (springs, flow, damper,
valves, friction, end stops) as an FMI 2.0 co-simulation slave.

The physics is :mod:`strut_physics`; the FMI plumbing is :mod:`strut_fmi`. Both are embedded
in the FMU's resources and imported under private names (see ``strut_fmi/private_import.py``).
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
    _fmi = _import_private(("strut_physics", "strut_fmi"), _resources, "HydroPneumaticStrut")["strut_fmi"]
    # pythonfmu's loader looks for the literal base name "Fmi2Slave": this is pythonfmu's
    # Fmi2Slave with the table-driven values, modes, state and errors both FMUs share.
    Fmi2Slave = _fmi.runtime.TableDrivenSlave


class HydroPneumaticStrut(Fmi2Slave):
    """Inputs x, v, spring_cmd, damper_cmd; outputs F and its parts, pressures, temperatures,
    volumes, flows and valve states; parameters as in docs/parameters.md."""

    description = "Semi-active hydro-pneumatic strut (Giliomee 2005): BWR gas springs, pipe flow, damper, valves"
    author = "hydropneumatic-strut-fmu developers"
    license = "MIT"
    version = _fmi.physics_version()
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=2.0, step_size=1e-3)
    variables = _fmi.table.STRUT_VARIABLES
    adapter = _fmi.strut_adapter.StrutAdapter
