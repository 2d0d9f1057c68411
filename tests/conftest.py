"""Make the shared harness importable as ``from harness import Harness``.

The project root goes first and ``tests/`` last: with ``tests/`` in front, plain
``pytest`` would import ``tests/blocks`` as a namespace package instead of ``blocks``.
"""
import sys
from pathlib import Path

_TESTS = Path(__file__).parent
sys.path.insert(0, str(_TESTS.parent))
if str(_TESTS) not in sys.path:
    sys.path.append(str(_TESTS))
