"""The native (C99) twin of :mod:`strut_physics` and :mod:`strut_fmi`: C sources only.

``physics/`` mirrors ``strut_physics`` file for file; ``fmi/`` holds the generic FMI 2.0 layer and
one binding per FMU. Nothing here is imported at run time: this package exists so that an
installed copy of the project carries the sources that ``cosim.fmu.native_build`` compiles.
"""

from pathlib import Path

SOURCE_DIR = Path(__file__).resolve().parent
