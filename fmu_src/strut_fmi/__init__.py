"""FMI plumbing for the strut physics: the variable tables, the table-driven pythonfmu slave
base and the slave scripts (:mod:`strut_fmi.slaves`).

This package adapts :mod:`strut_physics` to FMI 2.0 co-simulation; the physics never imports
it. The build (:mod:`cosim.fmu.build`) embeds both packages in each FMU.
"""

import strut_physics

# Every module is imported here, once: the FMU imports this package under a private name, and
# a lazy import later would find the host's copy instead (see private_import.py).
from . import (controller_adapter, quarter_car_adapter, registry, rig_adapter, runtime, strut_adapter,  # noqa: F401
               table, units, vehicle_adapter)


def physics_version() -> str:
    return strut_physics.__version__
