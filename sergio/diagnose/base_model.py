"""The base's nominal effort along a measured motion: inverse dynamics with compliant drive trains.

In robot coordinates (``x = pinv(T) theta_wheels`` from the motor encoders, the
nominal kinematics ``T`` of thesis eq. 2.2) the mecanum base's linear part
splits into three independent chains (``T^T T`` is diagonal), each

    motor side (measured) --drive spring k_d, c_d-- wheels --contact k_c, c_c-- platform

with the generalised masses of ``sergio.models.base``. The motor side follows the
log, so the chain's wheel and platform are simulated, driven by the measured
motor position, and the motor-side effort it needs is

    F = (m_m s^2 + b_m s) X_m + F_spring + F_motor friction,
    F_spring = Zm X_m (D - Zm P)/D + Zm P/D F_wheel + Zm Zc/D F_platform,

(Zm = c_d s + k_d, Zc = c_c s + k_c, P = M s^2 + b_r s + Zc, D = (m_w s^2 + Zm + Zc) P - Zc^2,
b_r the rollers' viscous friction),
friction and the frame's Coriolis terms entering as known forces computed from
the measured velocities. A wheel-radius error rho = r_true / r_nominal scales the
platform side: its mass by rho^2, its friction by rho. Both sides are seen
through the same low-pass L (Butterworth, a third of the residual rate), so no
numerical differentiation is needed and the residual can be decimated to about
white samples. Where friction sticks (a wheel or a roller at rest, a start, a
stop) its force is unknown: those samples are not used, and after every such
event the unknown state of the wheels and platform is a nuisance: its free
response (four columns per direction) is fitted along with every model.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import signal

RESIDUAL_RATE = 50.0      # [Hz] rate of the fitted residual samples
CUTOFF_SHARE = 0.5        # low-pass cut-off over that rate (Nyquist of the rows)
WHEEL_EPS = 0.05          # [rad/s] wheel speed below which a wheel counts as standing
HUB_EPS = 0.01            # [m/s] sideways hub speed below which the rollers stick
MOVE_EPS = (0.02, 0.02, 0.05)   # [m/s, m/s, rad/s] a direction moves above this
EVENT_GUARD = 0.1         # [s] samples this close to an event are not used
EVENT_MERGE = 0.05        # [s] events closer than this are one event
EVENT_SPAN = 20.0         # [s] a nuisance free response is followed at most this long


@dataclass(frozen=True)
class Constants:
    """The nominal base, per robot direction (x, y, phi) where it applies."""

    T: np.ndarray          # 4 x 3 kinematics (nominal radius)
    G: np.ndarray          # 4 x 3 sideways hub velocities
    TT: np.ndarray         # diag(T^T T)
    n: float
    J_m: float
    J_w: float
    k_d: float
    c_d: float
    b_m: float
    fc_m: float
    k_c: float
    c_c: float
    fc_roll: float
    fc_roller: float
    b_roller: float
    v_eps: float
    platform: np.ndarray   # [M, M, I]
    damping: np.ndarray    # roller viscous friction on the platform, diag(G^T b G)
    air: bool


def constants(plant) -> Constants:
    """Read the nominal constants from a ``sergio.models.base.MecanumBase``."""
    T = np.asarray(plant.T, dtype=float)
    return Constants(T=T, G=np.asarray(plant.G, dtype=float), TT=np.diag(T.T @ T).copy(),
                     n=float(plant.n), J_m=float(plant.J_m), J_w=float(plant.J_w),
                     k_d=float(plant.k_d), c_d=float(plant.c_d), b_m=float(plant.b_m),
                     fc_m=float(plant.fc_m), k_c=float(plant.k_c), c_c=float(plant.c_c),
                     fc_roll=float(plant.fc_roll), fc_roller=float(plant.fc_roller),
                     b_roller=float(plant.b_roller), v_eps=float(plant.v_eps),
                     platform=np.array([plant.mass, plant.mass, plant.inertia], dtype=float),
                     damping=float(plant.b_roller) * np.diag(np.asarray(plant.G).T @ np.asarray(plant.G)),
                     air=bool(plant.air))


@dataclass(frozen=True)
class Motion:
    """The measured motion in robot coordinates and what the model needs of it."""

    t: np.ndarray
    fs: float
    x: np.ndarray          # N x 3 motor-side position (robot coordinates), 0 at the start
    xd: np.ndarray         # N x 3 velocity
    wd: np.ndarray         # N x 4 wheel speeds [rad/s]
    events: np.ndarray     # sample indices where some friction sticks or slips
    usable: np.ndarray     # N x 3 samples where every friction force is known
    rows: np.ndarray       # indices of the decimated residual samples
    log_fs: float          # the log's own rate (it may have been brought to the bus rate)


def _savgol(x: np.ndarray, fs: float, deriv: int) -> np.ndarray:
    # 40 ms: the velocities only decide friction signs and the roller and Coriolis forces
    window = min(max(5, int(round(0.04 * fs)) | 1), x.shape[0] - 1 + x.shape[0] % 2)
    return signal.savgol_filter(x, window, min(3, window - 2), deriv=deriv, delta=1.0 / fs,
                                axis=0, mode="interp")


def _cutoff(log_fs: float) -> float:
    return min(CUTOFF_SHARE * RESIDUAL_RATE, 0.25 * log_fs)


def motion(t: np.ndarray, wheels: np.ndarray, c: Constants, log_fs: float | None = None) -> Motion:
    """Robot-space motion, stick/slip events and usable samples from the wheel angles."""
    fs = 1.0 / float(np.median(np.diff(t)))
    log_fs = fs if log_fs is None else log_fs
    pinv = np.linalg.pinv(c.T)
    x = (wheels - wheels[0]) @ pinv.T
    xd = _savgol(x, fs, 1)
    wd = xd @ c.T.T
    hub = xd @ c.G.T
    states = [np.sign(wd) * (np.abs(wd) > WHEEL_EPS)]
    if not c.air:
        states.append(np.sign(hub) * (np.abs(hub) > HUB_EPS))
    moving = np.abs(xd) > np.array(MOVE_EPS)
    state = np.column_stack(states)
    change = np.nonzero(np.any(np.diff(state, axis=0) != 0, axis=1))[0] + 1
    events: list[int] = []
    for e in change:
        if not events or t[e] - t[events[-1]] > EVENT_MERGE:
            events.append(int(e))
    events_arr = np.array(events, dtype=int)
    near = np.zeros(t.size, dtype=bool)
    for e in events_arr:
        near |= np.abs(t - t[e]) <= EVENT_GUARD
    wheels_rolling = np.all(np.abs(wd) > WHEEL_EPS, axis=1)
    rollers = np.all(np.abs(hub) > HUB_EPS, axis=1) if not c.air else np.ones(t.size, dtype=bool)
    usable = np.zeros((t.size, 3), dtype=bool)
    for i in range(3):
        need_rollers = rollers if (i > 0 and not c.air) else True
        usable[:, i] = moving[:, i] & wheels_rolling & need_rollers & ~near
    # the filters start from rest: skip their settling at the start of the log
    usable[t - t[0] < 0.5] = False
    # rows at twice the low-pass cut-off: about independent samples of the filtered residual
    step = max(1, int(round(fs / (2.0 * _cutoff(log_fs)))))
    return Motion(t, fs, x, xd, wd, events_arr, usable, np.arange(0, t.size, step), log_fs)


def cutoff(m: Motion) -> float:
    """Low-pass cut-off [Hz] of both sides (a quarter of the log rate at most)."""
    return _cutoff(m.log_fs)


def _lowpass(fc: float) -> tuple[np.ndarray, np.ndarray]:
    w = 2.0 * np.pi * fc
    return np.array([w * w]), np.array([1.0, np.sqrt(2.0) * w, w * w])


@lru_cache(maxsize=512)
def _sos(num: tuple[float, ...], den: tuple[float, ...], fs: float, fc: float) -> np.ndarray:
    ln, ld = _lowpass(fc)
    n, d = np.polymul(ln, num), np.polymul(ld, den)
    z, p, k = signal.tf2zpk(np.trim_zeros(n, "f"), d)
    return signal.zpk2sos(*signal.bilinear_zpk(z, p, k, fs))


def filtered(num: np.ndarray, den: np.ndarray, u: np.ndarray, fs: float, fc: float,
             steady: bool = False) -> np.ndarray:
    """``L(s) num(s)/den(s)`` applied to ``u`` (bilinear, second-order sections)."""
    sos = _sos(tuple(np.atleast_1d(num).tolist()), tuple(np.atleast_1d(den).tolist()), fs, fc)
    zi = signal.sosfilt_zi(sos) * u[0] if steady else None
    out = signal.sosfilt(sos, u, zi=zi)
    return out[0] if steady else out


@dataclass(frozen=True)
class Chain:
    """Transfer functions of one direction's chain (polynomials in s, highest power first)."""

    hx: tuple[np.ndarray, np.ndarray]     # motor position -> motor-side effort
    hw: tuple[np.ndarray, np.ndarray]     # wheel-side force -> effort
    hp: tuple[np.ndarray, np.ndarray]     # platform-side force -> effort


