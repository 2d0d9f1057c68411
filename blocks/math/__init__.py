"""The MATH family: gains, sums, matrices, comparisons, integration, limits, (de)multiplexing."""
from . import (addition, deadzone, demux, gain, integrator, matrix_transform, mux, saturation,
               smaller_larger)

__all__ = ["addition", "deadzone", "demux", "gain", "integrator", "matrix_transform", "mux",
           "saturation", "smaller_larger"]
