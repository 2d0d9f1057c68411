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


def _coulomb(v_free: np.ndarray, impulse: np.ndarray) -> np.ndarray:
    """Velocity change by a Coulomb friction impulse (>= 0) applied implicitly: it stops
    the motion when it can, and never reverses it."""
    return -np.minimum(np.maximum(v_free, -impulse), impulse)


def _max(a: float, b: float) -> float:
    """np.maximum on floats: the second operand on a tie (numpy's vector loops do so)."""
    return a if a > b else b


def _min(a: float, b: float) -> float:
    """np.minimum on floats, likewise."""
    return a if a < b else b


def _stop(v: float, impulse: float) -> float:
    """``_coulomb`` on floats, ``-_min(_max(v, -impulse), impulse)`` in one call."""
    m = v if v > -impulse else -impulse
    return -(m if m < impulse else impulse)


def _clip_unit(r: float) -> float:
    """``_min(_max(r, -1.0), 1.0)`` in one call."""
    m = r if r > -1.0 else -1.0
    return m if m < 1.0 else 1.0


# Slices of the state vector x.
_TH_M, _TH_W, _E = slice(0, 4), slice(4, 8), slice(8, 12)
_OM_M, _OM_W, _V = slice(12, 16), slice(16, 20), slice(20, 23)
_N_X = 23


