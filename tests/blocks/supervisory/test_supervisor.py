"""SUPERVISORY::Supervisor: body-part states, their peers, errors, emergency buttons, heartbeat."""
import logging

import numpy as np
import pytest
from hypothesis import event, settings, strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule
from budget import examples

from blocks.supervisory.safety import Safety
from blocks.supervisory.supervisor import (CMD_HOMING, CMD_RESET, CMD_RESTART, CMD_START, CMD_STOP,
                                           ERROR, HOMING, IDLE, OPERATIONAL, Supervisor)
from deployer.core import ConnPolicy, DeployerError, LookupFailed, State, TaskContext, connect
from deployer.core.msgs import Bool, DiagnosticArray, EncoderMsg
from deployer.testing import Harness

DT = 0.01  # the supervisor's period, and the base tick of these tests


class Peer(TaskContext):
    """A supervised component stand-in."""


class Refuser(TaskContext):
    """A peer whose start is refused (as ReadTwistMsg does above max_start_vel)."""

    def start_hook(self) -> bool:
        self.require(False, f"{self.name}: refused to start for the test")
        return True


PARTS = {  # name: (nr, homeable, homingmandatory, resettable, enabled, op-only, homing-only)
    "base": (1, False, False, True, ["base_ctrl", "base_safety"], ["base_ref"], []),
    "spindle": (2, True, True, True, ["sp_ctrl"], ["sp_ref"], ["sp_homer"]),
    "head": (3, True, False, False, ["head_ctrl"], [], ["head_homer"]),
}


class Rig:
    """A Supervisor with three parts and their peers in one engine, heartbeat connected."""

    def __init__(self, restart_aftererror=False, buttons=("Wireless", "Wired"), parts=PARTS,
                 extra_peers=()):
        self.h = Harness(Supervisor, {"ebuttonorder": list(buttons),
                                      "restart_aftererror": restart_aftererror},
                         name="Supervisor", period=DT, tick=DT, start=False)
        self.sup = s = self.h.comp
        names = ["Soem"] + [p for spec in parts.values() for group in spec[4:] for p in group]
        self.peer = {}
        for n in names:
            self.peer[n] = self.h.engine.add(Peer(n))
            self.peer[n].configure()
            s.peers[n] = self.peer[n]
        for comp in extra_peers:
            self.peer[comp.name] = self.h.engine.add(comp)
            s.peers[comp.name] = comp
        s.operation("CreateRobotObject")("sergio", list(parts))
        for name, (nr, homeable, mandatory, resettable, en, op, hom) in parts.items():
            s.operation("AddBodyPart")(nr, name, homeable, mandatory, resettable)
            for p in en:
                s.operation("AddEnabledPeer")(p, name)
            for p in op:
                s.operation("AddOpOnlyPeer")(p, nr)   # by number, as scripts also do
            for p in hom:
                s.operation("AddHomingOnlyPeer")(p, name)
        s.operation("AddAllwaysOnPeer")("Soem")
        self.h.wire()
        assert s.start(), s.last_error

    def running(self, name):
        return self.peer[name].state == State.Running

    def state(self, part):
        return self.sup.operation("GetBodyPartState")(part)

    def cmd(self, nr, code):
        self.h.feed("dashboardCmd", np.array([float(nr), float(code)]))
        self.h.step()

    def button(self, name, pressed):
        self.h.feed(f"ebutton{name}", Bool(data=pressed))
        self.h.step()

    def error(self, part, value=True):
        self.h.feed(f"{part}_error", value)
        self.h.step()

    def bus(self):
        return [s for s in self.h.output("hardware_status").status if s.name == "etherCAT"][0].message


def peers_of(part):
    nr, _, _, _, en, op, hom = PARTS[part]
    return en, op, hom


# -- interface ---------------------------------------------------------------------------
def test_ports_and_operations():
    r = Rig(buttons=("Wireless", "Wired", "Reset", "Endswitch"))
    for b in ("Wireless", "Wired", "Reset", "Endswitch"):
        assert r.sup.port(f"ebutton{b}").type == "std_msgs/Bool"
    for p in ("rosshutdown", "rosetherCATenabled", "serialRunning", "dashboardCmd",
              "hardware_status", "ebutton_status", "base_error", "base_homingfinished"):
        assert p in r.sup.ports
    assert r.sup.port("base_error").type == "bool"
    for op in ("CreateRobotObject", "AddBodyPart", "AddAllwaysOnPeer", "AddEnabledPeer",
               "AddOpOnlyPeer", "AddHomingOnlyPeer", "StartBodyPart", "StopBodyPart"):
        assert op in r.sup.operations