def chain(c: Constants, i: int, stiffness: float, rho: float) -> Chain:
    """The chain of direction ``i`` with drive stiffness ``stiffness`` and radius ratio ``rho``."""
    tt = c.TT[i]
    mm, bm = c.n ** 2 * c.J_m * tt, c.n ** 2 * c.b_m * tt
    zm = np.array([c.c_d, stiffness]) * tt
    mw = c.J_w * tt
    if c.air:
        d = np.polyadd([mw, 0.0, 0.0], zm)
        hx = np.polyadd(np.polymul([mm, bm, 0.0], d), np.polymul(zm, np.polysub(d, zm)))
        return Chain((hx, d), (np.zeros(1), np.ones(1)), (np.zeros(1), np.ones(1)))
    zc = np.array([c.c_c, c.k_c]) * tt
    p = np.polyadd([c.platform[i] * rho ** 2, c.damping[i] * rho ** 2, 0.0], zc)
    w = np.polyadd(np.polyadd([mw, 0.0, 0.0], zm), zc)
    d = np.polysub(np.polymul(w, p), np.polymul(zc, zc))
    hx = np.polyadd(np.polymul([mm, bm, 0.0], d), np.polymul(zm, np.polysub(d, np.polymul(zm, p))))
    return Chain((hx, d), (np.polymul(zm, p), d), (np.polymul(zm, zc), d))


