"""SERGIOCUSTOM::ConversionSpindleAngle: torso joint angles <-> lead-screw lengths."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.msgs import JointState
from deployer.core.samples import conform, report_nonfinite

from . import torso_kinematics as tk


def _three_names(comp: Any, names: list[str]) -> str | None:
    """Rule of JointNames: with output_joint_states, the ankle, knee and hip names."""
    if not comp.output_joint_states or len(names) == 3:
        return None
    return f"needs 3 names (ankle, knee, hip) for out_joints, got {len(names)}: {names}"


@component("SERGIOCUSTOM::ConversionSpindleAngle")
class ConversionSpindleAngle(TaskContext):
    """Convert torso joint angles [q0, q1, q2] to spindle lengths [l1, l2], or back.

    With ``spindle_to_angle`` false (joint references from ROS to the controller) the
    input is [q0, q1, q2] in rad; q1 is ignored, because the four-bar fixes it from q0;
    q0 and q2 are clamped to the ranges of the spindle formulas. With it true (measured
    spindle lengths to ROS) the input is [l1, l2] in m and the output [q0, q1, q2].
    Lengths outside the geometry saturate the angles (reported once).

    Bad data: ``in`` follows the library's rule for sizes (missing elements read as 0,
    extra ones are ignored, reported once). A NaN or inf element makes the outputs that
    depend on it NaN (reported once): l1 and q0, q1 hang on q0 and l1, l2 and q2 on q2
    and l2. An inf is not clamped to a range limit: that would turn a broken sensor or
    reference into a valid-looking end position. The reference generator downstream
    ignores a NaN goal; a Safety sees NaN measurements.
    """

    spindle_to_angle = Property("bool", False, "true: in = spindle lengths [l1, l2] (m), "
                                "out = joint angles [q0, q1, q2] (rad); false: the reverse",
                                structural=True)
    output_joint_states = Property("bool", False, "also write the joint angles (ankle, knee, hip) "
                                   "as sensor_msgs/JointState on out_joints (port made at configure)",
                                   structural=True)
    JointNames = Property("strings", [], "names of the ankle, knee and hip joints in out_joints",
                          check=_three_names)

    in_ = Input("doubles", name="in", event=True, size="in_size",
                doc="[q0, q1, q2] (rad), or [l1, l2] (m) with spindle_to_angle")
    out = Output("doubles", size="out_size",
                 doc="[l1, l2] (m), or [q0, q1, q2] (rad) with spindle_to_angle")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.out_joints = None

    @property
    def in_size(self) -> int:
        """Elements of ``in``: 2 spindle lengths or 3 joint angles."""
        return 2 if self.spindle_to_angle else 3

    @property
    def out_size(self) -> int:
        """Elements of ``out``."""
        return 3 if self.spindle_to_angle else 2

    def configure_hook(self) -> bool:
        # a re-configure keeps the port if it declares it again, and its connections
        self.out_joints = self.add_output("out_joints", "sensor_msgs/JointState",
                                          doc="ankle, knee, hip angles (rad)") if self.output_joint_states else None
        return True

    def start_hook(self) -> bool:
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        return True

    def cleanup_hook(self) -> None:
        self.out_joints = None   # the core removes the port configure made

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        # the maths on floats (tk.scalar_*): the numpy versions' bits, without a numpy
        # call per scalar
        v = conform(self, "in", x, self.in_size).tolist()
        if not all(map(math.isfinite, v)):
            report_nonfinite(self, "in", v, "the outputs that depend on it are NaN")
            v = [e if math.isfinite(e) else math.nan for e in v]
        if self.spindle_to_angle:
            l1, l2 = v
            outside1 = l1 == l1 and not tk.L1_MIN <= l1 <= tk.L1_MAX  # NaN is not "outside"
            outside2 = l2 == l2 and not tk.L2_MIN <= l2 <= tk.L2_MAX
            if outside1 or outside2:
                self.report_once("range", f"spindle lengths {v} m outside the geometry "
                                 f"[{tk.L1_MIN:.4f}, {tk.L1_MAX:.4f}] x [{tk.L2_MIN:.4f}, "
                                 f"{tk.L2_MAX:.4f}]; angles saturate")
            q0, q1, q2 = tk.scalar_joint_angles(l1, l2)
            self.out.write(np.array([q0, q1, q2]))
        else:
            q0, q2 = tk.scalar_clamp_angles(v[0], v[2])
            if (q0 == q0 and q0 != v[0]) or (q2 == q2 and q2 != v[2]):  # NaN is not clamped
                self.report_once("clamp", f"joint reference q0={v[0]:.6g}, q2={v[2]:.6g} "
                                 f"rad clamped to [{tk.Q0_MIN}, {tk.Q0_MAX}] and "
                                 f"[{tk.Q2_MIN}, {tk.Q2_MAX}]")
            l1, l2 = tk.scalar_spindle_lengths(q0, q2)
            self.out.write(np.array([l1, l2]))
            q1 = tk.scalar_knee_angle(q0) if self.out_joints is not None else 0.0  # out_joints only
        if self.out_joints is not None:
            self.out_joints.write(JointState(name=list(self.JointNames), position=np.array([q0, q1, q2]),
                                             stamp=self.time()))
