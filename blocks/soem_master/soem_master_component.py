"""soem_master::SoemMasterComponent: the EtherCAT master, simulated unless real hardware answers."""
from __future__ import annotations

import hashlib
import logging
import math
from importlib.metadata import entry_points
from dataclasses import replace
from typing import Any

import numpy as np

from deployer.core.compiled import jit_wanted
from deployer.core.errors import suggest
from deployer.core import DeployerError, LifecycleError, Property, TaskContext, component, operation

from blocks.sim import BusSpecError, FaultError, PlantError, SimBus, load_bus_spec

from .hardware import open_hardware

log = logging.getLogger("deployer")

#: Entry-point group and name of the installed default bus description: the value is a
#: ``module:attribute`` holding the path of a bus YAML (SERGIO's: ``sergio.bus:DEFAULT_BUS``).
BUS_GROUP = "deployer.simulated_buses"
BUS_DEFAULT = "default"


def default_bus_path() -> str | None:
    """The bus YAML announced as ``default`` in the entry-point group, if one is installed."""
    for ep in entry_points(group=BUS_GROUP):
        if ep.name == BUS_DEFAULT:
            return str(ep.load())
    return None


def _stable_hash(text: str) -> int:
    return int.from_bytes(hashlib.sha256(text.encode("utf-8")).digest()[:8], "little")


def _parse_scalar(text: str) -> Any:
    """A physics override value: a number, true/false, or the text itself."""
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return float(text) if any(c in text for c in ".eE") else int(text)
    except ValueError:
        return text


