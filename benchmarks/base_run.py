"""Run SERGIO's base test (``sergio/base.ops``) in this process and time it: the helper of
the ``base``, ``realtime``, ``batch`` and ``memory`` benchmarks."""
from __future__ import annotations

import logging
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from deployer import Session
from deployer.cli import parse_value
from deployer.core.kernel import KernelComponent

SCRIPT = Path(__file__).resolve().parent.parent / "sergio" / "base.ops"


def run_base(duration: float, seed: int = 0, sets: dict[str, str] | None = None,
             record: str | None = None, ports: list[str] | None = None, realtime: bool = False,
             setup: Any = None, workdir: str | None = None) -> dict[str, Any]:
    """Run the base test for ``duration`` simulated seconds; return the timing and figures.

    ``sets``: ``--set`` values as text; ``record``: a CSV file of ``ports`` (default every
    output port), as ``--record``; ``setup``: called with the Session before the script
    runs (e.g. to add a tick hook). The script's log (``base_log.csv``) is written in
    ``workdir`` (default: a temporary directory).
    """
    logger = logging.getLogger("deployer")
    level = logger.level
    logger.setLevel(logging.ERROR)  # the bus announces itself each run
    here = os.getcwd()
    tmp = None if workdir else tempfile.TemporaryDirectory()
    os.chdir(workdir or tmp.name)  # type: ignore[union-attr]
    printed: list[str] = []
    try:
        session = Session(seed=seed, realtime=realtime, out=printed.append)
        for k, v in (sets or {}).items():
            session.set(k, parse_value(v))
        if record is not None:
            session.on_run.append(lambda: None if session.records else session.record_to(record, ports))
        if setup is not None:
            setup(session)
        session.load(SCRIPT)
        c0 = time.process_time()
        session.run(duration)
        cpu = time.process_time() - c0
        engine = session.engine
        errors = engine.components["Errors"]
        figures = {"sim_seconds": engine.now(), "wall_seconds": session.wall, "cpu_seconds": cpu,
                   "norm2": [float(v) for v in np.atleast_1d(errors.norm2)],
                   "maximum": [float(v) for v in np.atleast_1d(errors.maximum)],
                   "tripped": bool(engine.components["Safety"].ports["error"].last),
                   "exceptions": len(engine.exceptions), "printed": "\n".join(printed),
                   # how far the graph is from one compiled kernel (issue 16)
                   "jit_refusal": engine.jit_refusal,
                   "with_step": sum(isinstance(c, KernelComponent) for c in engine.components.values()),
                   "components": len(engine.components)}
        if engine.clock.realtime:
            figures["realtime"] = engine.clock.stats()
            figures["realtime_setup"] = engine.clock.setup.describe() if engine.clock.setup else ""
        session.close()
        return figures
    finally:
        logger.setLevel(level)
        os.chdir(here)
        if tmp is not None:
            tmp.cleanup()
