"""The family of generated axis logs that the diagnosis is measured on, in two frozen halves.

A case is a closed-loop log (validate/closed_loop.py) of an axis whose plant
differs from the nominal model by zero, one or two causes of the vocabulary
(validate/causes.py). Every case is drawn from its seed alone:

- the plant: a rotating arm (gravity A cos(q + phase)) or, held-out only, a
  vertical lead screw seen from its motor (a constant gravity load, ripple once
  per turn); inertia, viscous and Coulomb friction and gravity drawn so that
  any of them can dominate;
- the trajectory (validate/trajectories.py) and the sample rate (500 Hz to
  4 kHz), the encoder resolution (1e-5 to 1e-3 rad per count), the effort
  noise (relative to the dominant effort term), a known actuator dead time;
- the controller: its structure, a bandwidth limited by the delay and by how
  much encoder quantisation its D term turns into effort, its feed-forward
  terms and its effort limit;
- each hidden effect's size: the rms of the effort it adds, over the rms of
  the nominal model's dominant term, both along the reference while moving
  (the "magnitude", uniform in 5-50 %).

``TUNING`` is the part of the family the method may be tuned on; ``HELDOUT``
is broader (lead screws, cascade and open-loop rigs, three more trajectory
shapes, process noise, effort quantisation, a current-loop lag, stiction above
Coulomb friction, a wider noise range). The benchmark's seeds of each are
fixed in benchmarks/diagnose_hit_rate.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from validate.basis import predict
from validate.closed_loop import Controller, Reference, Rig, Simulated, simulate, truth_delay
from validate.derivatives import States
from validate.model import EffortModel
from validate.trajectories import chirp, moves, multisine

CAUSES = ("coulomb_friction", "viscous_friction", "offset", "asymmetric_friction",
          "load_proportional_friction", "gravity_error", "inertia_error", "time_delay",
          "position_ripple")
NEEDS_GRAVITY = ("load_proportional_friction", "gravity_error")


@dataclass(frozen=True)
class Family:
    """What the generator may vary, and over which ranges."""

    name: str
    plants: tuple[str, ...]
    controllers: tuple[str, ...]
    trajectories: tuple[str, ...]
    rate: tuple[float, float] = (500.0, 4000.0)           # [Hz], log-uniform
    resolution: tuple[float, float] = (1e-5, 1e-3)        # [rad/count], log-uniform
    noise: tuple[float, float] = (0.002, 0.03)            # effort noise / dominant term rms
    magnitude: tuple[float, float] = (0.05, 0.5)          # hidden effect size, uniform
    duration: tuple[float, float] = (10.0, 20.0)          # [s]
    process_noise: bool = False
    effort_quantum: bool = False
    lag: bool = False
    stiction: tuple[float, float] = (1.0, 1.0)


TUNING = Family("tuning", plants=("arm",), controllers=("pid",),
                trajectories=("multisine", "trapezoid"))
HELDOUT = Family("heldout", plants=("arm", "arm", "screw"),
                 controllers=("pid", "pid", "cascade", "open_loop"),
                 trajectories=("multisine", "trapezoid", "scurve", "sweep", "chirp"),
                 noise=(0.001, 0.04), process_noise=True, effort_quantum=True, lag=True,
                 stiction=(1.0, 1.4))
FAMILIES = {f.name: f for f in (TUNING, HELDOUT)}


@dataclass(frozen=True)
class Effect:
    """One hidden effect: its cause, how it was made, its size and the parameters it changes.

    ``nominal`` and ``truth`` hold the cause's reported parameters (the tool's names and
    its "totals" convention) in the nominal model and in the plant."""

    cause: str
    kind: str
    magnitude: float
    nominal: dict[str, float]
    truth: dict[str, float]


@dataclass(frozen=True)
class Case:
    """A generated log with the nominal model given to the tool and the truth behind it."""

    seed: int
    family: str
    nominal: EffortModel
    truth: EffortModel
    effects: tuple[Effect, ...]
    sim: Simulated
    meta: dict[str, Any] = field(default_factory=dict)
    #: what made the log (reference, controller, rig): to simulate the same axis again
    setup: tuple[Reference, Controller, Rig] | None = None

    @property
    def data(self):
        """The log (validate.data.AxisData)."""
        return self.sim.data

    @property
    def causes(self) -> tuple[str, ...]:
        """The hidden causes."""
        return tuple(e.cause for e in self.effects)


def _logu(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _exact_states(ref: Reference) -> States:
    n = ref.t.size
    return States(t=ref.t, u=np.zeros(n), q=ref.q, qd=ref.qd, qdd=ref.qdd, eps=np.zeros(n),
                  valid=np.ones(n, dtype=bool), segments=(slice(0, n),), windows=(1,), max_delay=0.0)


def _effort(model: EffortModel, states: States) -> np.ndarray:
    return predict(replace(model, delay=0.0), states)


def _terms(model: EffortModel, states: States) -> dict[str, np.ndarray]:
    """The nominal model's terms along the reference (the candidates for 'dominant')."""
    zero = EffortModel()
    out = {}
    for name, part in (("inertia", {"inertia": model.inertia}), ("viscous", {"viscous": model.viscous}),
                       ("coulomb", {"coulomb": model.coulomb}), ("offset", {"offset": model.offset}),
                       ("gravity", {"gravity_amplitude": model.gravity_amplitude,
                                    "gravity_phase": model.gravity_phase})):
        out[name] = _effort(replace(zero, **part), states)
    return out


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2))) if x.size else 0.0


