"""Measurement campaigns: one deployment script run once per value of an environment
variable, as a batch (``analyze measure``).

An FRF of a MIMO plant takes one run per excited input (``sergio/frf_base_floor.ops``
with ``FRF_WHEEL=1..4``, thesis 2.3.3). Each run is ``python -m deployer.cli SCRIPT
--quiet ...`` in a process of its own, with ``VAR=value`` in its environment and a fresh
temporary directory as its working directory; the files it writes there come back to
the caller, because a cluster worker's disk is not the caller's. A subprocess, not the
deployer in the worker itself: the environment and the working directory are then the
run's own, whatever else the worker runs.
"""
from __future__ import annotations

import importlib.util
import os
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from deployer.batch import BatchError, BatchOptions

from .errors import AnalysisError


@dataclass(frozen=True)
class Run:
    """One run of a campaign."""
    script: str                 # absolute path on the caller's machine
    variable: str
    value: str
    duration: float | None      # [s] simulated; None: until the script finishes
    seed: int = 0
    sets: tuple[str, ...] = ()  # deployer --set Comp.prop=VALUE

    def __str__(self) -> str:   # how a failure names it
        return f"{self.variable}={self.value}"


@dataclass(frozen=True)
class Measured:
    """What a run wrote (name relative to its working directory -> bytes), and its wall time."""
    files: dict[str, bytes]
    wall: float


def locate(script: str) -> Path:
    """The script on this machine: the path as given, or else the file of that name in
    this machine's copy of the package whose directory holds it (a cluster worker runs
    the ``sergio/*.ops`` of its own installed ``sergio``)."""
    path = Path(script)
    if path.exists():
        return path
    package = path.parent.name
    spec = importlib.util.find_spec(package) if package.isidentifier() else None
    for folder in (spec.submodule_search_locations or []) if spec else []:
        if (Path(folder) / path.name).exists():
            return Path(folder) / path.name
    raise FileNotFoundError(f"{script}: no such script on {socket.gethostname()}")


def run_one(run: Run) -> Measured:
    """Run the deployer once (on a worker) and collect the files it wrote."""
    script = locate(run.script)
    cmd = [sys.executable, "-m", "deployer.cli", str(script), "--quiet", "--seed", str(run.seed)]
    if run.duration is not None:
        cmd += ["--duration", repr(run.duration)]
    for s in run.sets:
        cmd += ["--set", s]
    with tempfile.TemporaryDirectory(prefix="analyze_measure_") as tmp:
        t0 = time.perf_counter()
        done = subprocess.run(cmd, cwd=tmp, env={**os.environ, run.variable: run.value},
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if done.returncode != 0:
            last = (done.stderr.strip() or done.stdout.strip() or "no output").splitlines()[-1]
            raise RuntimeError(f"deployer {script.name} exited with status {done.returncode}: {last}")
        files = {str(f.relative_to(tmp)): f.read_bytes() for f in sorted(Path(tmp).rglob("*")) if f.is_file()}
    return Measured(files, wall)


def parse_each(text: str) -> tuple[str, list[str]]:
    """``VAR=V1,V2,...`` -> (VAR, [V1, V2, ...])."""
    var, eq, values = text.partition("=")
    items = [v.strip() for v in values.split(",") if v.strip()]
    if not eq or not var.strip().isidentifier() or not items:
        raise AnalysisError(f"--each {text!r}: expected VAR=V1,V2,... (e.g. FRF_WHEEL=1,2,3,4)")
    return var.strip(), items


def measure(script: str, variable: str, values: list[str], duration: float | None, out: Path,
            seed: int = 0, sets: tuple[str, ...] = (), batch: BatchOptions = BatchOptions()
            ) -> list[tuple[Run, list[Path], float]]:
    """Run ``script`` once per value of ``variable`` as a batch and write what the runs
    wrote into ``out``; per run, the files and the wall time. Two runs writing the same
    file name is an error (nothing is written): the script must name its files by run."""
    if not Path(script).is_file():
        raise AnalysisError(f"{script}: no such script")
    runs = [Run(str(Path(script).resolve()), variable, v, duration, seed, tuple(sets)) for v in values]
    try:
        measured = batch.run(run_one, runs)
    except BatchError as exc:       # no Dask or scheduler, or a run failed (named)
        raise AnalysisError(str(exc)) from None
    writer: dict[str, Run] = {}
    for run, m in zip(runs, measured):
        for name in m.files:
            if name in writer:
                raise AnalysisError(f"{writer[name]} and {run} both wrote {name}: let the script name its "
                                    f"files by {variable} (as FRF_TRACE does); nothing written")
            writer[name] = run
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for run, m in zip(runs, measured):
        paths = []
        for name, data in m.files.items():
            (out / name).parent.mkdir(parents=True, exist_ok=True)
            (out / name).write_bytes(data)
            paths.append(out / name)
        written.append((run, paths, m.wall))
    return written
