"""A discrete-time simulation of one actuated axis under its controller: the logs a robot writes.

The plant is the axis effort model run forwards (validate/model.py),

    J qdd = tau - (viscous, Coulomb, per-direction and load-proportional friction,
                   offset, gravity, ripple),

integrated with a few second-order (Heun) sub-steps per control cycle, with stick-slip friction
(an axis at rest stays at rest while the drive stays within the breakaway
friction). The controller runs once a cycle on the encoder's count (an
incremental encoder truncates), its command is held over the cycle (a
zero-order hold: half a cycle of delay) after an actuator dead time and an
optional current-loop lag, and is clipped at the effort limit. The log holds
what a real one holds: time, the quantised position, the command as
commanded (after the clip), measurement noise on it, and the reference.

Controllers: a PID on the position error with a low-pass filtered D term and
optional gravity, friction and acceleration feed-forward (from the nominal
model, which need not be the plant); a cascade of a P position loop and a PI
velocity loop on the filtered encoder difference; or no loop at all (the
reference is the motion, the effort is the model's: a test rig, open loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from validate.data import AxisData
from validate.model import EffortModel

MAX_SUBSTEP = 5e-4        # [s] longest integration step inside a control cycle


@dataclass(frozen=True)
class Reference:
    """The reference position, velocity and acceleration at the control instants."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


@dataclass(frozen=True)
class Controller:
    """The loop's structure and gains; feed-forward terms use ``model`` (the nominal)."""

    kind: str = "pid"                 # "pid", "cascade" or "open_loop"
    kp: float = 0.0                   # pid: effort per rad; cascade: (rad/s) per rad
    ki: float = 0.0                   # pid: effort per rad s; cascade: effort per rad
    kd: float = 0.0                   # pid: effort per rad/s; cascade: velocity gain, effort per rad/s
    d_filter: float = 0.0             # [s] time constant of the D term's (velocity's) low-pass
    gravity_ff: bool = True
    friction_ff: bool = False
    accel_ff: bool = False
    limit: float = math.inf           # effort saturation (the command is clipped)
    model: EffortModel = EffortModel()


@dataclass(frozen=True)
class Rig:
    """What lies between the controller and the plant, and between the plant and the log."""

    resolution: float = 1e-4          # [rad per count] of the incremental encoder
    dead_cycles: int = 0              # actuator dead time [cycles]
    lag: float = 0.0                  # [s] first-order current-loop lag (0: none)
    effort_noise: float = 0.0         # std of the noise on the logged effort
    process_noise: float = 0.0        # std of a torque disturbance on the plant, per cycle
    effort_quantum: float = 0.0       # resolution of the logged effort (0: none)
    stiction: float = 1.0             # breakaway friction over Coulomb friction


@dataclass(frozen=True)
class Simulated:
    """A simulated log and what no log has: the true states and the noise put on the effort."""

    data: AxisData
    q: np.ndarray                     # true position at the control instants
    qd: np.ndarray                    # true velocity
    applied: np.ndarray               # effort acting on the plant over each cycle
    noise: np.ndarray                 # logged effort minus the command's own value
    saturated: float                  # share of cycles at the effort limit
    tracking_rms: float               # rms of reference minus true position


def truth_delay(rig: Rig, fs: float, controller: Controller) -> float:
    """The delay the effort model needs for this rig: dead time, the hold's half cycle, the lag
    (open loop: the dead time only, the rig's effort being the model's at the sample)."""
    if controller.kind == "open_loop":
        return rig.dead_cycles / fs
    return (rig.dead_cycles + 0.5) / fs + rig.lag


def _friction_level(m: EffortModel, direction: float, gravity: float) -> float:
    """Coulomb friction magnitude in ``direction`` (+1 or -1) at a gravity effort."""
    side = m.coulomb_pos if direction > 0 else m.coulomb_neg
    return m.coulomb + side + m.load_friction * abs(gravity)


