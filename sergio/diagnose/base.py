"""``diagnose base``: a SERGIO base log against the nominal base model (plant and bus).

The logged wheel commands (bits -> volts -> amperes -> motor torque through the
bus's actuator chain, lagged by the nominal process-data delay) are compared,
in robot coordinates, with the effort the nominal base needs along the measured
motion (``sergio.diagnose.base_model``). Causes: ``actuator_offset`` (per
channel), ``time_delay``, ``drive_train_compliance``, ``wheel_radius_error``,
and, from held rows of a log at the bus rate, ``frame_loss``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from analysis.errors import InputError
from sergio.diagnose.base_eval import Evaluator, Params, noise_sigma, set_noise, split_rows
from sergio.diagnose.base_fit import apply_nominal, select
from sergio.diagnose.base_model import Constants, Motion, constants, motion
from sergio.diagnose.log import (BUS_PERIOD, Actuators, Log, frame_loss_finding, held_rows,
                                 is_bus_rate, nominal_frame_loss, parse_ports, signal)
from validate.statistics import ALPHA, MIN_GAIN, STRUCTURE_RATIO, gain, p_value

WHEELS = ("wheel1", "wheel2", "wheel3", "wheel4")
DIRECTIONS = ("x", "y", "phi")
UNITS = ("N", "N", "Nm")
PORTS = {"position": ("Encoders.out",), "command": ("Addition.out",)}
MIN_USABLE = 100          # residual rows over all directions


@dataclass(frozen=True)
class BaseLog:
    """The base signals of a log: wheel angles [rad], commands [bits], held rows."""

    log: Log
    wheels: np.ndarray
    bits: np.ndarray
    held: Any
    ports: dict[str, str]


def nominal_base(overrides: Mapping[str, Any] | None = None) -> Any:
    """The nominal base plant (``sergio.models.base.MecanumBase``) with overrides."""
    from sergio.models.base import MecanumBase
    from sergio.models.params import ParameterError
    try:
        return MecanumBase(overrides=dict(overrides or {}))
    except (ParameterError, ValueError) as exc:
        raise InputError(f"nominal base model: {exc}") from None


def read_base(log: Log, chain: Actuators, plant: Any, columns: str | None = None) -> BaseLog:
    """Pick the wheel angles and commands; repair rows held by lost frames (positions only)."""
    ports = parse_ports(columns, PORTS)
    pos_port, wheels = signal(log, ports["position"], 4, "the wheel angles [rad] of wheels 1..4")
    cmd_port, bits = signal(log, ports["command"], 4, "the wheel commands [bits] of wheels 1..4")
    held = held_rows(log, wheels) if is_bus_rate(log) else None
    if held is not None and held.mask.any():
        good = ~held.mask
        wheels = np.column_stack([np.interp(log.t, log.t[good], wheels[good, j]) for j in range(4)])
    return BaseLog(log, wheels, bits, held, {"position": pos_port, "command": cmd_port})


@dataclass
class Prepared:
    """A log turned into motion, generalised effort and an evaluator."""

    motion: Motion
    evaluator: Evaluator


def prepare(base: BaseLog, plant: Any, chain: Actuators) -> Prepared:
    """Motion, the logged effort in robot coordinates, and the evaluator."""
    c = constants(plant)
    t, wheels, bits = _bus_rate(base.log.t, base.wheels, base.bits)
    m = motion(t, wheels, c, 1.0 / base.log.period)
    torque = np.clip(chain.torque(bits), -plant.tau_max, plant.tau_max)
    effort = c.n * torque @ c.T                      # generalised: n T^T tau
    per_bit = c.n * (c.T * chain.nm_per_bit[:, None]).T     # 3 x 4
    fit_rows, hold_rows = split_rows(m)
    if sum(r.size for r in fit_rows) < MIN_USABLE:
        raise InputError(
            f"{base.log.name}: too little excitation: only {sum(r.size for r in fit_rows)} usable "
            f"samples where the base moves with every wheel and roller turning; drive it (in "
            f"several directions) for a few seconds")
    return Prepared(m, Evaluator(m, c, effort, per_bit, fit_rows, hold_rows))


def _bus_rate(t: np.ndarray, wheels: np.ndarray, bits: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A decimated log brought back to the bus rate: positions by cubic splines, commands
    linearly. The model's filters are discretised at that rate, where the bilinear
    transform hardly warps the drive trains' modes (at 100 Hz it would)."""
    if np.median(np.diff(t)) <= 1.05 * BUS_PERIOD:
        return t, wheels, bits
    from scipy.interpolate import CubicSpline
    fine = np.arange(t[0], t[-1], BUS_PERIOD)
    return (fine, CubicSpline(t, wheels, axis=0)(fine),
            np.column_stack([np.interp(fine, t, bits[:, j]) for j in range(bits.shape[1])]))


