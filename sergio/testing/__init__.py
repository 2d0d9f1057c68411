"""SERGIO's scenario mode: deploy the robot's scripts on the simulated bus, feed inputs and
faults on schedule, get the signals and what the I/O boards did as numpy arrays
(``sergio.testing.scenario``), judge fault runs (``sergio.testing.campaign``), and draw
hostile inputs with hypothesis (``sergio.testing.strategies``, needs the ``test`` extra).
For testing one component of your own, see ``deployer.testing``."""
from .scenario import BusTrace, FaultSpec, Recording, Scenario, Trip, first_true, ticks

__all__ = ["BusTrace", "FaultSpec", "Recording", "Scenario", "Trip", "first_true", "ticks"]
