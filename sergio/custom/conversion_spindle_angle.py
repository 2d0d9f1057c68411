"""SERGIOCUSTOM::ConversionSpindleAngle: torso joint angles <-> lead-screw lengths."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.msgs import JointState
from deployer.core.types import all_finite

from . import torso_kinematics as tk


@component("SERGIOCUSTOM::ConversionSpindleAngle")
class ConversionSpindleAngle(TaskContext):
    """Convert torso joint angles [q0, q1, q2] to spindle lengths [l1, l2], or back.

    With ``spindle_to_angle`` false (joint references from ROS to the controller) the
    input is [q0, q1, q2] in rad; q1 is ignored, because the four-bar fixes it from q0;
    q0 and q2 are clamped to the ranges of the spindle formulas. With it true (measured
    spindle lengths to ROS) the input is [l1, l2] in m and the output [q0, q1, q2].
    """

    spindle_to_angle = Property("bool", False, "true: in = spindle lengths [l1, l2] (m), "
                                "out = joint angles [q0, q1, q2] (rad); false: the reverse")
    output_joint_states = Property("bool", False, "also write the joint angles (ankle, knee, hip) "
                                   "as sensor_msgs/JointState on out_joints (port made at configure)")
    JointNames = Property("strings", [], "names of the ankle, knee and hip joints in out_joints")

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
        if not self.output_joint_states:
            self.cleanup_hook()
        elif self.out_joints is None:  # a re-configure keeps an existing port's connections
            self.out_joints = self.add_output("out_joints", "sensor_msgs/JointState",
                                              doc="ankle, knee, hip angles (rad)")
        return True

    def start_hook(self) -> bool:
        self.require(self.in_.connected(), f"{self.name}: input port 'in' is not connected")
        if self.output_joint_states:
            self.require(len(self.JointNames) == 3,
                         f"{self.name}: property JointNames needs 3 names (ankle, knee, hip) for "
                         f"out_joints, got {len(self.JointNames)}: {self.JointNames}")
        return True

    def cleanup_hook(self) -> None:
        self.remove_port("out_joints")
        self.out_joints = None

    def update_hook(self) -> None:
        status, x = self.in_.read()
        if status != NewData:
            return
        x = np.asarray(x, dtype=float)
        # A bad sample keeps the previous output: a zero spindle length would be a jump
        # to an end stop for the controller downstream.
        if x.shape != (self.in_size,):
            self.report_once("size", f"input 'in' has {x.size} elements, expected "
                             f"{self.in_size}; holding the last output")
            return
        if not all_finite(x):
            self.report_once("nan", f"input 'in' is not finite ({x.tolist()}); "
                             "holding the last output")
            return
        # the maths on floats (tk.scalar_*): the numpy versions' bits, without a numpy
        # call per scalar
        v = x.tolist()
        if self.spindle_to_angle:
            l1, l2 = v
            if not (tk.L1_MIN <= l1 <= tk.L1_MAX and tk.L2_MIN <= l2 <= tk.L2_MAX):
                self.report_once("range", f"spindle lengths {x.tolist()} m outside the "
                                 f"geometry [{tk.L1_MIN:.4f}, {tk.L1_MAX:.4f}] x "
                                 f"[{tk.L2_MIN:.4f}, {tk.L2_MAX:.4f}]; angles saturate")
            q0, q1, q2 = tk.scalar_joint_angles(l1, l2)
            self.out.write(np.array([q0, q1, q2]))
        else:
            q0, q2 = tk.scalar_clamp_angles(v[0], v[2])
            if q0 != v[0] or q2 != v[2]:
                self.report_once("clamp", f"joint reference q0={x[0]:.6g}, q2={x[2]:.6g} "
                                 f"rad clamped to [{tk.Q0_MIN}, {tk.Q0_MAX}] and "
                                 f"[{tk.Q2_MIN}, {tk.Q2_MAX}]")
            l1, l2 = tk.scalar_spindle_lengths(q0, q2)
            self.out.write(np.array([l1, l2]))
            q1 = tk.scalar_knee_angle(q0) if self.out_joints is not None else 0.0  # out_joints only
        if self.out_joints is not None:
            self.out_joints.write(JointState(name=list(self.JointNames), position=np.array([q0, q1, q2]),
                                             stamp=self.time()))
