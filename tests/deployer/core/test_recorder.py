"""Recording: CSV header naming, message flattening, streaming, flush on failure."""
import csv

import numpy as np

from deployer.core import Activity, Engine, TaskContext, connect
from deployer.core.msgs import AnalogMsg, Twist, Vector3
from deployer.core.recorder import Reporter
from runtime_parts import Counter, Scale


class TwistSource(TaskContext):
    def __init__(self, name):
        super().__init__(name)
        self.out = self.add_output("out", "geometry_msgs/Twist")
        self.flag = self.add_output("flag", "bool")

    def update_hook(self):
        t = self.time()
        self.out.write(Twist(Vector3(t, 0.0, 0.0), Vector3(0.0, 0.0, -t)))
        self.flag.write(t > 0.0015)


def rows(path):
    with open(path) as f:
        return list(csv.reader(f))


def test_columns_named_after_ports_and_fields(tmp_path):
    e = Engine()
    c, tw = e.add(Counter("c")), e.add(TwistSource("tw"))
    for comp in (c, tw):
        e.set_activity(comp, Activity(0.001)); comp.configure(); comp.start()
    r = Reporter(tmp_path / "log.csv", [c.out, tw.out, tw.flag])
    e.tick_hooks.append(r.sample)
    e.run(0.003)
    r.close()
    data = rows(tmp_path / "log.csv")
    assert data[0] == ["time", "c.out[0]", "c.out[1]", "tw.out.linear.x", "tw.out.linear.y", "tw.out.linear.z",
                       "tw.out.angular.x", "tw.out.angular.y", "tw.out.angular.z", "tw.flag"]
    assert [float(x) for x in data[3]] == [0.002, 3.0, 0.002, 0.002, 0, 0, 0, 0, -0.002, 1.0]
    assert len(data) == 4


def test_late_port_is_padded_then_header_fixed(tmp_path):
    e = Engine()
    c = e.add(Counter("c")); e.set_activity(c, Activity(0.001))
    s = e.add(Scale("s")); connect(c.out, s.inp)
    s.inp_gate = True
    for comp in (c, s):
        comp.configure(); comp.start()
    s.stop()
    r = Reporter(tmp_path / "log.csv", [c.out, s.out])
    e.tick_hooks.append(r.sample)
    e.run(0.002)
    s.start()
    e.run(0.002)
    r.close()
    data = rows(tmp_path / "log.csv")
    assert data[0] == ["time", "c.out[0]", "c.out[1]", "s.out[0]", "s.out[1]"]
    assert data[1][3] == "nan" and float(data[4][3]) == 8.0


def test_every_n_ticks_and_flush_keeps_rows(tmp_path):
    e = Engine()
    c = e.add(Counter("c")); e.set_activity(c, Activity(0.001)); c.configure(); c.start()
    r = Reporter(tmp_path / "log.csv", [c.out], every=10)
    e.tick_hooks.append(r.sample)
    e.run(0.1)
    r.log.push()  # what a failure or Ctrl-C does: the file is complete up to now
    data = rows(tmp_path / "log.csv")
    assert len(data) == 11 and float(data[-1][0]) == 0.09
    r.close()


def test_tracing_component_streams_and_names_sources(tmp_path):
    from deployer.testing import Harness
    from blocks.signal.tracing import Tracing
    h = Harness(Tracing, {"vector_sizes": [2.0, 1.0], "filename": str(tmp_path / "trace.csv")})
    assert h.started
    for k in range(3):
        h.feed("in2", np.array([10.0 * k]))
        h.feed("in1", np.array([k, -k], dtype=float))
        h.step()
    h.comp.stop()
    data = rows(tmp_path / "trace.csv")
    assert data[0] == ["time", "driver.feed_in1[0]", "driver.feed_in1[1]", "driver.feed_in2[0]"]
    assert [float(v) for v in data[3]] == [0.002, 2.0, -2.0, 20.0]


