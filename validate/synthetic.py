"""Synthetic axis logs with a hidden effect, shared by the tests and the hit-rate benchmark.

A case is a nominal model and a truth model that differ by one or more causes.
Each cause is sized by "knobs" in [0, 1] (drawn by hypothesis or a random
generator) that map into ranges the tool should be able to identify: every
effect is at least about three times the effort noise. The excitation is a sum
of three sines through both directions of motion (0.11, 0.37 and 1.05 Hz), the
position quantised like a 1024-line encoder read in quadrature, Gaussian noise
on the effort.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from validate.basis import predict
from validate.causes import BY_NAME
from validate.data import AxisData
from validate.derivatives import States
from validate.model import EffortModel

BASE = EffortModel(inertia=0.04, viscous=0.15, coulomb=0.25, gravity_amplitude=1.5, gravity_phase=0.25)
NOISE = 0.02                    # effort noise standard deviation
QUANTUM = 2 * math.pi / 4096    # encoder resolution [rad]
FS = 250.0                      # sample rate [Hz]
DURATION = 16.0                 # [s]
TOLERANCE = 0.15                # relative parameter error (absolute [rad] for phases)
PHASES = ("gravity.phase", "ripple.phase")

_AMPLITUDES = (1.2, 0.35, 0.12)
_FREQUENCIES = (0.11, 0.37, 1.05)


def _span(knob: float, lo: float, hi: float) -> float:
    return lo + (hi - lo) * float(knob)


def _factor(knob: float, lo: float, hi: float) -> float:
    # Knobs below 0.5 give a factor in [1/hi, 1/lo], above it one in [lo, hi].
    if knob >= 0.5:
        return _span((knob - 0.5) * 2, lo, hi)
    return 1.0 / _span((0.5 - knob) * 2, lo, hi)


Updates = tuple[dict[str, float], dict[str, float]]   # (nominal changes, truth changes) to BASE


def _coulomb(k):
    return {"coulomb": 0.0}, {"coulomb": _span(k[0], 0.08, 0.5)}


def _viscous(k):
    return {"viscous": 0.0}, {"viscous": _span(k[0], 0.06, 0.4)}


def _offset(k):
    return {}, {"offset": math.copysign(_span(k[0], 0.06, 0.4), k[1] - 0.5)}


def _asymmetric(k):
    cp, vp = _span(k[0], 0.1, 0.5), _span(k[2], 0.08, 0.4)
    off = {"coulomb": 0.0, "viscous": 0.0}
    return off, {**off, "coulomb_pos": cp, "coulomb_neg": cp * _factor(k[1], 1.6, 3.0),
                 "viscous_pos": vp, "viscous_neg": vp * _factor(k[3], 1.6, 3.0)}


def _load(k):
    return {}, {"load_friction": _span(k[0], 0.08, 0.4)}


def _gravity(k):
    factor = _factor(k[0], 1.12, 1.5)
    return {}, {"gravity_amplitude": BASE.gravity_amplitude * factor,
                "gravity_phase": BASE.gravity_phase + _span(k[1], -0.3, 0.3)}


def _inertia(k):
    return {}, {"inertia": BASE.inertia * _factor(k[0], 1.5, 2.5)}


def _delay(k):
    return {}, {"delay": _span(k[0], 0.008, 0.04)}


def _ripple(k):
    return {}, {"ripple_amplitude": _span(k[0], 0.06, 0.3), "ripple_period": _span(k[1], 0.08, 0.5),
                "ripple_phase": _span(k[2], -math.pi, math.pi)}


#: cause -> (number of knobs, knobs -> (nominal changes, truth changes)).
EFFECTS: dict[str, tuple[int, Callable[[Sequence[float]], Updates]]] = {
    "coulomb_friction": (1, _coulomb),
    "viscous_friction": (1, _viscous),
    "offset": (2, _offset),
    "asymmetric_friction": (4, _asymmetric),
    "load_proportional_friction": (1, _load),
    "gravity_error": (2, _gravity),
    "inertia_error": (1, _inertia),
    "time_delay": (1, _delay),
    "position_ripple": (3, _ripple),
}


@dataclass(frozen=True)
class Case:
    """A nominal model, the truth that generated the data, and the hidden causes."""

    causes: tuple[str, ...]
    nominal: EffortModel
    truth: EffortModel

    def expected(self, cause: str) -> dict[str, float]:
        """The parameters the tool should report for ``cause`` (truth's total values)."""
        fields = {"gravity.amplitude": "gravity_amplitude", "gravity.phase": "gravity_phase",
                  "ripple.amplitude": "ripple_amplitude", "ripple.period": "ripple_period",
                  "ripple.phase": "ripple_phase"}
        return {name: float(getattr(self.truth, fields.get(name, name)))
                for name in BY_NAME[cause].reports}


def make_case(effects: Mapping[str, Sequence[float]] | None = None) -> Case:
    """Build a case hiding each cause in ``effects`` (cause -> knobs in [0, 1])."""
    nominal, truth = {}, {}
    for cause, knobs in (effects or {}).items():
        count, build = EFFECTS[cause]
        if len(knobs) != count:
            raise ValueError(f"{cause} takes {count} knobs, got {len(knobs)}")
        nom, tru = build(knobs)
        nominal.update(nom)
        truth.update(nom)
        truth.update(tru)
    return Case(tuple(effects or {}), replace(BASE, **nominal),
                replace(BASE, **truth).with_coefficients({}))


def trajectory(t: np.ndarray, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact position, velocity and acceleration of the excitation at times ``t``."""
    phases = np.random.default_rng(seed).uniform(0, 2 * np.pi, len(_AMPLITUDES))
    q, qd, qdd = np.full_like(t, 0.1), np.zeros_like(t), np.zeros_like(t)
    for a, f, p in zip(_AMPLITUDES, _FREQUENCIES, phases):
        w = 2 * np.pi * f
        q += a * np.sin(w * t + p)
        qd += a * w * np.cos(w * t + p)
        qdd -= a * w * w * np.sin(w * t + p)
    return q, qd, qdd


def exact_effort(model: EffortModel, t: np.ndarray, seed: int = 0) -> np.ndarray:
    """The model's effort on the exact trajectory, the delay applied analytically."""
    q, qd, qdd = trajectory(t + model.delay, seed)
    states = States(t=t, u=np.zeros_like(t), q=q, qd=qd, qdd=qdd, eps=np.zeros_like(t),
                    valid=np.ones_like(t, dtype=bool), segments=(slice(0, t.size),),
                    windows=(1,), max_delay=0.0)
    return predict(replace(model, delay=0.0), states)


def generate(model: EffortModel, seed: int = 0, *, duration: float = DURATION, fs: float = FS,
             noise: float = NOISE, quantum: float = QUANTUM) -> AxisData:
    """Sample a log of ``model``: quantised position, noisy effort."""
    t = np.arange(0.0, duration, 1.0 / fs)
    q, _, _ = trajectory(t, seed)
    u = exact_effort(model, t, seed) + np.random.default_rng(seed + 1).normal(0.0, noise, t.size)
    return AxisData(t=t, u=u, q=np.round(q / quantum) * quantum, name=f"synthetic-{seed}")


def parameter_errors(estimated: Mapping[str, float], expected: Mapping[str, float]) -> dict[str, float]:
    """Relative error per parameter (absolute, wrapped, in rad for phases)."""
    out = {}
    for name, true in expected.items():
        est = estimated.get(name, 0.0)
        if name in PHASES:
            out[name] = abs(math.remainder(est - true, 2 * math.pi))
        else:
            out[name] = abs(est - true) / abs(true) if true else abs(est)
    return out


def within_tolerance(estimated: Mapping[str, float], expected: Mapping[str, float],
                     tolerance: float = TOLERANCE) -> bool:
    """Tell whether every parameter is within ``tolerance`` (see parameter_errors)."""
    return all(err <= tolerance for err in parameter_errors(estimated, expected).values())
