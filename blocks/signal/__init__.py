"""Signal recording components."""
from . import statistics, tracing  # noqa: F401
