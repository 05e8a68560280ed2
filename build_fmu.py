"""Build the FMUs into build/fmu/native/ (FMI 2.0), build/fmu/native-fmi3/ (FMI 3.0) and
build/fmu/python/ (FMI 2.0 co-simulation only): the same as ``strut-cosim build``.

``python build_fmu.py [--out FOLDER] [--flavour native|python|both] [--fmi 2|3|both] [--platforms win64,darwin64]``
"""

import sys

from cosim.cli import main

if __name__ == "__main__":
    sys.exit(main(["build", *sys.argv[1:]]))
