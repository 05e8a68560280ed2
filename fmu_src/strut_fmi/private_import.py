"""Start-up of the slave scripts, and importing the packages embedded in an FMU under private names.

pythonfmu runs an FMU's Python code in the host's interpreter, so a plain ``import
strut_physics`` inside the FMU would return whatever copy the host imported first (an installed
version of this project, say) instead of the copy embedded in the FMU. This loader imports the
FMU's own copies from its resources folder, then files them under private names and puts back
whatever the host had: the FMU always runs the code it was built with, and the host is left as
it was.

The loader imports every module of ``strut_fmi`` while its folder is on the path, so the
package's ``__init__`` need not import them (and the registry and tables import without
pythonfmu); ``strut_physics``' ``__init__`` imports its modules itself. The packages must not
import their own modules lazily (inside functions): such an import would resolve to the host's
copy. This file itself is loaded by path, so it needs no package.
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib
import pkgutil
import sys
from pathlib import Path

PACKAGES = ("strut_physics", "strut_fmi")
# Packages whose every module the loader imports: strut_fmi's __init__ imports none of them (so
# that its registry and tables import without pythonfmu). strut_physics' __init__ imports what
# the FMU runs (not sdof, which needs numpy).
IMPORT_ALL_MODULES = ("strut_fmi",)


def bootstrap(namespace: dict, model_identifier: str, resources: Path):
    """What each slave script does when pythonfmu runs it: returns the FMU's private ``strut_fmi``.

    pythonfmu 0.7 runs the script again at every instantiation and then releases a reference to
    the script's namespace that it never took (findClass decrefs the borrowed PyModule_GetDict).
    Unbalanced, that frees the namespace and the next instantiation fails, so each run gives it
    that reference: a bare incref that nobody owns. (Holding it in a container instead leaves the
    count one short per run; releasing the container at interpreter exit then frees the namespace
    while it is in use.) The packages are imported on the first run only; later runs reuse them.
    """
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(namespace))
    if "_fmi" not in namespace:
        namespace["_fmi"] = import_private(PACKAGES, resources, model_identifier)["strut_fmi"]
    return namespace["_fmi"]


def _owned(name: str, packages: tuple[str, ...]) -> bool:
    return name.split(".")[0] in packages


def import_private(packages: tuple[str, ...], root: Path, tag: str) -> dict[str, object]:
    """Import ``packages`` (and all their modules) from ``root``; return them by name."""
    root = Path(root).resolve()
    prefix = f"_{tag}_{hashlib.sha1(str(root).encode()).hexdigest()[:12]}"
    already = {pkg: sys.modules.get(f"{prefix}.{pkg}") for pkg in packages}
    if all(already.values()):
        return already
    host = {name: sys.modules.pop(name) for name in list(sys.modules) if _owned(name, packages)}
    sys.path.insert(0, str(root))
    try:
        loaded = {pkg: importlib.import_module(pkg) for pkg in packages}
        for pkg in (name for name in packages if name in IMPORT_ALL_MODULES):
            for info in pkgutil.walk_packages(loaded[pkg].__path__, f"{pkg}."):
                importlib.import_module(info.name)
    finally:
        sys.path.remove(str(root))
        ours = {name: sys.modules.pop(name) for name in list(sys.modules) if _owned(name, packages)}
        sys.modules.update(host)
    for name, module in ours.items():
        sys.modules[f"{prefix}.{name}"] = module
    return loaded
