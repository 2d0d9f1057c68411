"""``diagnose torso``: a SERGIO torso log against the nominal torso model, per joint.

The thesis's own workflow (3.4): the motor torques the log's commands applied
(PWM bits -> volts -> amperes -> Nm through the bus's actuator chain) against
the torques the nominal model needs along the measured trajectory (inverse
dynamics: K_a l'' + gravity load + friction). Per drive that is the axis
diagnosis, with the spindle length as position and the torso's gravity load,
linear in the lumped masses P1..P3 and the trunk's centre-of-mass offset, as
its gravity term (``sergio.models.torso`` computes the columns, so the geometry
is the plant's own). The trunk goes first: its corrected P3 and offset enter
the legs' load, as in the thesis (3.4.3 before 3.4.4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Mapping

import numpy as np

from validate.axis import check_excitation, diagnose_states
from validate.data import AxisData
from validate.derivatives import States, cutoff_of, estimate_states
from analysis.errors import InputError
from validate.model import EffortModel
from sergio.diagnose.log import (BUS_PERIOD, Actuators, Log, frame_loss_finding,
                                 held_rows, is_bus_rate, nominal_frame_loss, parse_ports, signal)
from validate.statistics import ALPHA

JOINTS = ("legs", "trunk")        # plant and log order: [0] legs, [1] trunk
ORDER = ("trunk", "legs")         # diagnosis order (thesis 3.4.3, then 3.4.4)
PORTS = {
    "position": ("Encoders.out",),
    "command": ("OutputLimit.out", "Soem.Slave_1003.pwmDutyMotors.values"),
}


@dataclass(frozen=True)
class TorsoLog:
    """The torso signals of a log: spindle lengths [m] and motor torques [Nm], N x 2."""

    log: Log
    spindles: np.ndarray
    torques: np.ndarray
    ports: dict[str, str]


def nominal_plant(model: str = "design", overrides: Mapping[str, Any] | None = None) -> Any:
    """The nominal torso plant (``sergio.models.torso.Torso``) with ``model`` and overrides."""
    return _torso({**dict(overrides or {}), "model": model})


def _torso(overrides: Mapping[str, Any]) -> Any:
    from sergio.models.params import ParameterError
    from sergio.models.torso import Torso
    try:
        return Torso(overrides=dict(overrides))
    except (ParameterError, ValueError) as exc:
        raise InputError(f"nominal torso model: {exc}") from None


def read_torso(log: Log, chain: Actuators, plant: Any, columns: str | None = None) -> TorsoLog:
    """Pick the spindle lengths and commands from a log and turn the commands into torques."""
    ports = parse_ports(columns, PORTS)
    pos_port, spindles = signal(log, ports["position"], 2, "the spindle lengths [legs, trunk] [m]")
    cmd_port, bits = signal(log, ports["command"], 2, "the motor commands [legs, trunk] [bits]")
    torques = np.clip(chain.torque(bits), -plant.tau_max, plant.tau_max)
    return TorsoLog(log, spindles, torques, {"position": pos_port, "command": cmd_port})


def gravity_basis(spindles: np.ndarray, overrides: Mapping[str, Any] | None = None
                  ) -> dict[str, np.ndarray]:
    """Load torques [Nm] at the motors (N x 2) per unit lumped mass, from the plant itself.

    ``fixed``: gas springs and arm mass; ``P1``, ``P2``: per kg m; ``P3c``, ``P3s``: per
    kg m of P3 cos(offset) and P3 sin(offset). The load is linear in all of them; each
    column is the load of a plant (``identified`` gravity) with that unit mass only, and
    the nominal model's other ``overrides`` (gas springs, arm mass).
    """
    keep = {k: v for k, v in (overrides or {}).items()
            if not k.startswith(("model", "identified.", "design."))}

    def loads(p: tuple[float, float, float], offset: float) -> np.ndarray:
        unit = _torso({**keep, "model": "identified", "identified.P1": p[0], "identified.P2": p[1],
                       "identified.P3": p[2], "identified.trunk_com_offset": offset})
        return np.array([unit.load_torques(row) for row in spindles])

    fixed = loads((0.0, 0.0, 0.0), 0.0)
    return {"fixed": fixed,
            "P1": loads((1.0, 0.0, 0.0), 0.0) - fixed,
            "P2": loads((0.0, 1.0, 0.0), 0.0) - fixed,
            "P3c": loads((0.0, 0.0, 1.0), 0.0) - fixed,
            "P3s": loads((0.0, 0.0, 1.0), 0.5 * math.pi) - fixed}


def joint_model(plant: Any, joint: str, delay: float) -> EffortModel:
    """The nominal effort model of one drive in axis form (gravity as the torso's columns)."""
    i = JOINTS.index(joint)
    coulomb, direction = float(plant.coulomb[i]), float(plant.direction[i])
    if joint == "trunk":
        amplitude, phase = float(plant.P[2]), float(plant.com_offset)
    else:
        amplitude, phase = math.hypot(plant.P[0], plant.P[1]), math.atan2(plant.P[1], plant.P[0])
    terms: dict[str, float] = {"inertia": float(plant.K_a[i]), "delay": delay,
                               "gravity_amplitude": amplitude, "gravity_phase": phase,
                               "load_friction": float(plant.proportional[i])}
    if direction:
        terms.update(coulomb_pos=coulomb + direction, coulomb_neg=coulomb - direction)
    else:
        terms["coulomb"] = coulomb
    return EffortModel(**terms)


def trunk_gravity(model: EffortModel) -> tuple[float, float]:
    """(P3 [kg m], centre-of-mass offset [rad]) of a trunk model."""
    return model.gravity_amplitude, model.gravity_phase


def joint_states(torso: TorsoLog) -> dict[str, States]:
    """Differentiated states per joint (spindle length as q, motor torque as u), on one time
    base: both joints get the broader of their two signal bands (the legs' gravity load
    depends on the trunk's position)."""
    data = {joint: AxisData(t=torso.log.t, u=torso.torques[:, i], q=torso.spindles[:, i],
                            name=f"{torso.log.name} ({joint})") for i, joint in enumerate(JOINTS)}
    band = max(cutoff_of(d) for d in data.values())
    return {joint: estimate_states(d, band) for joint, d in data.items()}


def with_gravity(states: States, joint: str, basis: dict[str, np.ndarray],
                 trunk: tuple[float, float]) -> States:
    """Attach the joint's gravity columns; the fixed part leaves the effort."""
    i = JOINTS.index(joint)
    if joint == "trunk":
        fixed, col_a, col_b = basis["fixed"][:, i], basis["P3c"][:, i], basis["P3s"][:, i]
    else:
        p3, offset = trunk
        fixed = (basis["fixed"][:, i] + p3 * math.cos(offset) * basis["P3c"][:, i]
                 + p3 * math.sin(offset) * basis["P3s"][:, i])
        col_a, col_b = basis["P1"][:, i], basis["P2"][:, i]
    # on a band-limited log the effort is filtered: so is the part of it taken out here (the
    # columns themselves get the filter where they are used, basis.regressors)
    return replace(states, u=states.u - states.smooth(fixed), gravity_columns=(fixed, col_a, col_b))


def _smoothed(states: dict[str, States]) -> np.ndarray:
    return np.column_stack([states[j].q for j in JOINTS])


def _prepared(torso: TorsoLog, overrides: Mapping[str, Any] | None
              ) -> tuple[dict[str, States], dict[str, np.ndarray]]:
    states = joint_states(torso)
    return states, gravity_basis(_smoothed(states), overrides)


def diagnose_torso(torso: TorsoLog, plant: Any, chain: Actuators,
                   validation: TorsoLog | None = None,
                   overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Diagnose both drives; return the report (JSON-ready) with per-joint axis reports.

    ``plant`` is the nominal torso (``nominal_plant``), ``overrides`` the parameter
    overrides it was made with."""
    delay = chain.delay_cycles * BUS_PERIOD
    states, basis = _prepared(torso, overrides)
    other = _prepared(validation, overrides) if validation is not None else None
    nominal_trunk = joint_model(plant, "trunk", delay)
    trunk_pq = trunk_gravity(nominal_trunk)
    joints: dict[str, Any] = {}
    skipped: dict[str, str] = {}
    extended: dict[str, EffortModel] = {}
    for joint in ORDER:
        nominal = joint_model(plant, joint, delay)
        s = with_gravity(states[joint], joint, basis, trunk_pq)
        name = f"{torso.log.name} ({joint})"
        try:
            check_excitation(s, name)
        except InputError as exc:
            skipped[joint] = str(exc).split(": ", 1)[-1]
            extended[joint] = nominal
            continue
        v = None
        if other is not None:
            v = with_gravity(other[0][joint], joint, other[1], trunk_pq)
        report, selection, _ = diagnose_states(s, nominal, v, frozenset(), name)
        speed = float(np.median(np.abs(s.direction_velocity[s.usable]))) if s.usable.any() else 0.0
        joints[joint] = {"nominal_model": nominal, "report": report, "selection": selection,
                         "speed": speed}
        extended[joint] = selection.extended
        if joint == "trunk":
            trunk_pq = trunk_gravity(selection.extended)
    if not joints:
        reasons = "; ".join(f"{j}: {r}" for j, r in skipped.items())
        raise InputError(f"{torso.log.name}: no joint can be diagnosed ({reasons})")
    from sergio.diagnose.torso_report import torso_report
    report = torso_report(torso, plant, chain, joints, extended, skipped)
    _frame_loss(report, torso)
    return report


def _frame_loss(report: dict[str, Any], torso: TorsoLog) -> None:
    if not is_bus_rate(torso.log):
        report["not_tried"]["frame_loss"] = (
            f"needs a log with a row every bus cycle ({BUS_PERIOD * 1e3:g} ms); this one has "
            f"{torso.log.period * 1e3:.3g} ms rows")
        return
    held = held_rows(torso.log, torso.spindles)
    probability, burst = nominal_frame_loss()
    finding = frame_loss_finding(held, probability, burst, ALPHA)
    if finding is not None:
        finding["joint"] = "bus"
        report["findings"].append(finding)
    else:
        report["not_tried"]["frame_loss"] = (
            f"{len(held.bursts)} held bursts in {held.observable} observable cycles: "
            f"not more than the nominal bus loses")
