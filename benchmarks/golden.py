"""Golden runs: prove that a speed-up changed no result, bit for bit.

``python benchmarks/golden.py record DIR [--scenario clean|faults] [--script S.ops]``
runs the base test with a fixed seed and writes to DIR: ``rec.csv`` (every output port,
every tick, as ``--record`` writes it), ``base_log.csv`` (the script's own log),
``stdout.txt`` (the printed figures) and ``state.txt`` (a running SHA-256 of every plant
state and board state, every 100 ticks: the plants' float state is hashed by its bytes,
so a last-bit change shows even where the sensors quantise it away).
``python benchmarks/golden.py compare DIR1 DIR2`` says whether two runs are identical.

Scenarios: ``clean``, 10 s of the test on the nominal robot; ``faults``, 7 s with seed 3,
low traction (the wheels slip), wheel radius and yaw variation, and eleven faults (frame
loss, encoder jump and freeze, a lifted and a blocked wheel, amplifier offset, heartbeat
loss, a wrong calliper, a released brake, a disconnected motor, an emergency stop).

To check a change: record with the code before it (e.g. ``git stash``, or with
``PYTHONPATH`` pointing at a checkout of the previous commit), record with the change,
compare.
"""
from __future__ import annotations

import argparse
import contextlib
import filecmp
import hashlib
import io
import os
import sys
from pathlib import Path

import numpy as np

SCRIPT = Path(__file__).resolve().parent.parent / "sergio" / "base.ops"
FILES = ("rec.csv", "base_log.csv", "stdout.txt", "state.txt")
FAULTS = ['"frame_loss","bus",1.0,0.01', '"encoder_jump","wheel1",1.5,0.2',
          '"wheel_lifted","wheel2",2.0,0.5', '"wheel_blocked","wheel3",3.0,0.3',
          '"amplifier_offset","wheel4",3.5,0.5', '"heartbeat_loss","Slave_1001",4.0,0.1',
          '"calliper_wrong","legs",4.2,0.2', '"brake_released","legs",4.5,0.5',
          '"motor_disconnected","trunk",5.0,0.5', '"encoder_freeze","wheel2",5.5,0.2',
          '"emergency_pressed","ebutton2",6.5,0.2']


def record(out: Path, scenario: str, script: Path) -> None:
    """Run one golden scenario and write its files to ``out``."""
    import deployer.cli as cli

    out.mkdir(parents=True, exist_ok=True)
    os.chdir(out)
    state = open("state.txt", "w")
    original = cli.Run.start_recording

    def start_recording(run: cli.Run) -> None:
        original(run)
        sim = run.engine.components["Soem"].sim
        h = hashlib.sha256()
        count = [0]

        def hook(t: float) -> None:
            for p in sim.plants.values():
                for attr in ("x", "pose", "l", "v", "tau", "slipping", "brakes"):
                    a = getattr(p, attr, None)
                    if a is not None:
                        h.update(np.asarray(a).tobytes())
            for s in sim.slaves:
                for attr in ("temperatures", "_enc_counter", "channel_currents", "digital_outs",
                             "positions", "goals", "outputs"):
                    a = getattr(s, attr, None)
                    if a is not None:
                        h.update(repr(a).encode())
            h.update(repr(sim.frames_lost).encode())
            count[0] += 1
            if count[0] % 100 == 0:
                state.write(f"{t!r} {h.hexdigest()}\n")
        run.engine.tick_hooks.append(hook)

    cli.Run.start_recording = start_recording  # type: ignore[method-assign]
    argv = [str(script), "--record", "rec.csv", "--quiet"]
    if scenario == "clean":
        argv += ["--duration", "10", "--seed", "0"]
    else:
        argv += ["--duration", "7", "--seed", "3", "--set",
                 "Soem.physics=[base.floor.traction_coefficient=0.08, "
                 "base.variation.wheel_radius_std=0.01, base.variation.misalignment_std=0.01]"]
        for f in FAULTS:
            argv += ["--at", "0", f"Soem.injectFault({f})"]
    buf = io.StringIO()
    try:
        with contextlib.redirect_stdout(buf):
            rc = cli.main(argv)
    finally:
        cli.Run.start_recording = original  # type: ignore[method-assign]
        state.close()
    Path("stdout.txt").write_text(buf.getvalue() + f"exit status {rc}\n")


def compare(a: Path, b: Path) -> list[str]:
    """The golden files that differ between two runs (empty: identical)."""
    return [f for f in FILES if not filecmp.cmp(a / f, b / f, shallow=False)]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record", help="run a golden scenario into DIR")
    r.add_argument("dir", type=Path)
    r.add_argument("--scenario", choices=("clean", "faults"), default="clean")
    r.add_argument("--script", type=Path, default=SCRIPT, help="the base script (default sergio/base.ops)")
    c = sub.add_parser("compare", help="compare two golden runs")
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = p.parse_args(argv)
    if args.cmd == "record":
        record(args.dir.resolve(), args.scenario, args.script.resolve())
        return 0
    diff = compare(args.a, args.b)
    print("identical" if not diff else "differ: " + ", ".join(diff))
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main())
