"""The effort model of one axis: its parameters, the MODEL.yaml schema and its linear coefficients.

effort(t) = inertia*qdd + viscous*qd + coulomb*sign(qd) + offset
          + gravity.amplitude*cos(q + gravity.phase)
          + [qd > 0]*(coulomb_pos + viscous_pos*qd) + [qd < 0]*(-coulomb_neg + viscous_neg*qd)
          + load_friction*|gravity effort|*sign(qd)
          + ripple.amplitude*sin(2*pi*q/ripple.period + ripple.phase)
with q, qd, qdd taken at t + delay. Absent terms are zero.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any, Mapping

import yaml

from analysis.errors import InputError

#: Nested groups of the YAML schema: group -> {key in the group: flat field name}.
GROUPS: dict[str, dict[str, str]] = {
    "gravity": {"amplitude": "gravity_amplitude", "phase": "gravity_phase"},
    "ripple": {"amplitude": "ripple_amplitude", "period": "ripple_period", "phase": "ripple_phase"},
}

#: The coefficients in which the model is linear (delay and ripple period excepted).
LINEAR = (
    "inertia", "viscous", "coulomb", "offset", "grav_a", "grav_b",
    "coulomb_pos", "coulomb_neg", "viscous_pos", "viscous_neg",
    "load_friction", "ripple_s", "ripple_c",
)
#: Parameters that enter nonlinearly and are searched, not solved.
NONLINEAR = ("delay", "ripple_period")


@dataclass(frozen=True)
class EffortModel:
    """All parameters of the axis effort model (flat names; zero means absent)."""

    inertia: float = 0.0
    viscous: float = 0.0
    coulomb: float = 0.0
    offset: float = 0.0
    gravity_amplitude: float = 0.0
    gravity_phase: float = 0.0
    coulomb_pos: float = 0.0
    coulomb_neg: float = 0.0
    viscous_pos: float = 0.0
    viscous_neg: float = 0.0
    load_friction: float = 0.0
    ripple_amplitude: float = 0.0
    ripple_period: float = 0.0
    ripple_phase: float = 0.0
    delay: float = 0.0

    def coefficients(self) -> dict[str, float]:
        """Return the linear coefficients plus delay and ripple period."""
        a, b = _polar_to_ab(self.gravity_amplitude, self.gravity_phase)
        rs, rc = _polar_to_ab(self.ripple_amplitude, self.ripple_phase)
        out = {name: getattr(self, name) for name in LINEAR if hasattr(self, name)}
        out.update(grav_a=a, grav_b=b, ripple_s=rs, ripple_c=rc)
        out.update(delay=self.delay, ripple_period=self.ripple_period)
        return out

    def with_coefficients(self, coef: Mapping[str, float]) -> "EffortModel":
        """Return a model with the given linear/nonlinear coefficients replaced."""
        merged = self.coefficients()
        merged.update(coef)
        amp, phase = _ab_to_polar(merged["grav_a"], merged["grav_b"])
        r_amp, r_phase = _ab_to_polar(merged["ripple_s"], merged["ripple_c"])
        flat = {k: float(v) for k, v in merged.items() if k in _FLAT}
        flat.update(gravity_amplitude=amp, gravity_phase=phase)
        flat.update(ripple_amplitude=r_amp, ripple_phase=r_phase)
        return replace(self, **flat)

    def has_direction_terms(self) -> bool:
        """Tell whether friction is given per direction of motion."""
        return any((self.coulomb_pos, self.coulomb_neg, self.viscous_pos, self.viscous_neg))

    def to_mapping(self, keep: frozenset[str] = frozenset()) -> dict[str, Any]:
        """Return the MODEL.yaml schema: nonzero terms plus the top-level keys in ``keep``."""
        flat = asdict(self)
        out: dict[str, Any] = {}
        grouped = {f for g in GROUPS.values() for f in g.values()}
        for name, value in flat.items():
            if name not in grouped and (value != 0.0 or name in keep):
                out[name] = float(value)
        for group, members in GROUPS.items():
            amplitude = flat[members["amplitude"]]
            if amplitude != 0.0 or group in keep:
                out[group] = {key: float(flat[field]) for key, field in members.items()}
        order = [f.name for f in fields(self)]
        rank = {name: i for i, name in enumerate(order)}
        rank.update(gravity=rank["gravity_amplitude"], ripple=rank["ripple_amplitude"])
        return dict(sorted(out.items(), key=lambda item: rank[item[0]]))


_FLAT = {f.name for f in fields(EffortModel)}


def _polar_to_ab(amplitude: float, phase: float) -> tuple[float, float]:
    return amplitude * math.cos(phase), amplitude * math.sin(phase)


def _ab_to_polar(a: float, b: float) -> tuple[float, float]:
    # A non-negative amplitude with the phase in (-pi, pi] makes the result unique.
    return math.hypot(a, b), (math.atan2(b, a) if (a or b) else 0.0)


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def model_from_mapping(data: Any, source: str = "model") -> EffortModel:
    """Build a model from the MODEL.yaml schema; unknown keys and non-numbers are errors."""
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise InputError(f"{source}: expected a mapping of model terms, got {type(data).__name__}")
    flat: dict[str, float] = {}
    top = (_FLAT - {f for g in GROUPS.values() for f in g.values()}) | set(GROUPS)
    for key, value in data.items():
        if key in GROUPS:
            if not isinstance(value, Mapping):
                raise InputError(f"{source}: {key} must be a mapping with {', '.join(GROUPS[key])}")
            for sub, sub_value in value.items():
                if sub not in GROUPS[key]:
                    raise InputError(
                        f"{source}: unknown key {key}.{sub} (known: {', '.join(GROUPS[key])})"
                    )
                flat[GROUPS[key][sub]] = _number(sub_value, f"{source}: {key}.{sub}")
        elif key in top:
            flat[key] = _number(value, f"{source}: {key}")
        else:
            raise InputError(f"{source}: unknown model term {key!r} (known: {', '.join(sorted(top))})")
    if flat.get("ripple_amplitude", 0.0) != 0.0 and flat.get("ripple_period", 0.0) <= 0.0:
        raise InputError(f"{source}: ripple.period must be positive when ripple.amplitude is set")
    for members in GROUPS.values():
        amp, phase = members["amplitude"], members["phase"]
        if flat.get(amp, 0.0) < 0.0:
            # A negative amplitude is the same term half a turn on; keep amplitudes >= 0.
            flat[amp] = -flat[amp]
            flat[phase] = flat.get(phase, 0.0) + math.pi
        if phase in flat:
            flat[phase] = math.remainder(flat[phase], 2.0 * math.pi)
    return EffortModel(**flat)


def load_model(path: str | Path) -> EffortModel:
    """Read MODEL.yaml; raise InputError for unreadable files and bad YAML."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise InputError(f"{path}: bad YAML{where}: {problem}") from None
    return model_from_mapping(data, str(path))