class MecanumBase:
    """SERGIO's mecanum base as a plant of the simulated bus: 4 motor torques in, 4 motor angles out.

    ``params_path`` None loads ``sergio/params/base.yaml``; ``overrides`` maps dotted
    parameter names to values (e.g. ``{"config": "air"}``). The state starts at rest at
    ``initial.pose`` with untwisted drive trains and motor angles 0.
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
                     "integration.roller_velocity_eps"):
            if not p[name] > 0.0:
                raise ValueError(f"MecanumBase: parameter {name} must be positive, got {p[name]}")
        for name in ("drive.stiffness", "drive.damping", "drive.motor_coulomb",
                     "drive.motor_viscous", "drive.motor_torque_max", "floor.contact_stiffness",
                     "floor.contact_damping", "floor.traction_coefficient",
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
        self._roller_lhs: dict[tuple, np.ndarray] = {}
        self._G_T = self.G.T  # one transposed view (the same strides, so the same BLAS call)
        self._mask_key: tuple | None = None
        self._mask_value = (np.zeros(4), np.zeros(4))
        self._mask_lists: tuple[list[float], list[float]] = ([0.0] * 4, [0.0] * 4)
        self._slip_on_floor = False
        self._traction_list = np.broadcast_to(self.traction, (4,)).tolist()
        self._motor_impulse: dict[float, list[float]] = {}
        self._slip_limit = self.traction / self.k_c if self.k_c > 0.0 else np.full(4, np.inf)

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
        milliseconds, which a real-time first cycle does not have."""
        self._discretisation(self._substeps(dt)[1])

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
        for _ in range(n_sub):
            self._substep(h, phi, drive)
        self.t += dt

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

    @property
    def _mask(self) -> tuple[np.ndarray, np.ndarray]:
        """(touching the floor, gripping) per wheel, recomputed only when faults or slip change."""
        key = (self.lifted.tobytes(), self.slipping.tobytes())
        if key != self._mask_key:
            self._mask_key = key
            self._mask_value = (self._contact(), self._gripping())
            self._mask_lists = (self._mask_value[0].tolist(), self._mask_value[1].tolist())
            # a slipping wheel on the floor (the first test of _traction_acts)
            self._slip_on_floor = any(s and c > 0.0
                                      for s, c in zip(self.slipping.tolist(), self._mask_lists[0]))
        return self._mask_value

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

    def _substep(self, h: float, phi: np.ndarray, drive: np.ndarray) -> None:
        # The element-wise part runs on floats (numpy costs a microsecond a call on these
        # 4-vectors), the matrix products stay numpy's: the same operations in the same
        # order as the array form, so the same bits. _stop keeps numpy's choice of the
        # second operand on a tie of maximum/minimum (it decides the sign of a zero).
        # Products are written a.dot(b): the same BLAS gemv call as a @ b (the same bits,
        # checked on these shapes), at half the call overhead.
        x_lin = phi.dot(self.x) + drive
        xs = x_lin.tolist()
        contact, grip = self._mask
        cl, gl = self._mask_lists
        # Coulomb friction of motors (brushes, gearbox) and wheels (rolling), implicit.
        im = self._motor_impulse.get(h)
        if im is None:
            im = self._motor_impulse[h] = np.broadcast_to(h * self.fc_m / self.J_m, (4,)).tolist()
        k_roll = h * self.fc_roll / self.J_w
        half = 0.5 * h
        for i in range(4):
            v = xs[12 + i]
            d = _stop(v, im[i])
            xs[12 + i] = v + d
            xs[i] += half * d
        for i in range(4):
            v = xs[16 + i]
            d = _stop(v, k_roll * cl[i])
            xs[16 + i] = v + d
            xs[4 + i] += half * d
            xs[8 + i] += (half * gl[i]) * d
        if not self.air:
            vx, vy, wz = xs[20], xs[21], xs[22]
            # x_lin[20:23]: the velocity as in xs (the friction loops above leave it)
            dv = self._roller_impulse(h, x_lin[20:23], cl)
            # the robot frame turns with wphi (the linear part leaves this out)
            dv[0] += h * wz * vy
            dv[1] -= h * wz * vx
            for j in range(3):
                xs[20 + j] += dv[j]
            tdv = self.T.dot(np.array(dv)).tolist()
            for i in range(4):
                xs[8 + i] -= (half * gl[i]) * tdv[i]
            x = np.array(xs)
            if self._traction_acts(x, xs, gl):
                self._traction(h, x, contact, grip)
                xs = x.tolist()
            vx, vy, wz = xs[20], xs[21], xs[22]
            px, py, pphi = self.pose.tolist()
            c, s = math.cos(pphi), math.sin(pphi)
            self.pose = np.array([px + h * (c * vx - s * vy), py + h * (s * vx + c * vy),
                                  pphi + h * wz])
            self.x = x
        else:
            self.x = np.array(xs)

    def _traction_acts(self, x: np.ndarray, xs: list[float], grip: list[float]) -> bool:
        """True when ``_traction`` would change anything: a gripping contact over the
        limit or a slipping one on the floor (its own tests, on floats; ``grip`` and the
        slip test come from ``_mask`` of this substep)."""
        if self._slip_on_floor:
            return True
        if not any(grip):
            return False
        tv = self.T.dot(x[_V]).tolist()
        k_c, c_c, lim = self.k_c, self.c_c, self._traction_list
        for i in range(4):
            tau_c = k_c * xs[8 + i] + c_c * (xs[16 + i] - tv[i])
            if grip[i] * (abs(tau_c) > lim[i]):
                return True
        return False

    def _traction(self, h: float, x: np.ndarray, contact: np.ndarray, grip: np.ndarray) -> None:
        """The traction limit mu N r: a gripping contact whose elastic torque exceeds it
        starts to slip; a slipping one passes kinetic friction between wheel and platform
        (a set-valued impulse, so it grips again once it can stop the relative motion)."""
        e_rate = x[_OM_W] - self.T @ x[_V]
        tau_c = self.k_c * x[_E] + self.c_c * e_rate
        lim = self.traction
        for i in np.flatnonzero(grip * (np.abs(tau_c) > lim)):
            self.slipping[i] = True
            x[_E.start + i] = math.copysign(self._slip_limit[i], tau_c[i])
        for i in np.flatnonzero(self.slipping & (contact > 0.0)):
            t_i = self.T[i]
            m_inv_v = t_i / np.diag(self.M)
            inv_mass = t_i @ m_inv_v + (0.0 if self.blocked[i] else 1.0 / self.J_w)
            slip = x[_OM_W.start + i] - t_i @ x[_V]
            impulse = h * lim[i]
            if abs(slip) <= impulse * inv_mass:      # friction can stop the sliding: grip again
                impulse = slip / inv_mass
                self.slipping[i] = False
                # the contact takes over what the drive train passes (the wheel is light)
                twist = x[_TH_M.start + i] / self.n - x[_TH_W.start + i]
                rate = x[_OM_M.start + i] / self.n - x[_OM_W.start + i]
                passed = self.k_d * twist + self.c_d * rate
                x[_E.start + i] = max(-self._slip_limit[i], min(self._slip_limit[i], passed / self.k_c))
            else:
                impulse = math.copysign(impulse, slip)
            dv = impulse * m_inv_v
            x[_V] += dv
            if not self.blocked[i]:
                x[_OM_W.start + i] -= impulse / self.J_w
                x[_TH_W.start + i] -= 0.5 * h * impulse / self.J_w
            self.pose = self.pose + 0.5 * h * self._world(dv)

    def _world(self, v: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.pose[2]), math.sin(self.pose[2])
        return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])

    def _roller_impulse(self, h: float, v: np.ndarray, contact: list[float]) -> list[float]:
        """Velocity change by the rollers' Coulomb friction over ``h``; linear below
        ``roller_velocity_eps`` of sideways hub speed and integrated linearly implicitly
        there, so it settles instead of chattering. ``contact``: 1.0 or 0.0 per wheel."""
        if self.fc_roller == 0.0:
            return [0.0, 0.0, 0.0]
        # element-wise on floats (see _substep), the products by G stay numpy's
        scale, fc = 1.0 / self.v_eps, -self.fc_roller
        ratio = [r * scale for r in self.G.dot(v).tolist()]
        inside_l = [abs(r) < 1.0 and c > 0.0 for r, c in zip(ratio, contact)]
        force = self._G_T.dot(np.array([(fc * c) * _clip_unit(r) for r, c in zip(ratio, contact)]))
        key = (h, bytes(inside_l))  # the bytes of the bool array the cache was keyed on
        lhs_inv = self._roller_lhs.get(key)
        if lhs_inv is None:
            inside = np.array(inside_l)
            slope = inside * (self.fc_roller / self.v_eps)
            lhs_inv = np.linalg.inv(self.M + h * (self.G.T * slope) @ self.G)
            self._roller_lhs[key] = lhs_inv
        return lhs_inv.dot(h * force).tolist()