def simulate(plant: EffortModel, reference: Reference, controller: Controller, rig: Rig,
             seed: int = 0, name: str = "closed-loop") -> Simulated:
    """Run the loop over the reference; ``plant`` is the truth (its ``delay`` is ignored:
    the rig's dead time, hold and lag make the delay)."""
    t = reference.t
    n = t.size
    dt = float(t[1] - t[0])
    rng = np.random.default_rng(seed)
    subs = max(2, math.ceil(dt / MAX_SUBSTEP))
    h = dt / subs
    meas_noise = rng.normal(0.0, rig.effort_noise, n) if rig.effort_noise else np.zeros(n)
    proc_noise = rng.normal(0.0, rig.process_noise, n) if rig.process_noise else np.zeros(n)
    enc_zero = float(rng.uniform(0.0, 1.0))    # where the counts flip, relative to the grid
    lag_decay = math.exp(-h / rig.lag) if rig.lag > 0 else 0.0

    J = plant.inertia
    grav_a, grav_p = plant.gravity_amplitude, plant.gravity_phase
    rip_a, rip_p = plant.ripple_amplitude, plant.ripple_phase
    rip_k = 2.0 * math.pi / plant.ripple_period if plant.ripple_period > 0 else 0.0
    visc_pos = plant.viscous + plant.viscous_pos
    visc_neg = plant.viscous + plant.viscous_neg
    ff = controller.model
    res = rig.resolution

    q = float(reference.q[0])
    v = 0.0
    tau = 0.0
    integral = 0.0
    d_state = 0.0
    vel_state = 0.0
    prev_e = 0.0
    prev_y: float | None = None
    pending = [0.0] * rig.dead_cycles          # commands on their way to the actuator

    log_q = np.empty(n)
    log_u = np.empty(n)
    true_q = np.empty(n)
    true_qd = np.empty(n)
    applied = np.empty(n)
    at_limit = 0
    open_loop = controller.kind == "open_loop"

    for k in range(n):
        true_q[k], true_qd[k] = q, v
        # the count truncates; its zero is set so that the reading is right on average (a
        # homed encoder), not half a count behind
        y = res * (math.floor(q / res + enc_zero) - enc_zero + 0.5)
        r, rd, rdd = float(reference.q[k]), float(reference.qd[k]), float(reference.qdd[k])
        if open_loop:
            u = 0.0
        else:
            u = 0.0
            if controller.gravity_ff:
                u += ff.offset + ff.gravity_amplitude * math.cos(r + ff.gravity_phase)
            if controller.friction_ff and rd != 0.0:
                u += math.copysign(ff.coulomb, rd) + ff.viscous * rd
            if controller.accel_ff:
                u += ff.inertia * rdd
            e = r - y
            if controller.kind == "pid":
                alpha = controller.d_filter / (controller.d_filter + dt)
                d_state = alpha * d_state + (1.0 - alpha) * (e - prev_e) / dt if k else 0.0
                prev_e = e
                u_fb = controller.kp * e + integral + controller.kd * d_state
            else:  # cascade: P on position, PI on the filtered encoder difference
                alpha = controller.d_filter / (controller.d_filter + dt)
                raw_v = (y - prev_y) / dt if prev_y is not None else 0.0
                vel_state = alpha * vel_state + (1.0 - alpha) * raw_v
                prev_y = y
                ve = controller.kp * e + rd - vel_state
                u_fb = controller.kd * ve + integral
                e = ve
            u_total = u + u_fb
            if abs(u_total) >= controller.limit:
                at_limit += 1
                u = math.copysign(controller.limit, u_total)
                # conditional integration: the integrator does not wind up against the limit
                if e * u_total < 0:
                    integral += controller.ki * e * dt
            else:
                u = u_total
                integral += controller.ki * e * dt
        log_q[k] = y
        log_u[k] = u
        pending.append(u)
        command = pending.pop(0)
        applied[k] = command
        disturbance = float(proc_noise[k])
        if open_loop:
            # the rig makes the plant follow the reference; its effort is the model's
            q, v = (float(reference.q[k + 1]), float(reference.qd[k + 1])) if k + 1 < n else (q, v)
            continue
        for _ in range(subs):
            start_tau = tau
            tau = command + (tau - command) * lag_decay if lag_decay else command
            base = 0.5 * (start_tau + tau) + disturbance - plant.offset if lag_decay else \
                tau + disturbance - plant.offset
            # Heun's method (second order: an explicit Euler velocity would lag half a step)
            gravity = grav_a * math.cos(q + grav_p) if grav_a else 0.0
            drive = base - gravity - (rip_a * math.sin(rip_k * q + rip_p) if rip_a else 0.0)
            if v == 0.0:
                s = 1.0 if drive > 0 else -1.0
                if abs(drive) <= rig.stiction * _friction_level(plant, s, gravity):
                    continue
            else:
                s = 1.0 if v > 0 else -1.0
            visc = visc_pos if s > 0 else visc_neg
            a1 = (drive - s * _friction_level(plant, s, gravity) - visc * v) / J
            v1 = v + h * a1
            if v1 * s < 0.0:
                q += 0.5 * h * v   # friction stops the axis within the step; it breaks away
                v = 0.0            # again when the drive exceeds the breakaway friction
                continue
            q1 = q + 0.5 * h * (v + v1)
            gravity1 = grav_a * math.cos(q1 + grav_p) if grav_a else 0.0
            drive1 = base - gravity1 - (rip_a * math.sin(rip_k * q1 + rip_p) if rip_a else 0.0)
            a2 = (drive1 - s * _friction_level(plant, s, gravity1) - visc * v1) / J
            v_new = v + 0.5 * h * (a1 + a2)
            if v_new * s < 0.0:
                v_new = 0.0
            q += 0.5 * h * (v + v_new)
            v = v_new

    if open_loop:
        from validate.basis import predict
        from validate.derivatives import States
        ones = np.ones(n, dtype=bool)
        exact = States(t=t, u=np.zeros(n), q=reference.q, qd=reference.qd, qdd=reference.qdd,
                       eps=np.zeros(n), valid=ones, segments=(slice(0, n),), windows=(1,),
                       max_delay=0.0)
        model_u = predict(replace(plant, delay=0.0), exact)
        shift = rig.dead_cycles
        log_u = np.concatenate([model_u[shift:], np.full(shift, model_u[-1])]) - proc_noise
        applied = log_u.copy()
        true_q, true_qd = reference.q.copy(), reference.qd.copy()
        log_q = res * (np.floor(reference.q / res + enc_zero) - enc_zero + 0.5)
    logged = log_u + meas_noise
    if rig.effort_quantum:
        logged = rig.effort_quantum * np.round(logged / rig.effort_quantum)
    noise = logged - log_u - proc_noise
    data = AxisData(t=t, u=logged, q=log_q, r=reference.q, name=name)
    return Simulated(data, true_q, true_qd, applied, noise, at_limit / n,
                     float(np.sqrt(np.mean((reference.q - true_q) ** 2))))
