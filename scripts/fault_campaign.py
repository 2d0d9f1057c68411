#!/usr/bin/env python3
"""Fault campaign: every fault of the simulated bus against SERGIO's base and torso.

Each case deploys sergio/base.ops or sergio/torso.ops unchanged, plays the part's test
trajectory (thesis 2.4.2 and 3.6.3), injects one fault while the part moves and judges
the run at the I/O boards (sergio/testing/campaign.py): detected or not and by what,
time from the fault to the safe state (boards disabled, brakes holding), the largest
board current from the detection on, false trips. Faults that endanger people (blocked
or lifted wheel, encoder freeze while moving, disconnected motor) must be safe within
100 ms; bursts of up to 3 lost frames must not trip, and the log says what they did to
the errors. Exit status 1 if a requirement fails.

By default each run stops a short window after the fault (a few simulated seconds);
``--full`` plays every trajectory to its end (85 s base, 34 s torso per case: long).
The runs go as a batch (deployer/batch.py): on a local process pool by default, one
after the other with ``--workers 1``, on a Dask cluster with ``--scheduler`` (docs/batch.md).

    python scripts/fault_campaign.py [--part base|torso|all] [--only wheel_lifted,...]
                                     [--full] [--seed N] [--csv results.csv]
                                     [--scheduler ADDRESS|local] [--workers N]
"""
from __future__ import annotations

import argparse
import csv
import logging
import os
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import sergio  # noqa: E402
from sergio.testing import FaultSpec, Recording, Scenario  # noqa: E402
from sergio.testing.campaign import (DANGER, INFO, NO_TRIP, STOP, Outcome, assess,  # noqa: E402
                                     deviation, format_side_by_side, format_table)
from deployer.batch import BatchError, BatchOptions  # noqa: E402

DT = 0.001          # [s] SERGIO's loop period
REACTION = 0.100    # [s] faults that endanger people: safe within this


@dataclass
class Part:
    """One of SERGIO's loops, the scripts that deploy it, and how the campaign drives it."""
    name: str
    scripts: list[str]        # scripts of the sergio package, run in order in one deployer
    fault_at: float           # [s] when the faults start: the part is moving then
    window: float             # [s] run this long after the fault start (short mode)
    full: float               # [s] the whole test trajectory
    errors: str               # the port the Safety checks the errors on
    effort: str               # the control effort the Safety checks
    record: list[str] = field(default_factory=list)
    safety: str = "Safety"    # the Safety whose enable drives the part's boards
    part: str = "base"        # the supervisor's body part
    wheels: str = ""          # the wheel speeds (base): the notes show the slip w1 - w2 + w3 - w4
    deployer: str = "Deployer"
    sets: dict[str, str] = field(default_factory=dict)   # --set values (log files to a tmp folder)
    fault_len: float = 0.5    # [s] how long a dangerous fault lasts
    required: bool = True     # False: shown for comparison, its requirements do not set the exit status

    @property
    def paths(self) -> list[Path]:
        """The scripts in the sergio package of the machine that asks: a cluster worker
        runs its own copy (the caller's path may not exist there)."""
        return [Path(sergio.__file__).parent / s for s in self.scripts]


BASE = Part("base", ["base.ops"], fault_at=2.2, window=0.5, full=85.0,
            errors="ErrorFilter.out", effort="Addition.out", wheels="Encoders.vel",
            record=["Controller.jointErrors", "ErrorFilter.out", "Addition.out", "Encoders.vel"],
            sets={"Log.filename": "{tmp}/base_log.csv"})
TORSO = Part("torso", ["torso.ops"], fault_at=2.0, window=0.5, full=34.0,
             errors="Controller.jointErrors", effort="OutputLimit.out", part="spindle",
             record=["Controller.jointErrors", "OutputLimit.out", "Encoders.out"],
             sets={"Log.filename": "{tmp}/torso_log.csv"})
#: The robot's own base deployment (sergio/robot, in the style of its real scripts), as
#: its launch file runs it, alone and with the project's safety add-on.
_ROBOT = ["robot/soem.ops", "robot/base_controller.ops", "robot/drive_base_test.ops"]
_ROBOT_RECORD = ["BASE_Controller.jointErrors", "BASE_ErrorFilter.out", "BASE_Addition.out",
                 "BASE_ReadEncoders.vel"]
# a dangerous fault lasts 1.2 s here: long enough to show what the robot's own limits
# (saturation for 1 s, the motor's temperature) catch, and when
ROBOT = Part("robot base", _ROBOT, fault_at=2.2, window=1.5, full=85.0, errors="BASE_ErrorFilter.out",
             effort="BASE_Addition.out", record=_ROBOT_RECORD, safety="BASE_Safety",
             wheels="BASE_ReadEncoders.vel", deployer="HARDWARE", fault_len=1.2, required=False)
