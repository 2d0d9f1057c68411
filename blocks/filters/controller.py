"""FILTERS::Controller: the TU/e feedback controller (error, gain and a fixed chain of filters)."""
from __future__ import annotations

import difflib
import logging
import math

import numpy as np

from deployer.core import (Input, InputPort, NewData, NoData, Output, Property, TaskContext,
                           component)

from . import checks
from .discretise import (Prototype, Tdf2Bank, lead_lag, low_pass_2, skewed_notch, tustin,
                         weak_integrator)

log = logging.getLogger("deployer")

#: The filters a controller may contain, in the order they are applied whatever the
#: order of the ``controllers`` strings, with the properties that parametrise them:
#: (property, kind) with kind "f" a frequency [Hz], "d" a damping, "D" a pole damping.
STAGES: dict[str, tuple[tuple[str, str], ...]] = {
    "WeakIntegrator": (("zero_freq_WeakIntegrator", "f"),),
    "LeadLag": (("zero_freq_LeadLag", "f"), ("pole_freq_LeadLag", "f")),
    "Notch": (("zero_freq_Notch", "f"), ("zero_damp_Notch", "d"),
              ("pole_freq_Notch", "f"), ("pole_damp_Notch", "D")),
    "LowPass": (("pole_freq_LowPass", "f"), ("pole_damp_LowPass", "D")),
}
_DESIGNS = {"WeakIntegrator": weak_integrator, "LeadLag": lead_lag, "Notch": skewed_notch,
            "LowPass": low_pass_2}


class _Stage:
    """One filter of the chain: coefficients and, as floats, the state of every element."""
    __slots__ = ("name", "b", "a", "bank")

    def __init__(self, name: str, b: np.ndarray, a: np.ndarray) -> None:
        self.name, self.b, self.a = name, b, a
        self.bank = Tdf2Bank(b, a)