# ------------------------------------------------------------------------------------- effects
_REPORTED = {
    "coulomb_friction": ("coulomb",), "viscous_friction": ("viscous",), "offset": ("offset",),
    "asymmetric_friction": ("coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg"),
    "load_proportional_friction": ("load_friction",),
    "gravity_error": ("gravity.amplitude", "gravity.phase"), "inertia_error": ("inertia",),
    "time_delay": ("delay",), "position_ripple": ("ripple.amplitude", "ripple.period", "ripple.phase"),
}
_FIELD = {"gravity.amplitude": "gravity_amplitude", "gravity.phase": "gravity_phase",
          "ripple.amplitude": "ripple_amplitude", "ripple.period": "ripple_period",
          "ripple.phase": "ripple_phase"}


def reported(cause: str, model: EffortModel) -> dict[str, float]:
    """The cause's parameters in ``model`` as the tool reports them (per-direction friction
    as totals: symmetric terms folded in, as the tool's asymmetric_friction does)."""
    if cause == "asymmetric_friction":
        return {"coulomb_pos": model.coulomb + model.coulomb_pos,
                "coulomb_neg": model.coulomb + model.coulomb_neg,
                "viscous_pos": model.viscous + model.viscous_pos,
                "viscous_neg": model.viscous + model.viscous_neg}
    return {name: float(getattr(model, _FIELD.get(name, name))) for name in _REPORTED[cause]}


def _scaled(base: EffortModel, unit: dict[str, float], target: float, states: States,
            moving: np.ndarray) -> tuple[dict[str, float], float]:
    """Changes ``unit`` scaled so that the effort they add has rms ``target`` while moving."""
    coef = base.coefficients()
    changed = base.with_coefficients({k: coef[k] + v for k, v in unit.items()})
    size = _rms((_effort(changed, states) - _effort(base, states))[moving])
    scale = target / size if size > 0 else 0.0
    return {k: v * scale for k, v in unit.items()}, scale


def _add(model: EffortModel, changes: dict[str, float]) -> EffortModel:
    coef = model.coefficients()
    return model.with_coefficients({k: coef[k] + v for k, v in changes.items()})


