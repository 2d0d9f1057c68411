"""The running simulated EtherCAT bus: plants, slaves, process-data delay, loss and faults.

One cycle (``SimBus.cycle``), as the SOEM master component runs it each period:

1. faults: switch plant faults at window edges, collect the active bus-level ones;
2. frame: lost if a fault window or the random burst process says so;
3. every board samples the plants now; the sample joins a queue ``delay_sensors``
   cycles long;
4. if the frame arrived: every slave writes the sample of ``delay_sensors`` cycles ago
   to its output ports, then reads its input ports (latest values) into a record; if
   lost, no port is written or read and the boards keep the previous record;
5. the record of ``delay_commands`` cycles ago reaches the boards: they drive the
   plants (torques, brakes); once no frame has arrived for longer than
   ``process_data.watchdog`` seconds, the boards' watchdog switches their outputs off
   (drives 0, enables and digital outputs false) until a frame arrives;
6. the plants integrate one period; the boards advance their own state.

So a command read in cycle k acts on the plant in cycle k + delay_commands, and its
effect on a sensor is written in cycle k + delay_commands + 1 + delay_sensors.
"""
from __future__ import annotations

import logging
import math
from collections import deque
from typing import Any

import numpy as np

from .dynamixel_bridge import DynamixelBridge
from .el2008 import EL2008, brake_plants
from .faults import BUS_KINDS, DEFAULT_MAGNITUDES, PLANT_KINDS, Fault, FaultError, FaultSchedule
from .plants import PlantError, build_plant
from .slave import Actuation, SampleContext, SimSlave
from .spec import BusSpec, DynamixelSpec, EL2008Spec, ES030Spec
from .tue_es030 import TUeES030

log = logging.getLogger("deployer")