@component("soem_master::SoemMasterComponent")
class SoemMasterComponent(TaskContext):
    """The SOEM EtherCAT master: one service ``Slave_<hex address>`` per slave.

    At configure it opens ``ifname`` with a real master (pysoem) when that is installed
    and the interface exists; otherwise the simulated bus described by ``bus`` stands in
    (logged once). Each cycle: receive process data; if the frame is lost, no slave's
    ports are written or read this cycle; the slaves write their sensors and take their
    commands; the (simulated) plants advance one period. No working-counter check, no
    retry. Its outputs do not depend on this tick's inputs (``feedthrough = False``), so
    it closes the control loop.
    """

    feedthrough = False

    ifname = Property("string", "eth0", "network interface of the EtherCAT bus")
    bus = Property("string", "", "bus-description YAML of the simulated bus; empty: the installed "
                   "default (entry point deployer.simulated_buses, name default)")
    physics = Property("strings", [], "overrides of the simulated plants' parameters, each "
                       "'plant.param=value' (e.g. 'base.config=air', 'torso.model=design'); read at configure")
    seed = Property("int", -1, "seed of the simulated bus (frame loss, noise, plants), read at configure; "
                    "-1: derived from the deployer's seed and the component name")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.sim: SimBus | None = None
        self.hardware: Any = None
        self._slaves: list[str] = []
        self._announced = False

    # -- lifecycle -----------------------------------------------------------------------------
    def configure_hook(self) -> bool:
        self._teardown()
        hardware, reason = open_hardware(self.ifname)
        if hardware is not None:
            self.hardware = hardware
            hardware.bind(self)
            self._slaves = hardware.slave_names()
            log.info("%s: EtherCAT master on %s, %d slaves", self.name, self.ifname, len(self._slaves))
            return True
        self.require(self.seed >= -1, f"{self.name}: property seed must be >= 0 (or -1: derived), got {self.seed}")
        path = self.bus or default_bus_path()
        self.require(bool(path), f"{self.name}: property bus is empty and no default simulated bus is "
                                 f"installed (entry point group {BUS_GROUP}, name {BUS_DEFAULT}); "
                                 "set bus to a bus-description YAML")
        what = f"property bus = {self.bus!r}" if self.bus else f"default bus {path!r}"
        try:
            spec = self._with_physics(load_bus_spec(path))
            sim = SimBus(spec, self._seed_sequence())
        except (BusSpecError, PlantError) as exc:
            raise LifecycleError(f"{self.name}: {what}: {exc}") from None
        sim.bind(self)
        self.sim = sim
        self._slaves = sim.slave_names()
        if not self._announced:
            self._announced = True
            plants = ", ".join(f"{n}: {note}" for n, note in sim.plant_notes.items())
            log.warning("%s: no EtherCAT master on %s: using the simulated bus (%s; slaves %s; "
                        "plants %s). Why no real master: %s", self.name, self.ifname, path,
                        ", ".join(self._slaves), plants, reason)
        return True

    def _with_physics(self, spec: Any) -> Any:
        """The bus spec with the ``physics`` overrides merged into its plants' overrides."""
        extra: dict[str, dict[str, Any]] = {}
        for item in self.physics:
            key, eq, value = item.partition("=")
            plant, dot, param = key.strip().partition(".")
            self.require(bool(eq and dot and param), f"{self.name}: property physics has {item!r}: "
                                                     "expected 'plant.param=value'")
            self.require(plant in spec.plants, f"{self.name}: property physics names plant {plant!r}; the "
                                               f"bus has {', '.join(spec.plants)}{suggest(plant, spec.plants)}")
            extra.setdefault(plant, {})[param] = _parse_scalar(value.strip())
        if not extra:
            return spec
        plants = {n: replace(ps, overrides={**(ps.overrides or {}), **extra.get(n, {})})
                  for n, ps in spec.plants.items()}
        return replace(spec, plants=plants)

    def _seed_sequence(self) -> np.random.SeedSequence:
        if self.seed >= 0:
            return np.random.SeedSequence(self.seed)
        run_seed = int(getattr(self.engine, "seed", 0) or 0)
        return np.random.SeedSequence([run_seed, _stable_hash(self.name)])

    def start_hook(self) -> bool:
        self.require(self.period() > 0, f"{self.name}: needs a periodic activity (the bus cycle), "
                                        f"its period is {self.period()} s")
        if self.sim is not None:
            self.sim.prepare(self.period(), self.engine.jit if self.engine is not None else jit_wanted())
        return True

    def update_hook(self) -> None:
        backend = self.sim if self.sim is not None else self.hardware
        backend.cycle(self.time(), self.period())

    def cleanup_hook(self) -> None:
        self._teardown()

    def _teardown(self) -> None:
        for name in self._slaves:
            svc = self.services.pop(name, None)
            if svc is not None:
                for port in list(svc.ports):
                    svc.remove_port(port)
        self._slaves = []
        if self.hardware is not None:
            self.hardware.close()
        self.hardware = None
        self.sim = None

    # -- fault injection -------------------------------------------------------------------------
    def _require_sim(self, op: str) -> SimBus:
        if self.sim is None:
            raise DeployerError(f"{self.name}.{op}: faults need the simulated bus, configured "
                                f"(state {self.state.name}{', real hardware' if self.hardware else ''})")
        return self.sim

    @operation(name="injectFault")
    def inject_fault(self, kind: str, target: str, start_time: float, duration: float,
                     magnitude: float = math.nan) -> bool:
        """Inject fault ``kind`` on ``target`` from start_time for duration [s] (simulated
        time); magnitude (counts, bits or metres, by kind) defaults to the bus YAML's."""
        sim = self._require_sim("injectFault")
        try:
            fault = sim.inject_fault(kind, target, start_time, duration, magnitude)
        except FaultError as exc:
            raise DeployerError(f"{self.name}.injectFault: {exc}") from None
        log.info("%s: fault scheduled: %s", self.name, fault.describe())
        return True

    @operation(name="clearFaults")
    def clear_faults(self) -> bool:
        """Remove every injected fault (active plant faults are switched off)."""
        self._require_sim("clearFaults").clear_faults()
        return True

    @operation(name="listFaults")
    def list_faults(self) -> list[str]:
        """The injected faults, one line each."""
        return self._require_sim("listFaults").faults.describe()

    @operation(name="faultKinds")
    def fault_kinds(self) -> list[str]:
        """Every fault kind of this bus with its valid targets, one line each."""
        return [f"{k}: {', '.join(t) or '(no target on this bus)'}"
                for k, t in self._require_sim("faultKinds").fault_kinds().items()]

    @operation(name="lostFrames")
    def lost_frames(self) -> int:
        """Cycles whose process-data frame was lost since configure."""
        backend = self.sim if self.sim is not None else self.hardware
        return int(backend.frames_lost) if backend is not None else 0