def test_unknown_button_name_is_refused_with_a_suggestion():
    h = Harness(Supervisor, {"ebuttonorder": ["Wirless"]}, name="Supervisor")
    assert not h.configured
    assert "Supervisor" in h.comp.last_error and "ebuttonorder" in h.comp.last_error
    assert "did you mean: Wireless" in h.comp.last_error


def test_unknown_peer_fails_naming_it_with_suggestions():
    r = Rig()
    with pytest.raises(LookupFailed, match=r"Supervisor has no peer 'base_ctrll' \(did you mean: base_ctrl"):
        r.sup.operation("AddEnabledPeer")("base_ctrll", "base")
    with pytest.raises(LookupFailed, match="no body part 'bas'"):
        r.sup.operation("AddEnabledPeer")("base_ctrl", "bas")
    with pytest.raises(DeployerError, match="no body part number 7"):
        r.sup.operation("AddEnabledPeer")("base_ctrl", 7)
    with pytest.raises(LookupFailed, match="did you mean: base"):
        r.sup.operation("StartBodyPart")("bsae")


def test_a_peer_not_added_with_addPeer_is_found_in_the_engine():
    r = Rig()
    other = r.h.engine.add(Peer("Late"))
    other.configure()
    assert r.sup.operation("AddOpOnlyPeer")("Late", "base")
    r.sup.operation("StartBodyPart")("base")
    assert other.state == State.Running


def test_duplicate_part_number_is_refused():
    r = Rig()
    with pytest.raises(DeployerError, match="number 1 is already body part 'base'"):
        r.sup.operation("AddBodyPart")(1, "torso", False, False, True)


# -- peers per state -----------------------------------------------------------------------
def test_allways_on_peers_start_with_the_supervisor_and_at_once_when_added_later():
    r = Rig()
    assert r.running("Soem")
    assert not any(r.running(p) for p in r.peer if p != "Soem")
    late = r.h.engine.add(Peer("Late"))
    late.configure()
    r.sup.operation("AddAllwaysOnPeer")("Late")
    assert late.state == State.Running


def test_start_runs_enabled_and_op_only_peers_and_stop_stops_them():
    r = Rig()
    assert r.sup.operation("StartBodyPart")("base")
    assert r.state("base") == OPERATIONAL
    assert all(r.running(p) for p in ("base_ctrl", "base_safety", "base_ref"))
    assert not r.running("sp_ctrl")
    assert r.sup.operation("StopBodyPart")("base")
    assert r.state("base") == IDLE
    assert not any(r.running(p) for p in ("base_ctrl", "base_safety", "base_ref"))
    assert r.running("Soem")


def test_a_preoperational_peer_is_configured_before_it_is_started():
    r = Rig()
    r.peer["base_ctrl"].cleanup()
    r.sup.operation("StartBodyPart")("base")
    assert r.running("base_ctrl")


def test_a_peer_that_refuses_to_start_sends_its_part_to_error(caplog):
    r = Rig(extra_peers=[Refuser("Twist")])
    r.peer["Twist"].configure()
    r.sup.operation("AddOpOnlyPeer")("Twist", "base")
    with caplog.at_level(logging.ERROR, logger="deployer"):
        assert r.sup.operation("StartBodyPart")("base")
    assert r.state("base") == ERROR
    assert not any(r.running(p) for p in ("base_ctrl", "base_safety", "base_ref"))
    assert any("Twist failed to start" in rec.message for rec in caplog.records)


def test_an_allways_on_peer_that_refuses_to_start_is_reported_once(caplog):
    r = Rig(extra_peers=[Refuser("Bad")])
    r.peer["Bad"].configure()
    with caplog.at_level(logging.ERROR, logger="deployer"):
        r.sup.operation("AddAllwaysOnPeer")("Bad")
        r.h.step(20)
    assert sum("AllwaysOn peer Bad failed to start" in rec.message for rec in caplog.records) == 1
    assert r.sup.state == State.Running


def test_a_peer_started_behind_the_supervisors_back_is_stopped_again():
    r = Rig()
    r.peer["base_ctrl"].start()
    r.h.step()
    assert r.state("base") == IDLE and not r.running("base_ctrl")


