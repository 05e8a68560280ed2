"""Co-simulation harness of the hydro-pneumatic strut FMUs, on fmpy.

``master`` steps the FMUs (``simulate``), ``traces`` reads and writes trace files, ``controllers``
holds the valve control laws, ``signals`` and ``protocols`` the seed's inputs, ``metrics`` and
``plots`` the evaluation, ``runner`` and ``cli`` the command line. See docs/harness.md.
"""

from importlib import metadata as _metadata

try:
    __version__ = _metadata.version("hydropneumatic-strut-fmu")
except _metadata.PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "unknown"
