"""Build the HydroPneumaticStrut and SprungMassRig FMUs into build/fmu/.

The FMU wrappers arrive with issue 3 ("The two FMUs"); until then this script builds nothing
and says so, with a non-zero exit code, instead of pretending.
"""

import sys


def main() -> int:
    print("build_fmu.py: the FMU wrappers are not written yet (issue 3). The strut physics is in "
          "fmu_src/strut_physics and runs today: try `strut-cosim demo`.", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