def nominal_params(plant: Any, chain: Actuators) -> Params:
    """The nominal values of the causes' parameters."""
    return Params(stiffness=float(plant.k_d), rho=1.0, delay=chain.delay_cycles * BUS_PERIOD)


def motor_scale(c: Constants) -> np.ndarray:
    """Motor torque per unit robot-space effort per direction (rms over the wheels)."""
    t_tau = np.linalg.pinv(c.T.T) / c.n
    return np.sqrt(np.mean(t_tau ** 2, axis=0))


def rms_parts(residuals: list[np.ndarray], scale: np.ndarray) -> tuple[float, list[float]]:
    """(pooled rms in motor torque [Nm], rms per direction in its own unit)."""
    per = [float(np.sqrt(np.mean(r ** 2))) if r.size else 0.0 for r in residuals]
    n = [r.size for r in residuals]
    total = sum(n)
    pooled = math.sqrt(sum(k * (s * v) ** 2 for k, s, v in zip(n, scale, per)) / total) if total else 0.0
    return pooled, per


def diagnose_base(base: BaseLog, plant: Any, chain: Actuators,
                  validation: BaseLog | None = None) -> dict[str, Any]:
    """Diagnose a base log; return the JSON-ready report."""
    from sergio.diagnose.base_report import base_report
    prepared = prepare(base, plant, chain)
    ev = prepared.evaluator
    nominal = nominal_params(plant, chain)
    steps, final = select(ev, nominal)
    steps, final = _backward(ev, steps, final, nominal)
    other = prepare(validation, plant, chain) if validation is not None else None
    report = base_report(base, plant, chain, prepared, nominal, steps, final, other)
    _frame_loss(report, base)
    return report


def _backward(ev: Evaluator, steps: list, final: Params, nominal: Params) -> tuple[list, Params]:
    """Drop a finding that the others made moot (not significantly worse without it)."""
    changed = True
    while changed and steps:
        changed = False
        set_noise(ev, final)
        full = ev.evaluate(final)
        for k, step in enumerate(steps):
            without = apply_nominal(final, nominal, step.cause)
            fit = ev.evaluate(without)
            dof = 3 if (step.cause == "actuator_offset" and final.offset == "general") else 1
            if p_value(fit.rss, full.rss, dof, 1.0) >= ALPHA or gain(fit.rss, full.rss) < MIN_GAIN:
                steps = steps[:k] + steps[k + 1:]
                final = without
                changed = True
                break
    return steps, final


def _frame_loss(report: dict[str, Any], base: BaseLog) -> None:
    if base.held is None:
        report["not_tried"]["frame_loss"] = (
            f"needs a log with a row every bus cycle ({BUS_PERIOD * 1e3:g} ms); this one has "
            f"{base.log.period * 1e3:.3g} ms rows")
        return
    probability, burst = nominal_frame_loss()
    finding = frame_loss_finding(base.held, probability, burst, ALPHA)
    if finding is None:
        report["not_tried"]["frame_loss"] = (
            f"{len(base.held.bursts)} held bursts in {base.held.observable} observable cycles: "
            f"not more than the nominal bus loses")
        return
    finding["channel"] = "bus"
    report["findings"].append(finding)


def structure_ratio(ev: Evaluator, residuals: list[np.ndarray], rows: list[np.ndarray]) -> dict[str, float]:
    """Per direction: residual variance over its white-noise variance."""
    sigma = noise_sigma(ev, residuals, rows)
    return {DIRECTIONS[i]: float(np.mean(r ** 2) / sigma[i] ** 2) for i, r in enumerate(residuals) if r.size}


def unexplained(ratios: dict[str, float]) -> bool:
    """Structure remains in some direction."""
    return any(v > STRUCTURE_RATIO for v in ratios.values())
