"""The FILTERS family: linear filters (Tustin, prewarped), polynomials, feedforward, controllers."""
from . import (controller, feed_forward, first_order_low_pass, lead_lag, pid, polynomials,
               second_order_low_passes, skewed_notch, weak_integrators)

__all__ = ["controller", "feed_forward", "first_order_low_pass", "lead_lag", "pid",
           "polynomials", "second_order_low_passes", "skewed_notch", "weak_integrators"]
