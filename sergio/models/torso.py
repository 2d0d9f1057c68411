"""SERGIO's torso: two lead-screw drives (legs, trunk) lifting a three-link body, with brakes and end stops.

Generalised coordinates are the two spindle (lead-screw) lengths ``l = [l1, l2]``; the
joint angles follow from them (ankle q0 from l1, knee q1 from q0 through the four-bar,
hip q2 from l2: ``sergio.models.torso_geometry``). Per drive, in motor-torque units as
the thesis identified it (3.4, eq. 3.41/3.45/3.48)::

    K_a l'' = tau_m - tau_load(l) - friction - tau_endstop

* ``tau_load``: gravity (eq. 3.32-3.37: lumped P1, P2, P3, the trunk's centre of mass
  2 deg off its line; arm mass m4 at the shoulder) plus gas springs (3.5, off by
  default), mapped to the motor by virtual work: joint torque Q_i over
  ``dtheta_m/dq_i = r_g (2 pi / lead) dl_i/dq_i``.
* friction (set-valued, so the screws stick): Coulomb, the trunk's direction-dependent
  offset (eq. 3.39: levels K_coul + K_dir up, K_coul - K_dir down), the legs'
  load-proportional part K_prop |tau_load| (eq. 3.44-3.45), and an engaged brake.
* ``K_a``: drive-train inertia per lead-screw acceleration (link inertia is part of the
  identified K_a; Coriolis terms are negligible, thesis 3.4.1).
* end stops: stiff unilateral spring-dampers at the spindle limits.

``model: design`` swaps the identified gravity and friction for the design estimate of
thesis 3.4.1 (masses 3.5, 5, 10 kg at the link middles, no friction).
Motor angle: ``theta_m = r_g (2 pi / lead) (l - l_initial)`` (0 at start, as encoders).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from deployer.core.compiled import jit_wanted
from sergio.models import plant_step
from sergio.models import torso_geometry as geo
from sergio.models import torso_step as ts
from sergio.models.motors import clip_torques, torque_values
from sergio.models.params import load_params

DRIVES = ("legs", "trunk")


class Torso:
    """SERGIO's torso as a plant of the simulated bus: 2 motor torques in (legs, trunk), 2 motor angles out.

    ``params_path`` None loads ``sergio/params/torso.yaml``; ``overrides`` maps dotted
    parameter names to values (e.g. ``{"model": "design"}``). Starts at rest at
    ``initial.spindle_lengths`` with the brakes as ``brakes.initially_engaged`` says.
    The parameters are read once, here: the step's constants are made from them.
    """

    n_motors = 2

    def __init__(self, params_path: str | Path | None = None,
                 rng: np.random.Generator | None = None,
                 overrides: Mapping[str, Any] | None = None) -> None:
        self.params = p = load_params(params_path, "torso.yaml", overrides)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.model = p["model"]
        self.g = p["geometry.gravity"]
        self.link = np.array([p["geometry.l1"], p["geometry.l2"], p["geometry.l3"]])
        self.gain = p["drive.gear_ratio"] * 2.0 * np.pi / p["drive.lead"]   # motor rad per m
        self.K_a = p["drive.inertia_gain"]
        self.tau_max = p["drive.motor_torque_max"]
        if self.model == "identified":
            self.P = np.array([p["identified.P1"], p["identified.P2"], p["identified.P3"]])
            self.com_offset = p["identified.trunk_com_offset"]
            self.coulomb = p["identified.coulomb"]
            self.direction = p["identified.direction"]
            self.proportional = p["identified.proportional"]
        else:
            m = np.array([p["design.m1"], p["design.m2"], p["design.m3"]])
            c = p["design.com_fraction"] * self.link
            l1, l2, _ = self.link
            self.P = np.array([c[0] * m[0] + l1 * (m[1] + m[2]), c[1] * m[1] + l2 * m[2], c[2] * m[2]])
            self.com_offset = 0.0
            self.coulomb = np.zeros(2)
            self.direction = np.zeros(2)
            self.proportional = np.zeros(2)
        self.m_arms = p["arms.mass"]
        self.n_springs = p["gas_springs.count"]
        self.spring_load = p["gas_springs.load"]
        self.spring_rise = p["gas_springs.progression"]
        self.brake_torque = p["brakes.holding_torque"]
        self.l_min = p["endstops.min"]
        self.l_max = p["endstops.max"]
        self.k_es = p["endstops.stiffness"]
        self.c_es = p["endstops.damping"]
        self.calliper_offset = p["callipers.offset"]
        self.h_max = p["integration.max_substep"]
        self._check()
        # gas-spring strokes: extended at the upper end stop, compressed at the lower
        q_lo = np.array([geo.ankle(self.l_min[0]), geo.hip(self.l_min[1])])
        q_hi = np.array([geo.ankle(self.l_max[0]), geo.hip(self.l_max[1])])
        self.gs_short = np.array([geo.leg_gas_spring(q_lo[0])[0], geo.trunk_gas_spring(q_lo[1])[0]])
        self.gs_long = np.array([geo.leg_gas_spring(q_hi[0])[0], geo.trunk_gas_spring(q_hi[1])[0]])
        # the end stops are explicit stiff springs: keep their substep well resolved
        w_es = np.sqrt(np.max(self.k_es / self.K_a))
        z_es = np.max(self.c_es / self.K_a)
        self.h_max = min(self.h_max, 0.5 / w_es if w_es > 0 else np.inf,
                         1.0 / z_es if z_es > 0 else np.inf)

        self._gain = np.broadcast_to(self.gain, (2,)).tolist()
        self._calliper_offset = np.broadcast_to(self.calliper_offset, (2,)).tolist()
        self._brake_torque = np.broadcast_to(self.brake_torque, (2,)).tolist()
        self._c = self._step_constants()
        #: whether the per-cycle maths runs compiled (numba); the bus sets it from the
        #: engine's mode (--no-jit) when it starts
        self.compiled = jit_wanted()
        self._gas_springs_at: tuple[float, float] | None = None
        self._gas_springs_value = (0.0, 0.0)

        self.t = 0.0
        self.tau = np.zeros(2)
        self.l0 = p["initial.spindle_lengths"]
        self._l0 = self.l0.tolist()
        self.l = self.l0.copy()
        self.v = np.zeros(2)
        self.brakes = np.full(2, bool(p["brakes.initially_engaged"]))
        self.brake_released = np.zeros(2, dtype=bool)
        self.disconnected = np.zeros(2, dtype=bool)

    def _step_constants(self) -> np.ndarray:
        """The constants of torso_step (its G ... K_A entries)."""
        c = np.zeros(ts.N_C)
        c[ts.G], c[ts.COM], c[ts.ARMS] = self.g, self.com_offset, self.m_arms
        c[ts.L1:ts.L3 + 1], c[ts.P1:ts.P3 + 1] = self.link, self.P
        c[ts.SPRINGS] = float(np.any(self.n_springs > 0.0))
        for at, value in ((ts.GAIN, self.gain), (ts.N_SPRINGS, self.n_springs),
                          (ts.SPRING_LOAD, self.spring_load), (ts.SPRING_RISE, self.spring_rise),
                          (ts.GS_LONG, self.gs_long), (ts.GS_SHORT, self.gs_short),
                          (ts.L_MIN, self.l_min), (ts.L_MAX, self.l_max), (ts.K_ES, self.k_es),
                          (ts.C_ES, self.c_es), (ts.COULOMB, self.coulomb),
                          (ts.PROP, self.proportional), (ts.DIRECTION, self.direction),
                          (ts.K_A, self.K_a)):
            c[at:at + 2] = np.broadcast_to(value, (2,))
        return c

    def _check(self) -> None:
        p = self.params
        for name in ("drive.lead", "drive.gear_ratio", "drive.inertia_gain", "geometry.gravity",
                     "endstops.stiffness", "integration.max_substep"):
            if not np.all(p[name] > 0.0):
                raise ValueError(f"Torso: parameter {name} must be positive, got {p[name]}")
        for name in ("brakes.holding_torque", "gas_springs.count", "gas_springs.load",
                     "endstops.damping", "arms.mass"):
            if np.any(p[name] < 0.0):
                raise ValueError(f"Torso: parameter {name} must not be negative, got {p[name]}")
        if np.any(self.coulomb < np.abs(self.direction)) or np.any(self.proportional < 0.0):
            raise ValueError(f"Torso: friction levels must stay >= 0 in both directions "
                             f"(coulomb {self.coulomb}, direction {self.direction}, "
                             f"proportional {self.proportional})")
        if np.any(self.l_min >= self.l_max):
            raise ValueError(f"Torso: endstops.min {self.l_min} must lie below endstops.max {self.l_max}")
        lo = np.array([geo.leg_spindle(-geo.C3), geo.trunk_spindle(geo.C6)])
        hi = np.array([geo.leg_spindle(np.pi - geo.C3), geo.trunk_spindle(np.pi + geo.C6)])
        if np.any(self.l_min <= lo) or np.any(self.l_max >= hi):
            raise ValueError(f"Torso: end stops {self.l_min}..{self.l_max} leave the geometry's "
                             f"range {lo}..{hi}")
        l_init = p["initial.spindle_lengths"]
        if np.any(l_init < self.l_min) or np.any(l_init > self.l_max):
            raise ValueError(f"Torso: initial.spindle_lengths {l_init} lie outside the end stops "
                             f"{self.l_min}..{self.l_max}")

    # ----------------------------------------------------------------- bus interface
    def set_motor_torques(self, torques: np.ndarray) -> None:
        """Motor shaft torques [Nm] (legs, trunk), held until the next call; clipped to the
        motor's peak torque, non-finite entries read as 0."""
        t = torque_values(torques)
        if len(t) != 2:
            raise ValueError(f"Torso: set_motor_torques needs 2 torques (legs, trunk), got {len(t)}")
        self.tau = clip_torques(t, self.tau_max)

    def step(self, dt: float) -> None:
        """Integrate ``dt`` seconds in equal substeps of at most ``integration.max_substep``
        (less when the end stops need it)."""
        if not dt > 0.0:
            raise ValueError(f"Torso: step dt must be positive, got {dt}")
        n_sub = max(1, math.ceil(dt / self.h_max - 1e-9))
        h = dt / n_sub
        # np.where(disconnected, 0, tau) and np.where(brakes & ~released, holding, 0) on floats
        tau = np.array([0.0 if off else t for t, off in zip(self.tau.tolist(), self.disconnected.tolist())])
        brake = np.array([torque if on and not released else 0.0 for torque, on, released
                          in zip(self._brake_torque, self.brakes.tolist(), self.brake_released.tolist())])
        # updated in place: whatever a caller put there, float arrays of their own
        self.l, self.v = plant_step.state_array(self.l), plant_step.state_array(self.v)
        plant_step.run(ts.substeps, self.compiled, n_sub, h, tau, brake, self.l, self.v, self._c)
        self.t += dt

    def prepare(self, dt: float) -> None:
        """Compile the step (or load it from numba's cache) now, when the bus starts, not in
        the first cycle: a call of no substeps."""
        plant_step.run(ts.substeps, self.compiled, 0, dt, np.zeros(2), np.zeros(2),
                       plant_step.state_array(self.l), plant_step.state_array(self.v), self._c)

    def motor_angles(self) -> np.ndarray:
        """Motor shaft angles [rad] (legs, trunk), 0 at the initial pose."""
        # gain * (l - l0) on floats (the bus asks every cycle)
        return np.array([g * (li - l0) for g, li, l0 in zip(self._gain, self.l.tolist(), self._l0)])

    def sensors(self) -> dict[str, np.ndarray]:
        """``calipers``: [leg, trunk] calliper readings [m] of the gas springs, unwrapped
        and unquantised (the bus wraps at 0.65536 m, quantises and swaps the wiring);
        reading = gas-spring length - ``callipers.offset``, so InitCalipherToSpindle's
        ``offset_caliphers`` recover the length."""
        x1, x2 = self._gas_spring_floats()
        o1, o2 = self._calliper_offset
        return {"calipers": np.array([x1 - o1, x2 - o2])}

    def set_brakes(self, engaged: np.ndarray) -> None:
        """Brakes (legs, trunk): engaged ones hold their spindle up to ``brakes.holding_torque``."""
        if type(engaged) is list and engaged == self.brakes.tolist():
            return  # unchanged (the bus sends them every cycle)
        b = np.array(engaged, dtype=bool).reshape(-1)  # a copy
        if b.size != 2:
            raise ValueError(f"Torso: set_brakes needs 2 values (legs, trunk), got {b.size}")
        self.brakes = b

    def inject(self, kind: str, target: str, active: bool) -> bool:
        """Switch a plant fault: ``motor_disconnected`` or ``brake_released`` on ``legs`` or
        ``trunk``; False for anything else."""
        if target not in DRIVES or kind not in ("motor_disconnected", "brake_released"):
            return False
        i = DRIVES.index(target)
        if kind == "motor_disconnected":
            self.disconnected[i] = active
        else:
            self.brake_released[i] = active
        return True

    def truth(self) -> dict[str, np.ndarray]:
        """Ground truth: joint angles q0, q1, q2 [rad], spindle_lengths and
        spindle_velocities [m, m/s], gas_spring_lengths [m], load_torques (gravity and
        springs at the motors) [Nm], brakes_holding."""
        q0, q2 = self.joint_angles()
        q1, _ = geo.knee(q0)
        return {"q0": np.array([q0]), "q1": np.array([q1]), "q2": np.array([q2]),
                "joint_angles": np.array([q0, q1, q2]),
                "spindle_lengths": self.l.copy(), "spindle_velocities": self.v.copy(),
                "gas_spring_lengths": self.gas_spring_lengths(),
                "load_torques": self.load_torques(self.l),
                "brakes_holding": self.brakes & ~self.brake_released}

    # ----------------------------------------------------------------- model pieces
    def joint_angles(self, l: np.ndarray | None = None) -> tuple[float, float]:
        """(q0, q2) at spindle lengths ``l`` (default: the current ones)."""
        l = self.l if l is None else l
        return float(geo.ankle(l[0])), float(geo.hip(l[1]))

    def gas_spring_lengths(self) -> np.ndarray:
        """[leg, trunk] gas-spring lengths [m] at the current pose."""
        return np.array(self._gas_spring_floats())

    def _gas_spring_floats(self) -> tuple[float, float]:
        # geo's formulas on floats: the bus asks every cycle (calliper readings); kept
        # for the last lengths (the torso often stands still: brakes, static friction)
        l1, l2 = self.l.tolist()
        if (l1, l2) == self._gas_springs_at:
            return self._gas_springs_value
        q0 = math.acos(geo.clip_unit((l1 * l1 - geo.C1) / geo.C2)) - geo.C3
        q2 = math.acos(geo.clip_unit((l2 * l2 - geo.C4) / geo.C5)) + geo.C6
        self._gas_springs_at = (l1, l2)
        self._gas_springs_value = (math.sqrt(geo.GS1_A - geo.GS1_B * math.cos(q0 + geo.C9)),
                                   math.sqrt(geo.GS2_A - geo.GS2_B * math.cos(q2 - geo.GS2_OFFSET)))
        return self._gas_springs_value

    def joint_loads(self, q0: float, q2: float) -> np.ndarray:
        """Generalised forces [Q0, Q2] [Nm] of gravity and gas springs, dV/dq (eq. 3.36-3.37
        plus the springs): the joint torques that hold the pose."""
        q1, dq1 = geo.knee(q0)
        return self._joint_loads(float(q0), float(q1), float(dq1), float(q2))

    def _joint_loads(self, q0: float, q1: float, dq1: float, q2: float) -> np.ndarray:
        return np.array(ts.joint_load(q0, q1, dq1, q2, self._c))

    def load_torques(self, l: np.ndarray) -> np.ndarray:
        """Motor torques [Nm] (legs, trunk) that statically balance gravity and gas springs
        at spindle lengths ``l``: joint load over dtheta_m/dq."""
        return np.array(ts.load(float(l[0]), float(l[1]), self._c))

    def friction_levels(self, load: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Friction torque [Nm] resisting motion (up: lengthening, down), without brakes."""
        base = self.coulomb + self.proportional * np.abs(load)
        return base + self.direction, base - self.direction
