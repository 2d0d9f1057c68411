"""A real-time run asks the OS for what ORO_SCHED_RT activities need, and gives it back."""
import gc
import logging
import os

import pytest

from deployer.core import Activity, Engine, TaskContext
from deployer.core.activity import PRIORITIES, SCHEDULERS
from deployer.core.realtime import realtime_process, requested_priority

RT, OTHER = SCHEDULERS["ORO_SCHED_RT"], SCHEDULERS["ORO_SCHED_OTHER"]


def test_the_thread_takes_the_highest_real_time_priority_asked_for():
    acts = [Activity(0.001, 10, RT), Activity(0.001, PRIORITIES["HighestPriority"], OTHER), Activity(0.01, 40, RT)]
    assert requested_priority(acts) == 40
    assert requested_priority([Activity(0.001, 99, OTHER)]) is None


def test_a_refused_scheduler_is_reported_and_the_run_goes_on(monkeypatch, caplog):
    def refuse(*_):
        raise PermissionError(1, "Operation not permitted")
    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    with caplog.at_level(logging.WARNING, logger="deployer"):
        with realtime_process(99) as setup:
            assert setup.policy == "SCHED_OTHER" and setup.gc_frozen
    assert "SCHED_FIFO priority 99: Operation not permitted" in caplog.text
    assert "refused" in setup.describe()


def test_everything_is_given_back_after_the_run():
    policy, frozen = os.sched_getscheduler(0), gc.get_freeze_count()
    with realtime_process(None) as setup:
        assert gc.get_freeze_count() > frozen and setup.policy == "SCHED_OTHER"
    assert os.sched_getscheduler(0) == policy and gc.get_freeze_count() == frozen


@pytest.mark.skipif(not hasattr(os, "sched_setscheduler"), reason="no POSIX scheduler")
def test_a_realtime_engine_run_reports_what_it_was_granted():
    e = Engine(realtime=True)
    c = e.add(TaskContext("c"))
    e.set_activity(c, Activity(0.001, 99, RT))
    c.configure()
    c.start()
    e.run(0.02)
    assert e.clock.setup is not None
    assert e.clock.setup.describe() in e.clock.report()
    assert os.sched_getscheduler(0) == os.SCHED_OTHER
    assert e.clock.stats()["ticks"] == 20
