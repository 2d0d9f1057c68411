"""The peer loop of issue 8: the same control loop in our framework, by hand and in bdsim.

Per channel (4 channels), dt = 1 ms: ``y = Cp xp``; ``e = r - y``; PI ``u = 2 e + 4 xi``,
``xi += dt e``; a second-order Butterworth low-pass at 50 Hz (scipy.signal.butter, as a
state space with feedthrough); gain 1.5; clip at +-1000; the plant ``m x'' + c x' + k x
= F`` (m = 1, c = 2, k = 4) discretised with a zero-order hold; references (1.0, 0.5,
-0.5, 2.0).

Implementations, all run in this process one after the other:

- ``framework_vector``: 10 components on 4-vectors (reference, plant, error, P gain,
  integrator, I gain, PI sum, low-pass, gain, clip), every one periodic at 1 kHz, run
  as one compiled kernel (warm: its compilation is cached and not timed);
- ``framework_scalar``: the same as 40 components on doubles (4 chains of 10);
- ``framework_vector_interpreted``, ``framework_scalar_interpreted``: the same
  components with ``jit=False`` (``--no-jit``), their steps called from Python;
- ``plain_python``: a hand-written loop over floats, the practical limit of Python;
- ``bdsim_vector``, ``bdsim_scalar``: bdsim's discrete-time blocks (when installed).

One tick is one 1 ms step of all four channels. Every implementation returns its final
states (plant position and velocity, integrator, both filter states, per channel) and
the framework and plain loops can also return the plant output of every tick; they
must agree to 1e-12.
"""
from __future__ import annotations

import contextlib
import functools
import io
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.signal

from deployer.core import Activity, Engine, Input, Output, TaskContext, connect
from deployer.core.kernel import Kernel, KernelComponent

DT = 1e-3                        # [s] the loop period
CHANNELS = 4
REFERENCES = (1.0, 0.5, -0.5, 2.0)
KP, KI = 2.0, 4.0                # PI: u = KP e + KI xi
GAIN = 1.5
LIMIT = 1000.0                   # [N] clip
MASS, DAMPING, STIFFNESS = 1.0, 2.0, 4.0
CUTOFF = 50.0                    # [Hz] Butterworth low-pass
TOLERANCE = 1e-12

#: The state names, per channel, in the order the implementations return them.
STATES = ("x", "v", "xi", "z1", "z2")


@functools.lru_cache(maxsize=1)  # scipy's design is setup, not part of any timed loop
def coefficients() -> dict[str, float]:
    """The scalar coefficients of the two state spaces (plant ZOH, Butterworth)."""
    a = np.array([[0.0, 1.0], [-STIFFNESS / MASS, -DAMPING / MASS]])
    b = np.array([[0.0], [1.0 / MASS]])
    c = np.array([[1.0, 0.0]])
    pa, pb, pc, _, _ = scipy.signal.cont2discrete((a, b, c, np.zeros((1, 1))), DT, "zoh")
    la, lb, lc, ld = scipy.signal.tf2ss(*scipy.signal.butter(2, CUTOFF, fs=1.0 / DT))
    f = float
    return {"pa11": f(pa[0, 0]), "pa12": f(pa[0, 1]), "pa21": f(pa[1, 0]), "pa22": f(pa[1, 1]),
            "pb1": f(pb[0, 0]), "pb2": f(pb[1, 0]), "pc1": f(pc[0, 0]), "pc2": f(pc[0, 1]),
            "la11": f(la[0, 0]), "la12": f(la[0, 1]), "la21": f(la[1, 0]), "la22": f(la[1, 1]),
            "lb1": f(lb[0, 0]), "lb2": f(lb[1, 0]), "lc1": f(lc[0, 0]), "lc2": f(lc[0, 1]),
            "ld": f(ld[0, 0])}


def n_ticks(duration: float) -> int:
    """Ticks in ``duration`` seconds."""
    return int(round(duration / DT))


