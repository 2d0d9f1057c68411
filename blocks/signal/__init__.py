"""Signal recording components."""
from . import statistics, trace_crash, tracing  # noqa: F401
