"""Golden runs: prove that a speed-up changed no result, bit for bit.

``python benchmarks/golden.py record DIR [--scenario clean|faults] [--script S.ops]``
runs the base test with a fixed seed and writes to DIR: ``rec.csv`` (every output port,
every tick, as ``--record`` writes it), ``base_log.csv`` (the script's own log),
``stdout.txt`` (the printed figures) and ``state.txt`` (a running SHA-256 of every plant
state and board state, every 100 ticks: the plants' float state is hashed by its bytes,
so a last-bit change shows even where the sensors quantise it away).
``python benchmarks/golden.py compare DIR1 DIR2`` says whether two runs are identical.

Bit-identity only means something between runs on one machine and software stack, so
each run also writes ``machine.txt`` (CPU, numpy and its SIMD kernels, BLAS, C library).
numpy's AVX-512 kernels, OpenBLAS's per-CPU kernels (FMA or not) and the C library's FMA
variants of sin, exp, ... each change last bits. Runs recorded on different machines are
compared with a tolerance instead (``--rtol``, default 1e-12 of each signal's largest
magnitude) and the discrete things exactly: the rows and their times, integer-valued
columns (encoder counts, states, enables, bits), where the NaNs are, the words of the
printed report (its numbers to their last printed digit). The state hashes cannot match
across machines and are left out then. A last-bit difference may still flip a quantised
value (an encoder count, a PWM bit) at a rounding edge, after which the runs part: the
comparison names the first column and time where that happened. ``--exact`` or ``--rtol
X`` choose a mode whatever ``machine.txt`` says.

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
from typing import Any

import numpy as np

SCRIPT = Path(__file__).resolve().parent.parent / "sergio" / "base.ops"
FILES = ("rec.csv", "base_log.csv", "stdout.txt", "state.txt")
MACHINE = "machine.txt"
#: Runs of both scenarios with numpy's SIMD dispatch, OpenBLAS's core type and glibc's FMA
#: variants all changed (NPY_DISABLE_CPU_FEATURES, OPENBLAS_CORETYPE, GLIBC_TUNABLES)
#: differ by at most 3.4e-16 of a signal's largest magnitude and in no discrete column:
#: 1e-12 leaves room for growth in the closed loop, and any change to a model or a
#: controller moves a signal by far more.
DEFAULT_RTOL = 1e-12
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
    (out / MACHINE).write_text(machine())
    os.chdir(out)
    state = open("state.txt", "w")

    def setup(session: Any) -> None:
        def hook_state() -> None:   # at the first run, when the bus exists
            sim = session.engine.components["Soem"].sim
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
            session.engine.tick_hooks.append(hook)
            session.on_run.remove(hook_state)
        session.on_run.append(hook_state)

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
            rc = cli.main(argv, setup=setup)
    finally:
        state.close()
    Path("stdout.txt").write_text(buf.getvalue() + f"exit status {rc}\n")


def machine() -> str:
    """What decides the last bits of a run: CPU, numpy and its SIMD kernels, BLAS, libc."""
    import platform

    lines = [f"cpu: {_cpu_model()}", f"python: {platform.python_version()}",
             f"numpy: {np.__version__}", f"libc: {' '.join(platform.libc_ver())}"]
    try:  # numpy's own names, not a promise (numpy.core before numpy 2)
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:
        from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    lines.append("numpy simd: " + " ".join(f for f in __cpu_dispatch__ if __cpu_features__.get(f)))
    try:
        blas = np.show_config(mode="dicts").get("Build Dependencies", {}).get("blas", {})
        lines.append(f"blas: {blas.get('name', '?')} {blas.get('version', '')}".rstrip())
    except TypeError:  # numpy < 1.26 prints its configuration only
        pass
    for var in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE", "GLIBC_TUNABLES"):
        if os.environ.get(var):
            lines.append(f"{var}={os.environ[var]}")
    return "\n".join(lines) + "\n"


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    import platform
    return platform.processor() or platform.machine()


def same_machine(a: Path, b: Path) -> bool:
    """Whether two runs were recorded on one machine and software stack (``machine.txt``)."""
    fa, fb = a / MACHINE, b / MACHINE
    if not (fa.exists() and fb.exists()):
        return not fa.exists() and not fb.exists()  # two runs from before machine.txt: as before
    return fa.read_text() == fb.read_text()


def compare(a: Path, b: Path, rtol: float | None = None) -> list[str]:
    """What differs between two golden runs (empty: identical, or within ``rtol``).

    ``rtol`` None: bit for bit, every file. Otherwise the numbers within ``rtol`` of each
    column's largest magnitude, the discrete things exactly (module docstring), and
    ``state.txt`` (hashes of float bytes) by its times only.
    """
    if rtol is None:
        return [f for f in FILES if not filecmp.cmp(a / f, b / f, shallow=False)]
    diff = [d for f in ("rec.csv", "base_log.csv") if (d := _csv_difference(a / f, b / f, rtol))]
    if d := _text_difference((a / "stdout.txt").read_text(), (b / "stdout.txt").read_text(), rtol):
        diff.append(f"stdout.txt ({d})")
    times = [[line.split()[0] for line in (d / "state.txt").read_text().splitlines()] for d in (a, b)]
    if times[0] != times[1]:
        diff.append("state.txt (other sample times)")
    return diff


def _csv_difference(fa: Path, fb: Path, rtol: float) -> str:
    """'' if the two recordings agree (see ``compare``), else the first difference."""
    with open(fa) as f, open(fb) as g:
        header = f.readline().rstrip("\n")
        if header != g.readline().rstrip("\n"):
            return f"{fa.name} (other columns)"
    names = header.split(",")
    x = np.loadtxt(fa, delimiter=",", skiprows=1, ndmin=2)
    y = np.loadtxt(fb, delimiter=",", skiprows=1, ndmin=2)
    if x.shape != y.shape:
        return f"{fa.name} ({len(x)} rows against {len(y)})"
    for j, name in enumerate(names):
        u, v = x[:, j], y[:, j]
        if not np.array_equal(np.isnan(u), np.isnan(v)):
            return f"{fa.name} ({name}: NaN at other times, from t = {_first(x, np.isnan(u) != np.isnan(v))})"
        inf = np.isinf(u) | np.isinf(v)
        finite = np.isfinite(u) & ~inf
        bad = np.zeros(len(u), dtype=bool)
        bad[inf] = u[inf] != v[inf]
        uf, vf = u[finite], v[finite]
        if j == 0 or (np.array_equal(uf, np.round(uf)) and np.array_equal(vf, np.round(vf))):
            bad[finite] = uf != vf  # the times, counts, states, enables: exactly
            bound = "exact"
        else:
            scale = max(np.max(np.abs(uf), initial=0.0), np.max(np.abs(vf), initial=0.0))
            bad[finite] = np.abs(uf - vf) > rtol * scale
            bound = f"beyond {rtol:g} x {scale:.6g}"
        if bad.any():
            k = int(np.argmax(bad))
            return (f"{fa.name} ({name} at t = {float(x[k, 0])!r}: {float(u[k])!r} against "
                    f"{float(v[k])!r}, {bound})")
    return ""


def _first(x: np.ndarray, where: np.ndarray) -> float:
    return float(x[np.argmax(where), 0])


def _text_difference(s: str, t: str, rtol: float) -> str:
    """'' if two printed reports say the same: the same words, each number within its last
    printed digit (a last-bit change may round the other way) plus ``rtol`` of it."""
    ws, wt = s.split(), t.split()
    if len(ws) != len(wt):
        return "other lines"
    for p, q in zip(ws, wt):
        if p == q:
            continue
        try:
            fp, fq = float(p), float(q)
        except ValueError:
            return f"{p!r} against {q!r}"
        # each printed value within half its last digit of what was computed
        half_units = (_last_digit(p) + _last_digit(q)) / 2 * (1 + 1e-9)  # 1e-9: the decimal parse
        if abs(fp - fq) > half_units + rtol * max(abs(fp), abs(fq)):
            return f"{p} against {q}"
    return ""


def _last_digit(number: str) -> float:
    """The value of one unit in the last printed digit of ``number`` (1e-6 for 0.776576)."""
    mantissa, _, exponent = number.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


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
    mode = c.add_mutually_exclusive_group()
    mode.add_argument("--exact", action="store_true", help="bit for bit, even across machines")
    mode.add_argument("--rtol", type=float, help="with this tolerance, even on one machine "
                      f"(default: bit for bit on one machine, {DEFAULT_RTOL:g} across machines)")
    args = p.parse_args(argv)
    if args.cmd == "record":
        record(args.dir.resolve(), args.scenario, args.script.resolve())
        return 0
    rtol = args.rtol
    if rtol is None and not args.exact and not same_machine(args.a, args.b):
        print(f"recorded on different machines ({MACHINE}): bit-identity is not expected there; "
              f"comparing the numbers within {DEFAULT_RTOL:g} of each signal's scale, the discrete "
              "values exactly (--exact to insist on the bits)")
        rtol = DEFAULT_RTOL
    diff = compare(args.a, args.b, rtol)
    same = "identical" if rtol is None else f"the same (numbers within {rtol:g}, the discrete values exact)"
    print(same if not diff else "differ: " + ", ".join(diff))
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main())
