"""Log each distinct run-time problem once: the ROS family's helper, shared (one copy)."""
from blocks.ros._once import OnceLog

__all__ = ["OnceLog"]
