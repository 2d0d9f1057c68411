"""Frequency-domain analysis of measured loops (thesis 2.3-2.4), generic over any traces.

* ``frf``: the three-point FRF (S, PS, P = -PS S^-1, coherence) from CSV traces;
* ``rga``: RGA and RGA number, transformations between spaces (wheel -> robot);
* ``loops``: margins per direction (python-control) and the decentralised MIMO criterion;
* ``mu``: bounds of the structured singular value for a diagonal structure;
* ``script``: a deployment script's controller and matrices, without running it;
* ``identify``: a two-mass drive-train fit (where the compliance is);
* ``lti``: sampled responses of linear models (to compare with measurements);
* ``plots`` (matplotlib, optional) and ``report`` (text tables); ``cli``: ``analyze``.

Shared with ``diagnose`` (validate/): ``traces`` (the one CSV reader), ``errors`` (the one
bad-input error), ``command`` (exit status and JSON output of both commands) and
``plots.pyplot``/``plots.save``. The names below are imported when first used, so that
those shared modules do not pull in the FRF machinery (python-control).
"""
from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {"AnalysisError": "errors", "InputError": "errors", "FRF": "frf", "Spectral": "frf",
            "three_point": "frf", "Margins": "loops", "MimoCheck": "loops", "mimo_check": "loops",
            "siso_margins": "loops", "rga": "rga", "rga_number": "rga", "transform": "rga"}

__all__ = list(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
