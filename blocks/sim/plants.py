"""Plants of the simulated bus: the interface, the built-in stand-in, and the loader.

A plant is what the I/O boards drive and measure: per motor a torque in and a shaft
angle out, plus named sensors (the torso's callipers). The robot's own plants live
outside ``blocks`` (``sergio.models``) and are named in the bus YAML as
``module:Class``; when such a class cannot be imported yet, the built-in
``InertiaPlant`` stands in with the YAML's ``fallback`` parameters.
"""
from __future__ import annotations

import importlib
import logging
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import yaml

log = logging.getLogger("deployer")


class PlantError(Exception):
    """A plant could not be built or does not honour the plant interface."""


class Plant(Protocol):
    """What the bus needs of a plant (``set_brakes``, ``inject`` and ``prepare(dt)``, which
    precomputes what depends on the cycle time before the first cycle, are optional; so
    is a bool attribute ``compiled``, which the bus sets before ``prepare`` to the engine's
    mode: whether a step written for numba runs compiled or as Python, ``--no-jit``)."""

    n_motors: int

    def set_motor_torques(self, torques: np.ndarray) -> None:
        """Torques [Nm] at the motor shafts, one per motor, held until the next call."""

    def step(self, dt: float) -> None:
        """Advance the physics by ``dt`` seconds under the torques last set."""

    def motor_angles(self) -> np.ndarray:
        """Shaft angles [rad], one per motor."""

    def sensors(self) -> dict[str, np.ndarray]:
        """Named sensor values, e.g. ``{"calipers": [m, m]}``."""


def _vector(params: dict[str, Any], key: str, n: int, default: float) -> np.ndarray:
    value = params.get(key, default)
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.size != n:
        raise PlantError(f"InertiaPlant: parameter {key} has {arr.size} entries, n_motors is {n}")
    return arr


class InertiaPlant:
    """One inertia with viscous and Coulomb friction and a constant load per motor.

    The stand-in plant of the simulated bus, and the plant of its tests. Parameters (a
    YAML file and/or ``overrides``): ``n_motors``; per motor (a list, or one number for
    all) ``inertia`` [kg m^2 at the shaft], ``viscous`` [Nm s/rad], ``coulomb`` [Nm],
    ``load_torque`` [Nm, e.g. gravity, acting against positive torque],
    ``initial_angles`` [rad]; ``lifted_ratio`` [-] (inertia, friction and load scale of a
    lifted wheel); ``targets`` {name: motor index} for ``inject``; ``sensors``
    {name: {gain: [unit/rad], offset: [unit], motors: [index]}}, linear in the angles.
    A held motor (brake engaged or ``*_blocked`` fault) does not move.
    """

    def __init__(self, params_path: str | None, rng: np.random.Generator,
                 overrides: dict | None = None) -> None:
        params: dict[str, Any] = {}
        if params_path:
            with open(params_path, encoding="utf-8") as f:
                params.update(yaml.safe_load(f) or {})
        params.update(overrides or {})
        if "n_motors" not in params:
            raise PlantError("InertiaPlant: parameter n_motors is missing")
        n = int(params["n_motors"])
        if n < 1:
            raise PlantError(f"InertiaPlant: n_motors must be at least 1, got {n}")
        self.n_motors = n
        self.rng = rng
        self.inertia = _vector(params, "inertia", n, 1e-4)
        if np.any(self.inertia <= 0):
            raise PlantError(f"InertiaPlant: inertia must be positive, got {self.inertia.tolist()}")
        self.viscous = _vector(params, "viscous", n, 0.0)
        self.coulomb = _vector(params, "coulomb", n, 0.0)
        self.load = _vector(params, "load_torque", n, 0.0)
        if np.any(self.viscous < 0) or np.any(self.coulomb < 0):
            raise PlantError("InertiaPlant: viscous and coulomb friction must be non-negative")
        self.lifted_ratio = float(params.get("lifted_ratio", 0.1))
        self.targets: dict[str, int] = {str(k): int(v) for k, v in (params.get("targets") or {}).items()}
        self._sensor_maps: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        for name, m in (params.get("sensors") or {}).items():
            gain = np.array(m.get("gain", []), dtype=float)
            offset = np.array(m.get("offset", np.zeros(gain.size)), dtype=float)
            motors = np.array(m.get("motors", range(gain.size)), dtype=int)
            if not (gain.size == offset.size == motors.size) or np.any(motors >= n) or np.any(motors < 0):
                raise PlantError(f"InertiaPlant: sensor {name}: gain, offset and motors must have "
                                 f"equal sizes and motors must lie in 0..{n - 1}")
            self._sensor_maps[str(name)] = (gain, offset, motors)
        self._j, self._b = self.inertia.tolist(), self.viscous.tolist()
        self._c, self._load = self.coulomb.tolist(), self.load.tolist()
        self.angles = _vector(params, "initial_angles", n, 0.0).copy()
        self.velocities = np.zeros(n)
        self.torques = np.zeros(n)
        self.brakes = np.zeros(n, dtype=bool)
        self.blocked = np.zeros(n, dtype=bool)
        self.lifted = np.zeros(n, dtype=bool)

    def set_motor_torques(self, torques: np.ndarray) -> None:
        """Torques [Nm] at the motor shafts."""
        self.torques = np.array(torques, dtype=float)

    def set_brakes(self, engaged: np.ndarray) -> None:
        """Engaged brakes hold their motors."""
        self.brakes = np.array(engaged, dtype=bool)

    def step(self, dt: float) -> None:
        """Semi-implicit Euler: viscous friction implicit (stable for any dt), Coulomb
        friction removes at most the velocity it can in ``dt`` (so it sticks, never
        reverses the motion)."""
        scale = np.where(self.lifted, self.lifted_ratio, 1.0)
        j = self.inertia * scale
        denom = 1.0 + dt * self.viscous * scale / j
        drive = self.torques - self.load * scale
        v1 = (self.velocities + dt * drive / j) / denom
        dv_coulomb = dt * self.coulomb * scale / j / denom
        v2 = np.sign(v1) * np.maximum(np.abs(v1) - dv_coulomb, 0.0)
        held = self.brakes | self.blocked
        v2[held] = 0.0
        self.velocities = v2
        self.angles = self.angles + v2 * dt

    def motor_angles(self) -> np.ndarray:
        """Shaft angles [rad]."""
        return self.angles.copy()

    def sensors(self) -> dict[str, np.ndarray]:
        """The linear sensors of the parameters."""
        return {name: offset + gain * self.angles[motors]
                for name, (gain, offset, motors) in self._sensor_maps.items()}

    def inject(self, kind: str, target: str, active: bool) -> bool:
        """``*_blocked`` holds the target's motor, ``*_lifted`` scales its inertia,
        friction and load by ``lifted_ratio``; False for other kinds or unknown targets."""
        if target not in self.targets:
            return False
        i = self.targets[target]
        if kind.endswith("_blocked"):
            self.blocked[i] = active
        elif kind.endswith("_lifted"):
            self.lifted[i] = active
        else:
            return False
        return True


