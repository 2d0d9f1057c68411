"""Run SERGIO's base test (``sergio/base.ops``) in this process and time it: the helper of
the ``base``, ``realtime``, ``batch`` and ``memory`` benchmarks."""
from __future__ import annotations

import contextlib
import io
import logging
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import deployer.cli as cli

SCRIPT = Path(__file__).resolve().parent.parent / "sergio" / "base.ops"


class _TimedRun(cli.Run):
    """A deployer run that also measures the CPU time of the engine run."""

    cpu = 0.0

    def run_engine(self) -> None:
        c0 = time.process_time()
        super().run_engine()
        self.cpu += time.process_time() - c0


def run_base(duration: float, seed: int = 0, extra: list[str] | None = None,
             realtime: bool = False, setup: Any = None, workdir: str | None = None) -> dict[str, Any]:
    """Run the base test for ``duration`` simulated seconds; return the timing and figures.

    ``extra``: more command-line arguments (``--set``, ``--record``, ...); ``setup``:
    called with the Run before the script runs (e.g. to add a tick hook). The script's
    log (``base_log.csv``) is written in ``workdir`` (default: a temporary directory).
    """
    argv = [str(SCRIPT), "--duration", f"{duration:g}", "--seed", str(seed), "--quiet", *(extra or [])]
    if realtime:
        argv.append("--realtime")
    args = cli.parse_args(argv)
    logger = logging.getLogger("deployer")
    level = logger.level
    logger.setLevel(logging.ERROR)  # the bus announces itself each run
    here = os.getcwd()
    tmp = None if workdir else tempfile.TemporaryDirectory()
    os.chdir(workdir or tmp.name)  # type: ignore[union-attr]
    try:
        run = _TimedRun(args)
        if setup is not None:
            setup(run)
        with contextlib.redirect_stdout(io.StringIO()) as out:
            run.interp.run_file(str(SCRIPT))
        engine = run.engine
        errors = engine.components["Errors"]
        figures = {"sim_seconds": engine.now(), "wall_seconds": run.wall, "cpu_seconds": run.cpu,
                   "norm2": [float(v) for v in np.atleast_1d(errors.norm2)],
                   "maximum": [float(v) for v in np.atleast_1d(errors.maximum)],
                   "tripped": bool(engine.components["Safety"].ports["error"].last),
                   "exceptions": len(engine.exceptions), "printed": out.getvalue()}
        if engine.clock.realtime:
            figures["realtime"] = engine.clock.stats()
            figures["realtime_setup"] = engine.clock.setup.describe() if engine.clock.setup else ""
        engine.shutdown()
        return figures
    finally:
        logger.setLevel(level)
        os.chdir(here)
        if tmp is not None:
            tmp.cleanup()