# -- the hand-written loop -----------------------------------------------------------------
def plain_python(ticks: int, record: bool = False) -> tuple[np.ndarray, list[list[float]]]:
    """The loop over floats; returns (final states (4, 5), plant outputs per tick)."""
    k = coefficients()
    pa11, pa12, pa21, pa22 = k["pa11"], k["pa12"], k["pa21"], k["pa22"]
    pb1, pb2, pc1, pc2 = k["pb1"], k["pb2"], k["pc1"], k["pc2"]
    la11, la12, la21, la22 = k["la11"], k["la12"], k["la21"], k["la22"]
    lb1, lb2, lc1, lc2, ld = k["lb1"], k["lb2"], k["lc1"], k["lc2"], k["ld"]
    state = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0] for _ in range(CHANNELS)]  # x, v, xi, z1, z2, F
    refs = list(REFERENCES)
    ys: list[list[float]] = []
    for _ in range(ticks):
        row = []
        for c in range(CHANNELS):
            x, v, xi, z1, z2, f = state[c]
            x, v = pa11 * x + pa12 * v + pb1 * f, pa21 * x + pa22 * v + pb2 * f
            y = pc1 * x + pc2 * v
            e = refs[c] - y
            u = KP * e + KI * xi
            xi = xi + DT * e
            w = lc1 * z1 + lc2 * z2 + ld * u
            z1, z2 = la11 * z1 + la12 * z2 + lb1 * u, la21 * z1 + la22 * z2 + lb2 * u
            g = GAIN * w
            f = -LIMIT if g < -LIMIT else LIMIT if g > LIMIT else g
            state[c] = [x, v, xi, z1, z2, f]
            row.append(y)
        if record:
            ys.append(row)
    return np.array([s[:5] for s in state]), ys


# -- the framework's blocks ----------------------------------------------------------------
# Each block's maths is written once, as a compilable step (deployer/core/kernel.py) on
# arrays: 4 entries for the vector loop, 1 for the scalar one. The engine runs the graph as
# one numba kernel, or interpreted with ``jit=False``.
def _blocks(kind: str) -> dict[str, type[TaskContext]]:
    """The peer loop's components for port type ``kind`` ("doubles" or "double")."""
    size = CHANNELS if kind == "doubles" else None

    class Reference(KernelComponent):
        """A constant reference."""
        out = Output(kind, size=size)
        kernel = Kernel(params=("value",))

        @staticmethod
        def step_kernel(p, x, flow, out):  # type: ignore[no-untyped-def]
            for i in range(out.size):
                out[i] = p[i]
            return 0

    class Sum(KernelComponent):
        """out = a + sign * b."""
        a = Input(kind, size=size)
        b = Input(kind, size=size)
        out = Output(kind, size=size)
        sign = 1.0
        kernel = Kernel(params=("sign",))

        @staticmethod
        def step_kernel(p, x, flow, a, b, out):  # type: ignore[no-untyped-def]
            for i in range(out.size):
                out[i] = a[i] - b[i] if p[0] < 0 else a[i] + b[i]
            return 0

    class Gain(KernelComponent):
        """out = k * in."""
        in_ = Input(kind, name="in", size=size)
        out = Output(kind, size=size)
        k = 1.0
        kernel = Kernel(params=("k",))

        @staticmethod
        def step_kernel(p, x, flow, u, out):  # type: ignore[no-untyped-def]
            for i in range(out.size):
                out[i] = p[0] * u[i]
            return 0

    class Integrator(KernelComponent):
        """out = xi; then xi += dt * in (forward Euler)."""
        in_ = Input(kind, name="in", size=size)
        out = Output(kind, size=size)
        kernel = Kernel(params=("dt",), state=("xi",))
        dt = DT

        @staticmethod
        def step_kernel(p, x, flow, e, out):  # type: ignore[no-untyped-def]
            for i in range(out.size):
                out[i] = x[i]
                x[i] = x[i] + p[0] * e[i]
            return 0

    class Clip(KernelComponent):
        """out = in clipped to +-limit."""
        in_ = Input(kind, name="in", size=size)
        out = Output(kind, size=size)
        kernel = Kernel(params=("limit",))
        limit = LIMIT

        @staticmethod
        def step_kernel(p, x, flow, u, out):  # type: ignore[no-untyped-def]
            for i in range(out.size):
                out[i] = -p[0] if u[i] < -p[0] else p[0] if u[i] > p[0] else u[i]
            return 0

    class LowPass(KernelComponent):
        """The Butterworth state space: out = C z + D in; z = A z + B in."""
        in_ = Input(kind, name="in", size=size)
        out = Output(kind, size=size)
        kernel = Kernel(params=("abcd",), state=("z1", "z2"))

        @staticmethod
        def step_kernel(p, x, flow, u, out):  # type: ignore[no-untyped-def]
            n = out.size
            for i in range(n):
                z1, z2 = x[i], x[n + i]
                out[i] = p[6] * z1 + p[7] * z2 + p[8] * u[i]
                x[i] = p[0] * z1 + p[1] * z2 + p[4] * u[i]
                x[n + i] = p[2] * z1 + p[3] * z2 + p[5] * u[i]
            return 0

    class Plant(KernelComponent):
        """The ZOH mass-spring-damper: x = A x + B F (last tick's force); out = C x."""
        feedthrough = False
        force = Input(kind, size=size)
        out = Output(kind, size=size)
        kernel = Kernel(params=("abc",), state=("x", "v"))

        @staticmethod
        def step_kernel(p, s, flow, f, out):  # type: ignore[no-untyped-def]
            n = out.size
            for i in range(n):
                x, v = s[i], s[n + i]
                if flow[0] != 0:      # NoData: no force yet
                    x, v = p[0] * x + p[1] * v + p[4] * f[i], p[2] * x + p[3] * v + p[5] * f[i]
                    s[i], s[n + i] = x, v
                out[i] = p[6] * x + p[7] * v
            return 0

    return {"Reference": Reference, "Sum": Sum, "Gain": Gain, "Integrator": Integrator, "Clip": Clip,
            "LowPass": LowPass, "Plant": Plant}


