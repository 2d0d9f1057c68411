"""Make ``from harness import Harness`` work: put tests/ on sys.path.

The project root goes in front of it: with only tests/ on the path, plain ``pytest``
(unlike ``python -m pytest``, which adds the working directory) would import the
directories tests/blocks and tests/sergio as namespace packages instead of the real
``blocks`` and ``sergio``.
"""
import sys
from pathlib import Path

_TESTS = Path(__file__).resolve().parents[2]
for _p in (str(_TESTS), str(_TESTS.parent)):
    if _p not in sys.path:
        sys.path.insert(0, _p)
