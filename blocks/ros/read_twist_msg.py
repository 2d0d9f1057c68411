"""ROS::ReadTwistMsg: the base's velocity reference from ROS cmd_vel messages."""
from __future__ import annotations

import logging
import math

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.types import all_finite


log = logging.getLogger("deployer")

#: Reads per update at most, so a flooded BUFFER connection cannot stall the tick.
MAX_READS = 1000


@component("ROS::ReadTwistMsg")
class ReadTwistMsg(TaskContext):
    """Turn ROS velocity commands into a smooth, bounded base velocity reference.

    Every period: take the newest valid command as target, clamped to ``max_vel``;
    ramp the output towards it with at most ``max_acc``; set the target to zero when no
    command came for ``max_interval`` (engine clock). After start and after such a
    timeout the first command it follows must have every component at most
    ``max_start_vel``: a stale or runaway high-level command does not start the base.
    NaN/inf commands are ignored. Needs a periodic activity.
    """

    max_start_vel = Property("double", 0.0, "largest |vx|, |vy|, |wz| of the first command followed "
                             "after start or after a timeout", unit="m/s (rad/s for wz)")
    max_vel = Property("array", [], "velocity limits (vx, vy, wz)", unit="m/s, m/s, rad/s")
    max_acc = Property("array", [], "acceleration limits (vx, vy, wz)", unit="m/s^2, m/s^2, rad/s^2")
    max_interval = Property("double", 0.0, "time without a command after which the target is zero",
                            unit="s")

    cmd_vel = Input("geometry_msgs/Twist", event=True, doc="velocity command (linear.x, linear.y, angular.z)")
    out = Output("doubles", size=3, doc="reference [vx, vy, wz] (m/s, m/s, rad/s)")
    out_acc = Output("doubles", size=3, doc="reference acceleration (m/s^2, m/s^2, rad/s^2)")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._reset_state()

    def _reset_state(self) -> None:
        self.velocity = np.zeros(3)
        self.target = np.zeros(3)
        self.following = False  # a command was accepted since start or the last timeout
        self._last_t: float | None = None
        self._last_cmd_t = -math.inf
        self._refusing = False

    # -- lifecycle -----------------------------------------------------------------------
    def start_hook(self) -> bool:
        n = self.name
        for prop in ("max_vel", "max_acc"):
            v = getattr(self, prop)
            self.require(len(v) == 3, f"{n}: property {prop} needs 3 entries (vx, vy, wz), got {len(v)}: "
                         f"{v.tolist()}")
            self.require(bool(np.all(np.isfinite(v)) and np.all(v > 0)),
                         f"{n}: property {prop} must be finite and > 0, got {v.tolist()}")
        self.require(math.isfinite(self.max_start_vel) and self.max_start_vel > 0,
                     f"{n}: property max_start_vel must be > 0, got {self.max_start_vel}")
        self.require(math.isfinite(self.max_interval) and self.max_interval > 0,
                     f"{n}: property max_interval must be > 0 s, got {self.max_interval}")
        self.require(self.cmd_vel.connected(), f"{n}: input port 'cmd_vel' is not connected")
        self.require(self.period() > 0,
                     f"{n}: needs a periodic activity (got period {self.period()} s): it ramps the "
                     "reference and times out every period, with or without new commands")
        self._reset_state()
        # a command that arrived while stopped is stale: only commands sent from now count
        self.cmd_vel.clear()
        return True

    def stop_hook(self) -> None:
        # Whoever stops the reference stops the base: a held velocity would drive on.
        self.velocity = np.zeros(3)
        self.out.write(np.zeros(3))
        self.out_acc.write(np.zeros(3))

    # -- commands ------------------------------------------------------------------------
    def _command(self, msg: object) -> list[float] | np.ndarray | None:
        """[vx, vy, wz] of a Twist: a list of floats when its fields are floats (numpy
        costs a microsecond a call on 3 entries), else converted by numpy as ever."""
        try:
            v = [msg.linear.x, msg.linear.y, msg.angular.z]  # type: ignore[attr-defined]
            if not (type(v[0]) is float and type(v[1]) is float and type(v[2]) is float):
                v = np.array(v, dtype=float)
                if v.shape == (3,):
                    v = v.tolist()
        except (AttributeError, TypeError, ValueError):
            self.report_once("type", f"cmd_vel sample {msg!r} is not a Twist; ignored")
            return None
        if not (all(map(math.isfinite, v)) if type(v) is list else all_finite(v)):
            self.report_once("nan", f"cmd_vel command {v if type(v) is list else v.tolist()} is not "
                             "finite; ignored")
            return None
        return v

    def _accept(self, v: list[float] | np.ndarray, now: float) -> None:
        fast = type(v) is list  # else an array of another shape (fields that were sequences)
        if not self.following and ((max(abs(v[0]), abs(v[1]), abs(v[2])) if fast else np.abs(v).max())
                                   > self.max_start_vel):
            if not self._refusing:
                log.warning("%s: refusing to start at cmd_vel %s: above max_start_vel %g; waiting for a "
                            "smaller command", self.name, v if fast else v.tolist(), self.max_start_vel)
                self._refusing = True
            return
        self._refusing = False
        self.following = True
        self._last_cmd_t = now
        m = self.max_vel
        if fast and type(m) is np.ndarray and m.dtype == np.float64 and m.shape == (3,):
            # v.clip(-m, m) on floats, as numpy's clip does it: max(v, lo) then min(., hi),
            # each keeping the bound on a tie and a NaN operand (the same bits, signed
            # zeros included)
            target = []
            for x, hi in zip(v, m.tolist()):
                lo = -hi
                x = x if (x != x or x > lo) else lo
                target.append(x if (x != x or x < hi) else hi)
            self.target = np.array(target)
        else:
            self.target = np.asarray(v).clip(-m, m)

    def update_hook(self) -> None:
        now = self.time()
        dt = self.period() if self._last_t is None else now - self._last_t
        self._last_t = now
        for _ in range(MAX_READS):
            status, msg = self.cmd_vel.read()
            if status != NewData:
                break
            v = self._command(msg)
            if v is not None:
                self._accept(v, now)
        if self.following and now - self._last_cmd_t > self.max_interval + 1e-9:
            log.info("%s: no cmd_vel for %g s: reference to zero", self.name, self.max_interval)
            self.following = False
            self.target = np.zeros(3)
        if dt > 0 and self.max_acc.shape == self.max_vel.shape == self.target.shape == self.velocity.shape == (3,):
            # the branch below on floats (numpy costs microseconds a call on 3 entries);
            # both limits are positive (configure checks), so clipping has no ties at zero
            new_l, acc_l = [], []
            for t, v, a, m in zip(self.target.tolist(), self.velocity.tolist(),
                                  self.max_acc.tolist(), self.max_vel.tolist()):
                step = a * dt
                d = t - v
                w = t if abs(d) <= step else v + (-step if d < -step else step if d > step else d)
                w = -m if w < -m else m if w > m else w
                new_l.append(w)
                acc_l.append((w - v) / dt)
            new, acc = np.array(new_l), np.array(acc_l)
        elif dt > 0:
            step = self.max_acc * dt
            diff = self.target - self.velocity
            # land exactly on the target (zero above all) once it is within one step
            new = np.where(np.abs(diff) <= step, self.target, self.velocity + diff.clip(-step, step))
            new = new.clip(-self.max_vel, self.max_vel)
            acc = (new - self.velocity) / dt
        else:  # a second update within the same instant: nothing to integrate
            new, acc = self.velocity.copy(), np.zeros(3)
        self.velocity = new
        self.out.write(new.copy())
        self.out_acc.write(acc)
