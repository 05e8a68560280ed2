"""Build the FMUs into build/fmu/native/ and build/fmu/python/: the same as ``strut-cosim build``.

``python build_fmu.py [--out FOLDER] [--flavour native|python|both] [--platforms win64,darwin64]``
"""

import sys

from cosim.cli import main

if __name__ == "__main__":
    sys.exit(main(["build", *sys.argv[1:]]))
