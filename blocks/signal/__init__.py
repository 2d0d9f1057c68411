"""Signal recording components."""
from . import tracing  # noqa: F401