def test_a_peer_in_exception_sends_its_part_to_error():
    r = Rig()
    r.sup.operation("StartBodyPart")("base")
    r.peer["base_ref"].exception()
    r.h.step()
    assert r.state("base") == ERROR
    assert not r.running("base_ctrl")


# -- commands --------------------------------------------------------------------------------
def test_error_then_reset_then_start():
    r = Rig()
    r.cmd(1, CMD_START)
    r.error("base")
    assert r.state("base") == ERROR
    assert not any(r.running(p) for p in ("base_ctrl", "base_safety", "base_ref"))
    r.cmd(1, CMD_START)
    assert r.state("base") == ERROR                      # refused in Error
    r.cmd(1, CMD_RESET)
    assert r.state("base") == IDLE and not r.running("base_ctrl")
    r.cmd(1, CMD_START)
    assert r.state("base") == OPERATIONAL and r.running("base_ctrl")


def test_error_false_does_nothing_and_an_error_in_idle_still_counts():
    r = Rig()
    r.error("base", False)
    assert r.state("base") == IDLE
    r.error("base", True)
    assert r.state("base") == ERROR


def test_restart_aftererror_makes_reset_start_the_part():
    r = Rig(restart_aftererror=True)
    r.cmd(1, CMD_START)
    r.error("base")
    r.cmd(1, CMD_RESET)
    assert r.state("base") == OPERATIONAL and r.running("base_ctrl")


def test_a_part_that_is_not_resettable_stays_in_error():
    r = Rig()
    r.error("head")
    r.cmd(3, CMD_RESET)
    r.cmd(3, CMD_RESTART)
    assert r.state("head") == ERROR


def test_restart_is_stop_reset_start():
    r = Rig()
    r.cmd(1, CMD_START)
    r.error("base")
    r.cmd(1, CMD_RESTART)
    assert r.state("base") == OPERATIONAL and r.running("base_ctrl")


def test_homing_runs_homing_only_peers_until_homing_finished():
    r = Rig()
    r.cmd(3, CMD_HOMING)
    assert r.state("head") == HOMING
    assert r.running("head_ctrl") and r.running("head_homer")
    r.h.feed("head_homingfinished", True)
    r.h.step()
    assert r.state("head") == OPERATIONAL
    assert r.running("head_ctrl") and not r.running("head_homer")


def test_mandatory_homing_comes_first_then_start_goes_straight_to_operational():
    r = Rig()
    r.cmd(2, CMD_START)
    assert r.state("spindle") == HOMING
    assert r.running("sp_homer") and not r.running("sp_ref")
    r.h.feed("spindle_homingfinished", True)
    r.h.step()
    assert r.state("spindle") == OPERATIONAL and r.running("sp_ref") and not r.running("sp_homer")
    r.cmd(2, CMD_STOP)
    r.cmd(2, CMD_START)
    assert r.state("spindle") == OPERATIONAL


def test_homing_a_part_that_is_not_homeable_is_refused():
    r = Rig()
    r.cmd(1, CMD_HOMING)
    assert r.state("base") == IDLE


def test_part_zero_addresses_every_part():
    r = Rig()
    r.cmd(0, CMD_START)
    assert [r.state(p) for p in PARTS] == [OPERATIONAL, HOMING, OPERATIONAL]
    r.cmd(0, CMD_STOP)
    assert [r.state(p) for p in PARTS] == [IDLE, IDLE, IDLE]


def test_bad_dashboard_commands_are_logged_and_ignored(caplog):
    r = Rig()
    with caplog.at_level(logging.WARNING, logger="deployer"):
        r.cmd(1, 99)
        r.cmd(9, CMD_START)
        r.h.feed("dashboardCmd", np.array([1.0, np.nan]))
        r.h.step()
    assert r.state("base") == IDLE
    text = " ".join(rec.message for rec in caplog.records)
    assert "unknown command 99" in text and "no body part number 9" in text
    assert "[part number, command]" in text
    assert r.sup.state == State.Running


