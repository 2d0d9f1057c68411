"""The per-cycle maths of SERGIO's base (models/base.py) as one compilable function.

``substeps`` advances the state over the substeps of one bus cycle: the exact step of the
smooth part (``phi``, ``drive``), the implicit Coulomb impulses of motors and wheels, the
rollers' linearly implicit one, the turning robot frame, the traction limit and the
pose. It is written once, in numba's subset (floats, float64 and bool arrays, ``math``,
``np.dot``), and runs compiled by numba or, with ``--no-jit``, as this Python function.
Either way it does the same floating-point operations in the same order as the float
form it replaces (the matrix products are BLAS's, as numpy's), so the two modes agree to
the last bits but for BLAS and libm builds.

The model (MecanumBase) keeps what is not per-cycle: the parameters, the matrix
exponentials (cached per substep length, configuration, fault and slip set) and the
rollers' inverses, the faults, the ground truth.
"""
from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

# Slices of the state vector x (as models/base.py).
TH_M, TH_W, E, OM_M, OM_W, V = 0, 4, 8, 12, 16, 20
N_X = 23

# Entries of the constants array ``k``.
K_ROLL = 0          # h * rolling Coulomb / J_w: the wheels' impulse on the floor
FC_ROLLER = 1       # roller Coulomb friction [N]
ROLLER_SCALE = 2    # 1 / roller_velocity_eps
K_C, C_C = 3, 4     # contact stiffness and damping
K_D, C_D = 5, 6     # drive-train stiffness and damping
GEAR = 7            # gear ratio
J_W = 8             # wheel inertia
AIR = 9             # 1.0: on blocks (the platform stands still)
N_K = 10


@register_jitable
def _stop(v: float, impulse: float) -> float:
    """Velocity change by a Coulomb impulse (>= 0) applied implicitly,
    ``-min(max(v, -impulse), impulse)`` with numpy's choice (the second operand) on a tie."""
    m = v if v > -impulse else -impulse
    return -(m if m < impulse else impulse)


@register_jitable
def _clip_unit(r: float) -> float:
    m = r if r > -1.0 else -1.0
    return m if m < 1.0 else 1.0


def substeps(n_sub: int, h: float, phi: np.ndarray, drive: np.ndarray, x: np.ndarray,
             pose: np.ndarray, slipping: np.ndarray, lifted: np.ndarray, blocked: np.ndarray,
             motor_impulse: np.ndarray, k: np.ndarray, T: np.ndarray, G: np.ndarray,
             roller_inverse: np.ndarray, m_diag: np.ndarray, traction: np.ndarray,
             slip_limit: np.ndarray) -> None:
    """Advance ``x`` and ``pose`` (and ``slipping``) in place by ``n_sub`` substeps of ``h``.

    ``motor_impulse``: h * motor Coulomb / J_m per motor; ``k``: the constants (K_ROLL ...);
    ``roller_inverse[pattern]``: (M + h G^T diag(slope) G)^-1 for each pattern of wheels
    inside the rollers' linear band (bit i: wheel i); ``m_diag``: the platform's mass,
    mass, inertia."""
    air = k[AIR] != 0.0
    half = 0.5 * h
    contact = np.empty(4)
    grip = np.empty(4)
    for _ in range(n_sub):
        x_lin = np.dot(phi, x) + drive
        for i in range(4):
            contact[i] = 0.0 if air or lifted[i] else 1.0
            grip[i] = contact[i] * (0.0 if slipping[i] else 1.0)
        # Coulomb friction of motors (brushes, gearbox) and wheels (rolling), implicit
        for i in range(4):
            v = x_lin[OM_M + i]
            d = _stop(v, motor_impulse[i])
            x_lin[OM_M + i] = v + d
            x_lin[TH_M + i] += half * d
        for i in range(4):
            v = x_lin[OM_W + i]
            d = _stop(v, k[K_ROLL] * contact[i])
            x_lin[OM_W + i] = v + d
            x_lin[TH_W + i] += half * d
            x_lin[E + i] += (half * grip[i]) * d
        if air:
            x[:] = x_lin
            continue
        vx, vy, wz = x_lin[V], x_lin[V + 1], x_lin[V + 2]
        dv = _roller_impulse(h, x_lin[V:V + 3].copy(), contact, k, G, roller_inverse)
        # the robot frame turns with wphi (the linear part leaves this out)
        dv[0] += h * wz * vy
        dv[1] -= h * wz * vx
        for j in range(3):
            x_lin[V + j] += dv[j]
        tdv = np.dot(T, dv)
        for i in range(4):
            x_lin[E + i] -= (half * grip[i]) * tdv[i]
        if _traction_acts(x_lin, slipping, contact, grip, k, T, traction):
            _traction(h, x_lin, pose, slipping, contact, grip, blocked, k, T, m_diag,
                                 traction, slip_limit)
        vx, vy, wz = x_lin[V], x_lin[V + 1], x_lin[V + 2]
        px, py, pphi = pose[0], pose[1], pose[2]
        c, s = math.cos(pphi), math.sin(pphi)
        pose[0] = px + h * (c * vx - s * vy)
        pose[1] = py + h * (s * vx + c * vy)
        pose[2] = pphi + h * wz
        x[:] = x_lin


