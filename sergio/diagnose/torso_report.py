"""The torso report: per-joint axis reports merged into one, in torso parameters.

Findings keep the axis mode's causes and fields, tagged with their ``joint``;
the gravity error is given as the thesis's lumped masses (legs: ``P1``, ``P2``;
trunk: ``P3`` and ``trunk_com_offset``), an ``offset`` as ``actuator_offset``
(Nm and command bits). The extended model is also given as the torso
parameters of ``sergio/params/torso.yaml``, ready for the simulator's
``Soem.physics`` (so the fitted model can be simulated).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from validate.model import EffortModel
from validate.uncertainty import interval
from sergio.diagnose.log import Actuators

JOINT_INDEX = {"legs": 0, "trunk": 1}
_SOURCES = {"held-out blocks of DATA": "held-out blocks of LOG", "validation data": "validation log"}


def _gravity_parameters(joint: str, amplitude: float, phase: float) -> dict[str, float]:
    if joint == "trunk":
        return {"P3": amplitude, "trunk_com_offset": phase}
    return {"P1": amplitude * math.cos(phase), "P2": amplitude * math.sin(phase)}


def _gravity_errors(joint: str, params: dict[str, float], errors: dict[str, float]
                    ) -> dict[str, float]:
    """Standard errors in torso parameters (the legs' P1, P2 from amplitude and phase,
    their correlation neglected)."""
    s_a, s_p = errors.get("gravity.amplitude", 0.0), errors.get("gravity.phase", 0.0)
    if joint == "trunk":
        return {"P3": s_a, "trunk_com_offset": s_p}
    amplitude = math.hypot(params["P1"], params["P2"])
    phase = math.atan2(params["P2"], params["P1"])
    return {"P1": math.hypot(math.cos(phase) * s_a, amplitude * math.sin(phase) * s_p),
            "P2": math.hypot(math.sin(phase) * s_a, amplitude * math.cos(phase) * s_p)}


def _gravity_signature(joint: str, params: dict[str, float], nominal: dict[str, float]) -> str:
    if joint == "trunk":
        return (f"the trunk's load follows its gravity term with P3 = {params['P3']:.4g} kg m "
                f"(nominal {nominal['P3']:.4g}) and the centre of mass "
                f"{math.degrees(params['trunk_com_offset']):+.2f} deg off the hip-shoulder line "
                f"(nominal {math.degrees(nominal['trunk_com_offset']):+.2f}): a mass or "
                f"centre-of-mass error (thesis eq. 3.37)")
    return (f"the legs' load follows their gravity terms with P1 = {params['P1']:.4g}, "
            f"P2 = {params['P2']:.4g} kg m (nominal {nominal['P1']:.4g}, {nominal['P2']:.4g}): "
            f"mass or centre-of-mass errors of the links (thesis eq. 3.36)")


def _translate(finding: dict[str, Any], joint: str, nominal: EffortModel,
               chain: Actuators) -> dict[str, Any]:
    out = {"joint": joint, **finding}
    cause = finding["cause"]
    if cause == "gravity_error":
        p = finding["parameters"]
        params = _gravity_parameters(joint, p["gravity.amplitude"], p["gravity.phase"])
        nom = _gravity_parameters(joint, nominal.gravity_amplitude, nominal.gravity_phase)
        out["parameters"] = params
        out["evidence"] = {**finding["evidence"], "signature": _gravity_signature(joint, params, nom)}
        if "uncertainty" in finding:
            out["uncertainty"] = _gravity_errors(joint, params, finding["uncertainty"])
            out["ci95"] = {k: interval(params[k], e) for k, e in out["uncertainty"].items()}
    elif cause == "offset":
        offset = finding["parameters"]["offset"]
        bits = offset / float(chain.nm_per_bit[JOINT_INDEX[joint]])
        out["cause"] = "actuator_offset"
        out["parameters"] = {"offset": offset, "offset_bits": bits}
        if "uncertainty" in finding:
            error = finding["uncertainty"]["offset"]
            out["uncertainty"] = {"offset": error,
                                  "offset_bits": error / abs(float(chain.nm_per_bit[JOINT_INDEX[joint]]))}
            out["ci95"] = {k: interval(out["parameters"][k], e) for k, e in out["uncertainty"].items()}
        out["evidence"] = {**finding["evidence"], "signature": (
            f"a constant {offset:+.4g} Nm ({bits:+.1f} command bits) on the {joint} drive, "
            f"whatever the direction or pose: an amplifier offset (or a constant load)")}
    return out


def physics(extended: dict[str, EffortModel], nominal: dict[str, EffortModel],
            plant: Any, speeds: dict[str, float]) -> tuple[dict[str, Any], list[str]]:
    """The extended model as torso.yaml parameters, and the terms those cannot carry.

    The torso model has no viscous friction: viscous terms are folded into the Coulomb
    levels at the log's median speed (at one speed the two cannot be told apart anyway).
    """
    out: dict[str, Any] = {"model": "identified"}
    trunk, legs = extended["trunk"], extended["legs"]
    legs_p = _gravity_parameters("legs", legs.gravity_amplitude, legs.gravity_phase)
    out["identified.P1"], out["identified.P2"] = legs_p["P1"], legs_p["P2"]
    out["identified.P3"] = trunk.gravity_amplitude
    out["identified.trunk_com_offset"] = trunk.gravity_phase
    coulomb, direction, proportional, inertia = [], [], [], []
    left: list[str] = []
    for joint in ("legs", "trunk"):
        m, v = extended[joint], speeds.get(joint, 0.0)
        # an offset is, while the drive moves, the direction term (the torso model has no
        # offset; diagnose's separability says the data cannot tell them apart)
        up = m.coulomb + m.coulomb_pos + (m.viscous + m.viscous_pos) * v + m.offset
        down = m.coulomb + m.coulomb_neg + (m.viscous + m.viscous_neg) * v - m.offset
        coulomb.append(0.5 * (up + down))
        direction.append(0.5 * (up - down))
        proportional.append(m.load_friction)
        inertia.append(m.inertia)
        if any((m.viscous, m.viscous_pos, m.viscous_neg)):
            left.append(f"{joint}.viscous (folded into the Coulomb levels at {v:.3g} m/s)")
        if m.offset:
            left.append(f"{joint}.offset (as the direction term: the same while moving)")
        if m.ripple_amplitude:
            left.append(f"{joint}.ripple_amplitude")
        if m.delay != nominal[joint].delay:
            left.append(f"{joint}.delay (a bus delay, sergio/bus.yaml process_data)")
    out["identified.coulomb"] = coulomb
    out["identified.direction"] = direction
    out["identified.proportional"] = proportional
    if not np.allclose(inertia, plant.K_a):
        out["drive.inertia_gain"] = inertia
    return out, left


def _override(params: dict[str, Any]) -> str:
    def fmt(v: Any) -> str:
        if isinstance(v, list):
            return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"
        return f"{v:.6g}" if isinstance(v, float) else str(v)
    return "[" + ", ".join(f"torso.{k}={fmt(v)}" for k, v in params.items()) + "]"


def _pooled(parts: list[tuple[int, float]]) -> float:
    total = sum(n for n, _ in parts)
    return math.sqrt(sum(n * r * r for n, r in parts) / total) if total else 0.0


def torso_report(torso: Any, plant: Any, chain: Actuators, joints: dict[str, Any],
                 extended: dict[str, EffortModel], skipped: dict[str, str]) -> dict[str, Any]:
    """Merge the per-joint axis reports into the torso report."""
    nominal_models = {j: joints[j]["nominal_model"] if j in joints else extended[j]
                      for j in ("legs", "trunk")}
    reports = {j: v["report"] for j, v in joints.items()}
    findings = []
    for joint, report in reports.items():
        findings += [_translate(f, joint, nominal_models[joint], chain) for f in report["findings"]]
    fit = [(r["data"]["fit_samples"], r["nominal"]["rms"]) for r in reports.values()]
    effort = [(r["data"]["fit_samples"], r["nominal"]["rms"] / max(r["nominal"]["relative_error"], 1e-300))
              for r in reports.values()]
    val = [(r["validation"]["samples"], r["validation"]["rms_nominal"]) for r in reports.values()]
    val_ext = [(r["validation"]["samples"], r["validation"]["rms_extended"]) for r in reports.values()]
    rms_nominal, rms_extended = _pooled(val), _pooled(val_ext)
    params, left = physics(extended, nominal_models, plant,
                           {j: v["speed"] for j, v in joints.items()})
    return {
        "mode": "torso",
        "data": {"name": torso.log.name, "samples": int(torso.log.t.size),
                 "period": torso.log.period, "ports": torso.ports,
                 "joints": {j: r["data"] for j, r in reports.items()}},
        "nominal": {"model": plant.model, "rms": _pooled(fit),
                    "relative_error": _pooled(fit) / max(_pooled(effort), 1e-300),
                    "joints": {j: r["nominal"] for j, r in reports.items()}},
        "findings": findings,
        "extended_model": {
            "physics": params,
            "soem_physics": _override(params),
            "not_in_physics": left,
            "joints": {j: m.to_mapping() for j, m in extended.items()},
        },
        "validation": {"source": _SOURCES.get(next(iter(reports.values()))["validation"]["source"]),
                       "rms_nominal": rms_nominal, "rms_extended": rms_extended,
                       "gain": (1.0 - rms_extended / rms_nominal) if rms_nominal > 0 else 0.0,
                       "joints": {j: r["validation"] for j, r in reports.items()}},
        "unexplained": any(r["unexplained"] for r in reports.values()),
        "residual_structure_ratio": {j: r["residual_structure_ratio"] for j, r in reports.items()},
        "not_tried": {**{j: r["not_tried"] for j, r in reports.items()},
                      **{j: f"not diagnosed: {reason}" for j, reason in skipped.items()}},
    }