# -- emergency buttons --------------------------------------------------------------------------
def test_emergency_sends_every_part_idle_and_release_restores_the_operational_ones():
    r = Rig()
    r.cmd(1, CMD_START)
    r.cmd(3, CMD_HOMING)
    r.button("Wireless", True)
    assert [r.state(p) for p in PARTS] == [IDLE, IDLE, IDLE]
    assert not any(r.running(p) for p in r.peer if p != "Soem")
    r.cmd(1, CMD_START)
    assert r.state("base") == IDLE                      # refused while pressed
    r.button("Wired", True)
    r.button("Wireless", False)
    assert r.state("base") == IDLE                      # one still pressed
    r.button("Wired", False)
    assert r.state("base") == OPERATIONAL and r.running("base_ref")
    assert r.state("head") == IDLE                      # it was homing, not operational


def test_a_part_stopped_during_the_emergency_is_not_restored_an_error_is_ignored():
    r = Rig()
    r.cmd(0, CMD_START)
    r.h.feed("spindle_homingfinished", True)
    r.h.step()
    r.button("Wired", True)
    r.cmd(1, CMD_STOP)
    r.error("head")  # the power cut's consequence, not a fault of the part
    r.button("Wired", False)
    assert [r.state(p) for p in PARTS] == [IDLE, OPERATIONAL, OPERATIONAL]


def test_ebutton_status_reports_each_button():
    r = Rig()
    r.button("Wired", True)
    status = r.h.output("ebutton_status")
    assert isinstance(status, DiagnosticArray)
    assert [(s.name, s.message) for s in status.status] == [("Wireless", "released"), ("Wired", "pressed")]


def test_ethercat_disabled_by_the_operator_sends_parts_idle_without_restore():
    r = Rig()
    r.cmd(1, CMD_START)
    r.h.feed("rosetherCATenabled", Bool(data=False))
    r.h.step()
    assert r.state("base") == IDLE and not r.running("base_ctrl")
    r.h.feed("rosetherCATenabled", Bool(data=True))
    r.h.step()
    assert r.state("base") == IDLE


def test_rosshutdown_sends_parts_idle_and_ends_the_run():
    r = Rig()
    r.cmd(1, CMD_START)
    r.h.feed("rosshutdown", Bool(data=True))
    r.h.step()
    assert r.state("base") == IDLE and not r.running("base_ctrl")
    assert "Supervisor finished" in r.h.engine.finish_reason


def test_stopping_the_supervisor_stops_part_peers_but_keeps_errors():
    r = Rig()
    r.cmd(1, CMD_START)
    r.error("head")
    r.sup.stop()
    assert r.state("base") == IDLE and not r.running("base_ctrl")
    assert r.state("head") == ERROR
    assert r.running("Soem")


# -- heartbeat and status ---------------------------------------------------------------------
def test_the_heartbeat_is_new_data_not_a_changing_value():
    """SERGIO wires serialRunning to a wheel encoder, which stands still with the robot:
    the same value arriving every cycle is a live bus."""
    r = Rig()
    for _ in range(300):                    # 3 s of a robot standing still
        r.h.feed("serialRunning", EncoderMsg(value=49))
        r.h.step()
    assert r.bus() == "running" and not r.sup.bus_down
    r.h.step(99)                            # then nothing arrives: a lost bus
    assert r.bus() == "running"
    r.h.step()                              # 1 s after the last sample
    assert r.bus() == "down" and r.sup.bus_down
    r.h.feed("serialRunning", EncoderMsg(value=49))
    r.h.step()
    assert r.bus() == "running"


def test_bus_is_down_after_a_second_without_any_heartbeat_and_unmonitored_if_unconnected():
    r = Rig()
    r.h.step(100)                           # t = 0 .. 0.99 s
    assert r.bus() == "running"
    r.h.step()
    assert r.bus() == "down"
    r.sup.port("serialRunning").disconnect()
    r.h.step()
    assert r.bus() == "not monitored"


def test_hardware_status_reports_each_part_state():
    r = Rig()
    r.cmd(1, CMD_START)
    r.error("head")
    status = r.h.output("hardware_status").status
    parts = [(s.name, s.level, s.message) for s in status if s.name != "etherCAT"]
    assert parts == [("base", 1, OPERATIONAL), ("spindle", 0, IDLE), ("head", 3, ERROR)]


