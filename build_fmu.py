"""Build the HydroPneumaticStrut and SprungMassRig FMUs into build/fmu/ (see cosim/fmu/build.py).

Same as ``strut-cosim build``:
``python build_fmu.py [--out FOLDER] [--flavour native|python|both] [--platforms win64,darwin64]``.
"""

import sys

from cosim.fmu.build import main

if __name__ == "__main__":
    sys.exit(main())
