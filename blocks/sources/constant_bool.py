"""SOURCES::ConstantBool: a constant boolean."""
from __future__ import annotations

from deployer.core import Output, Property, TaskContext, component


@component("SOURCES::ConstantBool")
class ConstantBool(TaskContext):
    """Write the boolean ``value`` every period."""

    value = Property("bool", False, "the constant")

    out = Output("bool", doc="value")

    def update_hook(self) -> None:
        self.out.write(bool(self.value))