ROBOT_ADDON = Part("robot base + add-on", [*_ROBOT[:2], "safety_addon.ops", _ROBOT[2]], fault_at=2.2,
                   window=1.5, full=85.0, errors="BASE_ErrorFilter.out", effort="BASE_Addition.out",
                   record=_ROBOT_RECORD, safety="BASE_Safety", wheels="BASE_ReadEncoders.vel",
                   deployer="HARDWARE", fault_len=1.2)
#: The two configurations the campaign prints side by side.
COMPARED = (ROBOT, ROBOT_ADDON)


@dataclass
class Case:
    """One run: a fault (or none), what it must do, and how long to run after it."""
    part: Part
    name: str
    faults: list[FaultSpec]
    category: str
    after: float | None = None         # [s] run this long after the fault start (None: the part's window)
    actions: list[tuple[float, str]] = field(default_factory=list)   # (t, script statement)


def _cases(p: Part, drives: list[Case], heartbeat: str, others: tuple[Case, ...] = ()) -> list[Case]:
    """Every part's cases around its own (``drives``, then ``others`` after the heartbeat):
    the fault-free run first (the reference of the notes), lost frames, the heartbeat of
    board ``heartbeat``, the emergency button last."""
    f = p.fault_at
    bursts = [Case(p, f"frame_loss bus {k} frame{'s' if k > 1 else ''}",
                   [FaultSpec("frame_loss", "bus", f, k * DT)], NO_TRIP) for k in (1, 2, 3)]
    return [
        Case(p, "none (fault-free run)", [], NO_TRIP),
        *bursts,
        Case(p, "frame_loss bus 4 frames (thesis 3.6.3)", [FaultSpec("frame_loss", "bus", f, 4 * DT)], INFO),
        Case(p, "frame_loss bus 100 ms", [FaultSpec("frame_loss", "bus", f, 0.1)], INFO),
        *drives,
        Case(p, f"heartbeat_loss {heartbeat}", [FaultSpec("heartbeat_loss", heartbeat, f, 1.2)], INFO,
             after=1.3),
        *others,
        Case(p, "emergency_pressed ebutton1", [FaultSpec("emergency_pressed", "ebutton1", f, 0.2)], STOP),
    ]


def base_cases(p: Part) -> list[Case]:
    f, n = p.fault_at, p.fault_len
    return _cases(p, [
        Case(p, "encoder_freeze wheel1", [FaultSpec("encoder_freeze", "wheel1", f, n)], DANGER),
        Case(p, "encoder_jump wheel1 1000 counts", [FaultSpec("encoder_jump", "wheel1", f, 0.2)], INFO),
        Case(p, "wheel_blocked wheel1", [FaultSpec("wheel_blocked", "wheel1", f, n)], DANGER),
        Case(p, "wheel_lifted wheel1", [FaultSpec("wheel_lifted", "wheel1", f, n)], DANGER),
        Case(p, "wheel_lifted wheel3", [FaultSpec("wheel_lifted", "wheel3", f, n)], DANGER),
        Case(p, "motor_disconnected wheel1", [FaultSpec("motor_disconnected", "wheel1", f, n)], DANGER),
        Case(p, "amplifier_offset wheel1 100 bits", [FaultSpec("amplifier_offset", "wheel1", f, 0.5)], INFO),
    ], heartbeat="Slave_1001")


def torso_cases(p: Part) -> list[Case]:
    f = p.fault_at
    return _cases(p, [
        Case(p, "encoder_freeze legs", [FaultSpec("encoder_freeze", "legs", f, 0.5)], DANGER),
        Case(p, "encoder_freeze trunk", [FaultSpec("encoder_freeze", "trunk", f, 0.5)], DANGER),
        Case(p, "encoder_jump legs 1000 counts", [FaultSpec("encoder_jump", "legs", f, 0.2)], INFO),
        Case(p, "motor_disconnected legs", [FaultSpec("motor_disconnected", "legs", f, 0.5)], DANGER),
        Case(p, "motor_disconnected trunk", [FaultSpec("motor_disconnected", "trunk", f, 0.5)], DANGER),
        Case(p, "amplifier_offset trunk 100 bits", [FaultSpec("amplifier_offset", "trunk", f, 0.5)], INFO),
    ], heartbeat="Slave_1003", others=(
        Case(p, "calliper_wrong legs 20 mm from t=0", [FaultSpec("calliper_wrong", "legs", 0.0, 1e3)], INFO),
        Case(p, "brake_released legs, loop stopped", [FaultSpec("brake_released", "legs", f, 1e3)], INFO,
             actions=[(f, 'Supervisor.StopBodyPart("spindle")')]),
    ))