# -- with a real Safety ------------------------------------------------------------------------
def test_a_tripped_safety_sends_its_part_to_error_and_reset_start_clears_its_latch():
    safety = Safety("BaseSafety")
    for k, v in {"Nj": 1, "Nm": 1, "maxJointErrors": [1.0], "motorSaturations": [100.0]}.items():
        safety.property(k).set(v)
    assert safety.configure()
    parts = {"base": (1, False, False, True, ["BaseSafety"], [], [])}
    r = Rig(parts=parts, extra_peers=[safety])
    connect(safety.port("error"), r.sup.port("base_error"), ConnPolicy())
    drv = r.h.driver
    je = drv.add_output("je", "doubles", size=1)
    u = drv.add_output("u", "doubles", size=1)
    connect(je, safety.port("jointErrors"), ConnPolicy())
    connect(u, safety.port("controlEffort"), ConnPolicy())
    r.h.engine.invalidate()
    r.cmd(1, CMD_START)
    assert safety.state == State.Running
    je.write(np.array([0.0]))
    u.write(np.array([float("nan")]))
    r.h.step(2)
    assert r.state("base") == ERROR and safety.state == State.Stopped
    assert safety.port("enable").last is False
    r.cmd(1, CMD_RESET)
    r.h.step(3)
    assert r.state("base") == IDLE
    r.cmd(1, CMD_START)
    for _ in range(6):      # the Safety enables once both inputs show a steady period
        je.write(np.array([0.0]))
        u.write(np.array([0.0]))
        r.h.step()
    assert r.state("base") == OPERATIONAL and safety.port("enable").last is True


# -- the state machine against a model -----------------------------------------------------------
CMDS = [CMD_START, CMD_STOP, CMD_RESET, CMD_HOMING, CMD_RESTART]


