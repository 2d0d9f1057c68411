"""ROS::ReadTwistMsg: the base's velocity reference from ROS cmd_vel messages."""
from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component


log = logging.getLogger("deployer")

#: Reads per update at most, so a flooded BUFFER connection cannot stall the tick.
MAX_READS = 1000


def _three_axes(comp: Any, v: np.ndarray) -> str | None:
    """Rule of max_vel and max_acc: one limit per axis (vx, vy, wz)."""
    if len(v) == 3:
        return None
    return f"needs 3 entries (vx, vy, wz), got {len(v)}: {v.tolist()}"


@component("ROS::ReadTwistMsg")
class ReadTwistMsg(TaskContext):
    """Turn ROS velocity commands into a smooth, bounded base velocity reference.

    Every period: take the newest valid command as target, clamped to ``max_vel``;
    ramp the output towards it with at most ``max_acc``; set the target to zero when no
    command came for ``max_interval`` (engine clock). After start and after such a
    timeout the first command it follows must have every component at most
    ``max_start_vel``: a stale or runaway high-level command does not start the base.
    Needs a periodic activity.

    Every limit must be finite and > 0 (max_vel and max_acc with 3 entries): start
    refuses otherwise, and so does a write while running, which keeps the old limit.
    Valid writes while running take effect at the next period.

    Bad data: a command with a NaN or inf component, or a sample that is not a Twist, is
    a command, not a measurement: it is ignored (reported once) and the last valid
    command stays the target. The output is still written every period, and an ignored
    command does not keep the stream alive: without a valid one for ``max_interval`` the
    target goes to zero.
    """

    max_start_vel = Property("double", 0.0, "largest |vx|, |vy|, |wz| of the first command followed "
                             "after start or after a timeout", unit="m/s (rad/s for wz)", positive=True)
    max_vel = Property("array", [], "velocity limits (vx, vy, wz)", unit="m/s, m/s, rad/s",
                       positive=True, check=_three_axes)
    max_acc = Property("array", [], "acceleration limits (vx, vy, wz)", unit="m/s^2, m/s^2, rad/s^2",
                       positive=True, check=_three_axes)
    max_interval = Property("double", 0.0, "time without a command after which the target is zero",
                            unit="s", positive=True)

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
        # the core has checked the limits' rules
        n = self.name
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
    def _command(self, msg: object) -> list[float] | None:
        """[vx, vy, wz] of a Twist as floats, or None (reported once) when it is no valid
        command."""
        try:
            lin, ang = msg.linear, msg.angular  # type: ignore[attr-defined]
            v = [lin.x, lin.y, ang.z]
            if not (type(v[0]) is float and type(v[1]) is float and type(v[2]) is float):
                v = [float(x) for x in v]  # other number types give their float values
        except (AttributeError, TypeError, ValueError):
            self.report_once("type", f"cmd_vel sample {msg!r} is not a Twist; ignored, the last valid "
                             "command stays the target", logging.ERROR)
            return None
        if not all(map(math.isfinite, v)):
            self.report_once("nan", f"cmd_vel command {v} is not finite; ignored, the last valid "
                             "command stays the target")
            return None
        return v

    def _accept(self, v: list[float], now: float) -> None:
        if not self.following and max(abs(v[0]), abs(v[1]), abs(v[2])) > self.max_start_vel:
            if not self._refusing:
                log.warning("%s: refusing to start at cmd_vel %s: above max_start_vel %g; waiting for a "
                            "smaller command", self.name, v, self.max_start_vel)
                self._refusing = True
            return
        self._refusing = False
        self.following = True
        self._last_cmd_t = now
        # v.clip(-m, m) on floats, as numpy's clip does it: max(v, lo) then min(., hi),
        # each keeping the bound on a tie (the same bits, signed zeros included)
        target = []
        for x, hi in zip(v, self.max_vel.tolist()):
            lo = -hi
            x = x if x > lo else lo
            target.append(x if x < hi else hi)
        self.target = np.array(target)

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
        if dt > 0:
            # on floats (numpy costs microseconds a call on 3 entries); both limits are
            # positive (their rules), so clipping has no ties at zero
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
        else:  # a second update within the same instant: nothing to integrate
            new, acc = self.velocity.copy(), np.zeros(3)
        self.velocity = new
        self.out.write(new.copy())
        self.out_acc.write(acc)