def import_class(spec: str) -> type:
    """The class named ``module:Class`` (ImportError/AttributeError if it is not there)."""
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise PlantError(f"plant class {spec!r} must be written module:Class")
    module = importlib.import_module(module_name)
    obj: Any = module
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def check_plant(name: str, plant: Any) -> None:
    """Raise PlantError unless ``plant`` has the methods and attributes the bus uses."""
    missing = [m for m in ("set_motor_torques", "step", "motor_angles", "sensors")
               if not callable(getattr(plant, m, None))]
    if missing:
        raise PlantError(f"plant {name} ({type(plant).__name__}) lacks {', '.join(missing)}")
    n = getattr(plant, "n_motors", None)
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise PlantError(f"plant {name} ({type(plant).__name__}): n_motors must be a positive int, got {n!r}")


def build_plant(name: str, class_spec: str, params: str | None, overrides: dict | None,
                fallback: dict | None, rng: np.random.Generator) -> tuple[Any, str]:
    """Build plant ``name``; return it and a note saying which class stands in.

    Import failures of ``class_spec`` (the robot's model not written or installed yet)
    fall back to ``InertiaPlant(None, rng, fallback)`` with a warning; a failure inside
    the plant's constructor is an error, not hidden by the fallback.
    """
    cls: type | None = None
    note = class_spec
    if class_spec:
        try:
            cls = import_class(class_spec)
        except (ImportError, AttributeError) as exc:
            if fallback is None:
                raise PlantError(f"plant {name}: cannot import {class_spec} ({exc}) and the bus "
                                 f"gives no fallback parameters") from None
            log.warning("simulated bus: plant %s: cannot import %s (%s); the built-in InertiaPlant "
                        "stands in with the fallback parameters", name, class_spec, exc)
            note = f"blocks.sim.plants:InertiaPlant (fallback for {class_spec})"
    if cls is None:
        if fallback is None:
            raise PlantError(f"plant {name}: neither class nor fallback parameters given")
        plant: Any = InertiaPlant(None, rng, fallback)
        if not class_spec:
            note = "blocks.sim.plants:InertiaPlant"
    else:
        if params and not Path(params).exists():
            raise PlantError(f"plant {name}: parameter file {params} does not exist")
        try:
            plant = cls(params, rng, overrides)
        except PlantError:
            raise
        except Exception as exc:
            raise PlantError(f"plant {name}: {class_spec}({params!r}, rng, overrides) failed: "
                             f"{type(exc).__name__}: {exc}") from exc
    check_plant(name, plant)
    return plant, note
