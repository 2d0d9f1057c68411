"""Run SERGIO's scripts programmatically and sample signals every tick (test support)."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np

from deployer import Session
from deployer.cli import parse_value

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


def deploy(script: str, duration: float | None = None, sets: dict[str, str] | None = None,
           probes: dict[str, Callable[[Session], Any]] | None = None,
           tmp: Path | None = None) -> tuple[Session, Sampler]:
    """Deploy ``sergio/<script>`` with ``sets`` (``--set`` values as text) and run it for
    ``duration`` (None: until it ends itself) while sampling ``probes`` (functions of the
    Session) every tick. The caller closes the session."""
    import os
    cwd = os.getcwd()
    if tmp is not None:
        os.chdir(tmp)  # the scripts write their logs to the working directory
    try:
        session = Session(out=lambda line: None)
        for k, v in (sets or {}).items():
            session.set(k, parse_value(v))
        sampler = Sampler({k: (lambda f=f: f(session)) for k, f in (probes or {}).items()})
        session.engine.tick_hooks.append(sampler)
        session.load(SERGIO / script)
        session.run(duration)
    finally:
        os.chdir(cwd)
    return session, sampler


def last(run: Session, port: str) -> Any:
    """The last sample written on an output port ``Comp.port`` (or ``Comp.svc.port``)."""
    return run.deployer.find_port(port).last
