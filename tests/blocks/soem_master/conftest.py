"""Make the simulated-bus test kit (tests/blocks/sim/simbus_testkit.py) importable here."""
import sys
from pathlib import Path

_SIM_TESTS = str(Path(__file__).resolve().parents[1] / "sim")
if _SIM_TESTS not in sys.path:
    sys.path.insert(0, _SIM_TESTS)