def friction_inputs(m: Motion, c: Constants, rho: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Known forces (N x 3 each) from the measured velocities: motor side, wheel side, platform."""
    sign = np.clip(m.wd / WHEEL_EPS, -1.0, 1.0)
    motor = c.n * (c.fc_m * sign) @ c.T
    if c.air:
        return motor, np.zeros_like(motor), np.zeros_like(motor)
    wheel = (c.fc_roll * sign) @ c.T
    hub = rho * (m.xd @ c.G.T)
    roller = c.fc_roller * np.clip(hub / c.v_eps, -1.0, 1.0)     # its viscous part is in P
    v = m.xd
    # the robot frame turns: M dv/dt = F + M [w vy, -w vx, 0], a known force on the platform
    coriolis = np.column_stack([v[:, 2] * v[:, 1], -v[:, 2] * v[:, 0], np.zeros(v.shape[0])])
    platform = rho * roller @ c.G - rho ** 2 * c.platform * coriolis
    return motor, wheel, platform


def model_effort(m: Motion, c: Constants, stiffness: float, rho: float) -> np.ndarray:
    """The nominal motor-side effort (N x 3) along the motion, low-passed."""
    fc = cutoff(m)
    motor, wheel, platform = friction_inputs(m, c, rho)
    out = np.zeros_like(m.x)
    for i in range(3):
        ch = chain(c, i, stiffness, rho)
        out[:, i] = (filtered(*ch.hx, m.x[:, i], m.fs, fc)
                     + filtered(np.ones(1), np.ones(1), motor[:, i], m.fs, fc))
        if not c.air:
            out[:, i] += (filtered(*ch.hw, wheel[:, i], m.fs, fc)
                          + filtered(*ch.hp, platform[:, i], m.fs, fc))
    return out


def measured_effort(m: Motion, effort: np.ndarray, delay: float) -> np.ndarray:
    """The logged effort (N x 3) shifted by ``delay`` (it acts that much later), low-passed."""
    fc = cutoff(m)
    shifted = np.column_stack([np.interp(m.t - delay, m.t, effort[:, i]) for i in range(3)])
    return np.column_stack([filtered(np.ones(1), np.ones(1), shifted[:, i], m.fs, fc, steady=True)
                            for i in range(3)])


def nuisance(m: Motion, c: Constants, i: int, stiffness: float, rho: float) -> np.ndarray:
    """Free-response columns of direction ``i`` after every event, at the residual rows."""
    if c.air or m.events.size == 0:
        return np.zeros((m.rows.size, 0))
    ch = chain(c, i, stiffness, rho)
    # followed until the slowest mode has decayed to 1e-3 (the platform's bounce on the
    # drive trains is lightly damped: seconds)
    decay = float(np.min(np.abs(np.real(np.roots(ch.hw[1])))))
    span = min(m.t.size, int(min(EVENT_SPAN, 7.0 / max(decay, 1e-3)) * m.fs))
    impulse = np.zeros(span)
    impulse[0] = m.fs
    responses = []
    for num, den in (ch.hw, ch.hp):
        responses.append(filtered(num, den, impulse, m.fs, cutoff(m)))
        responses.append(filtered(np.polymul(num, [1.0, 0.0]), den, impulse, m.fs, cutoff(m)) / m.fs)
    cols = []
    lag = int(round(EVENT_GUARD * m.fs))
    ends = np.append(m.events[1:], m.t.size)
    for e, end in zip(m.events, ends):
        # the friction error is spread over the transition: responses from its start and
        # end; each lasts until the next event, whose own free response takes over then
        for start in (e - lag, e + lag):
            offset = m.rows - max(start, 0)
            inside = (offset >= 0) & (offset < span) & (m.rows < end + lag)
            if not inside.any():
                continue
            for resp in responses:
                col = np.zeros(m.rows.size)
                col[inside] = resp[offset[inside]]
                cols.append(col)
    return np.column_stack(cols) if cols else np.zeros((m.rows.size, 0))