class FrameworkLoop:
    """The peer loop deployed on an Engine: 10 blocks on 4-vectors, or 40 on doubles."""

    def __init__(self, vector: bool, jit: bool = True) -> None:
        self.engine = Engine(jit=jit)
        self.vector = vector
        k = coefficients()
        blocks = _blocks("doubles" if vector else "double")
        zero: Callable[[], Any] = (lambda: np.zeros(CHANNELS)) if vector else (lambda: 0.0)
        state: Callable[[], Any] = (lambda: [0.0] * CHANNELS) if vector else (lambda: 0.0)
        self.chains = []
        for c in ([None] if vector else range(CHANNELS)):
            tag = "" if c is None else str(c)

            def make(cls: str, name: str, **attrs: Any) -> TaskContext:
                comp = blocks[cls](name + tag)
                for key, value in attrs.items():
                    setattr(comp, key, value)
                self.engine.add(comp)
                self.engine.set_activity(comp, Activity(DT))
                return comp

            ref = make("Reference", "ref",
                       value=np.array(REFERENCES) if c is None else REFERENCES[c])
            plant = make("Plant", "plant", x=state(), v=state(),
                         abc=tuple(k[n] for n in ("pa11", "pa12", "pa21", "pa22", "pb1", "pb2", "pc1", "pc2")))
            err = make("Sum", "error", sign=-1.0)
            kp = make("Gain", "kp", k=KP)
            integ = make("Integrator", "integrator", xi=zero())
            ki = make("Gain", "ki", k=KI)
            pi = make("Sum", "pi", sign=1.0)
            lp = make("LowPass", "lowpass", z1=state(), z2=state(),
                      abcd=tuple(k[n] for n in ("la11", "la12", "la21", "la22", "lb1", "lb2", "lc1", "lc2", "ld")))
            gain = make("Gain", "gain", k=GAIN)
            clip = make("Clip", "clip")
            for a, b in [(ref.out, err.a), (plant.out, err.b), (err.out, kp.in_), (err.out, integ.in_),
                         (integ.out, ki.in_), (kp.out, pi.a), (ki.out, pi.b), (pi.out, lp.in_),
                         (lp.out, gain.in_), (gain.out, clip.in_), (clip.out, plant.force)]:
                connect(a, b)
            self.chains.append((plant, integ, lp))
        for comp in self.engine.components.values():
            comp.configure()
            comp.start()

    def run(self, ticks: int, record: bool = False) -> tuple[np.ndarray, list[list[float]]]:
        """Run ``ticks`` ticks; return (final states (4, 5), plant outputs per tick)."""
        run = self.engine.run
        ys: list[list[float]] = []
        if record:   # a tick per call, so that every tick's output can be read
            plants = [p for p, _, _ in self.chains]
            for _ in range(ticks):
                run(DT)
                ys.append([float(v) for p in plants for v in np.atleast_1d(p.out.last)])
        else:
            run(ticks * DT)
        return self.states(), ys

    def states(self) -> np.ndarray:
        """Final states per channel, columns as STATES."""
        cols = []
        for plant, integ, lp in self.chains:
            cols.append(np.array([np.atleast_1d(v) for v in (plant.x, plant.v, integ.xi, lp.z1, lp.z2)]))
        return np.concatenate(cols, axis=1).T


