"""What a deployment script configures, read by running it without running the engine.

The script is interpreted by the deployer's own interpreter against the real component
library, up to its ``waitForInterrupt()`` (or its end): every component is loaded and
configured exactly as the robot would (so ``--set`` overrides and values computed in
the script apply), then the deployment is shut down without a single tick. Side effects
of a script that starts components (e.g. a ``Signal::Tracing`` opening its file) land in
a temporary directory.

From the snapshot this module computes the frequency response of a
``FILTERS::Controller`` (its gain and Tustin-discretised filter chain, the same
``blocks.filters.discretise`` functions the component uses) and reads the matrices of
``MATH::MatrixTransform`` components.
"""
from __future__ import annotations

import contextlib
import logging
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np

from .errors import AnalysisError


@dataclass
class ComponentSnapshot:
    """A component's type, its properties (values copied) and its port connections."""
    name: str
    type_name: str
    properties: dict[str, Any]
    inputs_from: dict[str, list[str]]
    outputs_to: dict[str, list[str]]


class _Reached(Exception):
    """Raised at waitForInterrupt(): the deployment is complete."""


@contextlib.contextmanager
def _in_directory(path: str) -> Iterator[None]:
    old = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    log = logging.getLogger("deployer")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


def deploy(script: str | Path, sets: Sequence[str] = ()) -> dict[str, ComponentSnapshot]:
    """Run ``script`` up to ``waitForInterrupt()`` and snapshot every component.

    ``sets`` are ``Comp.prop=VALUE`` overrides, as the deployer's ``--set``.
    """
    from deployer import Session
    from deployer.cli import parse_value
    from deployer.core.errors import DeployerError
    from deployer.script.errors import ScriptError

    path = Path(script).resolve()
    if not path.exists():
        raise AnalysisError(f"{script}: no such script")

    def reached() -> None:   # a wait inside a block: the deployment is complete there too
        raise _Reached()
    # the script's print.ln output is not ours to show
    session = Session(out=lambda line: None)
    session.deployer.on_wait = session.interpreter.on_wait = reached
    with tempfile.TemporaryDirectory(prefix="analyze-") as tmp, _in_directory(tmp), _quiet():
        try:
            for item in sets:
                target, eq, value = item.partition("=")
                if not eq:
                    raise AnalysisError(f"--set {item!r}: expected Comp.prop=VALUE")
                try:
                    session.set(target, parse_value(value))
                except DeployerError as exc:
                    raise AnalysisError(f"--set: {exc}") from None
            try:
                session.load(path)     # a top-level wait ends the load
                session.check_overrides()
            except ScriptError as exc:
                if not _caused_by_reached(exc):
                    raise AnalysisError(f"the script failed: {exc}") from None
            except DeployerError as exc:
                raise AnalysisError(f"the script failed: {exc}") from None
            return {name: _snapshot(comp) for name, comp in session.engine.components.items()}
        finally:
            with contextlib.suppress(Exception):
                session.close()


def _caused_by_reached(exc: BaseException) -> bool:
    seen = 0
    cause: BaseException | None = exc
    while cause is not None and seen < 50:
        if isinstance(cause, _Reached):
            return True
        cause = cause.__cause__ or cause.__context__
        seen += 1
    return False


def _copy(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, list):
        return list(value)
    return value


def _snapshot(comp: Any) -> ComponentSnapshot:
    props = {}
    for name in list(comp.properties):
        with contextlib.suppress(Exception):
            props[name] = _copy(comp.property(name).get())
    inputs_from: dict[str, list[str]] = {}
    outputs_to: dict[str, list[str]] = {}
    for port in comp.all_ports():
        channels = getattr(port, "channels", [])
        if port.direction == "out":
            outputs_to[port.name] = [ch.input.full_name for ch in channels]
        else:
            inputs_from[port.name] = [ch.output.full_name for ch in channels]
    return ComponentSnapshot(comp.name, getattr(comp, "type_name", type(comp).__name__), props,
                             inputs_from, outputs_to)


