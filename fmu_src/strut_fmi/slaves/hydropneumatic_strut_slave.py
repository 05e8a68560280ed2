"""FMU HydroPneumaticStrut: the seed's four-state switchable strut (springs, flow, damper,
valves, friction, end stops) as an FMI 2.0 co-simulation slave.

The physics is :mod:`strut_physics`; the FMI plumbing is :mod:`strut_fmi`. Both are embedded
in the FMU's resources and imported under private names (``strut_fmi/private_import.py``).
"""

import runpy
from pathlib import Path

# pythonfmu runs this script again at each instantiation, in the namespace of the first run, whose
# __file__ may be gone by then (another copy of the FMU, since freed): load the bootstrap once.
if "_bootstrap" not in globals():
    _resources = Path(__file__).resolve().parent
    _bootstrap = runpy.run_path(str(_resources / "strut_fmi" / "private_import.py"))["bootstrap"]
_fmi = _bootstrap(globals(), "HydroPneumaticStrut", _resources)
# pythonfmu's loader looks for the literal base name "Fmi2Slave": this is pythonfmu's Fmi2Slave
# with the table-driven values, modes, state and errors the FMUs share.
Fmi2Slave = _fmi.runtime.TableDrivenSlave


class HydroPneumaticStrut(Fmi2Slave):
    """Inputs x, v, spring_cmd, damper_cmd; outputs F and its parts, pressures, temperatures,
    volumes, flows and valve states; parameters as in docs/parameters.md."""

    spec = _fmi.registry.STRUT  # its description, version, experiment, variables
    adapter = _fmi.strut_adapter.StrutAdapter