def framework(vector: bool, jit: bool = True) -> Callable[[int, bool], tuple[np.ndarray, list[list[float]]]]:
    """A runner ``(ticks, record) -> (states, outputs)`` on a freshly deployed loop."""
    def run(ticks: int, record: bool = False) -> tuple[np.ndarray, list[list[float]]]:
        return FrameworkLoop(vector, jit).run(ticks, record)
    return run


# -- bdsim -----------------------------------------------------------------------------------
def bdsim_available() -> bool:
    """True when bdsim (the ``bench`` extra) is installed."""
    try:
        import bdsim  # noqa: F401
    except ImportError:
        return False
    return True


def _vector_state_space() -> type:
    """bdsim's LTI_SS_S with one vector input and output port (bdsim gives a C of n
    rows n ports, and its feedthrough does not take a vector signal)."""
    from bdsim.blocks.sampled import LTI_SS_S

    class VectorSS(LTI_SS_S):
        def __init__(self, *args: Any, **kw: Any) -> None:
            super().__init__(*args, **kw)
            self.nin = self.nout = 1

        def output(self, t: float, u: list[Any], x: np.ndarray) -> list[Any]:
            y = self.C @ x
            if self.D is not None:
                y = y + self.D @ np.ravel(u[0])
            return [y]

        def next(self, t: float, u: list[Any], x: np.ndarray) -> np.ndarray:
            return self.A @ x + self.B @ np.ravel(u[0])
    return VectorSS


