"""Finding deployment scripts: a path, or a script an installed package ships.

A package announces its scripts through the entry-point group ``deployer.scripts``
(``sergio = "sergio"`` in its pyproject.toml), and its scripts are then known by the
package's name: ``sergio/base.ops`` works from any folder once the package is installed,
as it does in a checkout, where the path itself exists.
"""
from __future__ import annotations

import importlib.util
from importlib.metadata import entry_points
from pathlib import Path

from .core.errors import DeployerError, suggest

#: Entry-point group of the packages that ship scripts.
GROUP = "deployer.scripts"
#: What counts as a script when listing.
SUFFIXES = (".ops", ".osd", ".cpf")


def script_packages() -> dict[str, Path]:
    """Announced package name -> its folder."""
    out: dict[str, Path] = {}
    for ep in entry_points(group=GROUP):
        folder = _package_folder(ep.value)
        if folder is not None:
            out[ep.name] = folder
    return out


def _package_folder(module: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(next(iter(spec.submodule_search_locations)))


def installed_scripts() -> list[str]:
    """Every script of every announced package, as ``package/relative/path.ops``."""
    names = []
    for pkg, folder in script_packages().items():
        for p in sorted(folder.rglob("*")):
            if p.suffix in SUFFIXES and p.is_file() and "__pycache__" not in p.parts:
                names.append(f"{pkg}/{p.relative_to(folder).as_posix()}")
    return names


def resolve_script(name: str | Path) -> Path:
    """The file a script name stands for: the path if it exists, else the installed
    package's script of that name; a clear error with suggestions otherwise."""
    path = Path(name)
    if path.is_file():
        return path
    if path.exists():
        raise DeployerError(f"{name}: not a file")
    parts = path.as_posix().split("/", 1)
    if len(parts) == 2 and not path.is_absolute():
        folder = script_packages().get(parts[0]) or _package_folder(parts[0])
        if folder is not None and (folder / parts[1]).is_file():
            return folder / parts[1]
    known = installed_scripts()
    hint = suggest(str(name), known) or (" (installed scripts: deployer --list-scripts)" if known else "")
    raise DeployerError(f"{name}: no such script{hint}")


__all__ = ["resolve_script", "installed_scripts", "script_packages"]
