"""``--profile``: where a tick's time goes, per component, without changing what runs."""
import time

from deployer.core import Activity, Engine, TaskContext
from deployer.core.profile import Profile


class Busy(TaskContext):
    def __init__(self, name, seconds):
        super().__init__(name)
        self.seconds = seconds
        self.calls = 0

    def update_hook(self):
        self.calls += 1
        end = time.perf_counter() + self.seconds
        while time.perf_counter() < end:
            pass


def _engine():
    e = Engine()
    # 1 ms a call: a preemption of "quick" on a loaded machine (a few ms) must not outweigh it
    slow, quick, rare = e.add(Busy("slow", 1e-3)), e.add(Busy("quick", 0.0)), e.add(Busy("rare", 0.0))
    for c, period in ((slow, 0.001), (quick, 0.001), (rare, 0.004)):
        e.set_activity(c, Activity(period))
        c.configure()
        c.start()
    return e, slow, quick, rare


def test_the_profile_names_the_slow_component_first_and_counts_calls():
    e, slow, quick, rare = _engine()
    prof = e.start_profile()
    for _ in range(40):
        e.step()
    rows = {name: (us_tick, us_call) for name, us_tick, us_call, _ in prof.rows()}
    assert prof.rows()[0][0] == "slow" and rows["slow"][1] >= 1000.0
    assert prof.entries["rare"][1] == 10 and prof.entries["slow"][1] == 40 == slow.calls
    assert prof.ticks == 40 and prof.tick_ns >= 40 * 1_000_000
    report = prof.report(top=2)
    assert "slow" in report and "rare" not in report.split("\n", 2)[2].split("(engine")[0]
    assert "x real time" in report


def test_profiling_runs_even_the_plain_schedule_fused_and_changes_no_call():
    e, slow, quick, rare = _engine()
    e.fused = False
    e.start_profile()
    for _ in range(8):
        e.step()
    assert (slow.calls, quick.calls, rare.calls) == (8, 8, 2)


def test_an_empty_profile_says_so():
    assert "no tick" in Profile().report()
