"""Supervisory components: the Safety that enables the hardware, the SafetyInterlock that
adds checks to a configured Safety, and the Supervisor that switches the control loop's
components on and off per body part."""
from . import safety, safety_interlock, supervisor

__all__ = ["safety", "safety_interlock", "supervisor"]