class SupervisorMachine(RuleBasedStateMachine):
    """Random operator commands, part errors, homing, buttons and heartbeat loss."""

    @initialize(restart=st.booleans())
    def setup(self, restart):
        self.r = Rig(restart_aftererror=restart)
        self.restart = restart
        self.state = {p: IDLE for p in PARTS}
        self.homed = {p: False for p in PARTS}
        self.pressed = set()
        self.restore = set()
        self.beat = 0
        self.last_change = 0.0    # the start counts as a sign of life
        self.last_update = None

    # model ------------------------------------------------------------------------------
    def m_start(self, p):
        _, homeable, mandatory, *_ = PARTS[p]
        if self.state[p] in (ERROR, OPERATIONAL, HOMING) or self.pressed:
            return
        if mandatory and not self.homed[p]:
            self.state[p] = HOMING
        else:
            self.state[p] = OPERATIONAL

    def m_stop(self, p):
        self.restore.discard(p)
        if self.state[p] in (OPERATIONAL, HOMING):
            self.state[p] = IDLE

    def m_reset(self, p):
        if self.state[p] == ERROR and PARTS[p][3]:
            self.state[p] = IDLE
            if self.restart:
                self.m_start(p)

    def m_homing(self, p):
        if PARTS[p][1] and self.state[p] != ERROR and not self.pressed:
            self.state[p] = HOMING

    def m_command(self, p, code):
        if code == CMD_START:
            self.m_start(p)
        elif code == CMD_STOP:
            self.m_stop(p)
        elif code == CMD_RESET:
            self.m_reset(p)
        elif code == CMD_HOMING:
            self.m_homing(p)
        else:
            self.m_stop(p)
            if self.state[p] == ERROR and not PARTS[p][3]:
                return
            self.m_reset(p)
            self.m_start(p)

    def m_error(self, p):
        if self.pressed:  # the power is cut: an error then is a consequence, ignored
            return
        self.restore.discard(p)
        self.state[p] = ERROR

    def step(self, n=1):
        for _ in range(n):
            self.last_update = self.r.h.engine.now()
            self.r.h.step()

    # rules ------------------------------------------------------------------------------
    @rule(part=st.sampled_from(list(PARTS) + ["all"]), code=st.sampled_from(CMDS))
    def command(self, part, code):
        before = dict(self.state)
        targets = list(PARTS) if part == "all" else [part]
        nr = 0 if part == "all" else PARTS[part][0]
        for p in targets:
            self.m_command(p, code)
        self.r.h.feed("dashboardCmd", np.array([float(nr), float(code)]))
        self.step()
        for p in PARTS:   # only RESET (or RESTART, which resets) leaves Error
            if before[p] == ERROR and self.state[p] != ERROR:
                assert code in (CMD_RESET, CMD_RESTART) and p in targets

    @rule(part=st.sampled_from(list(PARTS)), code=st.sampled_from([CMD_START, CMD_RESET]))
    def error_and_command_in_one_tick(self, part, code):
        self.m_error(part)
        self.m_command(part, code)
        self.r.h.feed(f"{part}_error", True)
        self.r.h.feed("dashboardCmd", np.array([float(PARTS[part][0]), float(code)]))
        self.step()

    @rule(part=st.sampled_from(list(PARTS)))
    def part_error(self, part):
        self.m_error(part)
        self.r.h.feed(f"{part}_error", True)
        self.step()

    @rule(part=st.sampled_from(list(PARTS)))
    def homing_finished(self, part):
        if self.state[part] == HOMING:
            self.homed[part] = True
            self.state[part] = OPERATIONAL
        self.r.h.feed(f"{part}_homingfinished", True)
        self.step()

    @precondition(lambda self: HOMING in self.state.values())
    @rule()
    def finish_a_homing(self):
        self.homing_finished([p for p in PARTS if self.state[p] == HOMING][0])

    @rule(part=st.sampled_from(list(PARTS)), start=st.booleans())
    def operation(self, part, start):
        if start:
            self.m_start(part)
            self.r.sup.operation("StartBodyPart")(part)
        else:
            self.m_stop(part)
            self.r.sup.operation("StopBodyPart")(part)
        self.step()

    @rule(button=st.sampled_from(["Wireless", "Wired"]), pressed=st.booleans())
    def button(self, button, pressed):
        before = bool(self.pressed)
        (self.pressed.add if pressed else self.pressed.discard)(button)
        if self.pressed and not before:
            self.restore = {p for p in PARTS if self.state[p] == OPERATIONAL}
            for p in PARTS:
                if self.state[p] in (OPERATIONAL, HOMING):
                    self.state[p] = IDLE
        elif before and not self.pressed:
            for p in self.restore:
                if self.state[p] == IDLE:
                    self.state[p] = OPERATIONAL
            self.restore = set()
        self.r.h.feed(f"ebutton{button}", Bool(data=pressed))
        self.step()

    def beat_once(self):
        self.last_change = self.r.h.engine.now()   # any new sample is a sign of life
        self.r.h.feed("serialRunning", EncoderMsg(value=self.beat))
        self.step()

    @rule()
    def heartbeat(self):
        self.beat += 1
        self.beat_once()

    @rule(n=st.sampled_from([1, 30, 99, 150]))
    def standing_still(self, n):
        for _ in range(n):   # the encoder's value arrives but does not change: still alive
            self.beat_once()

    @rule(n=st.sampled_from([1, 7, 40, 99, 101]))
    def time_passes(self, n):
        self.step(n)

    # invariants -----------------------------------------------------------------------------
    @invariant()
    def states_match_the_model(self):
        for p in PARTS:
            assert self.r.state(p) == self.state[p], p
            event(f"{p} {self.state[p]}")
        if self.pressed:
            event("emergency")
        if self.r.sup.bus_down:
            event("bus down")

    @invariant()
    def peers_run_exactly_as_the_part_state_says(self):
        assert self.r.running("Soem")
        for p in PARTS:
            en, op, hom = peers_of(p)
            s = self.state[p]
            for name in en:
                assert self.r.running(name) == (s in (OPERATIONAL, HOMING)), (p, name, s)
            for name in op:
                assert self.r.running(name) == (s == OPERATIONAL), (p, name, s)
            for name in hom:
                assert self.r.running(name) == (s == HOMING), (p, name, s)

    @invariant()
    def bus_status_follows_the_heartbeat(self):
        if self.last_update is None:
            return
        down = self.last_update - self.last_change >= 1.0 - 1e-9
        assert self.r.bus() == ("down" if down else "running")


SupervisorMachine.TestCase.settings = settings(max_examples=examples(50), stateful_step_count=40, deadline=None)
TestSupervisorMachine = SupervisorMachine.TestCase


def test_an_error_while_an_emergency_button_is_pressed_is_ignored():
    """The power cut makes a safety trip (no current, a sagging joint): on release the
    part comes back, as the contract's emergency rule says, instead of staying in Error."""
    r = Rig()
    r.sup.operation("StartBodyPart")("base")
    r.h.step()
    assert r.state("base") == OPERATIONAL
    r.button("Wireless", True)
    r.error("base", True)
    assert r.state("base") == IDLE
    r.error("base", False)
    r.button("Wireless", False)
    assert r.state("base") == OPERATIONAL
