"""FILTERS::Controller: the TU/e feedback controller (error, gain and a fixed chain of filters)."""
from __future__ import annotations

import difflib
import logging
import math
from typing import Any

import numpy as np

from deployer.core import Input, InputPort, Output, Property, component
from deployer.core.kernel import Kernel, KernelComponent
from deployer.core.samples import conform, report_nonfinite

from . import checks
from .discretise import (Prototype, lead_lag, low_pass_2, skewed_notch, tdf2_element, tustin,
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


def design(controllers: list[str], settings: dict[str, Any], sampling_time: float
           ) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The controller's chain as (stage, b, a) per chosen stage, in the fixed order, each
    the Tustin discretisation at ``sampling_time`` of the stage's prototype; ``b``, ``a``
    have a row per element, ascending powers of z^-1. ``settings`` maps the stage
    properties (``zero_freq_WeakIntegrator`` ...) to their arrays. What the component
    runs, and what analysis tools read (no copy of the design elsewhere)."""
    out = []
    for name in STAGES:
        if name in controllers:
            values = [np.asarray(settings[prop], dtype=float) for prop, _ in STAGES[name]]
            disc = tustin(_DESIGNS[name](*values), sampling_time)
            out.append((name, disc.b, disc.a))
    return out


def transfer_function(gain: float, stages: list[tuple[str, np.ndarray, np.ndarray]], element: int,
                      sampling_time: float) -> Any:
    """Element ``element`` of a chain (``design``) times its gain, as a discrete
    ``control.TransferFunction`` with ``dt = sampling_time`` (python-control)."""
    import control
    tf = control.TransferFunction([float(gain)], [1.0], sampling_time)
    for _, b, a in stages:
        bi, ai = np.atleast_2d(b)[element], np.atleast_2d(a)[element]
        # b0 + b1 z^-1 + ... over a0 + a1 z^-1 + ...: the same coefficients in powers of z
        tf = tf * control.TransferFunction(bi.tolist(), ai.tolist(), sampling_time)
    return tf


#: What the controller does with an element whose error is not finite (in its report).
_BAD_ERROR = "that element's effort is NaN and its filters keep their state"


def _known_stages(comp: Any, names: list[str]) -> str | None:
    """Rule of ``controllers``: every name one of STAGES (a close match suggested)."""
    for i, name in enumerate(names):
        if name not in STAGES:
            close = difflib.get_close_matches(name, list(STAGES), n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            return f"[{i}] = {name!r} is not one of {', '.join(STAGES)}{hint}"
    return None


def _sum_is_vector_size(comp: Any, sizes: list[int]) -> str | None:
    """Rule of ``refinport_sizes``: the reference ports together carry vector_size elements."""
    return None if sum(sizes) == comp.vector_size else \
        f"= {sizes} must sum to vector_size = {comp.vector_size}"


def _stage_parameter(stage: str, kind: str, doc: str) -> Property:
    """A parameter of one filter of the chain: ``vector_size`` frequencies (each > 0, at
    most Nyquist) or dampings (>= 0), checked only when ``controllers`` names the stage
    (the others are not used, and scripts leave them empty). Structural: configure
    designs the filters from it."""
    rule = checks.frequencies(doc) if kind == "f" else checks.dampings(doc)

    def check(comp: Any, value: np.ndarray) -> str | None:
        return rule.problem(comp, value) if stage in comp.controllers else None

    # finite=False: finiteness is part of ``rule``, which applies to a chosen stage only
    return Property("array", [], doc, unit=rule.unit, finite=False, check=check, structural=True)


class _Stage:
    """One filter of the chain: its coefficients, a row per element."""
    __slots__ = ("name", "b", "a")

    def __init__(self, name: str, b: np.ndarray, a: np.ndarray) -> None:
        self.name, self.b, self.a = name, b, a


@component("FILTERS::Controller")
class Controller(KernelComponent):
    """Feedback controller per element: e = ref - pos, u = filters(gain * e) + feedforward.

    The filters run as gain, weak integrator, lead-lag, notch, low-pass, whichever of
    them ``controllers`` names and in whatever order. While ``enable`` is false (or has
    never been written) ``out`` is zero and the filters keep their state; ``stop`` writes
    zeros and resets them, so a restart begins from zero state. ``pos_in`` is whatever the
    loop measures: on SERGIO's base the robot-space velocities (a velocity loop), on the
    torso the lead-screw lengths.

    Configure refuses what the rules of the structural properties refuse (an unknown
    filter name, reference sizes that do not sum to ``vector_size``, a chosen filter's
    parameters of the wrong size, a frequency above Nyquist ...); start refuses ``gains``
    of the wrong size. ``gains`` may be changed while running; the rest shapes the
    filters at configure.

    Bad data: every input follows the library's rule for sizes (missing elements read as
    0, extra ones are ignored, reported once); a reference or feedforward port that has
    delivered nothing reads as zeros. An element whose error is NaN or inf (a bad
    measurement or reference) shows NaN in ``jointErrors`` and, while enabled, writes a
    NaN effort on ``out`` (an invalid value: the safety downstream trips) while its
    filters keep their state; a NaN feedforward makes that element's effort NaN.
    The maths is a compiled step (docs/writing-components.md, "A compiled step").
    """

    vector_size = Property("int", 1, "number of controlled elements", unit="-", min=1, structural=True)
    sampling_time = Property("double", 0.001, "sampling time the filters are designed for", unit="s",
                             positive=True, structural=True)
    number_of_refports = Property("int", 1, "number of reference inputs ref_in1.. (1 to 3)", unit="-",
                                  min=1, max=3, structural=True)
    refinport_sizes = Property("ints", [], "size of each reference input; they sum to vector_size",
                               unit="-", size="number_of_refports", min=1, check=_sum_is_vector_size,
                               structural=True)
    number_of_ffwports = Property("int", 0, "number of feedforward inputs ffw_in1.. (0 to 3)",
                                  unit="-", min=0, max=3, structural=True)
    controllers = Property("strings", [], "filters to apply, from WeakIntegrator, LeadLag, "
                           "Notch, LowPass (always applied in that order)", check=_known_stages,
                           structural=True)
    gains = Property("array", [], "gain per element, applied first", unit="out/in", size="vector_size")
    zero_freq_WeakIntegrator = _stage_parameter("WeakIntegrator", "f", "weak integrator zero per element")
    zero_freq_LeadLag = _stage_parameter("LeadLag", "f", "lead-lag zero per element")
    pole_freq_LeadLag = _stage_parameter("LeadLag", "f", "lead-lag pole per element")
    zero_freq_Notch = _stage_parameter("Notch", "f", "notch zero frequency per element")
    zero_damp_Notch = _stage_parameter("Notch", "d", "notch zero damping per element")
    pole_freq_Notch = _stage_parameter("Notch", "f", "notch pole frequency per element")
    pole_damp_Notch = _stage_parameter("Notch", "d", "notch pole damping per element")
    pole_freq_LowPass = _stage_parameter("LowPass", "f", "second-order low-pass pole per element")
    pole_damp_LowPass = _stage_parameter("LowPass", "d", "second-order low-pass damping per element")

    pos_in = Input("doubles", event=True, size="vector_size",
                   doc="measured signal (velocities on the base, lengths on the torso)")
    enable = Input("bool", doc="true lets the controller act (mandatory: start fails unconnected)")
    out = Output("doubles", size="vector_size", doc="control effort (0 while disabled, NaN where "
                 "the error is not finite)")
    jointErrors = Output("doubles", size="vector_size",
                         doc="e = references - pos_in (NaN where the measurement is NaN)")
    references = Output("doubles", size="vector_size", doc="the reference inputs, muxed")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.n = 1  # vector_size at the last configure: the size of the filters' state
        self.stages: list[_Stage] = []
        self.ref_ports: list[InputPort] = []
        self.ffw_ports: list[InputPort] = []
        self.z = np.zeros(0)        # the filters' state: stage by stage, element by element
        self.layout: list[float] = [1.0, 0.0, 0.0, 0.0]
        self.coefficients = np.zeros(0)

    # -- configuration -----------------------------------------------------------------
    def configure_hook(self) -> bool:
        # the core has checked every structural property's rules
        n, ts = self.vector_size, self.sampling_time
        seen: set[str] = set()
        for name in self.controllers:
            if name in seen:
                log.warning("%s: property controllers names %s twice; it is applied once",
                            self.name, name)
            seen.add(name)
        self.stages = [self._design(name, ts) for name in STAGES if name in seen]
        self.n = n
        self._make_ports(list(self.refinport_sizes), self.number_of_ffwports)
        self.layout = [float(n), float(len(self.ref_ports)), float(len(self.ffw_ports)),
                       float(len(self.stages))]
        parts = [np.concatenate([[st.b.shape[1] - 1.0], st.b.ravel(), st.a.ravel()]) for st in self.stages]
        self.coefficients = np.concatenate(parts) if parts else np.zeros(0)
        return True

    def _design(self, name: str, ts: float) -> _Stage:
        values = [getattr(self, prop) for prop, _ in STAGES[name]]
        for (prop, kind), v in zip(STAGES[name], values):
            if kind == "D":
                checks.warn_undamped(self, prop, v)
        proto: Prototype = _DESIGNS[name](*values)
        disc = tustin(proto, ts)
        freqs = {prop: v for (prop, kind), v in zip(STAGES[name], values) if kind == "f"}
        checks.warn_passthrough(self, disc, freqs, ts, what=f"the {name}")
        return _Stage(name, disc.b, disc.a)

    def chain(self) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """The configured chain: (stage, b, a) per stage in the order applied, a row of
        ``b``, ``a`` per element (ascending powers of z^-1)."""
        return [(st.name, st.b, st.a) for st in self.stages]

    def transfer_function(self, element: int) -> Any:
        """Element ``element`` of the configured controller (gain and chain) as a
        discrete python-control ``TransferFunction``, ``dt = sampling_time``; the
        feedforward inputs are not part of it."""
        self.require(bool(self.stages) or self.is_configured or self.is_running,
                     f"{self.name}: configure the controller before asking for its transfer function")
        self.require(0 <= element < self.n, f"{self.name}: element {element} out of range 0..{self.n - 1}")
        return transfer_function(float(self.gains[element]), self.chain(), element, self.sampling_time)

    def _make_ports(self, sizes: list[int], nffw: int) -> None:
        # a reconfigure keeps the ports (and connections) it declares again the same way
        self.ref_ports = [self.add_input(f"ref_in{i + 1}", "doubles", size=s, doc="reference")
                          for i, s in enumerate(sizes)]
        self.ffw_ports = [self.add_input(f"ffw_in{j + 1}", "doubles", size=self.n, doc="feedforward effort")
                          for j in range(nffw)]

    def cleanup_hook(self) -> None:
        self.ref_ports, self.ffw_ports = [], []   # the core removes the ports configure made

    # -- running -----------------------------------------------------------------------
    def start_hook(self) -> bool:
        self.require(self.enable.connected(), f"{self.name}: input enable is not connected: "
                     "the controller may only start with an enable signal (the Safety's)")
        self.reset()
        return True

    def stop_hook(self) -> None:
        self.out.write(np.zeros(self.n))
        self.reset()

    def reset(self) -> None:
        """Zero the state of every filter."""
        self.z = np.zeros(sum(self.n * (st.b.shape[1] - 1) for st in self.stages))

    # the step's parameters: n, the numbers of reference and feedforward inputs and of
    # stages, the gains, then per stage its order, b and a (a row per element)
    kernel = Kernel(params=("layout", "gains", "coefficients"), state=("z",))


    @staticmethod
    def step_kernel(p, x, flow, ports):  # type: ignore[no-untyped-def]
        """Ports: pos_in, enable, ref_in1.., ffw_in1.., then out, jointErrors, references.
        The operations of the interpreted chain in its order (gain, then each stage's
        transposed direct form II, then the feedforward), so its bits. Status: bit 0 a
        non-finite error, bit 1 + j a non-finite feedforward j."""
        n, nref, nffw, nstages = int(p[0]), int(p[1]), int(p[2]), int(p[3])
        n_in = 2 + nref + nffw
        if flow[0] != 2:            # only a new measurement runs the loop
            for j in range(3):
                flow[n_in + j] = 0
            return 0
        pos, out, err, refs = ports[0], ports[n_in], ports[n_in + 1], ports[n_in + 2]
        k = 0
        for r in range(nref):        # a reference that never wrote reads as zeros
            ref = ports[2 + r]
            for e in range(ref.size):
                refs[k] = ref[e]
                k += 1
        code = 0
        for i in range(n):
            err[i] = refs[i] - pos[i]
            if not math.isfinite(err[i]):
                code |= 1
        if flow[1] == 0 or ports[1][0] == 0.0:      # disabled (or never enabled): zeros
            return code
        for i in range(n):
            out[i] = p[4 + i] * err[i]
        at, z0 = 4 + n, 0
        for _ in range(nstages):
            m = int(p[at])
            w = m + 1
            for i in range(n):
                if not math.isfinite(err[i]):
                    continue                       # its filters hold their state
                out[i] = tdf2_element(p, at + 1 + i * w, at + 1 + (n + i) * w, x, z0 + i * m, m, out[i])
            at += 1 + 2 * n * w
            z0 += n * m
        for i in range(n):
            if not math.isfinite(err[i]):
                out[i] = math.nan
        for f in range(nffw):
            if flow[2 + nref + f] == 0:
                continue
            ff = ports[2 + nref + f]
            for i in range(n):
                if not math.isfinite(ff[i]):
                    code |= 2 << f
                out[i] = out[i] + ff[i]
        return code

    def on_status(self, code: int) -> None:
        def values(port: InputPort, size: int) -> list[float]:
            return [0.0] * size if port.last is None else conform(self, port.name, port.last, size).tolist()
        if code & 1:
            self._report_bad(values(self.pos_in, self.n),
                             [v for p in self.ref_ports for v in values(p, p.size)])
        for j, port in enumerate(self.ffw_ports):
            if code >> (j + 1) & 1:
                report_nonfinite(self, port.name, values(port, self.n), "that element's effort is NaN")

    def _report_bad(self, pos: list[float], ref: list[float]) -> None:
        """Name the input behind a non-finite error (once per start and port)."""
        report_nonfinite(self, "pos_in", pos, _BAD_ERROR)
        k = 0
        for p in self.ref_ports:
            report_nonfinite(self, p.name, ref[k:k + p.size], _BAD_ERROR)
            k += p.size