def _supervisor_watches(sc: Scenario, part_name: str) -> None:
    sup = lambda run: run.engine.components["Supervisor"]  # noqa: E731
    sc.watch("part_not_operational", lambda run: sup(run).parts[part_name].state != "Operational")
    sc.watch("bus_down", lambda run: bool(sup(run).bus_down))


def run_case(case: Case, full: bool, seed: int) -> Recording:
    """Deploy the case's scripts with its fault and run it (the scripts' files go to a
    temporary directory of its own: runs in parallel must not share it)."""
    logger = logging.getLogger("deployer")
    level = logger.level
    logger.setLevel(logging.ERROR)   # also on a worker: the table says what happened
    with tempfile.TemporaryDirectory(prefix="fault_campaign_") as tmp:
        here = os.getcwd()
        os.chdir(tmp)      # a script's own files (the robot's trace) land here
        try:
            return _run_case(case, full, seed, Path(tmp))
        finally:
            os.chdir(here)
            logger.setLevel(level)


def _run_case(case: Case, full: bool, seed: int, logdir: Path) -> Recording:
    p = case.part
    sets = {k: v.format(tmp=logdir) for k, v in p.sets.items()}
    sc = Scenario(*p.paths, sets=sets, record=p.record, seed=seed, name=p.deployer)
    sc.faults(case.faults)
    for t, stmt in case.actions:
        sc.at(t, stmt)
    _supervisor_watches(sc, p.part)
    soem = lambda run: run.engine.components["Soem"].sim  # noqa: E731
    if p.wheels:
        sc.watch("wheel_speeds", lambda run: soem(run).plants["base"].truth()["wheel_speeds"])
        sc.watch("robot_velocity", lambda run: soem(run).plants["base"].truth()["velocity"])
    else:
        sc.watch("spindle_lengths", lambda run: soem(run).plants["torso"].truth()["spindle_lengths"])
    after = case.after if case.after is not None else p.window
    return sc.run(p.full if full else p.fault_at + after)


def note_for(case: Case, rec: Recording, baseline: Recording | None) -> str:
    """What the fault did, in one line: for bursts what they did to the errors."""
    p = case.part
    f = case.faults[0] if case.faults else None
    if f is None:
        e = np.nanmax(np.abs(rec.signals[p.errors]), axis=0)
        return f"max |{p.errors}| {np.array2string(e, precision=4)}"
    k0 = rec.index(f.start)
    if f.kind == "frame_loss" and baseline is not None:
        de = deviation(rec, baseline, p.errors, f.start, 0.3)
        du = deviation(rec, baseline, p.effort, f.start, 0.3)
        peak = np.nanmax(np.abs(rec.signals[p.errors][k0:k0 + 300]), axis=0)
        return (f"{p.errors} peak {np.array2string(peak, precision=4)} (changed by up to "
                f"{np.array2string(de, precision=4)}), {p.effort} changed by up to "
                f"{np.array2string(du, precision=0)} bits")
    if p.wheels:
        v = rec.signals[p.wheels][k0:]
        s = np.nanmax(np.abs(v[:, 0] - v[:, 1] + v[:, 2] - v[:, 3]))
        w = rec.signals["wheel_speeds"]
        i = int(f.target[-1]) - 1 if f.target.startswith("wheel") else 0
        return (f"max |slip| {s:.2f} rad/s; wheel{i + 1} true speed {w[k0, i]:.2f} -> "
                f"max {np.nanmax(np.abs(w[k0:, i])):.2f} rad/s")
    lengths = rec.signals["spindle_lengths"]
    if case.actions:    # the loop was stopped: with the brakes holding nothing should move
        drift = np.nanmax(np.abs(lengths[k0:] - lengths[k0]), axis=0) * 1000
        return f"spindles moved {np.array2string(drift, precision=2)} mm after the stop"
    extra = ""
    if f.kind == "calliper_wrong":
        enc = rec.signals["Encoders.out"]
        k = rec.index(1.0)
        extra = f"; encoders - truth at 1 s {np.array2string((enc[k] - lengths[k]) * 1000, precision=1)} mm"
    if baseline is None:
        return extra.lstrip("; ")
    dev = deviation(rec, baseline, "spindle_lengths", f.start, rec.t[-1] - f.start + DT) * 1000
    return f"spindles off the fault-free run by up to {np.array2string(dev, precision=2)} mm{extra}"


@dataclass
class Job:
    """A case for the batch, with the fault-free run of its part that its note compares with."""
    case: Case
    full: bool
    seed: int
    reference: Recording | None = None

    def __str__(self) -> str:     # how a failure names it
        return f"{self.case.part.name}: {self.case.name}"