@register_jitable
def _roller_impulse(h: float, v: np.ndarray, contact: np.ndarray, k: np.ndarray, G: np.ndarray,
                    roller_inverse: np.ndarray) -> np.ndarray:
    """Velocity change by the rollers' Coulomb friction over ``h``: linear below the
    velocity band of sideways hub speed, integrated linearly implicitly there, so that it
    settles instead of chattering."""
    if k[FC_ROLLER] == 0.0:
        return np.zeros(3)
    scale, fc = k[ROLLER_SCALE], -k[FC_ROLLER]
    hub = np.dot(G, v)
    pattern = 0
    forces = np.empty(4)
    for i in range(4):
        r = hub[i] * scale
        if abs(r) < 1.0 and contact[i] > 0.0:
            pattern += 1 << i
        forces[i] = (fc * contact[i]) * _clip_unit(r)
    force = np.dot(G.T, forces)
    return np.dot(roller_inverse[pattern], h * force)


@register_jitable
def _traction_acts(x: np.ndarray, slipping: np.ndarray, contact: np.ndarray, grip: np.ndarray,
                   k: np.ndarray, T: np.ndarray, traction: np.ndarray) -> bool:
    """Whether ``_traction`` would change anything: a slipping contact on the floor, or a
    gripping one whose elastic torque is over the limit."""
    any_grip = False
    for i in range(4):
        if slipping[i] and contact[i] > 0.0:
            return True
        any_grip = any_grip or grip[i] != 0.0
    if not any_grip:
        return False
    tv = np.dot(T, x[V:V + 3].copy())
    for i in range(4):
        tau_c = k[K_C] * x[E + i] + k[C_C] * (x[OM_W + i] - tv[i])
        if grip[i] != 0.0 and abs(tau_c) > traction[i]:
            return True
    return False


@register_jitable
def _traction(h: float, x: np.ndarray, pose: np.ndarray, slipping: np.ndarray,
              contact: np.ndarray, grip: np.ndarray, blocked: np.ndarray, k: np.ndarray,
              T: np.ndarray, m_diag: np.ndarray, traction: np.ndarray, slip_limit: np.ndarray
              ) -> None:
    """The traction limit mu N r: a gripping contact whose elastic torque exceeds it
    starts to slip; a slipping one passes kinetic friction between wheel and platform (a
    set-valued impulse, so that it grips again once it can stop the relative motion)."""
    tv = np.dot(T, x[V:V + 3].copy())
    for i in range(4):
        tau_c = k[K_C] * x[E + i] + k[C_C] * (x[OM_W + i] - tv[i])
        if grip[i] != 0.0 and abs(tau_c) > traction[i]:
            slipping[i] = True
            x[E + i] = math.copysign(slip_limit[i], tau_c)
    for i in range(4):
        if not (slipping[i] and contact[i] > 0.0):
            continue
        t_i = T[i].copy()
        m_inv_v = t_i / m_diag
        inv_mass = np.dot(t_i, m_inv_v) + (0.0 if blocked[i] else 1.0 / k[J_W])
        slip = x[OM_W + i] - np.dot(t_i, x[V:V + 3].copy())
        impulse = h * traction[i]
        if abs(slip) <= impulse * inv_mass:      # friction can stop the sliding: grip again
            impulse = slip / inv_mass
            slipping[i] = False
            # the contact takes over what the drive train passes (the wheel is light)
            twist = x[TH_M + i] / k[GEAR] - x[TH_W + i]
            rate = x[OM_M + i] / k[GEAR] - x[OM_W + i]
            passed = k[K_D] * twist + k[C_D] * rate
            lim, e = slip_limit[i], passed / k[K_C]
            e = e if e < lim else lim                     # max(-lim, min(lim, e)), as the
            x[E + i] = e if e > -lim else -lim            # builtins (numba's may differ on ties)
        else:
            impulse = math.copysign(impulse, slip)
        dv = impulse * m_inv_v
        for j in range(3):
            x[V + j] += dv[j]
        if not blocked[i]:
            x[OM_W + i] -= impulse / k[J_W]
            x[TH_W + i] -= 0.5 * h * impulse / k[J_W]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        w0, w1, w2 = c * dv[0] - s * dv[1], s * dv[0] + c * dv[1], dv[2]
        pose[0] += 0.5 * h * w0
        pose[1] += 0.5 * h * w1
        pose[2] += 0.5 * h * w2
