"""A user's own component module, imported by scripts with ``import("user_components")``."""
import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component, operation
from deployer.core.msgs import Twist


@component("USER::Ramp")
class Ramp(TaskContext):
    """Writes slope * t; asks to finish at ``stop_at`` (if > 0)."""
    slope = Property("array", [1.0], "slope per element", unit="1/s")
    stop_at = Property("double", 0.0, "finish time (0: never)", unit="s")
    out = Output("doubles")

    def update_hook(self) -> None:
        self.out.write(self.slope * self.time())
        if 0 < self.stop_at <= self.time():
            self.engine.request_finish(self.name, "ramp done")

    @operation
    def scale(self, factor: float) -> bool:
        """Multiply the slope."""
        self.slope = self.slope * factor
        return True


@component("USER::Sink")
class Sink(TaskContext):
    """Keeps what it receives; refuses to start unconnected."""
    inp = Input("doubles", name="in", event=True)
    twist = Input("geometry_msgs/Twist")

    def configure_hook(self) -> bool:
        self.got: list = []
        return True

    def start_hook(self) -> bool:
        self.require(self.inp.connected(), f"{self.name}: input 'in' is not connected")
        return True

    def update_hook(self) -> None:
        status, v = self.inp.read()
        if status == NewData:
            self.got.append(v)


@component("USER::TwistSource")
class TwistSource(TaskContext):
    """Publishes a constant twist."""
    vx = Property("double", 0.5, "forward speed", unit="m/s")
    out = Output("geometry_msgs/Twist")

    def update_hook(self) -> None:
        t = Twist()
        t.linear.x = self.vx
        self.out.write(t)


@component("USER::Broken")
class Broken(TaskContext):
    """Raises in update after ``after`` updates."""
    after = Property("int", 2, "updates before failing")
    out = Output("doubles")

    def configure_hook(self) -> bool:
        self.n = 0
        return True

    def update_hook(self) -> None:
        self.n += 1
        self.out.write(np.array([float(self.n)]))
        if self.n > self.after:
            raise RuntimeError("sensor unplugged")
