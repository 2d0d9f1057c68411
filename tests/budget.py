"""How many examples each hypothesis property draws: the number written in the test,
scaled by the active profile, so that one switch turns every property into a soak test.

    HYPOTHESIS_PROFILE=ci        the written numbers, derandomised (CI sets CI=true)
    HYPOTHESIS_PROFILE=explore   the written numbers, new examples each run (the default locally)
    HYPOTHESIS_PROFILE=thorough  ten times the written numbers
    HYPOTHESIS_SCALE=125         any factor (wins over the profile's); at least 1 example

``max_examples`` in a test is always ``examples(N)``, never a bare number: a bare number
would pin the property and the profile would change nothing.
"""
from __future__ import annotations

import os

#: Profile name -> the factor its properties' written numbers are multiplied by.
SCALES = {"ci": 1.0, "explore": 1.0, "thorough": 10.0}


def scale() -> float:
    """The factor of this run."""
    explicit = os.environ.get("HYPOTHESIS_SCALE")
    if explicit:
        return max(float(explicit), 0.0)
    return SCALES.get(os.environ.get("HYPOTHESIS_PROFILE", ""), 1.0)


def examples(n: int) -> int:
    """``n`` examples, scaled (at least 1)."""
    return max(1, round(n * scale()))