class SimBus:
    """The state of one simulated bus built from a BusSpec (the description stays shared)."""

    def __init__(self, spec: BusSpec, seed: np.random.SeedSequence) -> None:
        self.spec = spec
        loss_seq, noise_seq, *plant_seqs = seed.spawn(2 + len(spec.plants))
        self.loss_rng = np.random.default_rng(loss_seq)
        self.noise_rng = np.random.default_rng(noise_seq)
        self.plants: dict[str, Any] = {}
        self.plant_notes: dict[str, str] = {}
        for (name, ps), ss in zip(spec.plants.items(), plant_seqs):
            self.plants[name], self.plant_notes[name] = build_plant(
                name, ps.class_, ps.params, ps.overrides, ps.fallback, np.random.default_rng(ss))
        self._check_targets()
        self.slaves: list[SimSlave] = []
        for s in spec.slaves:
            if isinstance(s, ES030Spec):
                self.slaves.append(TUeES030(s, spec.targets))
            elif isinstance(s, EL2008Spec):
                self.slaves.append(EL2008(s, spec.targets))
            elif isinstance(s, DynamixelSpec):
                self.slaves.append(DynamixelBridge(s))
        self._check_sensors()
        self.brake_plants = sorted({p for s in spec.slaves if isinstance(s, EL2008Spec)
                                    for p in brake_plants(s, spec.targets)})
        for p in list(self.brake_plants):
            if not callable(getattr(self.plants[p], "set_brakes", None)):
                log.warning("simulated bus: plant %s has no set_brakes; its brake bits have no effect", p)
                self.brake_plants.remove(p)
        self._slices: list[tuple[int, int]] = []
        k = 0
        for s in self.slaves:
            self._slices.append((k, k + s.n_noise))
            k += s.n_noise
        self.n_noise = k
        self._n_motors = {n: int(p.n_motors) for n, p in self.plants.items()}
        self._n_brakes = {n: int(self.plants[n].n_motors) for n in self.brake_plants}
        self.history: deque = deque(maxlen=spec.delay_sensors + 1)
        initial = tuple(s.initial_record() for s in self.slaves)
        self.commands: deque = deque([initial] * spec.delay_commands, maxlen=spec.delay_commands + 1)
        self._last_record = initial
        self.faults = FaultSchedule()
        self.frames_lost = 0
        self.last_lost = False
        self._silent = 0.0      # seconds since the last frame arrived (the boards' watchdog)
        self.watchdog_tripped = False
        self._safe_record = initial
        self._burst_left = 0
        self.last_actuation: Actuation | None = None

    # -- checks against the built plants -------------------------------------------------------
    def _check_targets(self) -> None:
        for t in self.spec.targets.values():
            n = int(self.plants[t.plant].n_motors)
            if t.motor >= n:
                raise PlantError(f"bus file {self.spec.path}: targets.{t.name}.motor is {t.motor}, "
                                 f"plant {t.plant} has {n} motors")

    def _check_sensors(self) -> None:
        needs: list[tuple[str, str, int, str]] = []
        for s in self.spec.slaves:
            if not isinstance(s, ES030Spec):
                continue
            for c in s.caliphers:
                if c is not None:
                    needs.append((self.spec.targets[c.target].plant, c.sensor, c.index, f"{s.name} caliphers"))
            for port, chans in s.analog.items():
                for a in chans:
                    if a.kind == "sensor":
                        if a.params["plant"] not in self.plants:
                            raise PlantError(f"bus file {self.spec.path}: {s.name} {port}: no plant "
                                             f"{a.params['plant']!r}")
                        needs.append((a.params["plant"], a.params["sensor"], a.params["index"], f"{s.name} {port}"))
        cache: dict[str, dict] = {}
        for plant, sensor, index, who in needs:
            values = cache.setdefault(plant, self.plants[plant].sensors())
            if sensor not in values or np.asarray(values[sensor]).size <= index:
                raise PlantError(f"{who} reads sensor {sensor}[{index}] of plant {plant} "
                                 f"({self.plant_notes[plant]}), which provides "
                                 f"{ {k: np.asarray(v).size for k, v in values.items()} }")

    # -- ports ------------------------------------------------------------------------------
    def bind(self, owner: Any) -> None:
        """Create one service per slave in ``owner`` (a component) and its ports."""
        for s in self.slaves:
            s.bind(owner.provides(s.name))

    def slave_names(self) -> list[str]:
        """The slaves in bus order."""
        return [s.name for s in self.slaves]

    # -- the cycle ----------------------------------------------------------------------------
    def _random_loss(self) -> bool:
        u = self.loss_rng.random()  # drawn every cycle, so faults never shift the stream
        if self._burst_left > 0:
            self._burst_left -= 1
            return True
        if u < self.spec.frame_loss_probability:
            self._burst_left = int(self.loss_rng.integers(self.spec.burst_min, self.spec.burst_max + 1)) - 1
            return True
        return False

    def prepare(self, dt: float, compiled: bool = True) -> None:
        """Let the plants precompute what depends on the cycle time ``dt`` (called when
        the master starts), so that the first cycle costs what the others do; a plant with
        a ``compiled`` attribute runs its step compiled or not as the engine (``--no-jit``)."""
        for plant in self.plants.values():
            if hasattr(plant, "compiled"):
                plant.compiled = compiled
            prepare = getattr(plant, "prepare", None)
            if prepare is not None:
                prepare(dt)

    def cycle(self, t: float, dt: float) -> None:
        """Run one bus cycle at time ``t`` and integrate the plants over ``dt``."""
        fs = self.faults.update(t, self.plants)
        lost = self._random_loss()
        if fs.any and "frame_loss" in fs.active:
            lost = True
        noise = self.noise_rng.standard_normal(self.n_noise).tolist() if self.n_noise else []
        ctx = SampleContext(t, self.plants)
        self.history.append(tuple([s.sample(ctx, fs, noise[a:b])
                                   for s, (a, b) in zip(self.slaves, self._slices)]))
        self.last_lost = lost
        if lost:
            self.frames_lost += 1
            self._silent += dt
            record = self._last_record
            if self.spec.watchdog > 0.0 and self._silent > self.spec.watchdog + 1e-12:
                record = self._safe_record
                if not self.watchdog_tripped:
                    self.watchdog_tripped = True
                    log.warning("simulated bus: t=%.3f s: no process data for %.0f ms: the boards' "
                                "watchdog switched their outputs off (drives 0, enables false) "
                                "until a frame arrives", t, self._silent * 1e3)
        else:
            if self.watchdog_tripped:
                self.watchdog_tripped = False
                log.warning("simulated bus: t=%.3f s: process data again after %.0f ms: the boards "
                            "take the commands that arrive", t, self._silent * 1e3)
            self._silent = 0.0
            for s, snap in zip(self.slaves, self.history[0]):
                s.write(snap, fs)
            record = tuple(s.read() for s in self.slaves)
            self._last_record = record
        self.commands.append(record)
        applied = self.commands[0]

        power_cut = bool(self.spec.emergency_cuts_power and fs.any
                         and any(fs.has("emergency_pressed", line) for line in self.spec.emergency_lines))
        # plain lists (floats, bools): the boards set single entries, slow on numpy arrays
        act = Actuation({n: [0.0] * k for n, k in self._n_motors.items()},
                        {n: [False] * k for n, k in self._n_brakes.items()}, {}, power_cut)
        for s, r in zip(self.slaves, applied):
            s.apply(r, fs, act)
        for n, p in self.plants.items():
            p.set_motor_torques(act.torques[n])
        for n in self.brake_plants:
            self.plants[n].set_brakes(act.brakes[n])
        for p in self.plants.values():
            p.step(dt)
        for s in self.slaves:
            s.advance(dt, act)
        self.last_actuation = act

    # -- faults ---------------------------------------------------------------------------------
    def _bus_targets(self, kind: str) -> list[str]:
        es = [s for s in self.spec.slaves if isinstance(s, ES030Spec)]
        if kind == "frame_loss":
            return ["bus", *self.slave_names()]
        if kind == "heartbeat_loss":
            return ["bus", *(s.name for s in es)]
        if kind in ("encoder_freeze", "encoder_jump"):
            tg = [e.target for s in es for e in s.encoders if e is not None]
            return _unique(tg) + [s.name for s in es]
        if kind in ("motor_disconnected", "amplifier_offset"):
            return _unique([d.target for s in es for d in s.drives])
        if kind == "calliper_wrong":
            return _unique([c.target for s in es for c in s.caliphers if c is not None])
        if kind == "brake_released":
            return _unique([t for s in self.spec.slaves if isinstance(s, EL2008Spec) for _, t in s.brakes])
        if kind == "emergency_pressed":
            return list(self.spec.emergency_lines)
        return []

    def _plant_targets(self, kind: str) -> dict[str, str]:
        """Target -> plant for every target whose plant models ``kind``."""
        out: dict[str, str] = {}
        busy = {(f.kind, f.target) for f in self.faults.faults if f.plant and f.active}
        for name, t in self.spec.targets.items():
            plant = self.plants[t.plant]
            inject = getattr(plant, "inject", None)
            if not callable(inject):
                continue
            # a plant fault off that is already off is a no-op: it tells whether the plant knows it
            if (kind, name) in busy or inject(kind, name, False):
                out[name] = t.plant
        return out

    def fault_kinds(self) -> dict[str, list[str]]:
        """Every fault kind this bus can inject and its valid targets."""
        kinds = {k: self._bus_targets(k) for k in BUS_KINDS}
        for k in PLANT_KINDS:
            kinds[k] = list(self._plant_targets(k))
        return kinds

    def inject_fault(self, kind: str, target: str, start: float, duration: float,
                     magnitude: float = math.nan) -> Fault:
        """Schedule a fault; raise FaultError naming the valid kinds or targets."""
        if not math.isfinite(start):
            raise FaultError(f"start_time must be a finite time in seconds, got {start}")
        if math.isnan(duration) or duration < 0:
            raise FaultError(f"duration must be a non-negative time in seconds, got {duration}")
        if math.isnan(magnitude):
            magnitude = self.spec.fault_magnitudes.get(kind, DEFAULT_MAGNITUDES.get(kind, math.nan))
        if kind in BUS_KINDS:
            valid = self._bus_targets(kind)
            if target not in valid:
                raise FaultError(f"fault {kind} takes a target among {', '.join(valid) or 'none on this bus'}; "
                                 f"got {target!r}")
            fault = Fault(kind, target, start, duration, magnitude)
        else:
            plant_targets = self._plant_targets(kind)
            if not plant_targets:
                known = [*BUS_KINDS, *PLANT_KINDS]
                raise FaultError(f"unknown fault kind {kind!r} (no plant models it either); valid kinds: "
                                 f"{', '.join(known)}")
            if target not in plant_targets:
                raise FaultError(f"fault {kind} takes a target among {', '.join(plant_targets)}; got {target!r}")
            fault = Fault(kind, target, start, duration, magnitude, plant=plant_targets[target])
        self.faults.add(fault)
        return fault

    def clear_faults(self) -> None:
        """Remove every injected fault (plant faults switched off)."""
        self.faults.clear(self.plants)


def _unique(names: list[str]) -> list[str]:
    return list(dict.fromkeys(names))
