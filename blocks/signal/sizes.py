"""The properties both tracing components share: ``vector_sizes`` (one whole size >= 1 per
input) and ``filename`` (not empty)."""
from __future__ import annotations

import math
from typing import Any

from deployer.core import Property


def _whole_sizes(comp: Any, value: Any) -> str | None:
    sizes = [float(v) for v in value]
    if not sizes:
        return "is empty: give one size per input, e.g. array(3.0, 3.0, 4.0)"
    if not all(math.isfinite(s) and s >= 1 and s.is_integer() for s in sizes):
        return f"must hold whole sizes of at least 1, got {sizes}"
    return None


def vector_sizes(default: list[float]) -> Property:
    """The declaration: structural (it makes the inputs at configure)."""
    return Property("array", default, "size of each input vector, one entry per input",
                    check=_whole_sizes, structural=True)


def trace_filename(default: str, doc: str) -> Property:
    """The file a tracing component writes: any path but the empty one."""
    return Property("string", default, doc, check=lambda comp, v: "is empty" if v == "" else None)
