"""The progress display: quiet for short runs, a line every few seconds off a terminal,
the simulated time, the real-time factor and an ETA where the end is known."""
from __future__ import annotations

import io

import deployer.progress as progress
from deployer.progress import Progress


def test_off_a_terminal_a_plain_line_with_the_factor_and_the_eta(monkeypatch):
    clock = [100.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    out = io.StringIO()
    p = Progress(out, tty=False)
    p.update(0.0, 85.0)
    clock[0] += 1.0
    p.update(2.0, 85.0)                # 1 s of wall time: still quiet
    assert out.getvalue() == ""
    clock[0] += 2.0
    p.update(6.0, 85.0)                # 6 s simulated in 3 s wall: 2x, 79 s left -> 40 s
    assert out.getvalue() == "[deployer] simulated 6.0 s of 85.0 s, 2.0x real time, about 40 s to go\n"
    clock[0] += 1.0
    p.update(8.0, 85.0)                # the next line only after LINE_EVERY_S
    assert out.getvalue().count("\n") == 1
    clock[0] += progress.LINE_EVERY_S
    p.update(30.0, None)               # an end nobody announced: no ETA
    assert out.getvalue().splitlines()[-1] == "[deployer] simulated 30.0 s, 2.1x real time"
    p.close()
