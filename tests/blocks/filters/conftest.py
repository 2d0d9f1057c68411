"""Put this directory on sys.path for ``filters_support`` (tests/ itself: tests/conftest.py)."""
import sys
from pathlib import Path

if str(Path(__file__).parent) not in sys.path:
    sys.path.append(str(Path(__file__).parent))
