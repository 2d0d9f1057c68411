"""SOURCES::ReferenceGenerator: trapezoidal position profiles towards goal positions."""
from __future__ import annotations

import logging
import math

import numpy as np

from deployer.core import Input, NewData, NoData, Output, Property, TaskContext, component, operation
from deployer.core.samples import conform, invalid

from blocks.math._support import ordered
from deployer.core.types import shown

log = logging.getLogger("deployer")


def clamp_goals(goal: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Clamp each goal to ``[lower, upper]``; a joint with both bounds 0 is unbounded."""
    if not (type(goal) is type(lower) is type(upper) is np.ndarray and goal.ndim == 1
            and goal.shape == lower.shape == upper.shape
            and goal.dtype == lower.dtype == upper.dtype == np.float64):
        bounded = (lower != 0) | (upper != 0)
        return np.where(bounded, np.clip(goal, lower, upper), goal)
    # the same per joint on floats (numpy costs a microsecond a call on a few joints):
    # np.clip is max(g, lo) then min(., hi), each keeping the bound on a tie and a NaN
    # operand, which gives the same bits, signed zeros included
    out = []
    for g, lo, hi in zip(goal.tolist(), lower.tolist(), upper.tolist()):
        if lo != 0 or hi != 0:
            g = g if (g != g or g > lo) else lo
            g = g if (g != g or g < hi) else hi
        out.append(g)
    return np.array(out)


def _cruise_speed(distance: float, amax: float, dt: float) -> float:
    """The largest speed for the coming step from which braking by ``amax*dt`` per step
    still stops exactly on a goal ``distance`` ahead (0 for distance 0).

    Moving at ``s`` and then ``s-h, s-2h, ...`` (``h = amax*dt``) until the last positive
    remainder covers ``T(s) = dt * sum_{j>=0} max(s - j h, 0)``; T is piecewise linear and
    increasing, ``T(n h) = dt h n(n+1)/2``, so ``T(s) = distance`` has a closed-form root.
    """
    h = amax * dt
    unit = dt * h
    n = math.floor((math.sqrt(1.0 + 8.0 * distance / unit) - 1.0) / 2.0)
    # guard the floor against rounding: T(n h) <= distance < T((n+1) h)
    if n > 0 and unit * n * (n + 1) / 2 > distance:
        n -= 1
    elif unit * (n + 1) * (n + 2) / 2 <= distance:
        n += 1
    return (distance / dt + h * n * (n + 1) / 2) / (n + 1)


def profile_step(x: np.ndarray, v: np.ndarray, goal: np.ndarray, vmax: np.ndarray,
                 amax: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One step of the per-joint trapezoidal (accelerate, coast, decelerate) profile.

    Returns the new position, velocity and the acceleration used (``|a| <= amax``,
    ``|v| <= vmax``, ``x_new = x + v_new dt``). The velocity aims at the goal, limited by
    ``vmax`` and by the speed from which it can still brake onto the goal: so it
    decelerates when the remaining distance is at most the braking distance, or the goal
    lies behind the motion (the aimed velocity then has the other sign), and lands on the
    goal exactly. Within ``0.5 amax dt^2`` of the goal at a speed it can shed in one step
    it snaps onto the goal at rest (this absorbs rounding).
    """
    n = len(x)
    x_new, v_new, acc = np.empty(n), np.empty(n), np.empty(n)
    # plain floats: for the handful of joints of a robot this is ~20x faster than numpy
    for i, (xi, vi, gi, vm, am) in enumerate(zip(x.tolist(), v.tolist(), goal.tolist(),
                                                 vmax.tolist(), amax.tolist())):
        e = gi - xi
        h = am * dt
        if abs(e) <= 0.5 * h * dt and abs(vi) <= h:
            x_new[i], v_new[i], acc[i] = gi, 0.0, -vi / dt
            continue
        # min(c, vm) and min(max(r, -am), am) as the builtins do them (a later argument
        # wins only when strictly smaller/larger), without their call overhead
        c = _cruise_speed(abs(e), am, dt)
        speed = vm if vm < c else c
        aim = speed if e > 0 else -speed
        r = (aim - vi) / dt
        r = -am if -am > r else r
        a = am if am < r else r
        vn = vi + a * dt
        x_new[i], v_new[i], acc[i] = xi + vn * dt, vn, a
    return x_new, v_new, acc


def _sums_to_vector_size(comp: TaskContext, sizes: list[int]) -> str | None:
    total = sum(sizes)
    return None if total == comp.vector_size else f"sums to {total} ({shown(sizes)}), vector_size is {comp.vector_size}"


_MIN_RULE, _MAX_RULE = ordered("minPosition", "maxPosition")


@component("SOURCES::ReferenceGenerator")
class ReferenceGenerator(TaskContext):
    """Per joint a trapezoidal position profile from where it is to the latest goal, never
    faster than ``maxVelocity`` nor accelerating harder than ``maxAcceleration``.

    Goals arrive on ``posin1`` .. ``posinN`` (sizes ``inport_sizes``, made at configure) and
    are clamped to ``[minPosition, maxPosition]`` (both 0 for a joint: unbounded). Start and
    ``resetReference()`` put the profile at rest on ``initial_pos`` and make that the goal
    until a new one arrives; while ``initial_pos`` is connected but has delivered nothing,
    the generator waits and writes nothing (rather than driving the joints to zero).

    The limits are checked at start and on every write while running (a bad write is
    refused and the profile goes on with the old limits). Bad data: sizes follow the
    library's rule (missing elements read as 0, extra ones are ignored, reported once:
    deployer/core/samples.py). A goal is a command: a NaN or infinite goal element is
    ignored, that joint keeps its last valid goal (reported once), and the outputs are
    written every period as ever. ``initial_pos`` is where the joints are: a seed with a
    NaN or infinite element cannot be used, so until a valid one arrives the three outputs
    are NaN every period (reported once), which trips the safeties downstream.
    """

    vector_size = Property("int", 1, "number of joints", min=1, structural=True)
    number_of_inports = Property("int", 1, "number of goal input ports posin1..", min=1, structural=True)
    inport_sizes = Property("ints", [], "size of each posin port (sum = vector_size)",
                            size="number_of_inports", min=1, check=_sums_to_vector_size, structural=True)
    InterpolatorDt = Property("double", 0.001, "time step of the profile, > 0", unit="s", positive=True)
    InterpolatorEps = Property("double", 1.0, "accepted for script compatibility; the profile "
                               "lands on the goal exactly, so no tolerance is needed", unit="unit of pos")
    minPosition = Property("array", [], "lower goal bound per joint (both bounds 0: unbounded)",
                           unit="unit of pos", size="vector_size", check=_MIN_RULE)
    maxPosition = Property("array", [], "upper goal bound per joint (both bounds 0: unbounded)",
                           unit="unit of pos", size="vector_size", check=_MAX_RULE)
    maxVelocity = Property("array", [], "velocity limit per joint, > 0", unit="unit of pos/s",
                           size="vector_size", positive=True)
    maxAcceleration = Property("array", [], "acceleration limit per joint, > 0", unit="unit of pos/s^2",
                               size="vector_size", positive=True)

    initial_pos = Input("doubles", size="vector_size", doc="where start and resetReference() put the profile")
    posout = Output("doubles", size="vector_size", doc="reference position")
    velout = Output("doubles", size="vector_size", doc="reference velocity")
    accout = Output("doubles", size="vector_size", doc="reference acceleration")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.goal_ports: list = []
        self.x = self.v = self.goal = np.zeros(0)
        self.seeded = False
        self.seed_invalid = False  # the last initial_pos sample had a NaN or inf

    def configure_hook(self) -> bool:
        sizes = list(self.inport_sizes)
        self.bounds = np.concatenate([[0], np.cumsum(sizes)]).astype(int).tolist()
        self.goal_ports = [self.add_input(f"posin{i}", "doubles", size=s, doc=f"goal positions, part {i}")
                           for i, s in enumerate(sizes, start=1)]
        return True

    def start_hook(self) -> bool:
        period = self.period()
        if period > 0 and abs(period - self.InterpolatorDt) > 1e-9 * period:
            log.warning("%s: property InterpolatorDt %g s differs from the activity period %g s: the "
                        "profile runs %g times %s than its limits say", self.name, self.InterpolatorDt,
                        period, max(period, self.InterpolatorDt) / min(period, self.InterpolatorDt),
                        "faster" if self.InterpolatorDt > period else "slower")
        self.x = self.v = self.goal = np.zeros(self.vector_size)
        self.seeded = False
        self._seed()
        return True

    def _seed(self) -> None:
        """Put the profile at rest on initial_pos (zeros when that is not connected)."""
        n = self.vector_size
        self.seed_invalid = False
        if not self.initial_pos.connected():
            pos = np.zeros(n)
        else:
            status, sample = self.initial_pos.read()
            if status == NoData:
                self.seeded = False
                return
            pos = conform(self, "initial_pos", sample, n)
            if not all(map(math.isfinite, pos.tolist())):
                self.report_once("seed:nan", f"input initial_pos received {pos.tolist()}, not a "
                                 "position to start from: the outputs read NaN until a valid one "
                                 "arrives", logging.ERROR)
                self.seeded, self.seed_invalid = False, True
                return
        # a seed outside the bounds is where the joint is: hold it there, do not jump
        self.x, self.v, self.goal = pos.copy(), np.zeros(n), pos.copy()
        self.seeded = True

    @operation(name="resetReference")
    def reset_reference(self) -> None:
        """Restart the profile at rest on initial_pos, which becomes the goal."""
        self._seed()

    def _read_goals(self) -> None:
        goal = None
        for i, port in enumerate(self.goal_ports):
            status, sample = port.read()
            if status != NewData:
                continue
            lo, hi = self.bounds[i], self.bounds[i + 1]
            part = conform(self, port.name, sample, hi - lo)
            if goal is None:
                goal = self.goal.copy()
            if not all(map(math.isfinite, part.tolist())):
                self.report_once(f"{port.name}:nan", f"input {port.name} received the goal "
                                 f"{part.tolist()}: its NaN or infinite elements are ignored, "
                                 "those joints keep their last valid goal", logging.ERROR)
                part = np.where(np.isfinite(part), part, goal[lo:hi])
            # only what arrived is clamped: the seed goal of the other joints (where they
            # are, possibly outside the bounds) stays
            goal[lo:hi] = clamp_goals(part, self.minPosition[lo:hi], self.maxPosition[lo:hi])
        if goal is not None:
            self.goal = goal

    def update_hook(self) -> None:
        if not self.seeded:
            self._seed()
            if self.seed_invalid:
                n = self.vector_size
                self.posout.write(invalid(n))
                self.velout.write(invalid(n))
                self.accout.write(invalid(n))
                return
            if not self.seeded:
                self.report_once("seed", "initial_pos is connected but has no sample yet: "
                                 "waiting for it before writing references", logging.ERROR)
                return
        self._read_goals()
        self.x, self.v, a = profile_step(self.x, self.v, self.goal, self.maxVelocity,
                                         self.maxAcceleration, self.InterpolatorDt)
        self.posout.write(self.x)
        self.velout.write(self.v)
        self.accout.write(a)

    def cleanup_hook(self) -> None:
        self.goal_ports = []
