"""MATH::Integrator: integrate a vector over the engine clock."""
from __future__ import annotations

import math

import numpy as np

from deployer.core import Input, NewData, NoData, Output, Property, TaskContext, component
from deployer.core.samples import conform
from deployer.core.types import all_finite


@component("MATH::Integrator")
class Integrator(TaskContext):
    """Integrate each element over time: ``out += in * dt`` (rectangle rule on the new sample).

    ``dt`` is the engine-clock time since the previous sample on ``in`` (the first sample
    after start contributes nothing: the integral starts there), so an event-driven
    integrator fed at any rate integrates correctly. A new ``true`` on ``reset`` sets the
    state to the last ``initial`` sample (zeros if none) at that instant; start does the same.

    Bad data never enters the state. Sizes follow the library's rule (missing elements
    read as 0, extra ones are ignored, reported once: deployer/core/samples.py). A NaN or
    infinite element of ``in`` leaves that element's integral as it was (that interval
    counts as nothing) and makes that element of ``out`` NaN for that sample, so the
    safeties downstream see it; a NaN or infinite element of ``initial`` resets that
    element to 0 and is NaN in ``out`` at the reset. Each is reported once per start.
    """

    vector_size = Property("int", 1, "number of elements", min=1, structural=True)

    in_ = Input("doubles", name="in", event=True, size="vector_size", doc="integrand [unit/s]")
    reset = Input("bool", event=True, doc="a new true sample resets the state to initial")
    initial = Input("doubles", size="vector_size", doc="value the state resets to [unit]")
    out = Output("doubles", size="vector_size", doc="integral [unit]")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.integral = np.zeros(0)
        self.last_time: float | None = None

    def _initial(self) -> tuple[np.ndarray, np.ndarray | None]:
        """The state to reset to, and the finite mask of ``initial`` (None: all finite)."""
        n = self.vector_size
        status, x = self.initial.read()
        if status == NoData:
            return np.zeros(n), None
        x = conform(self, "initial", x, n)
        ok = _finite_mask(x)
        if ok is None:
            return x.copy(), None
        self.report_once("initial:nan", f"input initial received {x.tolist()}: the non-finite "
                         "elements reset to 0 and read NaN in out at the reset")
        return np.where(ok, x, 0.0), ok

    def start_hook(self) -> bool:
        self.integral, _ = self._initial()
        self.last_time = None
        return True

    def update_hook(self) -> None:
        now = self.time()
        bad = None  # the finite mask of a bad sample: those elements of out are NaN
        status, r = self.reset.read()
        if status == NewData and bool(r):
            self.integral, bad = self._initial()
            # the state is `initial` at this instant: a sample in the same tick covers time
            # before the reset and adds nothing
            self.last_time = now
            wrote = True
        else:
            wrote = False
        status, x = self.in_.read()
        if status == NewData:
            x = conform(self, "in", x, self.vector_size)
            ok = _finite_mask(x)
            if ok is not None:
                self.report_once("in:nan", f"input in received {x.tolist()}: the non-finite "
                                 "elements leave their integral as it was and read NaN in out")
                x = np.where(ok, x, 0.0)
                bad = ok if bad is None else bad & ok
            if self.last_time is not None:
                self.integral = self.integral + x * (now - self.last_time)
            self.last_time = now
            wrote = True
        if wrote:
            self.out.write(self.integral.copy() if bad is None else np.where(bad, self.integral, math.nan))


def _finite_mask(x: np.ndarray) -> np.ndarray | None:
    """None when every element is finite (the fast path), else the mask of finite ones."""
    return None if all_finite(x) else np.isfinite(x)