def _effect(cause: str, rng: np.random.Generator, truth: EffortModel, nominal: EffortModel,
            target: float, states: States, moving: np.ndarray, plant: str, span: float,
            fs: float) -> tuple[EffortModel, str, int]:
    """Apply one hidden effect of size ``target`` (effort rms) to ``truth``.

    Returns the new truth, how the effect was made and the extra actuator dead time."""
    sign = 1.0 if rng.uniform() < 0.5 else -1.0
    if cause == "coulomb_friction":
        if truth.coulomb < 1e-9 or truth.coulomb < 1.5 * target:
            sign = 1.0
        changes, _ = _scaled(truth, {"coulomb": sign}, target, states, moving)
        return _add(truth, changes), "more" if sign > 0 else "less", 0
    if cause == "viscous_friction":
        moving_qd = _rms(states.qd[moving])
        if truth.viscous * moving_qd < 1.5 * target:
            sign = 1.0
        changes, _ = _scaled(truth, {"viscous": sign}, target, states, moving)
        return _add(truth, changes), "more" if sign > 0 else "less", 0
    if cause == "offset":
        changes, _ = _scaled(truth, {"offset": sign}, target, states, moving)
        return _add(truth, changes), "mass" if plant == "screw" else "constant", 0
    if cause == "asymmetric_friction":
        # one direction gains friction, the other gains or loses a little; viscous likewise
        strong, weak = (("coulomb_pos", "coulomb_neg") if rng.uniform() < 0.5
                        else ("coulomb_neg", "coulomb_pos"))
        v_strong = strong.replace("coulomb", "viscous")
        v_weak = weak.replace("coulomb", "viscous")
        speed = max(_rms(states.qd[moving]), 1e-9)
        unit = {strong: 1.0, weak: float(rng.uniform(-0.3, 0.3)),
                v_strong: float(rng.uniform(0.0, 1.0)) / speed,
                v_weak: float(rng.uniform(-0.3, 0.3)) / speed}
        changes, _ = _scaled(truth, unit, target, states, moving)
        out = _add(truth, changes)
        # friction still opposes the motion in each direction
        fix = {}
        for side in ("coulomb_pos", "coulomb_neg"):
            total = out.coulomb + getattr(out, side)
            if total < 0:
                fix[side] = getattr(out, side) - total
        return (replace(out, **fix) if fix else out), "asymmetric", 0
    if cause == "load_proportional_friction":
        changes, _ = _scaled(truth, {"load_friction": 1.0}, target, states, moving)
        return _add(truth, changes), "load", 0
    if cause == "gravity_error":
        kind = str(rng.choice(["amplitude", "mass", "com_angle"]))
        if kind == "com_angle":
            lo, hi = 0.0, 1.0
            for _ in range(40):             # the angle whose effort change has rms ``target``
                mid = 0.5 * (lo + hi)
                test = replace(truth, gravity_phase=truth.gravity_phase + sign * mid)
                size = _rms((_effort(test, states) - _effort(truth, states))[moving])
                lo, hi = (mid, hi) if size < target else (lo, mid)
            return replace(truth, gravity_phase=math.remainder(truth.gravity_phase + sign * lo,
                                                                2 * math.pi)), kind, 0
        unit = {"grav_a": math.cos(truth.gravity_phase), "grav_b": math.sin(truth.gravity_phase)}
        share = float(rng.uniform(0.2, 0.8)) if kind == "mass" else 0.0
        if share:
            # a load's mass m at radius l: gravity m g l, inertia m l^2, a share of the total
            unit["inertia"] = share * truth.inertia / truth.gravity_amplitude
        if sign < 0 and truth.gravity_amplitude < 2.0 * target:
            sign = 1.0
        changes, _ = _scaled(truth, {k: sign * v for k, v in unit.items()}, target, states, moving)
        return _add(truth, changes), kind, 0
    if cause == "inertia_error":
        if sign < 0 and _rms(truth.inertia * states.qdd[moving]) < 2.0 * target:
            sign = 1.0
        changes, _ = _scaled(truth, {"inertia": sign}, target, states, moving)
        return _add(truth, changes), "more" if sign > 0 else "less", 0
    if cause == "time_delay":
        base = _effort(truth, states)
        best, best_err = 1, math.inf
        for cycles in range(1, int(min(0.06 * fs, 200)) + 1):
            shifted = np.concatenate([base[cycles:], np.full(cycles, base[-1])])
            size = _rms((shifted - base)[moving[:base.size]])
            err = abs(math.log(max(size, 1e-300) / target))
            if err < best_err:
                best, best_err = cycles, err
            if size > target:
                break
        return truth, "dead_time", best
    if cause == "position_ripple":
        if plant == "screw":
            period = 2.0 * math.pi / int(rng.integers(1, 4))
        else:
            cycles = max(4.0, float(rng.uniform(4.0, 30.0)))
            period = min(2.0 * span / cycles, 2.0 * math.pi / 4)
        phase = float(rng.uniform(-math.pi, math.pi))
        probe = replace(truth, ripple_amplitude=1.0, ripple_period=period, ripple_phase=phase)
        size = _rms((_effort(probe, states) - _effort(truth, states))[moving])
        return replace(truth, ripple_amplitude=target / size, ripple_period=period,
                       ripple_phase=phase), "ripple", 0
    raise ValueError(f"unknown cause {cause!r}")


