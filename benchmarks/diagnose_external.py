"""An independent check of `diagnose axis`: closed-loop logs no one on the tool's side generated.

The generator here was written from the physics and from docs/diagnose.md only (the input
CSV, MODEL.yaml, the causes table and the JSON report), without reading the project's own
log generators or scoring. One case is one rotary arm joint with gravity:

- plant: ``J qdd = u_applied - (b qd + friction(qd) + A cos(q + phi) + hidden)``, the
  Coulomb step smoothed by ``tanh(qd / 1e-3)``, integrated by RK4 with the command held over
  each log period (zero-order hold), at least 10 steps a period (more when the smoothed
  friction is stiff: h * lambda <= 2);
- controller at the log rate on the *quantised* position: PID on the position error, its D
  term low-passed (first order at 5-10 times the bandwidth), gravity feed-forward with the
  NOMINAL gravity, clipped at 1.5-3 times the peak effort the reference needs, conditional
  integration as anti-windup;
- sensing: incremental encoder, 1e-4..5e-4 rad a count (log-uniform); rate 500, 1000 or
  2000 Hz; white noise of 0.2-1 % of the rms effort on the logged effort (the plant gets the
  clean command); the logged effort is the command after saturation, logged at the sample it
  was computed (so, as on a robot, it acts over the following period: an inherent half
  sample the nominal model does not have);
- known actuator delay: in 30 % of the cases the command acts 1 or 2 samples later, and the
  nominal MODEL.yaml has that delay (`delay: k / fs`), so it is not a finding; otherwise both
  are 0;
- reference: minimum-jerk point-to-point moves with dwells, a sum of 2-4 sines with a smooth
  start and stop, or both; both directions, standstill at the ends, 0.5-2 rad from a centre
  in [-1, 1] rad, 10-30 s; the validation log (``--validate``) is a second simulation of the
  same rig with another reference (10-20 s);
- one hidden effect per case (or none), its rms effort 10-40 % of the dominant load term
  (the largest rms of J rdd, b rd, c sign(rd), A cos(r + phi) along the reference), in the
  docs' causes and conventions: offset, coulomb_friction, viscous_friction,
  asymmetric_friction (one direction's Coulomb level raised), load_proportional_friction,
  gravity_error (amplitude; and, as kind ``centre_of_mass``, the phase), inertia_error,
  time_delay (3 samples of actuator delay beyond the nominal's), position_ripple.

Scoring from the JSON report: a case is a *hit* when a (not absorbed) finding names the
hidden cause, *top* when it is the first finding, *confound* when no finding names it but a
finding lists it in ``not_separable_from`` / ``confounded_with`` and the pair is one the docs
document (offset / asymmetric friction, inertia / delay, centre of mass / offset,
load-proportional / Coulomb friction). A clean case is a *false alarm* when a finding has a
held-out gain >= 0.15, or there are findings and the validation gain is >= 0.15; any
finding at all is counted too (the docs' own, stricter definition).

    python benchmarks/diagnose_external.py --cases 3 --seed 1 --json /tmp/external_run.json
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import sys
import tempfile
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

EPS_VELOCITY = 1e-3          # rad/s, the Coulomb step's smoothing
RATES = (500.0, 1000.0, 2000.0)
FALSE_ALARM_GAIN = 0.15
# "sized": the docs' own tolerances (the correction within 20 %, the gravity phase within
# 0.02 rad, the delay within 2 samples); a ripple also needs its period within 2 %
TOLERANCE = {"rel": 0.2, "rad": 0.02, "samples": 2.0}
RIPPLE_PERIOD_TOLERANCE = 0.02
# The logged command u_k (computed from q_k at t_k) acts over [t_k, t_k + T) (plus the known
# delay): on average half a sample after it is logged. In the model's convention (u(t) is the
# model at the states at t + delay) that is a delay of T / 2 the clean plant has. By default
# MODEL.yaml holds only the whole samples and the tool is told the effort is a held command
# (``--hold tool``, its default ``--effort command``: it adds the half sample itself and
# reports delays net of it); ``--hold nominal`` puts the half sample in MODEL.yaml and runs
# ``--effort measured``; ``--hold none`` does neither, and the tool then finds it.
HOLD = 0.5

# kind -> the cause the report should name
KINDS = {
    "offset": "offset",
    "coulomb_friction": "coulomb_friction",
    "viscous_friction": "viscous_friction",
    "asymmetric_friction": "asymmetric_friction",
    "load_proportional_friction": "load_proportional_friction",
    "gravity_error": "gravity_error",
    "centre_of_mass": "gravity_error",
    "inertia_error": "inertia_error",
    "time_delay": "time_delay",
    "position_ripple": "position_ripple",
}
# the confound pairs docs/diagnose.md documents (accepted only if the report says so)
DOCUMENTED_PAIRS = [
    {"offset", "asymmetric_friction"},
    {"inertia_error", "time_delay"},
    {"gravity_error", "offset"},
    {"load_proportional_friction", "coulomb_friction"},
]


# ---------------------------------------------------------------- the plant and its loop

def _kernel(r, dt, nsub, delay, p, ctrl, res, enc_off, q0):
    """Closed loop over len(r) log samples; returns measured q, logged command, true q, qd.

    p: J, b, c_pos, c_neg, offset, A, phi, load_friction, rip_amp, rip_period, rip_phase, eps
    ctrl: Kp, Ki, Kd, d_pole (a of the D filter), umax, A_nom, phi_nom
    """
    n = r.shape[0]
    qm_log = np.empty(n)
    u_log = np.empty(n)
    q_log = np.empty(n)
    qd_log = np.empty(n)
    J, b, cp, cn, off, A, phi, lf, ra, rp, rph, eps = (p[0], p[1], p[2], p[3], p[4], p[5],
                                                       p[6], p[7], p[8], p[9], p[10], p[11])
    Kp, Ki, Kd, a, umax, An, phin = ctrl[0], ctrl[1], ctrl[2], ctrl[3], ctrl[4], ctrl[5], ctrl[6]
    q = q0
    qd = 0.0
    integ = 0.0
    dfilt = 0.0
    e_prev = 0.0
    h = dt / nsub
    two_pi = 2.0 * math.pi
    for k in range(n):
        qm = res * math.floor((q - enc_off) / res) + enc_off
        e = r[k] - qm
        if k == 0:
            e_prev = e
        draw = (e - e_prev) / dt
        dfilt = a * dfilt + (1.0 - a) * draw
        e_prev = e
        integ_new = integ + Ki * e * dt
        u = Kp * e + integ_new + Kd * dfilt + An * math.cos(qm + phin)
        if u > umax:
            u = umax
            if e < 0.0:
                integ = integ_new
        elif u < -umax:
            u = -umax
            if e > 0.0:
                integ = integ_new
        else:
            integ = integ_new
        qm_log[k] = qm
        u_log[k] = u
        q_log[k] = q
        qd_log[k] = qd
        ua = u_log[k - delay] if k >= delay else u_log[0]
        for _ in range(nsub):
            # RK4 on (q, qd) with the held command
            x1, v1 = q, qd
            a1 = (ua - _load(x1, v1, b, cp, cn, off, A, phi, lf, ra, rp, rph, eps, two_pi)) / J
            x2, v2 = q + 0.5 * h * v1, qd + 0.5 * h * a1
            a2 = (ua - _load(x2, v2, b, cp, cn, off, A, phi, lf, ra, rp, rph, eps, two_pi)) / J
            x3, v3 = q + 0.5 * h * v2, qd + 0.5 * h * a2
            a3 = (ua - _load(x3, v3, b, cp, cn, off, A, phi, lf, ra, rp, rph, eps, two_pi)) / J
            x4, v4 = q + h * v3, qd + h * a3
            a4 = (ua - _load(x4, v4, b, cp, cn, off, A, phi, lf, ra, rp, rph, eps, two_pi)) / J
            q = q + h * (v1 + 2.0 * v2 + 2.0 * v3 + v4) / 6.0
            qd = qd + h * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0
    return qm_log, u_log, q_log, qd_log


def _load(q, qd, b, cp, cn, off, A, phi, lf, ra, rp, rph, eps, two_pi):
    """Everything the actuator works against: viscous, (per-direction) Coulomb, offset,
    gravity, load-proportional friction, ripple."""
    s = math.tanh(qd / eps)
    grav = A * math.cos(q + phi)
    f = b * qd + off + grav + lf * abs(grav) * s
    if s > 0.0:
        f += cp * s
    else:
        f += cn * s
    if ra != 0.0:
        f += ra * math.sin(two_pi * q / rp + rph)
    return f


try:  # numba is a project dependency; fall back to plain Python (slow) without it
    from numba import njit
    _load = njit(cache=False)(_load)
    _kernel = njit(cache=False)(_kernel)
except ImportError:  # pragma: no cover
    pass


# ---------------------------------------------------------------- references

def _min_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s ** 3 * (10.0 - 15.0 * s + 6.0 * s * s)


def _smoothstep(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    return _min_jerk((t - t0) / (t1 - t0))


def reference(rng: np.random.Generator, t: np.ndarray, kind: str | None = None) -> tuple[np.ndarray, str]:
    """A smooth reference over ``t``: point-to-point, sines or both, with standstill at the ends."""
    kind = kind or str(rng.choice(["p2p", "sines", "mixed"], p=[0.4, 0.35, 0.25]))
    duration = t[-1]
    centre = rng.uniform(-1.0, 1.0)
    amp = rng.uniform(0.5, 2.0)
    rest0, rest1 = rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)
    r = np.full_like(t, centre)
    if kind in ("p2p", "mixed"):
        vmax = rng.uniform(1.0, 4.0)
        now, pos, side = rest0, centre, rng.choice([-1.0, 1.0])
        while True:
            target = centre + side * amp * rng.uniform(0.3, 1.0)
            side = -side if rng.random() < 0.85 else side
            dist = abs(target - pos)
            if dist < 0.05:
                continue
            tm = max(0.4, 1.875 * dist / vmax)
            if now + tm > duration - rest1:
                break
            r += (target - pos) * _min_jerk((t - now) / tm)
            pos, now = target, now + tm + rng.uniform(0.1, 1.0)
        if kind == "mixed":
            amp *= 0.3
    if kind in ("sines", "mixed"):
        k = int(rng.integers(2, 5))
        f = rng.uniform(0.08, 0.6, k)
        ph = rng.uniform(0, 2 * np.pi, k)
        w = rng.uniform(0.3, 1.0, k)
        s = (w[:, None] * np.sin(2 * np.pi * f[:, None] * t[None, :] + ph[:, None])).sum(0)
        ramp = rng.uniform(1.0, 2.0)
        env = _smoothstep(t, rest0, rest0 + ramp) * (1.0 - _smoothstep(t, duration - rest1 - ramp,
                                                                          duration - rest1))
        s = s - s[np.searchsorted(t, rest0)]    # start from rest at the centre
        s *= env
        peak = np.max(np.abs(s))
        r += amp * s / peak if peak > 0 else 0.0
    return r, kind


# ---------------------------------------------------------------- a case

@dataclass
class Rig:
    fs: float
    res: float
    inertia: float
    viscous: float
    coulomb: float
    g_amp: float
    g_phase: float
    known_delay: int            # samples, in the plant and in MODEL.yaml
    bandwidth_hz: float
    damping: float
    d_filter_ratio: float
    sat_factor: float
    noise_frac: float
    duration: float
    duration_validate: float
    seed: int

    def nominal_model(self, hold: bool = True) -> dict[str, Any]:
        """MODEL.yaml: the nominal parameters and the known delay; with ``hold`` also the
        half sample by which a held command leads the logged motion (see HOLD)."""
        return {"inertia": self.inertia, "viscous": self.viscous, "coulomb": self.coulomb,
                "offset": 0.0, "gravity": {"amplitude": self.g_amp, "phase": self.g_phase},
                "delay": (self.known_delay + (HOLD if hold else 0.0)) / self.fs}


@dataclass
class Truth:
    """The plant actually simulated (totals, in the docs' conventions)."""
    inertia: float
    viscous: float
    coulomb_pos: float
    coulomb_neg: float
    offset: float = 0.0
    g_amp: float = 0.0
    g_phase: float = 0.0
    load_friction: float = 0.0
    ripple_amplitude: float = 0.0
    ripple_period: float = 1.0
    ripple_phase: float = 0.0
    delay: int = 0               # samples of actuator delay

    def array(self) -> np.ndarray:
        return np.array([self.inertia, self.viscous, self.coulomb_pos, self.coulomb_neg, self.offset,
                         self.g_amp, self.g_phase, self.load_friction, self.ripple_amplitude,
                         self.ripple_period, self.ripple_phase, EPS_VELOCITY])


@dataclass
class Case:
    name: str
    kind: str                    # a KINDS key or "clean"
    rig: Rig
    truth: Truth
    fraction: float              # the hidden effect's rms over the dominant term's
    dominant: str
    reference_kinds: list[str] = field(default_factory=list)
    saturated_share: float = 0.0
    tracking_rms: float = 0.0
    hold: str = "tool"           # who accounts for the held command's half sample (HOLD)


def draw_rig(rng: np.random.Generator, seed: int) -> Rig:
    return Rig(
        fs=float(rng.choice(RATES)),
        res=float(np.exp(rng.uniform(np.log(1e-4), np.log(5e-4)))),
        inertia=rng.uniform(0.02, 0.2), viscous=rng.uniform(0.05, 0.5),
        coulomb=rng.uniform(0.1, 0.6), g_amp=rng.uniform(0.5, 4.0),
        g_phase=rng.uniform(-0.3, 0.3),
        known_delay=int(rng.choice([1, 2])) if rng.random() < 0.3 else 0,
        bandwidth_hz=rng.uniform(3.0, 8.0), damping=rng.uniform(0.7, 1.0),
        d_filter_ratio=rng.uniform(5.0, 10.0), sat_factor=rng.uniform(1.5, 3.0),
        noise_frac=rng.uniform(0.002, 0.01),
        duration=rng.uniform(10.0, 30.0), duration_validate=rng.uniform(10.0, 20.0), seed=seed)


def _terms(rig: Rig, r: np.ndarray) -> dict[str, np.ndarray]:
    """The nominal load terms along the reference."""
    dt = 1.0 / rig.fs
    rd = np.gradient(r, dt)
    rdd = np.gradient(rd, dt)
    return {"inertia": rig.inertia * rdd, "viscous": rig.viscous * rd,
            "coulomb": rig.coulomb * np.tanh(rd / EPS_VELOCITY),
            "gravity": rig.g_amp * np.cos(r + rig.g_phase), "rd": rd, "rdd": rdd}


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def hide(rng: np.random.Generator, kind: str, rig: Rig, r: np.ndarray) -> tuple[Truth, float, str]:
    """The true plant for ``kind``: the nominal one plus one hidden effect of 10-40 % of the
    dominant load term's rms (returns the truth, the achieved fraction, the dominant term)."""
    tr = Truth(rig.inertia, rig.viscous, rig.coulomb, rig.coulomb, 0.0, rig.g_amp, rig.g_phase,
               delay=rig.known_delay)
    terms = _terms(rig, r)
    levels = {k: _rms(terms[k]) for k in ("inertia", "viscous", "coulomb", "gravity")}
    dominant = max(levels, key=levels.get)
    if kind == "clean":
        return tr, 0.0, dominant
    m = rng.uniform(0.1, 0.4) * levels[dominant]
    sign = float(rng.choice([-1.0, 1.0]))
    rd, rdd = terms["rd"], terms["rdd"]
    moving = np.tanh(rd / EPS_VELOCITY)
    effect = None
    if kind == "offset":
        tr.offset = sign * m
    elif kind == "coulomb_friction":
        dc = m / _rms(moving)
        if sign < 0 and rig.coulomb - dc < 0.2 * rig.coulomb:
            sign = 1.0
        tr.coulomb_pos = tr.coulomb_neg = rig.coulomb + sign * dc
        effect = sign * dc * moving
    elif kind == "viscous_friction":
        db = m / _rms(rd)
        if sign < 0 and rig.viscous - db < 0.2 * rig.viscous:
            sign = 1.0
        tr.viscous = rig.viscous + sign * db
        effect = sign * db * rd
    elif kind == "asymmetric_friction":
        # one direction's Coulomb level raised by dc
        dc = m / _rms(np.where(moving > 0, moving, 0.0) if sign > 0 else np.where(moving < 0, moving, 0.0))
        if sign > 0:
            tr.coulomb_pos += dc
        else:
            tr.coulomb_neg += dc
        effect = dc * np.where(moving > 0, moving, 0.0) if sign > 0 else dc * np.where(moving < 0, moving, 0.0)
    elif kind == "load_proportional_friction":
        tr.load_friction = m / _rms(np.abs(terms["gravity"]) * moving)
    elif kind == "gravity_error":
        c = np.cos(r + rig.g_phase)
        da = m / _rms(c)
        if sign < 0 and rig.g_amp - da < 0.3 * rig.g_amp:
            sign = 1.0
        da = min(da, 3.0 * rig.g_amp)
        tr.g_amp = rig.g_amp + sign * da
        effect = sign * da * c
    elif kind == "centre_of_mass":
        base = terms["gravity"]
        lo, hi = 0.0, 0.8
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            if _rms(rig.g_amp * np.cos(r + rig.g_phase + mid) - base) < m:
                lo = mid
            else:
                hi = mid
        tr.g_phase = rig.g_phase + sign * lo
        effect = rig.g_amp * np.cos(r + tr.g_phase) - base
    elif kind == "inertia_error":
        dj = m / _rms(rdd)
        if sign < 0 and rig.inertia - dj < 0.3 * rig.inertia:
            sign = 1.0
        dj = min(dj, 5.0 * rig.inertia)
        tr.inertia = rig.inertia + sign * dj
        effect = sign * dj * rdd
    elif kind == "time_delay":
        tr.delay = rig.known_delay + 3
    elif kind == "position_ripple":
        tr.ripple_amplitude = m * math.sqrt(2.0)
        tr.ripple_period = rng.uniform(0.05, 0.3)
        tr.ripple_phase = rng.uniform(-math.pi, math.pi)
    else:
        raise ValueError(kind)
    if kind == "time_delay":
        fraction = 0.0      # a time shift, not a load term: its size is 3 samples
    elif effect is None:
        fraction = m / levels[dominant]
    else:
        fraction = _rms(effect) / levels[dominant]
    return tr, float(fraction), dominant


def controller(rig: Rig, truth: Truth, r: np.ndarray) -> np.ndarray:
    """PID gains (tuned on the nominal inertia), D filter pole, effort limit, nominal gravity."""
    dt = 1.0 / rig.fs
    # keep the loop's phase lost to the total dead time (plant delay plus hold) below ~0.25 rad
    wc = min(2 * np.pi * rig.bandwidth_hz, 0.25 / ((truth.delay + 1.5) * dt))
    kp = rig.inertia * wc ** 2
    kd = 2.0 * rig.damping * rig.inertia * wc
    ki = kp * wc / 8.0
    a = math.exp(-rig.d_filter_ratio * wc * dt)
    t = _terms(rig, r)
    need = t["inertia"] + t["viscous"] + t["coulomb"] + t["gravity"]
    umax = rig.sat_factor * float(np.max(np.abs(need)))
    return np.array([kp, ki, kd, a, umax, rig.g_amp, rig.g_phase])


def simulate(rig: Rig, truth: Truth, r: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """One closed-loop log: t, measured q, logged effort u (with noise), r; and the truth."""
    dt = 1.0 / rig.fs
    stiff = (truth.viscous + (max(truth.coulomb_pos, truth.coulomb_neg)
                              + truth.load_friction * abs(truth.g_amp)) / EPS_VELOCITY) / truth.inertia
    nsub = max(10, int(math.ceil(dt * stiff / 2.0)))
    ctrl = controller(rig, truth, r)
    enc_off = float(rng.uniform(0.0, rig.res))
    qm, u, q, qd = _kernel(np.ascontiguousarray(r, float), dt, nsub, int(truth.delay),
                           truth.array(), ctrl, rig.res, enc_off, float(r[0]))
    if not np.all(np.isfinite(q)):
        raise RuntimeError("simulation diverged")
    noise = rig.noise_frac * _rms(u) * rng.standard_normal(u.size)
    return {"t": np.arange(r.size) * dt, "q": qm, "u": u + noise, "u_cmd": u, "r": r,
            "q_true": q, "qd_true": qd, "saturated": np.abs(u) >= ctrl[4] * (1 - 1e-12),
            "nsub": np.array([nsub])}


def write_csv(path: Path, log: dict[str, np.ndarray]) -> None:
    data = np.column_stack([log["t"], log["q"], log["u"], log["r"]])
    np.savetxt(path, data, delimiter=",", header="t,q,u,r", comments="",
               fmt=["%.7f", "%.10g", "%.9g", "%.10g"])


def write_model(path: Path, model: dict[str, Any]) -> None:
    lines = []
    for key, value in model.items():
        if isinstance(value, dict):
            inner = ", ".join(f"{k}: {float(v)!r}" for k, v in value.items())
            lines.append(f"{key}: {{{inner}}}")
        else:
            lines.append(f"{key}: {float(value)!r}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def make_case(kind: str, seed: int, folder: Path, hold: str = "tool") -> tuple[Case, Path, Path, Path]:
    """Draw a rig, hide ``kind``, simulate the log and the validation log; write the files."""
    rng = np.random.default_rng(seed)
    rig = draw_rig(rng, seed)
    t = np.arange(int(round(rig.duration * rig.fs))) / rig.fs
    r, rkind = reference(rng, t)
    truth, fraction, dominant = hide(rng, kind, rig, r)
    log = simulate(rig, truth, r, rng)
    tv = np.arange(int(round(rig.duration_validate * rig.fs))) / rig.fs
    rv, rvkind = reference(rng, tv)
    logv = simulate(rig, truth, rv, rng)
    name = f"{kind}-{seed}"
    case = Case(name, kind, rig, truth, fraction, dominant, [rkind, rvkind],
                float(np.mean(log["saturated"])), _rms(log["r"] - log["q_true"]), hold)
    folder.mkdir(parents=True, exist_ok=True)
    data, other, model = folder / f"{name}.csv", folder / f"{name}_validate.csv", folder / f"{name}.yaml"
    write_csv(data, log)
    write_csv(other, logv)
    write_model(model, rig.nominal_model(hold == "nominal"))
    return case, data, other, model


# ---------------------------------------------------------------- running the tool

def run_tool(data: Path, model: Path, other: Path | None, report: Path,
             effort: str = "command") -> dict[str, Any]:
    """`diagnose axis DATA --model MODEL [--validate OTHER] --json REPORT`, in process."""
    from validate.cli import main as diagnose
    argv = ["axis", str(data), "--model", str(model), "--json", str(report), "--effort", effort]
    if other is not None:
        argv += ["--validate", str(other)]
    out, err = io.StringIO(), io.StringIO()
    start = time.process_time()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = diagnose(argv)
    result: dict[str, Any] = {"rc": rc, "stderr": err.getvalue().strip(),
                              "cpu_s": time.process_time() - start}
    if rc == 1:   # a bug: get the traceback
        os.environ["DIAGNOSE_DEBUG"] = "1"
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                diagnose(argv)
        except Exception:  # noqa: BLE001 - we report it
            result["traceback"] = traceback.format_exc()
        finally:
            del os.environ["DIAGNOSE_DEBUG"]
    if rc == 0:
        result["report"] = json.loads(report.read_text(encoding="utf-8"))
    return result


def _truth_parameters(case: Case) -> dict[str, float]:
    tr = case.truth
    kind = case.kind
    if kind == "offset":
        return {"offset": tr.offset}
    if kind == "coulomb_friction":
        return {"coulomb": tr.coulomb_pos}
    if kind == "viscous_friction":
        return {"viscous": tr.viscous}
    if kind == "asymmetric_friction":
        return {"coulomb_pos": tr.coulomb_pos, "coulomb_neg": tr.coulomb_neg,
                "viscous_pos": tr.viscous, "viscous_neg": tr.viscous}
    if kind == "load_proportional_friction":
        return {"load_friction": tr.load_friction}
    if kind in ("gravity_error", "centre_of_mass"):
        return {"gravity.amplitude": tr.g_amp, "gravity.phase": tr.g_phase}
    if kind == "inertia_error":
        return {"inertia": tr.inertia}
    if kind == "time_delay":
        # the tool reports delays net of the hold it was told of
        return {"delay": (tr.delay + (0.0 if case.hold == "tool" else HOLD)) / case.rig.fs}
    if kind == "position_ripple":
        return {"ripple.amplitude": tr.ripple_amplitude, "ripple.period": tr.ripple_period,
                "ripple.phase": tr.ripple_phase}
    return {}


def parameter_error(case: Case, found: dict[str, float]) -> tuple[float | None, str]:
    """The main parameter's error: relative to the hidden change, or in rad / samples."""
    truth, rig, kind = _truth_parameters(case), case.rig, case.kind
    try:
        if kind == "offset":
            return abs(found["offset"] - truth["offset"]) / abs(truth["offset"]), "rel"
        if kind == "coulomb_friction":
            return abs(found["coulomb"] - truth["coulomb"]) / abs(truth["coulomb"] - rig.coulomb), "rel"
        if kind == "viscous_friction":
            return abs(found["viscous"] - truth["viscous"]) / abs(truth["viscous"] - rig.viscous), "rel"
        if kind == "asymmetric_friction":
            step = abs(truth["coulomb_pos"] - truth["coulomb_neg"])
            return max(abs(found["coulomb_pos"] - truth["coulomb_pos"]),
                       abs(found["coulomb_neg"] - truth["coulomb_neg"])) / step, "rel"
        if kind == "load_proportional_friction":
            return abs(found["load_friction"] - truth["load_friction"]) / truth["load_friction"], "rel"
        if kind == "gravity_error":
            return (abs(found["gravity.amplitude"] - truth["gravity.amplitude"])
                    / abs(truth["gravity.amplitude"] - rig.g_amp)), "rel"
        if kind == "centre_of_mass":
            d = found["gravity.phase"] - truth["gravity.phase"]
            return abs(math.remainder(d, 2 * math.pi)), "rad"
        if kind == "inertia_error":
            return abs(found["inertia"] - truth["inertia"]) / abs(truth["inertia"] - rig.inertia), "rel"
        if kind == "time_delay":
            return abs(found["delay"] - truth["delay"]) * rig.fs, "samples"
        if kind == "position_ripple":
            return (abs(found["ripple.amplitude"] - truth["ripple.amplitude"])
                    / truth["ripple.amplitude"]), "rel"
    except (KeyError, TypeError, ZeroDivisionError):
        return None, ""
    return None, ""


def score(case: Case, result: dict[str, Any]) -> dict[str, Any]:
    """Outcome of one case from the tool's report."""
    out: dict[str, Any] = {"rc": result["rc"], "cpu_s": round(result["cpu_s"], 2)}
    if result["rc"] != 0:
        out.update(outcome="error", stderr=result["stderr"], traceback=result.get("traceback"))
        return out
    rep = result["report"]
    findings = rep.get("findings", [])
    final = [f for f in findings if not f.get("evidence", {}).get("absorbed_by")]
    names = [f["cause"] for f in final]
    out["findings"] = [{"cause": f["cause"], "gain": f.get("gain"),
                        "holdout_gain": f.get("evidence", {}).get("holdout_gain"),
                        "parameters": f.get("parameters"),
                        "not_separable_from": f.get("evidence", {}).get("not_separable_from", []),
                        "confounded_with": f.get("evidence", {}).get("confounded_with", []),
                        "absorbed_by": f.get("evidence", {}).get("absorbed_by")} for f in findings]
    out["validation_gain"] = rep.get("validation", {}).get("gain")
    out["unexplained"] = rep.get("unexplained")
    out["structure_ratio"] = rep.get("residual_structure_ratio")
    out["nominal_relative_error"] = rep.get("nominal", {}).get("relative_error")
    out["conditioning"] = rep.get("data", {}).get("conditioning")
    if case.kind == "clean":
        big = [f for f in findings
               if (f.get("evidence", {}).get("holdout_gain") or 0.0) >= FALSE_ALARM_GAIN]
        vgain = out["validation_gain"] or 0.0
        alarm = bool(big) or (bool(findings) and vgain >= FALSE_ALARM_GAIN)
        out.update(outcome="false_alarm" if alarm else "ok", any_finding=bool(findings))
        return out
    want = KINDS[case.kind]
    out["expected"] = want
    out["truth_parameters"] = _truth_parameters(case)
    top = max(final, key=lambda f: f.get("gain") or 0.0)["cause"] if final else None
    if want in names:
        finding = final[names.index(want)]
        err, unit = parameter_error(case, finding["parameters"])
        out.update(outcome="hit", top=top == want,
                   found=finding["parameters"], error=err, error_unit=unit,
                   extra=[n for n in names if n != want])
        sized = err is not None and err <= TOLERANCE[unit]
        if case.kind == "position_ripple" and "ripple.period" in finding["parameters"]:
            out["period_error"] = (abs(finding["parameters"]["ripple.period"] - case.truth.ripple_period)
                                   / case.truth.ripple_period)
            sized = sized and out["period_error"] <= RIPPLE_PERIOD_TOLERANCE
        out["sized"] = bool(sized)
        return out
    for f in final:
        ev = f.get("evidence", {})
        said = set(ev.get("not_separable_from", [])) | set(ev.get("confounded_with", []))
        if want in said and {want, f["cause"]} in DOCUMENTED_PAIRS:
            out.update(outcome="confound", top=False, via=f["cause"],
                       extra=[n for n in names if n != f["cause"]])
            if case.kind == "asymmetric_friction" and f["cause"] == "offset":
                # the documented split: coulomb_pos = coulomb + offset, coulomb_neg = coulomb - offset
                params: dict[str, float] = {}
                for g in final:
                    params.update(g.get("parameters") or {})
                c = params.get("coulomb", case.rig.coulomb)
                o = params.get("offset", 0.0)
                err, unit = parameter_error(case, {"coulomb_pos": c + o, "coulomb_neg": c - o})
                out.update(found={"coulomb_pos": c + o, "coulomb_neg": c - o}, error=err,
                           error_unit=unit, sized=err is not None and err <= TOLERANCE[unit])
            return out
    out.update(outcome="miss", top=False, extra=names)
    return out


# ---------------------------------------------------------------- the benchmark

def run_case(kind: str, seed: int, folder: Path, validate_log: bool = True,
             hold: str = "tool") -> dict[str, Any]:
    case, data, other, model = make_case(kind, seed, folder, hold)
    result = run_tool(data, model, other if validate_log else None, folder / f"{case.name}.json",
                      "command" if hold == "tool" else "measured")
    outcome = score(case, result)
    rig = case.rig
    return {"name": case.name, "kind": kind, "seed": seed, "rate_hz": rig.fs, "res": rig.res,
            "fraction": round(case.fraction, 4), "dominant": case.dominant,
            "references": case.reference_kinds, "saturated_share": case.saturated_share,
            "tracking_rms": case.tracking_rms, "rig": asdict(rig), "truth": asdict(case.truth),
            **outcome}


def _said(row: dict[str, Any]) -> str:
    if row["outcome"] == "error":
        return f"rc {row['rc']}: {row['stderr'][:160]}"
    fs = [f for f in row.get("findings", []) if not f.get("absorbed_by")]
    return ", ".join(f"{f['cause']} (gain {f['gain']:.2f})" for f in fs) or "no finding"


def table(rows: list[dict[str, Any]]) -> str:
    lines = [f"{'kind':<28}{'hits':>7}{'top':>6}{'sized':>6}{'conf':>6}{'miss':>6}{'err':>5}"
             f"  parameter error: median (max)"]
    for kind in KINDS:
        rs = [r for r in rows if r["kind"] == kind]
        if not rs:
            continue
        hits = [r for r in rs if r["outcome"] == "hit"]
        sized = [r for r in rs if r["outcome"] in ("hit", "confound") and r.get("error") is not None]
        errs = [r["error"] for r in sized]
        unit = sized[0].get("error_unit", "") if sized else ""
        perr = f"{np.median(errs):.3f} ({max(errs):.3f}) {unit}" if errs else "-"
        lines.append(f"{kind:<28}{len(hits):>3}/{len(rs):<3}{sum(bool(r.get('top')) for r in rs):>6}"
                     f"{sum(bool(r.get('sized')) for r in rs):>6}"
                     f"{sum(r['outcome'] == 'confound' for r in rs):>6}"
                     f"{sum(r['outcome'] == 'miss' for r in rs):>6}"
                     f"{sum(r['outcome'] == 'error' for r in rs):>5}  {perr}")
    clean = [r for r in rows if r["kind"] == "clean"]
    if clean:
        fa = sum(r["outcome"] == "false_alarm" for r in clean)
        anyf = sum(bool(r.get("any_finding")) for r in clean)
        err = sum(r["outcome"] == "error" for r in clean)
        lines.append(f"{'clean: false alarms (>=0.15)':<28}{fa:>3}/{len(clean):<3}   any finding: "
                     f"{anyf}/{len(clean)}, errors: {err}")
    hidden = [r for r in rows if r["kind"] != "clean"]
    if hidden:
        h = sum(r["outcome"] == "hit" for r in hidden)
        c = sum(r["outcome"] == "confound" for r in hidden)
        z = sum(bool(r.get("sized")) for r in hidden)
        lines.append(f"{'all hidden':<28}{h:>3}/{len(hidden):<3} named, +{c} as documented confound; "
                     f"{z} sized within the docs' tolerance")
    return "\n".join(lines)


def failures(rows: list[dict[str, Any]]) -> list[str]:
    out = []
    for r in rows:
        bad = r["outcome"] in ("miss", "error", "false_alarm", "confound")
        unsized = r["outcome"] == "hit" and not r.get("sized")
        if bad or unsized:
            what = "hit, not sized" if unsized else r["outcome"]
            extra = ""
            if unsized:
                extra = f" (error {r.get('error')}; truth {r.get('truth_parameters')}, found {r.get('found')})"
            out.append(f"{r['name']}: {what}, {r['rate_hz']:.0f} Hz, res {r['res']:.2e}, "
                       f"fraction {r['fraction']:.2f}: said {_said(r)}{extra}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=3, help="cases per hidden kind (default 3)")
    parser.add_argument("--clean", type=int, default=None, help="clean cases (default 2 * --cases)")
    parser.add_argument("--seed", type=int, default=1, help="first seed (default 1)")
    parser.add_argument("--kinds", default=None, help="comma-separated subset of kinds (and 'clean')")
    parser.add_argument("--json", metavar="OUT.json", help="write every case's outcome")
    parser.add_argument("--keep", metavar="DIR", help="keep the logs, models and reports here")
    parser.add_argument("--hold", choices=["tool", "nominal", "none"], default="tool",
                        help="who accounts for the held command's half sample: the tool "
                             "(--effort command, the default), MODEL.yaml's delay (--effort "
                             "measured), or no one (the tool then finds it)")
    parser.add_argument("--no-validate-log", action="store_true",
                        help="validate on the held-out blocks instead of a second log")
    args = parser.parse_args(argv)
    kinds = list(KINDS) + ["clean"]
    if args.kinds:
        kinds = [k.strip() for k in args.kinds.split(",") if k.strip()]
        unknown = set(kinds) - set(KINDS) - {"clean"}
        if unknown:
            parser.error(f"unknown kinds: {sorted(unknown)}")
    plan = []
    canonical = list(KINDS) + ["clean"]
    for kind in kinds:
        n = (args.clean if args.clean is not None else 2 * args.cases) if kind == "clean" else args.cases
        # a case's seed depends on its kind and number only, not on which kinds are run
        plan += [(kind, args.seed + 1000 * canonical.index(kind) + i) for i in range(n)]
    rows = []
    with tempfile.TemporaryDirectory(prefix="diagnose_external_") as tmp:
        folder = Path(args.keep) if args.keep else Path(tmp)
        for kind, seed in plan:
            row = run_case(kind, seed, folder, not args.no_validate_log, args.hold)
            rows.append(row)
            print(f"{row['name']:<34} {row['rate_hz']:>5.0f} Hz res {row['res']:.1e} "
                  f"frac {row['fraction']:.2f} {row['outcome']:<12} {row['cpu_s']:5.1f} s  {_said(row)}",
                  flush=True)
    print()
    print(table(rows))
    fails = failures(rows)
    if fails:
        print("\nnot hits:")
        print("\n".join(fails))
    if args.json:
        Path(args.json).write_text(json.dumps({"argv": argv if argv is not None else sys.argv[1:],
                                               "table": table(rows), "cases": rows}, indent=1,
                                              default=float) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