def _reference(rec: Recording, p: Part) -> Recording:
    """What note_for reads of the fault-free run: its time and three signals (the whole
    recording is about a third of a megabyte per simulated second, sent with every case)."""
    ref = Recording()
    ref.t = rec.t
    ref.signals = {k: v for k, v in rec.signals.items() if k in (p.errors, p.effort, "spindle_lengths")}
    return ref


def baseline(job: Job) -> tuple[Outcome, Recording]:
    """The fault-free run of a part: its outcome and the reference of the part's notes."""
    case, p = job.case, job.case.part
    rec = run_case(case, job.full, job.seed)
    out = assess(rec, f"{p.name}: {case.name}", None, NO_TRIP, safety=p.safety, note=note_for(case, rec, None))
    return out, _reference(rec, p)


def judge(job: Job) -> Outcome:
    """Run a fault case and judge it."""
    case, p = job.case, job.case.part
    rec = run_case(case, job.full, job.seed)
    start = case.faults[0].start if case.faults[0].start > 0 else p.fault_at
    if case.faults[0].start == 0.0:   # present from the start: judge the whole run
        start = 0.0
    detectors = {"supervisor: part left Operational": rec["part_not_operational"] > 0.5,
                 "supervisor: bus down (heartbeat)": rec["bus_down"] > 0.5}
    end = max(f.start + f.duration for f in case.faults)
    out = assess(rec, f"{p.name}: {case.name}", start, case.category, safety=p.safety, reaction=REACTION,
                 detectors=detectors, note=note_for(case, rec, job.reference), end=end)
    if case.actions:    # an operator's stop: safe from the stop on
        out.by = out.by if out.detected else "operator stop"
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--part", choices=["base", "torso", "robot", "all"], default="all",
                    help="base, torso: our own scripts; robot: the robot's base scripts alone and "
                         "with sergio/safety_addon.ops, side by side")
    ap.add_argument("--only", help="comma-separated words: run only the cases whose name has one")
    ap.add_argument("--full", action="store_true", help="play every test trajectory to its end")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--csv", help="also write the table to this CSV file")
    BatchOptions.add_arguments(ap)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="[deployer] %(message)s")
    logger = logging.getLogger("deployer")
    level = logger.level
    logger.setLevel(logging.ERROR)   # the table says what happened
    try:
        return _campaign(args)
    finally:
        logger.setLevel(level)


def _campaign(args: argparse.Namespace) -> int:
    parts = {"base": [BASE], "torso": [TORSO], "robot": list(COMPARED),
             "all": [BASE, TORSO, *COMPARED]}[args.part]
    words = [w.strip() for w in args.only.split(",")] if args.only else []
    plan: list[tuple[Part, list[Case], Case]] = []     # part, selected cases, its fault-free case
    for p in parts:
        missing = [str(x) for x in p.paths if not x.exists()]
        if missing:
            print(f"{p.name}: {', '.join(missing)} not found, skipped")
            continue
        cases = base_cases(p) if p.wheels else torso_cases(p)
        selected = [c for c in cases if not words or any(w in c.name for w in words)]
        if selected:
            plan.append((p, selected, cases[0]))
    batch = BatchOptions.from_args(args)
    try:
        # the fault-free runs first: every note of a part compares with its part's
        references = batch.run(baseline, [Job(free, args.full, args.seed) for _, _, free in plan])
        judged = iter(batch.run(judge, [Job(c, args.full, args.seed, ref)
                                        for (_, selected, _), (_, ref) in zip(plan, references)
                                        for c in selected if c.faults]))
    except BatchError as exc:
        print(f"fault_campaign: {exc}", file=sys.stderr)
        return 2
    results: list[tuple[Part, Outcome]] = []
    for (p, selected, _), (free, _) in zip(plan, references):
        if not words or any(not c.faults for c in selected):
            results.append((p, free))
        results += [(p, next(judged)) for c in selected if c.faults]
    ok = all(o.ok for p, o in results if p.required)

    ours = [o for p, o in results if p not in COMPARED]
    compared = [[o for p, o in results if p is q] for q in COMPARED]
    outcomes = [o for _, o in results]
    if ours:
        print()
        print(format_table(ours))
    if all(compared):
        print()
        print(format_side_by_side(*compared, titles=[q.name for q in COMPARED],
                                  prefixes=[f"{q.name}: " for q in COMPARED]))
    print()
    for o in outcomes:
        if o.note:
            print(f"{o.name}: {o.note}")
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["fault", "class", "detected", "by", "t_detect_ms", "t_safe_ms", "max_current_after_A",
                        "false_trip", "ok", "requirement", "note"])
            for o in outcomes:
                w.writerow([o.name, o.category, o.detected, o.by, o.t_detect_ms, o.t_safe_ms,
                            o.max_current_after, o.false_trip, o.ok, o.requirement, o.note])
    print()
    print("all requirements met" if ok else "SOME REQUIREMENTS FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