def find(components: dict[str, ComponentSnapshot], name: str, type_name: str) -> ComponentSnapshot:
    """The component ``name``, which must be of ``type_name``."""
    import difflib
    if name not in components:
        same = [c for c, s in components.items() if s.type_name == type_name]
        close = difflib.get_close_matches(name, list(components), n=3, cutoff=0.5)
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        kinds = f"; its {type_name} components: {', '.join(same)}" if same else f"; it has no {type_name}"
        raise AnalysisError(f"the script has no component {name!r}{hint}{kinds}")
    snap = components[name]
    if snap.type_name != type_name:
        raise AnalysisError(f"component {name} is a {snap.type_name}, not a {type_name}")
    return snap


# -- FILTERS::Controller -----------------------------------------------------------------
@dataclass
class ControllerModel:
    """The discrete controller per element: ``gain`` and the chain of (b, a) stages in
    ascending powers of z^-1, at ``sampling_time``."""
    name: str
    sampling_time: float
    gains: np.ndarray
    stages: list[tuple[str, np.ndarray, np.ndarray]]
    settings: dict[str, np.ndarray]

    @property
    def size(self) -> int:
        """Number of controlled elements."""
        return len(self.gains)

    def transfer_functions(self) -> list[Any]:
        """Each element's controller as a discrete python-control ``TransferFunction``
        (``dt = sampling_time``)."""
        from blocks.filters.controller import transfer_function
        return [transfer_function(self.gains[i], self.stages, i, self.sampling_time)
                for i in range(self.size)]

    def response(self, f: np.ndarray, elements: Sequence[int] | None = None) -> np.ndarray:
        """C(e^{j 2 pi f Ts}) per element: shape (elements, len(f)); ``f`` in Hz."""
        idx = list(range(self.size)) if elements is None else list(elements)
        zi = np.exp(-2j * np.pi * np.asarray(f, dtype=float) * self.sampling_time)
        out = np.empty((len(idx), zi.size), dtype=complex)
        for r, i in enumerate(idx):
            h = np.full(zi.size, self.gains[i], dtype=complex)
            for _, b, a in self.stages:
                h *= np.polyval(b[i][::-1], zi) / np.polyval(a[i][::-1], zi)
            out[r] = h
        return out


def controller_model(snap: ComponentSnapshot) -> ControllerModel:
    """The filters of a configured ``FILTERS::Controller`` snapshot, designed by the
    component's own ``design`` from its properties."""
    from blocks.filters.controller import STAGES, design
    p = snap.properties
    n = int(p["vector_size"])
    ts = float(p["sampling_time"])
    gains = np.asarray(p["gains"], dtype=float)
    if gains.size != n:
        raise AnalysisError(f"{snap.name}: gains has {gains.size} entries, vector_size is {n}")
    chosen = list(p.get("controllers", []))
    settings: dict[str, np.ndarray] = {"gains": gains}
    for stage, props in STAGES.items():
        if stage not in chosen:
            continue
        for prop, _ in props:
            v = np.asarray(p[prop], dtype=float)
            if v.size != n:
                raise AnalysisError(f"{snap.name}: {prop} has {v.size} entries, vector_size is {n}")
            settings[prop] = v
    return ControllerModel(snap.name, ts, gains, design(chosen, settings, ts), settings)


def matrix(snap: ComponentSnapshot) -> np.ndarray:
    """The matrix of a configured ``MATH::MatrixTransform`` snapshot (rows function1..)."""
    rows = int(snap.properties.get("Nrows", 0))
    cols = int(snap.properties.get("Ncolumns", 0))
    out = np.empty((rows, cols))
    for i in range(rows):
        row = np.asarray(snap.properties.get(f"function{i + 1}", []), dtype=float)
        if row.size != cols:
            raise AnalysisError(f"{snap.name}: function{i + 1} has {row.size} entries, "
                                f"Ncolumns is {cols}")
        out[i] = row
    return out


def neighbours(components: dict[str, ComponentSnapshot], controller: str) -> str:
    """A hint naming the MatrixTransforms wired to the controller's input and output."""
    snap = components[controller]
    ups = [src.split(".")[0] for src in snap.inputs_from.get("pos_in", [])]
    downs = [dst.split(".")[0] for dst in snap.outputs_to.get("out", [])]
    parts = []
    ups = [u for u in ups if components.get(u) and components[u].type_name == "MATH::MatrixTransform"]
    downs = [d for d in downs if components.get(d) and components[d].type_name == "MATH::MatrixTransform"]
    if ups:
        parts.append(f"--output-transform {ups[0]}")
    if downs:
        parts.append(f"--input-transform {downs[0]}")
    return " ".join(parts)
