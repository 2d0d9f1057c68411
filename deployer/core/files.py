"""Where a component writes a file: the path its script names, or the working folder."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING, Any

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
    if not folder.is_dir():
        fallback = Path.cwd() / path.name
        why = "is not a folder" if folder.exists() else "does not exist"
        comp.report_once(f"output_path:{path}",
                         f"folder {folder} of {filename} {why}: writing {fallback} instead",
                         logging.WARNING, until="configure")
        path = fallback
    if comp.engine is not None:
        note_written(comp.engine, path)
    return path


def note_written(engine: Any, path: str | Path) -> None:
    """Tell the engine that the deployment writes ``path`` (the run's summary lists it,
    and says whether it replaced a file that was there before)."""
    key = str(Path(path).resolve())
    if key not in engine.files:
        engine.files[key] = Path(path).exists()


def describe_written(engine: Any) -> list[str]:
    """One line per file the deployment wrote: its path, size, and whether it replaced one."""
    lines = []
    cwd = Path.cwd()
    for key, existed in engine.files.items():
        p = Path(key)
        if not p.is_file():          # never written (a failed write), or not a file
            continue
        try:
            shown = p.relative_to(cwd)
        except ValueError:
            shown = p
        size = p.stat().st_size
        text = f"{shown} ({_size(size)}" + (", replaced the file that was there)" if existed else ")")
        lines.append(text)
    return lines


def _size(n: int) -> str:
    value = float(n)
    for unit in ("bytes", "kB", "MB"):
        if value < 1000:
            return f"{value:.0f} {unit}" if unit == "bytes" else f"{value:.1f} {unit}"
        value /= 1000
    return f"{value:.1f} GB"


__all__ = ["output_path", "note_written", "describe_written"]