class LateWriter(TaskContext):
    """A Safety-like component: a bool and an analog message, written only once started."""

    def __init__(self, name):
        super().__init__(name)
        self.enable = self.add_output("enable", "bool")
        self.analog = self.add_output("analog", "AnalogMsg")

    def update_hook(self):
        self.enable.write(True)
        self.analog.write(AnalogMsg(values=np.array([1.5, 2.5])))


def _late(tmp_path, start_after, hold=1000):
    e = Engine()
    c, w = e.add(Counter("c")), e.add(LateWriter("w"))
    for comp in (c, w):
        e.set_activity(comp, Activity(0.001)); comp.configure()
    c.start()
    r = Reporter(tmp_path / "log.csv", [c.out, w.enable, w.analog], hold=hold)
    e.tick_hooks.append(r.sample)
    e.run(start_after)
    w.start()
    e.run(0.003)
    r.close()
    return r, rows(tmp_path / "log.csv")


def test_a_port_that_writes_late_has_its_declared_columns_and_reads_nan_until_then(tmp_path):
    r, data = _late(tmp_path, 0.005)
    assert data[0] == ["time", "c.out[0]", "c.out[1]", "w.enable", "w.analog.values[0]", "w.analog.values[1]"]
    assert data[1][3:] == ["nan", "nan", "nan"]
    assert [float(v) for v in data[-1][3:]] == [1.0, 1.5, 2.5]
    assert len(data) == 1 + 8 and r.not_recorded == []


def test_a_port_sized_at_its_first_write_that_never_writes_is_named(tmp_path, caplog):
    with caplog.at_level("WARNING", logger="deployer"):
        r, data = _late(tmp_path, 0.010, hold=5)
    assert data[0] == ["time", "c.out[0]", "c.out[1]", "w.enable"]   # the bool is declared: kept
    assert r.not_recorded == ["w.analog"]
    [msg] = [m.getMessage() for m in caplog.records if "not recorded" in m.getMessage()]
    assert "w.analog" in msg and "known only when it writes" in msg and "after 5 rows" in msg
    assert len(data) == 1 + 13    # no row is lost while the header waited


def test_rows_reach_the_file_whole_once_the_push_period_has_passed(tmp_path, monkeypatch):
    """What a process killed outright (SIGKILL) leaves: every row written before the last
    push period, each whole, whatever the size of the rows."""
    from deployer.core import recorder
    clock = [100.0]
    monkeypatch.setattr(recorder.time, "monotonic", lambda: clock[0])
    path = tmp_path / "rec.csv"
    log = recorder.CsvLog(path)
    log.set_columns([f"c{i}" for i in range(50)])
    assert path.read_text().startswith("time,c0,")           # the header goes at once
    for k in range(3):
        log.add_values(0.1 * k, np.full(50, 1.0 / 3.0))
    assert len(path.read_text().splitlines()) == 1            # within the period: held
    clock[0] += 1.5 * recorder.PUSH_PERIOD
    log.add_values(0.3, np.full(50, 2.0))
    rows = list(csv.reader(path.open()))
    assert len(rows) == 5 and all(len(r) == 51 for r in rows)
    for k in range(2000):                                    # rows larger than the chunk
        log.add_values(1.0 + k, np.full(50, 1.0 / 7.0))
    data = path.read_bytes()
    assert data.endswith(b"\r\n") and len(data) >= recorder._CHUNK
    assert all(len(r) == 51 for r in csv.reader(path.open()))
    log.close()
    assert len(list(csv.reader(path.open()))) == 2005


def test_a_port_of_zero_elements_is_named_as_not_recorded(tmp_path, caplog):
    e = Engine()
    c = e.add(Counter("c")); e.set_activity(c, Activity(0.001)); c.configure(); c.start()
    empty = c.add_output("none", "doubles", size=0)
    r = Reporter(tmp_path / "log.csv", [c.out, empty])
    e.tick_hooks.append(r.sample)
    with caplog.at_level("WARNING", logger="deployer"):
        e.run(0.005)
    r.close()
    assert r.not_recorded == ["c.none"]
    assert any("c.none: a vector of 0 elements" in m.getMessage() for m in caplog.records)
    assert rows(tmp_path / "log.csv")[0] == ["time", "c.out[0]", "c.out[1]"]
