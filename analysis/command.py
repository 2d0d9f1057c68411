"""What the ``analyze`` and ``diagnose`` commands share: how a run ends and how reports are
written.

Bad input (InputError) ends with one line on stderr and exit status 2, an interrupt
with 130, a bug with one line naming it and status 1 (its traceback when asked for),
so that scripts calling the tools can tell the three apart.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any, Callable

from .errors import InputError


def run_guarded(run: Callable[[], int], prefix: str, debug: bool = False,
                how_to_debug: str = "run with --debug for the traceback", bad_input: str = "") -> int:
    """Call ``run``; turn InputError into status 2 and a bug into status 1, each with one
    line ``PREFIX: ...`` on stderr (``prefix`` e.g. ``analyze frf`` or ``diagnose``; bad
    input's line reads ``PREFIX: BAD_INPUT<message>``)."""
    try:
        return run()
    except InputError as exc:
        if debug:
            raise
        print(f"{prefix}: {bad_input}{exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug, not bad input: still no traceback unless asked
        if debug:
            raise
        print(f"{prefix}: internal error: {type(exc).__name__}: {exc} ({how_to_debug})",
              file=sys.stderr)
        return 1


def json_ready(value: Any) -> Any:
    """``value`` with numpy scalars as Python numbers and inf/nan as None (JSON has neither,
    and a report must stay readable by the tools that read it)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if hasattr(value, "item") and hasattr(value, "dtype"):      # a numpy scalar
        return json_ready(value.item())
    return value


def write_json(path: str | Path, data: Any, indent: int | None = None) -> None:
    """Write ``data`` as JSON (see json_ready); an unwritable path is an InputError."""
    try:
        Path(path).write_text(json.dumps(json_ready(data), indent=indent) + "\n", encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
