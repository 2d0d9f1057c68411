"""Testing tools for users' deployments: hypothesis strategies (``blocks.testing.strategies``,
needs the ``test`` extra) and scenarios that deploy a script, feed it inputs and return
the recorded signals as numpy arrays (``blocks.testing.scenario``)."""
from .scenario import BusTrace, FaultSpec, Recording, Scenario, Trip, first_true, ticks

__all__ = ["BusTrace", "FaultSpec", "Recording", "Scenario", "Trip", "first_true", "ticks"]
