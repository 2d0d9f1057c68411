"""The base report: findings in base parameters, the extended model as physics and bus settings."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
from scipy import stats

from sergio.diagnose.base import (DIRECTIONS, UNITS, WHEELS, BaseLog, Prepared, motor_scale,
                                  rms_parts, structure_ratio, unexplained)
from sergio.diagnose.base_eval import Params, set_noise
from sergio.diagnose.base_fit import Step
from sergio.diagnose.base_model import cutoff
from sergio.diagnose.log import BUS_PERIOD, Actuators
from validate.statistics import ALPHA, gain


def _offset_bits(prepared: Prepared, p: Params) -> tuple[dict[str, float], np.ndarray]:
    """Offsets per wheel [bits] of the fitted offset terms, and the robot-space force."""
    ev = prepared.evaluator
    if p.offset == "none":
        return {}, np.zeros(3)
    # the residual (logged minus needed) lacks what the amplifiers add: the offset is -theta
    theta = -ev.evaluate(p).theta
    per_bit = ev.offset_columns
    if p.offset == "general":
        bits = np.linalg.pinv(per_bit) @ theta          # minimum norm over the four wheels
        return {w: float(b) for w, b in zip(WHEELS, bits)}, theta
    j = int(p.offset[-1]) - 1
    return {WHEELS[j]: float(theta[0])}, per_bit[:, j] * theta[0]


def _parameters(cause: str, p: Params, prepared: Prepared, plant: Any) -> dict[str, Any]:
    c = prepared.evaluator.c
    if cause == "actuator_offset":
        bits, _ = _offset_bits(prepared, p)
        return {f"{w}.offset_bits": b for w, b in bits.items()}
    if cause == "time_delay":
        return {"delay": p.delay, "delay_cycles": p.delay / BUS_PERIOD}
    if cause == "drive_train_compliance":
        return {"frequency": math.sqrt(p.stiffness / c.J_w) / (2 * math.pi), "stiffness": p.stiffness,
                "air_resonance": math.sqrt(p.stiffness * (1 / c.J_w + 1 / (c.n ** 2 * c.J_m))) / (2 * math.pi),
                "floor_frequency": math.sqrt(p.stiffness / (c.n ** 2 * c.J_m)) / (2 * math.pi)}
    return {"wheel_radius": p.rho * float(plant.radius[0]), "ratio": p.rho}


def equivalent_channels(prepared: Prepared, p: Params) -> dict[str, float]:
    """Other single wheels whose offset explains the data as well as the chosen one.

    Offsets act through T^T: without rotation, wheel 1 at -d and wheel 3 at +d (or 2 and
    4) push the platform alike, so only a log that turns tells them apart."""
    if not p.offset.startswith("wheel"):
        return {}
    ev = prepared.evaluator
    best = ev.evaluate(p).rss
    out = {}
    for wheel in WHEELS:
        if wheel == p.offset:
            continue
        q = replace(p, offset=wheel)
        if ev.evaluate(q).rss - best < stats.chi2.isf(ALPHA, 1):
            out[f"{wheel}.offset_bits"] = next(iter(_offset_bits(prepared, q)[0].values()))
    return out


def _signature(cause: str, params: dict[str, Any], nominal: Params, plant: Any, p: Params,
               same: dict[str, float] | None = None) -> str:
    if cause == "actuator_offset":
        parts = ", ".join(f"{k.split('.')[0]} {v:+.1f}" for k, v in params.items())
        note = "" if len(params) == 1 else (" (minimum norm: any multiple of [1, -1, 1, -1] bits "
                                            "added to all four moves nothing)")
        if same:
            alt = ", ".join(f"{k.split('.')[0]} {v:+.1f}" for k, v in same.items())
            note += f"; {alt} explains it as well (the log does not turn the base enough to tell)"
        return (f"a constant effort the motion does not need, as offsets of {parts} command bits "
                f"on top of the compensated amplifier offsets{note}: an amplifier offset")
    if cause == "time_delay":
        return (f"the commands act {1e3 * params['delay']:.2f} ms after they are logged (nominal "
                f"{1e3 * nominal.delay:.2f} ms): a longer process-data or command delay")
    if cause == "drive_train_compliance":
        scale = math.sqrt(nominal.stiffness / params["stiffness"])
        return (f"the effort's dynamics fit a drive-train stiffness of {params['stiffness']:.4g} Nm/rad "
                f"(nominal {nominal.stiffness:.4g}): in the air an anti-resonance at "
                f"{params['frequency']:.2f} Hz and a resonance at {params['air_resonance']:.2f} Hz "
                f"(nominal {scale * params['frequency']:.2f}, {scale * params['air_resonance']:.2f}); on the "
                f"floor the mass line changes at {params['floor_frequency']:.2f} Hz "
                f"(nominal {scale * params['floor_frequency']:.2f})")
    return (f"the platform side weighs and rubs as with wheels of radius {params['wheel_radius']:.5g} m "
            f"(nominal {float(plant.radius[0]):.5g}, ratio {p.rho:.4f}): mass and inertia scale "
            f"with its square, roller friction with it")


def _replay(steps: list[Step], final: Params, nominal: Params) -> list[Params]:
    """The cumulative parameter sets after each finding, with the final values."""
    out, p = [], nominal
    for step in steps:
        if step.cause == "actuator_offset":
            p = replace(p, offset=final.offset)
        elif step.cause == "time_delay":
            p = replace(p, delay=final.delay)
        elif step.cause == "drive_train_compliance":
            p = replace(p, stiffness=final.stiffness)
        else:
            p = replace(p, rho=final.rho)
        out.append(p)
    return out


def _extended(final: Params, nominal: Params, prepared: Prepared, plant: Any,
              chain: Actuators) -> dict[str, Any]:
    physics: dict[str, Any] = {}
    if final.stiffness != nominal.stiffness:
        physics["drive.stiffness"] = final.stiffness
    if final.rho != nominal.rho:
        physics["kinematics.wheel_radius"] = final.rho * float(plant.radius[0])
    bus: dict[str, Any] = {}
    if final.delay != nominal.delay:
        bus["command_to_motion_cycles"] = final.delay / BUS_PERIOD
        bus["extra_delay_cycles"] = (final.delay - nominal.delay) / BUS_PERIOD
    bits, force = _offset_bits(prepared, final)
    if bits:
        bus["offset_bits"] = {w: float(chain.offset_bits[WHEELS.index(w)]) + b for w, b in bits.items()}
        bus["offset_force"] = [float(f) for f in force]
    text = ", ".join(f"base.{k}={v:.6g}" for k, v in physics.items())
    return {"physics": physics, "bus": bus, "soem_physics": f"[{text}]" if physics else ""}


def _validation(prepared: Prepared, other: Prepared | None, nominal: Params, final: Params,
                scale: np.ndarray) -> dict[str, Any]:
    theta = None
    if other is None:
        ev, rows, source = prepared.evaluator, prepared.evaluator.hold_rows, "held-out blocks of LOG"
    else:
        ev = other.evaluator
        rows = [np.union1d(a, b) for a, b in zip(ev.fit_rows, ev.hold_rows)]
        source = "validation log"
        theta = prepared.evaluator.evaluate(final).theta     # the offsets of LOG, not refitted
    rms_nom, _ = rms_parts(ev.residual_rows(nominal, rows), scale)
    rms_ext, _ = rms_parts(ev.residual_rows(final, rows, theta=theta), scale)
    return {"source": source, "samples": int(sum(r.size for r in rows)),
            "rms_nominal": rms_nom, "rms_extended": rms_ext,
            "gain": (1.0 - rms_ext / rms_nom) if rms_nom > 0 else 0.0}


def base_report(base: BaseLog, plant: Any, chain: Actuators, prepared: Prepared, nominal: Params,
                steps: list[Step], final: Params, other: Prepared | None) -> dict[str, Any]:
    """The JSON-ready base report."""
    ev = prepared.evaluator
    scale = motor_scale(ev.c)
    rows = ev.fit_rows
    set_noise(ev, nominal)
    res_nom = ev.residual_rows(nominal, rows)
    effort = [ev._measured(nominal.delay)[r, i] for i, r in enumerate(rows)]
    rms_nom, per_nom = rms_parts(res_nom, scale)
    rms_eff, per_eff = rms_parts(effort, scale)
    findings, before = [], ev.evaluate(nominal)
    for step, p in zip(steps, _replay(steps, final, nominal)):
        after = ev.evaluate(p)
        params = _parameters(step.cause, final, prepared, plant)
        channel = "base"
        if step.cause == "actuator_offset" and final.offset.startswith("wheel"):
            channel = final.offset
        same = equivalent_channels(prepared, final) if step.cause == "actuator_offset" else {}
        evidence_extra = {"equivalent": same} if same else {}
        findings.append({
            "channel": channel, "cause": step.cause, "parameters": params,
            "rms_after": rms_parts(ev.residual_rows(p, rows), scale)[0],
            "gain": gain(before.rss, after.rss),
            "evidence": {"signature": _signature(step.cause, params, nominal, plant, final, same),
                         **evidence_extra,
                         "p_value": step.p, "added_parameters": 3 if final.offset == "general"
                         and step.cause == "actuator_offset" else 1,
                         "holdout_gain": step.hold_gain, "alternatives": step.alternatives}})
        before = after
    set_noise(ev, final)
    ratios = structure_ratio(ev, ev.residual_rows(final, rows, white=True), rows)
    used = [DIRECTIONS[i] for i, r in enumerate(rows) if r.size]
    return {
        "mode": "base",
        "data": {"name": base.log.name, "samples": int(base.log.t.size), "period": base.log.period,
                 "ports": base.ports, "residual_rows": {DIRECTIONS[i]: int(r.size) for i, r in enumerate(rows)},
                 "held_out_rows": {DIRECTIONS[i]: int(r.size) for i, r in enumerate(ev.hold_rows)},
                 "events": int(prepared.motion.events.size), "lowpass_hz": cutoff(ev.m)},
        "nominal": {"model": "nominal (sergio/params/base.yaml, sergio/bus.yaml)", "rms": rms_nom,
                    "relative_error": rms_nom / rms_eff if rms_eff > 0 else 0.0,
                    "channels": {f"{DIRECTIONS[i]} [{UNITS[i]}]": {
                        "rms": per_nom[i], "relative_error": per_nom[i] / per_eff[i] if per_eff[i] else 0.0}
                        for i in range(3) if DIRECTIONS[i] in used}},
        "findings": findings,
        "extended_model": _extended(final, nominal, prepared, plant, chain),
        "validation": _validation(prepared, other, nominal, final, scale),
        "unexplained": unexplained(ratios),
        "residual_structure_ratio": ratios,
        "not_tried": {DIRECTIONS[i]: "the base never moves in this direction with every wheel and "
                      "roller turning" for i in range(3) if DIRECTIONS[i] not in used},
    }
