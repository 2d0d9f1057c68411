"""SERGIO's base: a rigid platform on four mecanum wheels, each driven through a compliant drive train.

Per wheel ``i`` (1 front left, 2 front right, 3 rear right, 4 rear left, as the signs of
thesis eq. 2.2 place them):

    motor (J_m, at the shaft)  --gearbox 169/9-->  spring-damper (k_d, c_d)  -->  wheel (J_w)
    wheel  --contact spring-damper (k_c, c_c), traction limit mu N r-->  platform (M, I)

The contact spring acts along the wheel's rolling direction; the platform takes the
force ``F_R = T^T tau_c`` with ``T = T_Rw`` the kinematic matrix of eq. 2.2 (so the
fourth, non-rigid wheel combination ``w1 - w2 + w3 - w4`` of eq. 2.8 is held by the
contact springs only). Friction: Coulomb + viscous in the motor and gearbox (always),
Coulomb rolling resistance of the wheel (on the floor), and roller friction, a
Coulomb + viscous force opposing the sideways velocity of each wheel hub (the rollers
turn only then: forward motion does not turn them, thesis 2.5). With the parameter
file's numbers this reproduces the thesis feedforward ``K_c = diag(20, 80, 28)`` and
``K_a = diag(70, 70, 7)`` for motion in one direction; ``docs/sergio-models.md`` has the
derivations. A contact whose torque exceeds the traction limit slips (kinetic friction
between wheel and platform) until friction can stop the sliding. ``config: air`` puts
the base on blocks: the platform stands still and the wheels turn freely.

Integration, fixed-step in substeps of at most ``integration.max_substep``: the smooth
part (inertias, springs, dampers, viscous friction) is linear and is advanced exactly
(matrix exponential, cached per configuration, fault and slip set); the Coulomb friction of
motors and wheels then acts as an implicit, set-valued impulse (so they stick exactly
and never reverse), the regularised roller friction as a linearly implicit impulse;
positions take half the impulse's velocity change, as a force constant over the
substep would give. Stable and deterministic for any friction level and substep.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import scipy.linalg

from deployer.core.compiled import jit_wanted
from sergio.models import base_step as bs
from sergio.models import plant_step
from sergio.models.motors import clip_torques, torque_values
from sergio.models.params import load_params

WHEELS = ("wheel1", "wheel2", "wheel3", "wheel4")
#: The wheels' rows of eq. 2.2 without the 1/r_w: [vx, vy] coefficients, the rotation
#: coefficient is the centre factor l.
_DIRECTIONS = np.array([[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]])
#: Signs of (x, y) of each wheel centre: the only placement that gives eq. 2.2's
#: rotation column +l for every wheel with the direction rows above.
_PLACEMENT = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])


def kinematic_matrix(wheel_radius: float, centre_factor: float) -> np.ndarray:
    """T_Rw of thesis eq. 2.2: wheel speeds [rad/s] = T @ [vx, vy, wphi] (robot frame)."""
    a = np.column_stack([_DIRECTIONS, np.full(4, centre_factor)])
    return a / wheel_radius


def torque_matrix(wheel_radius: float, centre_factor: float) -> np.ndarray:
    """T_tau,Rw of thesis eq. 2.5: wheel torques = T_tau @ [Fx, Fy, Mphi] (pinv of T^T)."""
    a = np.column_stack([_DIRECTIONS, np.full(4, 1.0 / centre_factor)])
    return wheel_radius / 4.0 * a


# Slices of the state vector x.
_TH_M, _TH_W, _E = slice(0, 4), slice(4, 8), slice(8, 12)
_OM_M, _OM_W, _V = slice(12, 16), slice(16, 20), slice(20, 23)
_N_X = 23


class MecanumBase:
    """SERGIO's mecanum base as a plant of the simulated bus: 4 motor torques in, 4 motor angles out.

    ``params_path`` None loads ``sergio/params/base.yaml``; ``overrides`` maps dotted
    parameter names to values (e.g. ``{"config": "air"}``). The state starts at rest at
    ``initial.pose`` with untwisted drive trains and motor angles 0. The parameters are
    read once, here: the step's constants and matrix exponentials are made from them.
    """

    n_motors = 4

    def __init__(self, params_path: str | Path | None = None,
                 rng: np.random.Generator | None = None,
                 overrides: Mapping[str, Any] | None = None) -> None:
        self.params = p = load_params(params_path, "base.yaml", overrides)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.air = p["config"] == "air"
        for name in ("kinematics.wheel_radius", "kinematics.centre_factor", "drive.gear_ratio",
                     "drive.motor_inertia", "drive.wheel_inertia", "platform.mass",
                     "platform.inertia", "integration.max_substep",
                     "integration.roller_velocity_eps", "floor.contact_stiffness"):
            if not p[name] > 0.0:
                raise ValueError(f"MecanumBase: parameter {name} must be positive, got {p[name]}")
        for name in ("drive.stiffness", "drive.damping", "drive.motor_coulomb",
                     "drive.motor_viscous", "drive.motor_torque_max", "floor.contact_damping", "floor.traction_coefficient",
                     "floor.rolling_coulomb", "floor.roller_coulomb", "floor.roller_viscous",
                     "variation.wheel_radius_std", "variation.misalignment_std"):
            if p[name] < 0.0:
                raise ValueError(f"MecanumBase: parameter {name} must not be negative, got {p[name]}")

        r = p["kinematics.wheel_radius"]
        l = p["kinematics.centre_factor"]
        lx = p["kinematics.half_wheelbase"]
        if not 0.0 < lx < l:
            raise ValueError(f"MecanumBase: kinematics.half_wheelbase {lx} must lie in (0, {l})")
        # An imperfect robot (off by default): wheel radii and mounting yaw drawn once.
        self.radius = r * (1.0 + p["variation.wheel_radius_std"] * self.rng.standard_normal(4))
        yaw = p["variation.misalignment_std"] * self.rng.standard_normal(4)
        self.wheel_xy = _PLACEMENT * np.array([lx, l - lx])
        cy, sy = np.cos(yaw), np.sin(yaw)
        d = np.column_stack([cy * _DIRECTIONS[:, 0] - sy * _DIRECTIONS[:, 1],
                             sy * _DIRECTIONS[:, 0] + cy * _DIRECTIONS[:, 1]])
        x, y = self.wheel_xy[:, 0], self.wheel_xy[:, 1]
        # T: rolling constraint of each (possibly yawed) wheel, so wheel speeds = T v;
        # G: sideways hub velocity along the wheel's lateral n = (-sin, cos), which turns
        # the rollers (forward motion does not).
        self.T = np.column_stack([d, -y * d[:, 0] + x * d[:, 1]]) / self.radius[:, None]
        self.G = np.column_stack([-sy, cy, y * sy + x * cy])

        self.n = p["drive.gear_ratio"]
        self.J_m = p["drive.motor_inertia"]
        self.J_w = p["drive.wheel_inertia"]
        self.k_d = p["drive.stiffness"]
        self.c_d = p["drive.damping"]
        self.b_m = p["drive.motor_viscous"]
        self.fc_m = p["drive.motor_coulomb"]
        self.tau_max = p["drive.motor_torque_max"]
        self.mass = p["platform.mass"]
        self.inertia = p["platform.inertia"]
        self.M = np.diag([self.mass, self.mass, self.inertia])
        self.k_c = p["floor.contact_stiffness"]
        self.c_c = p["floor.contact_damping"]
        self.fc_roll = p["floor.rolling_coulomb"]
        self.fc_roller = p["floor.roller_coulomb"]
        self.b_roller = p["floor.roller_viscous"]
        self.traction = (p["floor.traction_coefficient"] * self.mass * p["floor.gravity"] / 4.0
                         * self.radius)
        self.h_max = p["integration.max_substep"]
        self.v_eps = p["integration.roller_velocity_eps"]

        self.t = 0.0
        self.tau = np.zeros(4)
        self.x = np.zeros(_N_X)
        self.pose = p["initial.pose"]     # [x, y, phi] in the world
        self.blocked = np.zeros(4, dtype=bool)
        self.lifted = np.zeros(4, dtype=bool)
        self.disconnected = np.zeros(4, dtype=bool)
        self.slipping = np.zeros(4, dtype=bool)
        self._discrete: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        #: per substep length: the per-motor Coulomb impulse, the step's constants and the
        #: rollers' inverses (base_step.substeps)
        self._per_h: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._slip_limit = self.traction / self.k_c
        self._traction4 = np.array(np.broadcast_to(self.traction, (4,)), dtype=float)
        self._m_diag = np.diag(self.M).copy()
        #: whether the per-cycle maths runs compiled (numba); the bus sets it from the
        #: engine's mode (--no-jit) when it starts
        self.compiled = jit_wanted()

    # ----------------------------------------------------------------- bus interface
    def set_motor_torques(self, torques: np.ndarray) -> None:
        """Motor shaft torques [Nm], held until the next call; clipped to the motor's
        peak torque, non-finite entries read as 0."""
        t = torque_values(torques)
        if len(t) != 4:
            raise ValueError(f"MecanumBase: set_motor_torques needs 4 torques, got {len(t)}")
        self.tau = clip_torques(t, self.tau_max)

    def prepare(self, dt: float) -> None:
        """Compute the exact discretisation for steps of ``dt`` now (the bus calls this
        at start), not in the first cycle: a matrix exponential of 27 x 27 takes
        milliseconds, which a real-time first cycle does not have; nor has it the time to
        compile the step (or load it from numba's cache), which a call of no substeps does."""
        h = self._substeps(dt)[1]
        phi, gamma = self._discretisation(h)
        self._advance(0, h, phi, gamma[:, 0].copy())

    def _substeps(self, dt: float) -> tuple[int, float]:
        """How many equal substeps of at most ``integration.max_substep`` make ``dt``, and their length."""
        if not dt > 0.0:
            raise ValueError(f"MecanumBase: step dt must be positive, got {dt}")
        n_sub = max(1, math.ceil(dt / self.h_max - 1e-9))
        return n_sub, dt / n_sub

    def step(self, dt: float) -> None:
        """Integrate ``dt`` seconds in equal substeps of at most ``integration.max_substep``."""
        n_sub, h = self._substeps(dt)
        phi, gamma = self._discretisation(h)
        # np.where(disconnected, 0, tau) only when a motor is disconnected (a fault):
        # otherwise tau as it is, the same values
        tau = self.tau
        if any(self.disconnected.tolist()):
            tau = np.where(self.disconnected, 0.0, tau)
        drive = gamma.dot(tau)  # the input's part of the exact step, the same every substep
        self._advance(n_sub, h, phi, drive)
        self.t += dt

    def _advance(self, n_sub: int, h: float, phi: np.ndarray, drive: np.ndarray) -> None:
        motor_impulse, k, roller_inverse = self._constants(h)
        # updated in place: whatever a caller put there, float arrays of their own
        self.x, self.pose = plant_step.state_array(self.x), plant_step.state_array(self.pose)
        if self.slipping.dtype != bool:
            self.slipping = np.array(self.slipping, dtype=bool)
        plant_step.run(bs.substeps, self.compiled, n_sub, h, phi, drive, self.x, self.pose,
                       self.slipping, np.asarray(self.lifted, dtype=bool),
                       np.asarray(self.blocked, dtype=bool), motor_impulse, k, self.T, self.G,
                       roller_inverse, self._m_diag, self._traction4, self._slip_limit)

    def motor_angles(self) -> np.ndarray:
        """Motor shaft angles [rad], 0 at start."""
        return self.x[_TH_M].copy()

    def sensors(self) -> dict[str, np.ndarray]:
        """The base has no sensors beyond its encoders."""
        return {}

    def set_brakes(self, engaged: np.ndarray) -> None:
        """The base has no brakes: accepted and ignored."""

    def inject(self, kind: str, target: str, active: bool) -> bool:
        """Switch a plant fault: ``wheel_blocked``, ``wheel_lifted`` or
        ``motor_disconnected`` on ``wheel1..wheel4``; False for anything else."""
        if target not in WHEELS:
            return False
        i = WHEELS.index(target)
        if kind == "wheel_blocked":
            self.blocked[i] = active
            if active:
                self.x[_OM_W.start + i] = 0.0
        elif kind == "wheel_lifted":
            self.lifted[i] = active
            self.slipping[i] = False
            self.x[_E.start + i] = 0.0    # lifted or put down: the contact starts unloaded
        elif kind == "motor_disconnected":
            self.disconnected[i] = active
        else:
            return False
        return True

    def truth(self) -> dict[str, np.ndarray]:
        """Ground truth: pose [x, y, phi] (world), velocity [vx, vy, wphi] (robot frame),
        velocity_world, wheel_speeds/wheel_angles [rad/s, rad], motor_speeds,
        drive_twist (gearbox output minus wheel angle) [rad], contact_deflection [rad],
        slip_indicator w1 - w2 + w3 - w4 [rad/s] (eq. 2.8)."""
        v = self.x[_V]
        c, s = np.cos(self.pose[2]), np.sin(self.pose[2])
        vw = np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])
        w = self.x[_OM_W]
        return {"pose": self.pose.copy(), "velocity": v.copy(), "velocity_world": vw,
                "wheel_speeds": w.copy(), "wheel_angles": self.x[_TH_W].copy(),
                "motor_speeds": self.x[_OM_M].copy(),
                "drive_twist": self.x[_TH_M] / self.n - self.x[_TH_W],
                "contact_deflection": self.x[_E].copy(),
                "slip_indicator": np.array([w[0] - w[1] + w[2] - w[3]])}

    # ----------------------------------------------------------------- analysis helpers
    def set_velocity(self, velocity: np.ndarray) -> None:
        """Put the base in steady rolling at robot velocity [vx, vy, wphi] (robot frame):
        wheels and motors turn accordingly, springs unloaded (for tests and scenarios)."""
        v = np.asarray(velocity, dtype=float).reshape(3)
        self.x[_V] = 0.0 if self.air else v
        w = np.where(self.blocked, 0.0, self.T @ v)
        self.x[_OM_W] = w
        self.x[_OM_M] = self.n * w

    def energy(self) -> float:
        """Kinetic energy plus the energy stored in drive-train and contact springs [J]."""
        x = self.x
        twist = x[_TH_M] / self.n - x[_TH_W]
        e = x[_E] * self._contact()
        return float(0.5 * self.J_m * x[_OM_M] @ x[_OM_M] + 0.5 * self.J_w * x[_OM_W] @ x[_OM_W]
                     + 0.5 * x[_V] @ self.M @ x[_V] + 0.5 * self.k_d * twist @ twist
                     + 0.5 * self.k_c * e @ e)

    def linear_model(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Small-signal model (A, B, C) in the current configuration and faults, about
        uniform motion: Coulomb friction only shifts the operating point and is left out.

        States [motor angles, wheel angles, contact deflections, motor speeds, wheel
        speeds, robot velocity (3)], inputs the 4 motor torques, outputs the 4 motor
        angles [rad]. This is the exact smooth part the integrator advances.
        """
        x0, u0 = np.zeros(_N_X), np.zeros(4)
        f0 = self._rates(x0, u0)
        eye_x, eye_u = np.eye(_N_X), np.eye(4)
        a = np.column_stack([self._rates(eye_x[j], u0) - f0 for j in range(_N_X)])
        b = np.column_stack([self._rates(x0, eye_u[j]) - f0 for j in range(4)])
        c = np.zeros((4, _N_X))
        c[:, _TH_M] = np.eye(4)
        return a, b, c

    # ----------------------------------------------------------------- dynamics
    def _contact(self) -> np.ndarray:
        """1.0 for wheels touching the floor, else 0.0."""
        if self.air:
            return np.zeros(4)
        return np.where(self.lifted, 0.0, 1.0)

    def _gripping(self) -> np.ndarray:
        """1.0 for wheels whose contact sticks (elastic, in the linear part), else 0.0."""
        return self._contact() * ~self.slipping

    def _rates(self, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Time derivative of the state under the smooth (non-Coulomb) forces; linear.
        A slipping contact is not elastic: its force is the friction impulse instead."""
        contact = self._gripping()
        th_m, th_w, e, om_m, v = x[_TH_M], x[_TH_W], x[_E], x[_OM_M], x[_V]
        om_w = np.where(self.blocked, 0.0, x[_OM_W])
        tau_s = self.k_d * (th_m / self.n - th_w) + self.c_d * (om_m / self.n - om_w)
        e_rate = contact * (om_w - self.T @ v)
        tau_c = contact * (self.k_c * e + self.c_c * e_rate)
        acc_m = (tau - tau_s / self.n - self.b_m * om_m) / self.J_m
        acc_w = np.where(self.blocked, 0.0, (tau_s - tau_c) / self.J_w)
        if self.air:
            acc_v = np.zeros(3)           # on blocks
        else:
            rollers = self._contact() * self.b_roller
            force = self.T.T @ tau_c - self.G.T @ (rollers * (self.G @ v))
            acc_v = force / np.diag(self.M)
        return np.concatenate([om_m, om_w, e_rate, acc_m, acc_w, acc_v])

    def _discretisation(self, h: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact zero-order-hold discretisation of the smooth part, cached per substep
        length, configuration and fault set."""
        key = (h, self.air, self.blocked.tobytes(), self.lifted.tobytes(), self.slipping.tobytes())
        if key not in self._discrete:
            a, b, _ = self.linear_model()
            big = np.zeros((_N_X + 4, _N_X + 4))
            big[:_N_X, :_N_X] = a * h
            big[:_N_X, _N_X:] = b * h
            ed = scipy.linalg.expm(big)
            self._discrete[key] = (ed[:_N_X, :_N_X].copy(), ed[:_N_X, _N_X:].copy())
        return self._discrete[key]

    def _constants(self, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What base_step.substeps needs for substeps of ``h`` beyond the state: the motors'
        Coulomb impulse, the constants ``k`` and the rollers' inverse for each pattern of
        wheels inside their linear band (16 3 x 3 inverses, cached per ``h``)."""
        entry = self._per_h.get(h)
        if entry is None:
            impulse = np.array(np.broadcast_to(h * self.fc_m / self.J_m, (4,)), dtype=float)
            k = np.zeros(bs.N_K)
            k[bs.K_ROLL] = h * self.fc_roll / self.J_w
            k[bs.FC_ROLLER] = self.fc_roller
            k[bs.ROLLER_SCALE] = 1.0 / self.v_eps
            k[bs.K_C], k[bs.C_C], k[bs.K_D], k[bs.C_D] = self.k_c, self.c_c, self.k_d, self.c_d
            k[bs.GEAR], k[bs.J_W], k[bs.AIR] = self.n, self.J_w, float(self.air)
            inverses = np.empty((16, 3, 3))
            for pattern in range(16):
                inside = np.array([bool(pattern >> i & 1) for i in range(4)])
                slope = inside * (self.fc_roller / self.v_eps)
                inverses[pattern] = np.linalg.inv(self.M + h * (self.G.T * slope) @ self.G)
            entry = self._per_h[h] = (impulse, k, inverses)
        return entry
