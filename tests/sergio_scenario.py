"""Run SERGIO's scripts programmatically and sample signals every tick (test support)."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np

from deployer.cli import Run, parse_args

SERGIO = Path(__file__).parents[1] / "sergio"


class Sampler:
    """Call ``probes`` every tick and keep their values as arrays."""

    def __init__(self, probes: dict[str, Callable[[], Any]]) -> None:
        self.probes = probes
        self.rows: dict[str, list] = {name: [] for name in probes}
        self.t: list[float] = []

    def __call__(self, t: float) -> None:
        self.t.append(t)
        for name, probe in self.probes.items():
            self.rows[name].append(probe())

    def array(self, name: str) -> np.ndarray:
        return np.array([np.nan if v is None else v for v in self.rows[name]], dtype=float)


def deploy(script: str, *args: str, probes: dict[str, Callable[[Run], Any]] | None = None,
           tmp: Path | None = None) -> tuple[Run, Sampler]:
    """Deploy ``sergio/<script>`` with CLI ``args``; run it (its waitForInterrupt runs the
    engine) while sampling ``probes`` (functions of the Run) every tick."""
    import os
    cwd = os.getcwd()
    if tmp is not None:
        os.chdir(tmp)  # the scripts write their logs to the working directory
    try:
        run = Run(parse_args([str(SERGIO / script), "--quiet", *args]))
        sampler = Sampler({k: (lambda f=f: f(run)) for k, f in (probes or {}).items()})
        run.engine.tick_hooks.append(sampler)
        run.schedule_at()
        run.interp.run_file(str(SERGIO / script))
    finally:
        os.chdir(cwd)
    return run, sampler


def last(run: Run, port: str) -> Any:
    """The last sample written on an output port ``Comp.port`` (or ``Comp.svc.port``)."""
    return run.deployer.find_port(port).last
