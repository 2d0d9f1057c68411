"""SUPERVISORY::Supervisor: body parts' states, and the peer components each state runs."""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from deployer.core import (Input, NewData, Output, Property, State, TaskContext, component,
                           operation)
from deployer.core.errors import DeployerError, not_found, suggest
from deployer.core.msgs import DiagnosticArray, DiagnosticStatus
from deployer.core.types import all_finite

log = logging.getLogger("deployer")

IDLE, OPERATIONAL, HOMING, ERROR = "Idle", "Operational", "Homing", "Error"
#: ``level`` of a part's entry in ``hardware_status``.
STATE_LEVELS = {IDLE: 0, OPERATIONAL: 1, HOMING: 2, ERROR: 3}
#: ``dashboardCmd`` = [part number, command].
CMD_RESTART, CMD_HOMING, CMD_START, CMD_STOP, CMD_RESET = 0, 21, 22, 23, 24
COMMANDS = {CMD_RESTART: "RESTART", CMD_HOMING: "HOMING", CMD_START: "START",
            CMD_STOP: "STOP", CMD_RESET: "RESET"}
BUTTONS = ("Wireless", "Wired", "Reset", "Endswitch")
#: No new sample on ``serialRunning`` for this long reports the bus as down.
HEARTBEAT_TIMEOUT_S = 1.0
#: diagnostic_msgs/DiagnosticStatus levels for the bus and button entries.
DIAG_OK, DIAG_ERROR = 0, 2

_RUNNING = (State.Running, State.RunTimeError)


@dataclass
class BodyPart:
    """One supervised part of the robot and the peers each of its states runs."""
    nr: int
    name: str
    homeable: bool = False
    homing_mandatory: bool = False
    resettable: bool = True
    state: str = IDLE
    homed: bool = False
    enabled: list[str] = field(default_factory=list)
    op_only: list[str] = field(default_factory=list)
    homing_only: list[str] = field(default_factory=list)

    def demands(self) -> list[str]:
        """The peers this part's state needs running."""
        if self.state == OPERATIONAL:
            return [*self.enabled, *self.op_only]
        if self.state == HOMING:
            return [*self.enabled, *self.homing_only]
        return []

    def peers(self) -> list[str]:
        """Every peer of this part."""
        return [*self.enabled, *self.op_only, *self.homing_only]


