"""Put tests/ on sys.path so ``from harness import Harness`` works from this directory.

The test directories ``tests/deployer/`` and ``tests/blocks/`` have no ``__init__``: with
tests/ on sys.path and the repository root not (plain ``pytest`` rather than ``python -m
pytest``, with the editable install's finder), they would shadow the real packages as
namespace packages. Import the real ones first, with tests/ off the path.
"""
import sys
from pathlib import Path

_TESTS = Path(__file__).resolve().parents[2]
_on_path = [p for p in sys.path if p and Path(p).resolve() == _TESTS]
for _p in _on_path:
    sys.path.remove(_p)
import blocks  # noqa: E402,F401
import deployer.core  # noqa: E402,F401

sys.path.insert(0, str(_TESTS))
