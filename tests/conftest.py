"""Make the shared harness importable as ``from harness import Harness``."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
