"""SERGIOCUSTOM::TorsoFeedForward: gravity and friction feedforward of the trunk lead screw."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, NewData, NoData, Output, Property, TaskContext, component
from deployer.core.samples import conform

from . import torso_kinematics as tk

# Identified on the robot (the real component's constants): gravity gain of the trunk
# (kg m) plus its share of the arms' mass, lever to force, friction, force to volts.
TRUNK_MASS_TERM = 2.7955
ARMS_MASS_FACTOR = 0.47
GRAVITY_TO_FORCE = 124.19
FORCE_OFFSET = 91.9194
COULOMB_FORCE = 394.8329
FORCE_TO_VOLT = 0.00025156


def trunk_force(l1: float, l2: float, v2: float, mass_arms: float) -> float:
    """Lead-screw force (N) that holds the trunk at spindle lengths (l1, l2) moving at v2;
    NaN when l2 is outside the trunk screw's geometry."""
    # on floats (tk.scalar_*, _sign): numpy's operations, without a numpy call per scalar
    # (within a few ulp of numpy where libm and numpy's SIMD kernels disagree)
    l1, l2, v2 = float(l1), float(l2), float(v2)
    q0, q1, q2 = tk.scalar_joint_angles(l1, l2)
    sin_th = math.sin(tk.scalar_trunk_screw_angle(l2))
    if not sin_th > 1e-9:  # NaN outside the geometry; 0 with the screw along the trunk
        return math.nan
    gravity = (TRUNK_MASS_TERM + ARMS_MASS_FACTOR * mass_arms) * GRAVITY_TO_FORCE \
        * math.cos(q2 + q0 - q1) / sin_th
    return gravity + FORCE_OFFSET + COULOMB_FORCE * _sign(v2)


def _sign(v: float) -> float:
    """``float(np.sign(v))``: 1.0, -1.0, 0.0 for either zero, NaN for NaN."""
    return 1.0 if v > 0.0 else -1.0 if v < 0.0 else 0.0 if v == 0.0 else v


@component("SERGIOCUSTOM::TorsoFeedForward")
class TorsoFeedForward(TaskContext):
    """Feedforward voltage for the torso motors from the spindle references (legs: 0).

    Trunk: ``th = acos((l2^2 - 0.1623)/(2*0.079*l2))``, ``F = (2.7955 + 0.47 m_arms) *
    124.19 * cos(q2 + q0 - q1)/sin(th) + 91.9194 + 394.8329 sign(v2)`` N, output
    ``F * 0.00025156`` V, with q from the spindle references. ``mass_arms`` (finite,
    >= 0) is checked at start and on a write while running, which is used from the next
    sample.

    Bad data: both inputs follow the library's rule for sizes (missing elements read as
    0, extra ones are ignored, reported once); a velocity never written counts as 0. A
    NaN or inf reference or velocity, or a trunk reference outside the lead screw's
    geometry, makes the trunk's feedforward NaN (reported once): an invalid effort, on
    which the safety downstream trips, rather than a wild one or a silent zero. The legs'
    output is 0 whatever comes.
    """

    mass_arms = Property("double", 0.0, "mass of the arms carried by the trunk", unit="kg", min=0.0)

    ref_in = Input("doubles", event=True, size=2, doc="spindle length references [l1, l2] (m)")
    vel_in = Input("doubles", size=2, doc="spindle velocity references [v1, v2] (m/s); zero if "
                   "not connected")
    ffw_out = Output("doubles", size=2, doc="feedforward [legs, trunk] (V)")

    def start_hook(self) -> bool:
        self.require(self.ref_in.connected(), f"{self.name}: input port 'ref_in' is not connected")
        return True

    def stop_hook(self) -> None:
        self.ffw_out.write(np.zeros(2))

    def update_hook(self) -> None:
        status, ref = self.ref_in.read()
        if status != NewData:
            return
        l1, l2 = conform(self, "ref_in", ref, 2).tolist()
        v2 = 0.0
        vstatus, vel = self.vel_in.read()
        if vstatus != NoData:
            v2 = conform(self, "vel_in", vel, 2).tolist()[1]
        if not (math.isfinite(l1) and math.isfinite(l2) and math.isfinite(v2)):
            # an inf must not pass: the formulas would clip it to a valid-looking angle
            self.report_once("nan", f"ref_in [{l1}, {l2}] or vel_in v2 = {v2} is not finite; the "
                             "trunk feedforward is NaN")
            self.ffw_out.write(np.array([0.0, math.nan]))
            return
        force = trunk_force(l1, l2, v2, self.mass_arms)
        if not math.isfinite(force):
            self.report_once("geom", f"trunk spindle reference {l2:.6g} m is outside the lead "
                             "screw's geometry; the trunk feedforward is NaN")
        self.ffw_out.write(np.array([0.0, force * FORCE_TO_VOLT]))