# ------------------------------------------------------------------------------------- drawing
def _nominal(rng: np.random.Generator, plant: str, ref: Reference, moving: np.ndarray,
             gravity: bool) -> EffortModel:
    """Nominal parameters with any of the terms dominant: each term's rms along the
    reference is drawn relative to an effort scale, one of them (drawn) being the largest."""
    states = _exact_states(ref)
    phase = 0.0 if plant == "screw" else float(rng.uniform(-0.5, 0.5))
    unit = _terms(EffortModel(inertia=1.0, viscous=1.0, coulomb=1.0, offset=1.0,
                              gravity_amplitude=1.0, gravity_phase=phase), states)
    names = ["inertia", "viscous", "coulomb", "offset" if plant == "screw" else "gravity"]
    dominant = str(rng.choice(names))
    scale = _logu(rng, 0.02, 0.5) if plant == "screw" else _logu(rng, 0.1, 5.0)
    size = {}
    for name in names:
        share = 1.0 if name == dominant else _logu(rng, 0.05, 0.8)
        if name in ("viscous", "coulomb") and name != dominant and rng.uniform() < 0.15:
            share = 0.0                 # some nominal models leave a friction term out
        if name == "gravity" and not gravity and name != dominant and rng.uniform() < 0.2:
            share = 0.0                 # a horizontal axis
        size[name] = share * scale / max(_rms(unit[name][moving]), 1e-300)
    terms = {"inertia": size["inertia"], "viscous": size["viscous"], "coulomb": size["coulomb"]}
    if plant == "screw":
        terms["offset"] = size["offset"]
    else:
        terms.update(gravity_amplitude=size["gravity"], gravity_phase=phase)
    return EffortModel(**terms)


def _reference(rng: np.random.Generator, family: Family, plant: str, t: np.ndarray
               ) -> tuple[Reference, str, float]:
    shape = str(rng.choice(family.trajectories))
    scale = 25.0 if plant == "screw" else 1.0
    centre = 0.0 if plant == "screw" else float(rng.uniform(-1.0, 1.0))
    span = scale * float(rng.uniform(0.4, 1.5))
    if shape == "multisine":
        ref = multisine(t, rng, centre, span, float(rng.uniform(0.6, 2.5)))
    elif shape == "chirp":
        ref = chirp(t, rng, centre, span, float(rng.uniform(1.0, 3.0)))
    else:
        speed = scale * float(rng.uniform(0.5, 3.0))
        ref = moves(t, rng, centre, span, speed, shape)
    return ref, shape, span


def _controller(rng: np.random.Generator, family: Family, nominal: EffortModel, dominant: float,
                delay: float, resolution: float, fs: float, peak: float) -> Controller:
    kind = str(rng.choice(family.controllers))
    if kind == "open_loop":
        return Controller(kind="open_loop")
    zeta = float(rng.uniform(0.6, 1.0))
    n_filter = float(rng.uniform(4.0, 12.0))
    chatter = _logu(rng, 0.05, 1.0)      # effort one count makes through the D term / dominant
    j = nominal.inertia
    limit_q = math.sqrt(chatter * dominant / (2.0 * zeta * j * n_filter * resolution))
    top = min(25.0, fs / 25.0, 0.3 / (2.0 * math.pi * delay), limit_q / (2.0 * math.pi))
    f_bw = _logu(rng, max(0.8, top / 5.0), max(top, 0.81))
    w = 2.0 * math.pi * f_bw
    common = dict(gravity_ff=bool(rng.uniform() < 0.8), friction_ff=bool(rng.uniform() < 0.3),
                  accel_ff=bool(rng.uniform() < 0.3), limit=peak * float(rng.uniform(1.05, 2.0)),
                  model=nominal)
    if kind == "cascade":
        return Controller(kind="cascade", kp=w / float(rng.uniform(3.0, 6.0)), kd=j * w,
                          ki=j * w * w / float(rng.uniform(3.0, 8.0)), d_filter=1.0 / (n_filter * w),
                          **common)
    return Controller(kind="pid", kp=j * w * w, kd=2.0 * zeta * j * w,
                      ki=j * w**3 / float(rng.uniform(4.0, 10.0)), d_filter=1.0 / (n_filter * w),
                      **common)


def draw_case(family: Family | str, seed: int, causes: tuple[str, ...] = (),
              rate: float | None = None, resolution: float | None = None) -> Case:
    """Draw the case of ``seed`` from ``family`` hiding ``causes`` (none, one or two);
    ``rate`` [Hz] and ``resolution`` [rad/count] fix those two instead of drawing them."""
    family = FAMILIES[family] if isinstance(family, str) else family
    if rate is not None:
        family = replace(family, rate=(rate, rate))
    if resolution is not None:
        family = replace(family, resolution=(resolution, resolution))
    rng = np.random.default_rng([seed, sum(map(ord, family.name))])
    for _ in range(20):
        case = _attempt(family, seed, causes, rng)
        if case is not None:
            return case
    raise RuntimeError(f"{family.name} seed {seed}: no stable closed loop in 20 draws")


