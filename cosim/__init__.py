"""Co-simulation harness of the hydro-pneumatic strut.

Until the FMUs exist (issue 3) it holds the command line and a preview demo that runs the
physics library directly; the fmpy-based harness (issue 4) will take its place.
"""