@component("SUPERVISORY::Supervisor")
class Supervisor(TaskContext):
    """Run each body part's peer components according to its state, and react to errors,
    emergency buttons and operator commands.

    Part states: Idle, Operational (enabled + op-only peers running), Homing (enabled +
    homing-only peers running), Error. Idle and Error run none of the part's peers.
    START: Idle -> Operational (-> Homing first if homing is mandatory and not done);
    refused in Error and while an emergency button is pressed. STOP: Operational or
    Homing -> Idle. RESET: Error -> Idle (then START with ``restart_aftererror``),
    refused for a part added as not resettable. HOMING: a homeable part -> Homing;
    ``<part>_homingfinished`` true then makes it Operational. RESTART: STOP, RESET,
    START in turn. A new true on ``<part>_error`` sends the part to Error. A new true on
    any ``ebutton<Name>`` (pressed) sends every Operational or Homing part to Idle; when
    every button is released again, the parts that were Operational at the press and
    are still Idle go back to Operational. ``rosetherCATenabled`` false sends every part
    Idle (no restore); ``rosshutdown`` true does too and ends the run. No new sample on
    ``serialRunning`` for 1 s reports the bus as down in ``hardware_status``: the heartbeat
    is new data arriving, not a changing value (SERGIO wires it to a wheel encoder, which
    stands still whenever the robot does; the master writes every slave's process data every
    cycle, and none in a cycle whose frame was lost, or once it stopped).
    """

    # it starts and stops the components it finds, peers or not, and reads their states
    reaches_peers = "lifecycle"

    ebuttonorder = Property("strings", [], "emergency buttons, each one of Wireless, Wired, "
                            "Reset, Endswitch: one std_msgs/Bool input ebutton<Name> each (true = pressed)")
    restart_aftererror = Property("bool", False, "true: RESET of a part in Error also STARTs it")

    rosshutdown = Input("std_msgs/Bool", doc="true: every part Idle, then the run ends")
    rosetherCATenabled = Input("std_msgs/Bool", doc="false: every part Idle (an operator's disable)")
    serialRunning = Input("EncoderMsg", doc="bus heartbeat: any slave output the master writes every "
                          "cycle (a new sample, whatever its value)")
    dashboardCmd = Input("doubles", size=2, doc="[part number, command]: RESTART 0, HOMING 21, "
                         "START 22, STOP 23, RESET 24; part 0 addresses every part")
    hardware_status = Output("diagnostic_msgs/DiagnosticArray",
                             doc="one entry per part (level: Idle 0, Operational 1, Homing 2, "
                             "Error 3) and one for the bus (etherCAT)")
    ebutton_status = Output("diagnostic_msgs/DiagnosticArray",
                            doc="one entry per emergency button (level 0 released, 2 pressed)")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.robot_name = ""
        self.robot_parts: list[str] = []
        self.parts: dict[str, BodyPart] = {}
        self.always_on: list[str] = []
        self._button_ports: dict[str, Any] = {}
        self._pressed: dict[str, bool] = {}
        self._restore: set[str] = set()
        self._hb_time = 0.0
        self._bus_down = False
        self._always_failed: set[str] = set()

    # -- lifecycle ---------------------------------------------------------------------
    def configure_hook(self) -> bool:
        seen: set[str] = set()
        for b in self.ebuttonorder:
            self.require(b in BUTTONS, f"{self.name}: property ebuttonorder has '{b}', not one of "
                         f"{', '.join(BUTTONS)}{suggest(b, BUTTONS)}")
            self.require(b not in seen, f"{self.name}: property ebuttonorder lists '{b}' twice")
            seen.add(b)
        # a second configure keeps the inputs it declares again, and their connections
        self._button_ports = {b: self.add_input(f"ebutton{b}", "std_msgs/Bool",
                                                doc=f"{b} emergency button: true = pressed")
                              for b in self.ebuttonorder}
        self._pressed = {b: False for b in self.ebuttonorder}
        return True

    def start_hook(self) -> bool:
        self._pressed = {b: False for b in self.ebuttonorder}
        self._restore = set()
        self._hb_time = self.time()
        self._bus_down = False
        self._always_failed = set()
        self._reconcile(starting=True)
        return True

    def stop_hook(self) -> None:
        # unsupervised, nothing of a part may run; errors stay until a RESET
        for part in self.parts.values():
            if part.state in (OPERATIONAL, HOMING):
                self._set(part, IDLE, "supervisor stopped")
        self._reconcile(active=False)

    def cleanup_hook(self) -> None:
        self._button_ports = {}   # the core removes the inputs configure made

    def _active(self) -> bool:
        return self.state in _RUNNING

    # -- run time ----------------------------------------------------------------------
    def update_hook(self) -> None:
        now = self.time()
        status, msg = self.rosshutdown.read()
        if status == NewData and _flag(msg):
            self._all_idle("rosshutdown")
            if self.engine is not None:
                self.engine.request_finish(self.name, "rosshutdown received")
        self._read_buttons()
        self._read_heartbeat(now)
        for part in self.parts.values():
            self._read_part_inputs(part)
        self._check_peer_exceptions()
        status, msg = self.rosetherCATenabled.read()
        if status == NewData and not _flag(msg):
            self._all_idle("rosetherCATenabled false")
        status, cmd = self.dashboardCmd.read()
        if status == NewData:
            self._dashboard(cmd)
        self._reconcile()
        self._write_status(now)

    def _read_buttons(self) -> None:
        before = self.emergency
        for b, port in self._button_ports.items():
            status, msg = port.read()
            if status == NewData:
                pressed = _flag(msg)
                if pressed != self._pressed[b]:
                    log.warning("%s: t=%.3f s: emergency button %s %s", self.name, self.time(), b,
                                "pressed" if pressed else "released")
                self._pressed[b] = pressed
        after = self.emergency
        if after and not before:
            self._restore = {p.name for p in self.parts.values() if p.state == OPERATIONAL}
            for part in self.parts.values():
                if part.state in (OPERATIONAL, HOMING):
                    self._set(part, IDLE, "emergency button pressed")
            self._reconcile()
        elif before and not after:
            restore, self._restore = self._restore, set()
            for name in sorted(restore, key=lambda n: self.parts[n].nr):
                part = self.parts[name]
                if part.state == IDLE:
                    self._set(part, OPERATIONAL, "emergency buttons released")
            self._reconcile()

    def _read_heartbeat(self, now: float) -> None:
        if not self.serialRunning.connected():
            return
        status, _ = self.serialRunning.read()
        if status == NewData:
            self._hb_time = now
        down = now - self._hb_time >= HEARTBEAT_TIMEOUT_S - 1e-9
        if down != self._bus_down:
            self._bus_down = down
            if down:
                log.error("%s: t=%.3f s: no EtherCAT heartbeat (serialRunning) for %g s: bus down",
                          self.name, now, now - self._hb_time)
            else:
                log.warning("%s: t=%.3f s: EtherCAT heartbeat back", self.name, now)

    def _read_part_inputs(self, part: BodyPart) -> None:
        status, err = self.ports[f"{part.name}_error"].read()
        # while an emergency button is pressed the power is cut: a safety tripping on the
        # consequences (no current, a sagging joint) is not a fault of the part, which is
        # Idle already and restored (its safety restarted) on release
        if status == NewData and _flag(err) and part.state != ERROR and not self.emergency:
            self._to_error(part, f"{part.name}_error is true")
        status, done = self.ports[f"{part.name}_homingfinished"].read()
        if status == NewData and _flag(done) and part.state == HOMING:
            part.homed = True
            self._set(part, OPERATIONAL, "homing finished")

    def _check_peer_exceptions(self) -> None:
        for part in self.parts.values():
            for name in part.demands():
                peer = self._find(name)
                if peer is not None and peer.state in (State.Exception, State.FatalError):
                    self._to_error(part, f"peer {name} is in {peer.state.name}")
                    break

    # -- commands ----------------------------------------------------------------------
    @property
    def emergency(self) -> bool:
        """True while any emergency button is pressed."""
        return any(self._pressed.values())

    @property
    def bus_down(self) -> bool:
        """True while no heartbeat sample arrived for HEARTBEAT_TIMEOUT_S."""
        return self._bus_down

    def _dashboard(self, cmd: Any) -> None:
        try:
            v = np.asarray(cmd, dtype=float).ravel()
        except (TypeError, ValueError):
            v = np.zeros(0)
        if v.size != 2 or not all_finite(v) or not all(float(x).is_integer() for x in v):
            self.report_once("cmd", "dashboardCmd must be [part number, command] "
                             f"(two whole numbers), got {list(v)}: ignored", until="never")
            return
        nr, code = int(v[0]), int(v[1])
        if code not in COMMANDS:
            log.warning("%s: dashboardCmd: unknown command %d (RESTART 0, HOMING 21, START 22, "
                        "STOP 23, RESET 24): ignored", self.name, code)
            return
        parts = [p for p in self.parts.values() if p.nr == nr]
        if not parts and nr == 0:
            parts = sorted(self.parts.values(), key=lambda p: p.nr)
        if not parts:
            log.warning("%s: dashboardCmd: no body part number %d (parts: %s): ignored", self.name,
                        nr, ", ".join(f"{p.nr} {p.name}" for p in self.parts.values()) or "none")
            return
        for part in parts:
            self.command(part.name, code)

    def command(self, part_name: str, code: int) -> bool:
        """Apply a dashboard command to one part; return whether it was accepted."""
        part = self._part(part_name)
        ok = {CMD_START: self._start, CMD_STOP: self._stop, CMD_RESET: self._reset,
              CMD_HOMING: self._homing, CMD_RESTART: self._restart}[code](part)
        self._reconcile()
        return ok

    def _start(self, part: BodyPart) -> bool:
        if part.state == ERROR:
            return self._refuse(part, "START", "it is in Error: RESET it first")
        if self.emergency:
            return self._refuse(part, "START", "an emergency button is pressed")
        if part.state in (OPERATIONAL, HOMING):
            return True
        if part.homing_mandatory and not part.homed:
            if not part.homeable:
                return self._refuse(part, "START", "homing is mandatory but it is not homeable")
            self._set(part, HOMING, "START (homing is mandatory)")
        else:
            self._set(part, OPERATIONAL, "START")
        return True

    def _stop(self, part: BodyPart) -> bool:
        self._restore.discard(part.name)
        if part.state in (OPERATIONAL, HOMING):
            self._set(part, IDLE, "STOP")
        return True

    def _reset(self, part: BodyPart) -> bool:
        if part.state != ERROR:
            return True
        if not part.resettable:
            return self._refuse(part, "RESET", "it was added as not resettable")
        self._set(part, IDLE, "RESET")
        if self.restart_aftererror:
            return self._start(part)
        return True

    def _homing(self, part: BodyPart) -> bool:
        if not part.homeable:
            return self._refuse(part, "HOMING", "it was added as not homeable")
        if part.state == ERROR:
            return self._refuse(part, "HOMING", "it is in Error: RESET it first")
        if self.emergency:
            return self._refuse(part, "HOMING", "an emergency button is pressed")
        if part.state != HOMING:
            self._set(part, HOMING, "HOMING")
        return True

    def _restart(self, part: BodyPart) -> bool:
        self._stop(part)
        self._reconcile()  # the peers really stop, so that START starts them afresh
        if part.state == ERROR and not self._reset(part):
            return False
        return self._start(part)

    def _all_idle(self, why: str) -> None:
        self._restore = set()
        for part in self.parts.values():
            if part.state in (OPERATIONAL, HOMING):
                self._set(part, IDLE, why)
        self._reconcile()

    def _to_error(self, part: BodyPart, why: str) -> None:
        self._restore.discard(part.name)
        self._set(part, ERROR, why)
        self._reconcile()

    def _set(self, part: BodyPart, state: str, why: str) -> None:
        if part.state != state:
            (log.error if state == ERROR else log.info)(
                "%s: t=%.3f s: body part %s %s -> %s (%s)", self.name, self.time(), part.name,
                part.state, state, why)
            part.state = state

    def _refuse(self, part: BodyPart, what: str, why: str) -> bool:
        log.warning("%s: %s of body part %s refused: %s", self.name, what, part.name, why)
        return False

    # -- peers -------------------------------------------------------------------------
    def _find(self, name: str) -> TaskContext | None:
        peer = self.peers.get(name)
        if peer is None and self.engine is not None:
            peer = self.engine.components.get(name)
        return peer

    def _lookup(self, name: str) -> TaskContext:
        peer = self._find(name)
        if peer is None or peer is self:
            known = set(self.peers) | (set(self.engine.components) if self.engine else set())
            known.discard(self.name)
            raise not_found("peer", name, self.name, known)
        return peer

    def _reconcile(self, starting: bool = False, active: bool | None = None) -> None:
        """Start the peers some part's state (or AllwaysOn) needs, stop those none needs.

        A peer that fails to start sends the parts that needed it to Error; that stops
        their other peers again, so the loop settles in at most one pass per part."""
        if active is None:
            active = starting or self._active()
        for _ in range(len(self.parts) + 1):
            wanted: dict[str, list[BodyPart]] = {}
            for part in self.parts.values():
                for name in part.demands():
                    wanted.setdefault(name, []).append(part)
            supervised = {n for p in self.parts.values() for n in p.peers()}
            for name in sorted(supervised - set(wanted) - set(self.always_on)):
                peer = self._find(name)
                if peer is not None and peer.state in _RUNNING:
                    peer.stop()
            failed = False
            always = [n for n in self.always_on if n not in wanted and n not in self._always_failed]
            for name in list(wanted) + (always if active else []):
                peer = self._find(name)
                if peer is not None and peer.state in _RUNNING:
                    continue  # the usual case, every tick: nothing to do (_ensure_running's "")
                problem = self._ensure_running(name)
                if problem:
                    for part in wanted.get(name, []):
                        if part.state != ERROR:
                            self._restore.discard(part.name)
                            self._set(part, ERROR, problem)
                            failed = True
                    if name not in wanted:  # tried again at the next start, not every tick
                        self._always_failed.add(name)
                        log.error("%s: AllwaysOn peer %s", self.name, problem)
            if not failed:
                return

    def _ensure_running(self, name: str) -> str:
        """Start ``name`` (configuring it first if PreOperational); '' or what went wrong."""
        peer = self._find(name)
        if peer is None:
            return f"{name} no longer exists"
        if peer.state in _RUNNING:
            return ""
        if peer.state == State.PreOperational:
            log.info("%s: configuring peer %s before starting it", self.name, name)
            if not peer.configure():
                return f"{name} failed to configure: {peer.last_error or peer.exception_message}"
        if not peer.start():
            reason = peer.last_error or peer.exception_message or f"it is {peer.state.name}"
            return f"{name} failed to start: {reason}"
        return ""

    # -- status ------------------------------------------------------------------------
    def _write_status(self, now: float) -> None:
        statuses = [DiagnosticStatus(level=STATE_LEVELS[p.state], name=p.name, message=p.state,
                                     hardware_id=str(p.nr))
                    for p in sorted(self.parts.values(), key=lambda p: p.nr)]
        if not self.serialRunning.connected():
            bus = DiagnosticStatus(level=DIAG_OK, name="etherCAT", message="not monitored")
        elif self._bus_down:
            bus = DiagnosticStatus(level=DIAG_ERROR, name="etherCAT", message="down")
        else:
            bus = DiagnosticStatus(level=DIAG_OK, name="etherCAT", message="running")
        statuses.append(bus)
        self.hardware_status.write(DiagnosticArray(status=statuses, stamp=now))
        buttons = [DiagnosticStatus(level=DIAG_ERROR if self._pressed.get(b) else DIAG_OK, name=b,
                                    message="pressed" if self._pressed.get(b) else "released")
                   for b in self.ebuttonorder if b in self._pressed]
        self.ebutton_status.write(DiagnosticArray(status=buttons, stamp=now))

    def _part(self, name: str) -> BodyPart:
        try:
            return self.parts[name]
        except KeyError:
            raise not_found("body part", name, self.name, self.parts) from None

    def _part_ref(self, part: Any, op: str) -> BodyPart:
        """A part by name or by number (scripts pass either)."""
        if isinstance(part, str):
            return self._part(part)
        if isinstance(part, (int, float, np.integer, np.floating)) and not isinstance(part, bool) \
                and float(part).is_integer():
            for p in self.parts.values():
                if p.nr == int(part):
                    return p
            raise DeployerError(f"{self.name}.{op}: no body part number {int(part)} (parts: "
                                + (", ".join(f"{p.nr} {p.name}" for p in self.parts.values()) or "none")
                                + "); add it with AddBodyPart first")
        raise DeployerError(f"{self.name}.{op}: part must be a body part name or number, got {part!r}")

    # -- operations --------------------------------------------------------------------
    @operation(name="CreateRobotObject")
    def create_robot_object(self, name: str, parts: Any) -> bool:
        """Name the robot and list the names of its body parts."""
        if not isinstance(parts, (list, tuple)) or not all(isinstance(p, str) for p in parts):
            raise DeployerError(f"{self.name}.CreateRobotObject: parts must be strings, got {parts!r}")
        self.robot_name = name
        self.robot_parts = list(parts)
        return True

    @operation(name="AddBodyPart")
    def add_body_part(self, nr: int, name: str, homeable: bool, homingmandatory: bool,
                      resettable: bool) -> bool:
        """Add body part ``name`` with dashboard number ``nr``; makes its _error and
        _homingfinished inputs."""
        for p in self.parts.values():
            if p.nr == nr and p.name != name:
                raise DeployerError(f"{self.name}.AddBodyPart: number {nr} is already body part "
                                    f"'{p.name}', cannot also be '{name}'")
        if self.robot_parts and name not in self.robot_parts:
            log.warning("%s: AddBodyPart: '%s' is not among the parts given to CreateRobotObject "
                        "(%s)%s", self.name, name, ", ".join(self.robot_parts),
                        suggest(name, self.robot_parts))
        if name in self.parts:
            part = self.parts[name]
            part.nr, part.homeable, part.homing_mandatory, part.resettable = \
                nr, homeable, homingmandatory, resettable
        else:
            self.parts[name] = BodyPart(nr, name, homeable, homingmandatory, resettable)
            self.add_input(f"{name}_error", "bool", doc=f"true: body part {name} goes to Error")
            self.add_input(f"{name}_homingfinished", "bool",
                           doc=f"true: homing of body part {name} is done")
        return True

    def _add_peer(self, op: str, name: str, part: Any, kind: str) -> bool:
        self._lookup(name)
        target = self._part_ref(part, op)
        peers: list[str] = getattr(target, kind)
        if name not in peers:
            peers.append(name)
        self._reconcile()
        return True

    @operation(name="AddAllwaysOnPeer")
    def add_allways_on_peer(self, name: str) -> bool:
        """Supervise peer ``name``: started with the supervisor (at once if it runs), never stopped."""
        self._lookup(name)
        if name not in self.always_on:
            self.always_on.append(name)
        self._always_failed.discard(name)
        if self._active():
            self._reconcile()
        return True

    @operation(name="AddEnabledPeer")
    def add_enabled_peer(self, name: str, part: Any) -> bool:
        """Peer ``name`` runs while ``part`` (name or number) is Operational or Homing."""
        return self._add_peer("AddEnabledPeer", name, part, "enabled")

    @operation(name="AddOpOnlyPeer")
    def add_op_only_peer(self, name: str, part: Any) -> bool:
        """Peer ``name`` runs while ``part`` (name or number) is Operational."""
        return self._add_peer("AddOpOnlyPeer", name, part, "op_only")

    @operation(name="AddHomingOnlyPeer")
    def add_homing_only_peer(self, name: str, part: Any) -> bool:
        """Peer ``name`` runs while ``part`` (name or number) is Homing."""
        return self._add_peer("AddHomingOnlyPeer", name, part, "homing_only")

    @operation(name="StartBodyPart")
    def start_body_part(self, name: str) -> bool:
        """START body part ``name`` (as the dashboard's START)."""
        return self.command(name, CMD_START)

    @operation(name="StopBodyPart")
    def stop_body_part(self, name: str) -> bool:
        """STOP body part ``name`` (as the dashboard's STOP)."""
        return self.command(name, CMD_STOP)

    @operation(name="GetBodyPartState")
    def get_body_part_state(self, name: str) -> str:
        """The state of body part ``name``: Idle, Operational, Homing or Error."""
        return self._part(name).state


def _flag(msg: Any) -> bool:
    """The boolean a std_msgs/Bool or a plain bool carries."""
    return bool(getattr(msg, "data", msg))


__all__ = ["Supervisor", "BodyPart", "IDLE", "OPERATIONAL", "HOMING", "ERROR", "COMMANDS",
           "CMD_RESTART", "CMD_HOMING", "CMD_START", "CMD_STOP", "CMD_RESET"]