def _attempt(family: Family, seed: int, causes: tuple[str, ...], rng: np.random.Generator
             ) -> Case | None:
    plants = family.plants if not set(causes) & set(NEEDS_GRAVITY) else ("arm",)
    plant = str(rng.choice(plants))
    fs = _logu(rng, *family.rate)
    resolution = _logu(rng, *family.resolution)
    duration = float(rng.uniform(*family.duration))
    t = np.arange(0.0, duration, 1.0 / fs)
    ref, shape, span = _reference(rng, family, plant, t)
    states = _exact_states(ref)
    moving = np.abs(ref.qd) > 0.02 * float(np.max(np.abs(ref.qd)))
    nominal = _nominal(rng, plant, ref, moving, bool(set(causes) & set(NEEDS_GRAVITY)))
    terms = _terms(nominal, states)
    sizes = {k: _rms(v[moving]) for k, v in terms.items()}
    dominant_term = max(sizes, key=sizes.get)
    dominant = sizes[dominant_term]
    known_dead = int(rng.integers(0, 3))
    lag = _logu(rng, 1e-4, 1e-3) if family.lag and rng.uniform() < 0.4 else 0.0
    truth, effects_made, extra_dead = nominal, [], 0
    for cause in causes:
        target = float(rng.uniform(*family.magnitude))
        before = truth
        truth, kind, dead = _effect(cause, rng, truth, nominal, target * dominant, states, moving,
                                    plant, span, fs)
        extra_dead += dead
        effects_made.append((cause, kind, target, before, dead))
    if len(effects_made) > 1:
        # two effects that cancel along this trajectory hide each other: no test of anything
        moved = _effort(truth, states)
        moved = np.concatenate([moved[extra_dead:], np.full(extra_dead, moved[-1])])
        together = _rms((moved - _effort(nominal, states))[moving])
        if together < 0.5 * max(e[2] for e in effects_made) * dominant:
            return None
    peak = float(np.max(np.abs(_effort(truth, states))))
    noise = _logu(rng, *family.noise) * dominant
    rig = Rig(resolution=resolution, dead_cycles=known_dead + extra_dead, lag=lag, effort_noise=noise,
              process_noise=(_logu(rng, 0.002, 0.02) * dominant
                             if family.process_noise and rng.uniform() < 0.5 else 0.0),
              effort_quantum=(peak * 2.5 / 4096 if family.effort_quantum and rng.uniform() < 0.3
                              else 0.0),
              stiction=float(rng.uniform(*family.stiction)))
    known_rig = replace(rig, dead_cycles=known_dead)
    controller = _controller(rng, family, nominal, dominant, truth_delay(rig, fs, Controller()),
                             resolution, fs, peak)
    nominal = replace(nominal, delay=truth_delay(known_rig, fs, controller))
    truth = replace(truth, delay=truth_delay(rig, fs, controller))
    sim = simulate(truth, ref, controller, rig, seed=int(rng.integers(1 << 31)),
                   name=f"{family.name}-{seed}")
    q = sim.q
    if (not np.all(np.isfinite(q)) or sim.tracking_rms > 0.2 * span
            or not (np.any(sim.qd > 0.05 * np.max(np.abs(ref.qd)))
                    and np.any(sim.qd < -0.05 * np.max(np.abs(ref.qd))))):
        return None
    effects = []
    for cause, kind, target, before, dead in effects_made:
        if cause == "time_delay":
            base = _effort(before, states)
            shifted = np.concatenate([base[dead:], np.full(dead, base[-1])])
            size = _rms((shifted - base)[moving]) / dominant
            nom_p = {"delay": nominal.delay}
            tru_p = {"delay": nominal.delay + dead / fs}
        else:
            size = target
            nom_p, tru_p = reported(cause, nominal), reported(cause, truth)
        effects.append(Effect(cause, kind, size, nom_p, tru_p))
    meta = {"plant": plant, "rate": fs, "resolution": resolution, "duration": duration,
            "trajectory": shape, "controller": controller.kind, "effort_noise": noise,
            "noise_ratio": noise / dominant, "dominant_term": dominant_term, "dominant_rms": dominant,
            "rms_speed": _rms(ref.qd[moving]),
            "saturated": sim.saturated, "tracking_rms": sim.tracking_rms,
            "dead_cycles": rig.dead_cycles, "lag": lag, "process_noise": rig.process_noise,
            "effort_quantum": rig.effort_quantum, "stiction": rig.stiction,
            "bandwidth_hz": (controller.kp and math.sqrt(controller.kp / nominal.inertia)
                             / (2 * math.pi)) if controller.kind == "pid" else None}
    return Case(seed, family.name, nominal, truth, tuple(effects), sim, meta, (ref, controller, rig))
