"""Supervisory components: the Safety that enables the hardware and the Supervisor that
switches the control loop's components on and off per body part."""
from . import safety, supervisor

__all__ = ["safety", "supervisor"]
