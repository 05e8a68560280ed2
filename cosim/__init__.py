"""Co-simulation harness of the hydro-pneumatic strut FMUs, on fmpy, in layers (docs/architecture.md):

- ``cosim.common``: helpers every layer may use;
- ``cosim.inputs``: the seed's signals and protocols;
- ``cosim.fmu``: building the FMUs, hosting one by variable names, the bare reference loops;
- ``cosim.analysis``: metrics and plots;
- ``cosim.harness``: the master (``simulate``), trace files, controllers, the runner (``run_case``);
- ``cosim.validation``: tolerances, checks and the seed's programme as reference cases;
- ``cosim.seed``: the seed's reported results, the findings that reproduce them, the report;
- ``cosim.cli``: the ``strut-cosim`` command line.
"""

import importlib

from strut_physics import __version__  # noqa: F401 - the project's one version (pyproject.toml reads it too)

_LAZY = {"simulate": "cosim.harness.master", "run_case": "cosim.harness.runner"}


def __getattr__(name: str):
    # cosim.simulate and cosim.run_case, without importing pandas and fmpy for `import cosim`.
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'cosim' has no attribute {name!r}")
