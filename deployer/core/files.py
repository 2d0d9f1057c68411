"""Where a component writes a file: the path its script names, or the working folder."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .component import TaskContext


def output_path(comp: TaskContext, filename: str | Path) -> Path:
    """The path at which ``comp`` writes the file ``filename``.

    A robot's scripts name files in the robot's own folders (``/home/amigo/ros/data/...``).
    When the folder of ``filename`` does not exist, the file goes to the working folder
    under its own base name, ``Path.cwd() / basename``, and ``comp`` says so (a warning
    naming the requested path and the one used, once until the next configure): nothing
    the component records is lost. The missing folder is not created, so running a
    robot's script elsewhere does not scatter ``/home/...`` folders over the machine. A
    path whose folder exists, relative or absolute, is returned unchanged.
    """
    path = Path(filename)
    folder = path.parent
    if folder.is_dir():
        return path
    fallback = Path.cwd() / path.name
    why = "is not a folder" if folder.exists() else "does not exist"
    comp.report_once(f"output_path:{path}",
                     f"folder {folder} of {filename} {why}: writing {fallback} instead",
                     logging.WARNING, until="configure")
    return fallback


__all__ = ["output_path"]
