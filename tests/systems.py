"""A system's ``.ssp`` written from the session's FMUs (``native_fmus``, ``native_fmi3_fmus``)
rather than from FMUs ``build --system`` compiles again: the same SSD and files, without a
build per fixture. ``build_system`` itself, the command's path, is tested in tests/fmu/test_ssp.py."""

from pathlib import Path

from cosim.fmu.ssp import ssp_path, system, write_ssp


def session_system(name: str, fmus: dict[str, Path], folder: Path, fmi: int = 2) -> Path:
    """The ``.ssp`` of system ``name`` with these FMUs (by model identifier), where ``build --system``
    would put it under ``folder``."""
    made = system(name)
    return write_ssp(made, {c.model: fmus[c.model] for c in made.components}, ssp_path(folder, made.name, fmi))