@component("FILTERS::Controller")
class Controller(TaskContext):
    """Feedback controller per element: e = ref - pos, u = filters(gain * e) + feedforward.

    The filters run as gain, weak integrator, lead-lag, notch, low-pass, whichever of
    them ``controllers`` names and in whatever order. While ``enable`` is false (or has
    never been written) ``out`` is zero and the filters keep their state; ``stop`` writes
    zeros and resets them, so a restart begins from zero state. ``pos_in`` is whatever the
    loop measures: on SERGIO's base the robot-space velocities (a velocity loop), on the
    torso the lead-screw lengths.
    """

    vector_size = Property("int", 1, "number of controlled elements", unit="-")
    sampling_time = Property("double", 0.001, "sampling time the filters are designed for", unit="s")
    number_of_refports = Property("int", 1, "number of reference inputs ref_in1.. (1 to 3)", unit="-")
    refinport_sizes = Property("ints", [], "size of each reference input; they sum to "
                               "vector_size", unit="-")
    number_of_ffwports = Property("int", 0, "number of feedforward inputs ffw_in1.. (0 to 3)",
                                  unit="-")
    controllers = Property("strings", [], "filters to apply, from WeakIntegrator, LeadLag, "
                           "Notch, LowPass (always applied in that order)")
    gains = Property("array", [], "gain per element, applied first", unit="out/in")
    zero_freq_WeakIntegrator = Property("array", [], "weak integrator zero per element", unit="Hz")
    zero_freq_LeadLag = Property("array", [], "lead-lag zero per element", unit="Hz")
    pole_freq_LeadLag = Property("array", [], "lead-lag pole per element", unit="Hz")
    zero_freq_Notch = Property("array", [], "notch zero frequency per element", unit="Hz")
    zero_damp_Notch = Property("array", [], "notch zero damping per element", unit="-")
    pole_freq_Notch = Property("array", [], "notch pole frequency per element", unit="Hz")
    pole_damp_Notch = Property("array", [], "notch pole damping per element", unit="-")
    pole_freq_LowPass = Property("array", [], "second-order low-pass pole per element", unit="Hz")
    pole_damp_LowPass = Property("array", [], "second-order low-pass damping per element", unit="-")

    pos_in = Input("doubles", event=True, size="vector_size",
                   doc="measured signal (velocities on the base, lengths on the torso)")
    enable = Input("bool", doc="true lets the controller act (mandatory: start fails unconnected)")
    out = Output("doubles", size="vector_size", doc="control effort (0 while disabled)")
    jointErrors = Output("doubles", size="vector_size",
                         doc="e = references - pos_in (NaN where the measurement is unusable)")
    references = Output("doubles", size="vector_size", doc="the reference inputs, muxed")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.stages: list[_Stage] = []
        self.gain = np.zeros(1)
        self.ref_ports: list[InputPort] = []
        self.ffw_ports: list[InputPort] = []
        self.guard = checks.InputGuard(self)

    # -- configuration -----------------------------------------------------------------
    def configure_hook(self) -> bool:
        n = checks.vector_size(self)
        ts = checks.sampling_time(self)
        nref, nffw = self.number_of_refports, self.number_of_ffwports
        self.require(1 <= nref <= 3, f"{self.name}: property number_of_refports = {nref} "
                                     "must be 1, 2 or 3")
        self.require(0 <= nffw <= 3, f"{self.name}: property number_of_ffwports = {nffw} "
                                     "must be 0 to 3")
        sizes = list(self.refinport_sizes)
        self.require(len(sizes) == nref, f"{self.name}: property refinport_sizes has "
                                         f"{checks.entries(len(sizes))} ({sizes}), "
                                         f"number_of_refports is {nref}")
        self.require(all(s >= 1 for s in sizes) and sum(sizes) == n,
                     f"{self.name}: property refinport_sizes = {sizes} must be positive and "
                     f"sum to vector_size = {n}")
        chosen = self._chosen()
        self.gain = checks.sized(self, "gains", n)
        self.stages = [self._design(name, n, ts) for name in STAGES if name in chosen]
        self._make_ports(sizes, nffw)
        return True

    def _chosen(self) -> set[str]:
        chosen: set[str] = set()
        for i, name in enumerate(self.controllers):
            if name not in STAGES:
                close = difflib.get_close_matches(name, list(STAGES), n=1)
                hint = f" (did you mean {close[0]}?)" if close else ""
                self.require(False, f"{self.name}: property controllers[{i}] = {name!r} is not "
                                    f"one of {', '.join(STAGES)}{hint}")
            if name in chosen:
                log.warning("%s: property controllers names %s twice; it is applied once",
                            self.name, name)
            chosen.add(name)
        return chosen

    def _design(self, name: str, n: int, ts: float) -> _Stage:
        values = []
        freqs: dict[str, np.ndarray] = {}
        for prop, kind in STAGES[name]:
            if kind == "f":
                v = checks.frequencies(self, prop, n, ts)
                freqs[prop] = v
            else:
                v = checks.dampings(self, prop, n, pole=kind == "D")
            values.append(v)
        proto: Prototype = _DESIGNS[name](*values)
        disc = tustin(proto, ts)
        checks.warn_passthrough(self, disc, freqs, ts, what=f"the {name}")
        return _Stage(name, disc.b, disc.a)

    def _make_ports(self, sizes: list[int], nffw: int) -> None:
        n = self.vector_size
        wanted = {f"ref_in{i + 1}": s for i, s in enumerate(sizes)}
        wanted.update({f"ffw_in{j + 1}": n for j in range(nffw)})
        for name in [p for p in self.ports if p.startswith(("ref_in", "ffw_in"))]:
            if wanted.get(name) != self.ports[name].size:
                self.remove_port(name)
        for name, size in wanted.items():
            if name not in self.ports:  # a reconfigure keeps the connections of kept ports
                what = "reference" if name.startswith("ref") else "feedforward effort"
                self.add_input(name, "doubles", size=size, doc=what)
        self.ref_ports = [self.ports[f"ref_in{i + 1}"] for i in range(len(sizes))]
        self.ffw_ports = [self.ports[f"ffw_in{j + 1}"] for j in range(nffw)]

    def cleanup_hook(self) -> None:
        for port in [*self.ref_ports, *self.ffw_ports]:
            self.remove_port(port.name)
        self.ref_ports, self.ffw_ports = [], []

    # -- running -----------------------------------------------------------------------
    def start_hook(self) -> bool:
        self.require(self.enable.connected(), f"{self.name}: input enable is not connected: "
                     "the controller may only start with an enable signal (the Safety's)")
        self.reset()
        return True

    def stop_hook(self) -> None:
        self.out.write(np.zeros(len(self.gain)))
        self.reset()

    def reset(self) -> None:
        """Zero the state of every filter."""
        for s in self.stages:
            s.bank.reset()

    def _read(self, port: InputPort, n: int) -> np.ndarray | None:
        """The latest sample of ``port`` (zeros before the first), None if unusable."""
        status, sample = port.read()
        if status == NoData:
            return np.zeros(n)
        return self.guard.vector(port.name, sample, n)

    def _floats(self, name: str, x: np.ndarray | None, size: int) -> list[float]:
        """``x`` as floats, NaN-filled when unusable, its non-finite entries reported."""
        if x is None:
            return [math.nan] * size
        v = x.tolist()
        if not all(map(math.isfinite, v)):
            self.guard.finite(name, x)
        return v

    def update_hook(self) -> None:
        status, sample = self.pos_in.read()
        if status != NewData:
            return
        n = len(self.gain)
        # Python floats from here on: numpy costs about a microsecond a call on these
        # short vectors; the same element-wise operations in the same order give its bits
        pos = self._floats("pos_in", self.guard.vector("pos_in", sample, n), n)
        ref: list[float] = []
        for p in self.ref_ports:
            size = p.size
            ref += self._floats(p.name, self._read(p, size), size)
        err = [r - x for r, x in zip(ref, pos)]
        self.references.write(np.array(ref))
        self.jointErrors.write(np.array(err))
        status, enabled = self.enable.read()
        if status == NoData or not enabled:
            self.out.write(np.zeros(n))
            return
        # a bad element outputs 0 and its filters hold their state; the others run on
        active = None if all(map(math.isfinite, err)) else [math.isfinite(e) for e in err]
        u = [g * e for g, e in zip(self.gain.tolist(), err)]
        for s in self.stages:
            u = s.bank.step(u, active)
        for p in self.ffw_ports:
            f = self._read(p, n)
            if f is None:
                continue
            fs = f.tolist()
            if not all(map(math.isfinite, fs)):  # a bad entry adds 0.0 (and is reported)
                fs = [fi if ok else 0.0 for fi, ok in zip(fs, self.guard.finite(p.name, f).tolist())]
            u = [ui + fi for ui, fi in zip(u, fs)]
        if active is not None:
            u = [ui if a else 0.0 for ui, a in zip(u, active)]
        self.out.write(np.array(u))