def bdsim_runner(vector: bool) -> Callable[[int, bool], tuple[np.ndarray, list[list[float]]]]:
    """The loop in bdsim's discrete-time blocks: one chain on 4-vectors or four scalar ones."""
    def run(ticks: int, record: bool = False) -> tuple[np.ndarray, list[list[float]]]:
        import bdsim
        k = coefficients()
        pa = np.array([[k["pa11"], k["pa12"]], [k["pa21"], k["pa22"]]])
        pb, pc = np.array([k["pb1"], k["pb2"]]), np.array([k["pc1"], k["pc2"]])
        la = np.array([[k["la11"], k["la12"]], [k["la21"], k["la22"]]])
        lb, lc = np.array([k["lb1"], k["lb2"]]), np.array([k["lc1"], k["lc2"]])
        with contextlib.redirect_stdout(io.StringIO()):  # it announces missing toolboxes
            sim = bdsim.BDSim(sysargs=False, animation=False, graphics=False, progress=False,
                              hold=False, quiet=True)
        bd = sim.blockdiagram()
        clock = bd.clock(DT, "s")
        eye = np.eye(CHANNELS)
        groups = [(tuple(REFERENCES), eye)] if vector else [(r, None) for r in REFERENCES]
        names = []
        for i, (r, e) in enumerate(groups):
            if e is None:
                plant = bd.LTI_SS_S(clock, A=pa, B=pb, C=pc, name=f"plant{i}")
                lp = bd.LTI_SS_S(clock, A=la, B=lb, C=lc, D=np.array([k["ld"]]), name=f"lowpass{i}")
                x0 = 0.0
            else:  # block-diagonal: channel j owns states 2j, 2j + 1
                vss = _vector_state_space()
                plant = vss(clock, A=np.kron(e, pa), B=np.kron(e, pb[:, None]),
                            C=np.kron(e, pc[None, :]), bd=bd, name=f"plant{i}")
                lp = vss(clock, A=np.kron(e, la), B=np.kron(e, lb[:, None]),
                         C=np.kron(e, lc[None, :]), D=k["ld"] * e, bd=bd, name=f"lowpass{i}")
                x0 = np.zeros(CHANNELS)
            ref = bd.CONSTANT(np.array(r) if e is not None else r)
            err = bd.SUM("+-")
            kp = bd.GAIN(KP)
            integ = bd.INTEGRATOR_S(clock, x0=x0, name=f"integrator{i}")
            ki = bd.GAIN(KI)
            pi = bd.SUM("++")
            gain = bd.GAIN(GAIN)
            clip = bd.CLIP(-LIMIT, LIMIT)
            bd.connect(ref, err[0])
            bd.connect(plant, err[1])
            bd.connect(err, kp, integ)
            bd.connect(integ, ki)
            bd.connect(kp, pi[0])
            bd.connect(ki, pi[1])
            bd.connect(pi, lp)
            bd.connect(lp, gain)
            bd.connect(gain, clip)
            bd.connect(clip, plant)
            names.append(i)
        bd.compile(verbose=False)
        # bdsim logs at each clock tick the state after that tick's update (row j holds
        # x_(j+1)); the framework updates its plant at the start of a tick and the
        # integrator and filter at the end, so after N ticks it holds the plant's x_(N-1)
        out = sim.run(bd, (ticks + 0.5) * DT)
        log = next(v for key, v in out.data.items() if key.startswith("clock"))
        x, xn = log.X, list(log.Xnames)
        cols = []
        for i in names:
            def col(block: str, j: int) -> np.ndarray:
                return x[:, xn.index(f"{block}{i}:X_{j}")]
            chans = range(CHANNELS) if vector else [0]
            cols += [(col("plant", 2 * c), col("plant", 2 * c + 1), col("integrator", c),
                      col("lowpass", 2 * c), col("lowpass", 2 * c + 1)) for c in chans]
        states = np.array([[c[0][ticks - 2], c[1][ticks - 2], c[2][ticks - 1], c[3][ticks - 1],
                            c[4][ticks - 1]] for c in cols])
        ys = []
        if record:
            ys = [[0.0] * len(cols)] + [[k["pc1"] * c[0][t] + k["pc2"] * c[1][t] for c in cols]
                                        for t in range(ticks - 1)]
        return states, ys
    return run


IMPLEMENTATIONS = ("framework_vector", "framework_scalar", "framework_vector_interpreted",
                   "framework_scalar_interpreted", "plain_python", "bdsim_vector", "bdsim_scalar")


def runners() -> dict[str, Callable[[int, bool], tuple[np.ndarray, list[list[float]]]]]:
    """Every implementation available here, by name."""
    out = {"framework_vector": framework(True), "framework_scalar": framework(False),
           "framework_vector_interpreted": framework(True, False),
           "framework_scalar_interpreted": framework(False, False), "plain_python": plain_python}
    if bdsim_available():
        out["bdsim_vector"] = bdsim_runner(True)
        out["bdsim_scalar"] = bdsim_runner(False)
    return out


