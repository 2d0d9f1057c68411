"""Make the test helpers of ``tests/`` importable (``runtime_parts``, ``user_components``);
the component harness itself is ``deployer.testing``.

The project root goes first and ``tests/`` last: with ``tests/`` in front, plain
``pytest`` would import ``tests/blocks`` as a namespace package instead of ``blocks``.
"""
import sys
from pathlib import Path

_TESTS = Path(__file__).parent
sys.path.insert(0, str(_TESTS.parent))
if str(_TESTS) not in sys.path:
    sys.path.append(str(_TESTS))

import os  # noqa: E402

from hypothesis import settings  # noqa: E402

# CI runs the same examples every time (a red CI then means a change broke something,
# not that a new example was drawn); locally hypothesis explores.
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("explore")
# ten times each property's examples (tests/budget.py scales max_examples by the profile)
settings.register_profile("thorough", print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "explore"))
