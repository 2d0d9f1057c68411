"""Make tests/ (the shared harness) and this directory (filters_support) importable."""
import sys
from pathlib import Path

for _p in (Path(__file__).parents[2], Path(__file__).parent):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))