def compare(results: dict[str, np.ndarray], tol: float = TOLERANCE) -> float:
    """The largest difference of any implementation's result from plain Python's; raise
    AssertionError above ``tol``."""
    ref = np.asarray(results["plain_python"], dtype=float)
    worst = 0.0
    for name, r in results.items():
        r = np.asarray(r, dtype=float)
        assert r.shape == ref.shape, f"peer loop: {name} gives shape {r.shape}, plain Python {ref.shape}"
        d = float(np.max(np.abs(r - ref))) if r.size else 0.0
        assert d <= tol, f"peer loop: {name} differs from plain Python by {d:.3g} (> {tol:g})"
        worst = max(worst, d)
    return worst


# -- the benchmark ---------------------------------------------------------------------------
def measure(duration: float = 10.0, repeat: int = 3, check_seconds: float = 1.0) -> dict[str, Any]:
    """Ticks per second per implementation (best of ``repeat``, bdsim once), after
    checking that the per-tick plant outputs of a ``check_seconds`` run agree."""
    run = runners()
    check = {name: np.array(fn(n_ticks(check_seconds), True)[1]) for name, fn in run.items()}
    trajectory_diff = compare(check)
    ticks = n_ticks(duration)
    tps: dict[str, float] = {}
    finals: dict[str, np.ndarray] = {}
    for name, fn in run.items():
        best = float("inf")
        for _ in range(1 if name.startswith("bdsim") else repeat):
            if name.startswith("framework"):
                loop = FrameworkLoop(name.startswith("framework_vector"), not name.endswith("interpreted"))
                t0 = time.perf_counter()
                states, _ = loop.run(ticks)
            else:
                t0 = time.perf_counter()
                states, _ = fn(ticks, False)
            best = min(best, time.perf_counter() - t0)
        tps[name] = ticks / best
        finals[name] = states
    final_diff = compare(finals)
    out: dict[str, Any] = {"ticks": ticks, "ticks_per_second": tps,
                           "max_difference": max(trajectory_diff, final_diff)}
    out.update(tps)
    fw = max(tps["framework_vector"], tps["framework_scalar"])
    out["framework_vector_over_plain"] = tps["framework_vector"] / tps["plain_python"]
    out["framework_scalar_over_plain"] = tps["framework_scalar"] / tps["plain_python"]
    out["plain_over_interpreted_vector"] = tps["plain_python"] / tps["framework_vector_interpreted"]
    out["plain_over_interpreted_scalar"] = tps["plain_python"] / tps["framework_scalar_interpreted"]
    if "bdsim_vector" in tps:
        out["framework_vector_over_bdsim_vector"] = tps["framework_vector"] / tps["bdsim_vector"]
        out["framework_scalar_over_bdsim_scalar"] = tps["framework_scalar"] / tps["bdsim_scalar"]
        out["framework_best_over_bdsim_best"] = fw / max(tps["bdsim_vector"], tps["bdsim_scalar"])
    return out


def report(f: dict[str, Any]) -> str:
    """The table of ticks per second and the ratios against the targets."""
    lines = [f"peer loop ({f['ticks']} ticks of 4 channels; results agree to {f['max_difference']:.1e}):"]
    for name in IMPLEMENTATIONS:
        if name in f["ticks_per_second"]:
            lines.append(f"  {name:18s} {f['ticks_per_second'][name]:12.0f} ticks/s")
        else:
            lines.append(f"  {name:18s} {'(bdsim not installed: pip install bdsim)':>12s}")
    lines.append(f"  compiled framework / plain Python: vector {f['framework_vector_over_plain']:.1f} x, "
                 f"scalar {f['framework_scalar_over_plain']:.1f} x   (target: at least 2 x)")
    lines.append(f"  plain Python / interpreted framework: vector {f['plain_over_interpreted_vector']:.1f} x, "
                 f"scalar {f['plain_over_interpreted_scalar']:.1f} x")
    if "framework_vector_over_bdsim_vector" in f:
        lines.append(f"  compiled framework / bdsim: vector {f['framework_vector_over_bdsim_vector']:.1f} x, "
                     f"scalar {f['framework_scalar_over_bdsim_scalar']:.1f} x   (target: at least 100 x)")
    return "\n".join(lines)
