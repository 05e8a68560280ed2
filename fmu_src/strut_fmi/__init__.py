"""FMI plumbing for the strut physics: the registry of FMUs (:mod:`.registry`), their variable
tables (:mod:`.table`), the table-driven pythonfmu slave base (:mod:`.runtime`), the adapters of
the physics, and the slave scripts (``slaves/``).

This package adapts :mod:`strut_physics` to FMI 2.0 co-simulation; the physics never imports
it. The build (:mod:`cosim.fmu.build`) embeds both packages in each FMU.

Importing the package, its registry or its tables imports no pythonfmu: only :mod:`.runtime`
and the adapters need it. Inside an FMU the loader (``private_import.py``) imports every module
of the package under a private name, so nothing here has to.
"""
