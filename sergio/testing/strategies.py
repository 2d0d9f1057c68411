"""Hypothesis strategies for fuzzing a deployment's limits: signals, reference streams,
fault schedules, operator sequences.

Every stream strategy draws a list of ``(t, sample)`` pairs sorted by ``t`` (seconds
from the start of the run), ready for ``Scenario.publish_stream`` or for feeding a
component in a harness; several pairs with the same ``t`` are a burst (delivered in one
tick). The knobs say how hostile a draw may be: ``wild`` adds NaN, infinities and huge
values, ``out_of_range`` values beyond the limits, ``gaps`` silences longer than a
timeout. Needs hypothesis (the project's ``test`` extra).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from hypothesis import strategies as st

from deployer.core.msgs import JointState, Twist, Vector3

from .scenario import FaultSpec

#: Values that break arithmetic: NaN, both infinities, the largest and smallest doubles.
WILD_VALUES = (math.nan, math.inf, -math.inf, 1e308, -1e308, 1e30, -1e30, 5e-324)

#: Dashboard command codes of SUPERVISORY::Supervisor: RESTART, HOMING, START, STOP, RESET.
DASHBOARD_CODES = (0, 21, 22, 23, 24)


# -- values and vectors ------------------------------------------------------------------
def wild_floats() -> st.SearchStrategy[float]:
    """NaN, +-inf and huge or denormal values."""
    return st.sampled_from(WILD_VALUES)


def signal_values(bound: float = 10.0, wild: bool = True, wild_weight: float = 0.1) -> st.SearchStrategy[float]:
    """Finite values in ``[-bound, bound]``; with ``wild``, a share ``wild_weight`` of
    NaN, infinities and huge values."""
    finite = st.floats(-bound, bound, allow_nan=False, allow_infinity=False)
    if not wild:
        return finite
    # integers decide the mix, so the share holds however hypothesis shrinks
    pct = max(1, min(99, round(100 * wild_weight)))
    return st.tuples(st.integers(0, 99), finite, wild_floats()).map(lambda t: t[2] if t[0] < pct else t[1])


def signal_vectors(size: int, bound: float = 10.0, nan: bool = True, inf: bool = True,
                   huge: bool = True, wild_weight: float = 0.1) -> st.SearchStrategy[np.ndarray]:
    """Float vectors of exactly ``size`` entries, finite in ``[-bound, bound]`` with, as
    asked, NaN, infinities and huge values mixed in."""
    bad = [v for v in WILD_VALUES if (nan and math.isnan(v)) or (inf and math.isinf(v))
           or (huge and math.isfinite(v) and abs(v) > bound)]
    finite = st.floats(-bound, bound, allow_nan=False, allow_infinity=False)
    if bad:
        pct = max(1, min(99, round(100 * wild_weight)))
        value = st.tuples(st.integers(0, 99), finite, st.sampled_from(bad)).map(
            lambda t: t[2] if t[0] < pct else t[1])
    else:
        value = finite
    return st.lists(value, min_size=size, max_size=size).map(lambda v: np.array(v, dtype=float))


@st.composite
def signal_streams(draw: Any, size: int, length: int | tuple[int, int] = (1, 200), bound: float = 10.0,
                   wild: bool = True, noise: bool = True) -> np.ndarray:
    """An ``(n, size)`` array of samples made of segments: holds, steps, ramps and noise
    around a level, with (``wild``) single NaN/inf/huge samples dropped in.

    ``length``: the number of samples, or ``(min, max)``."""
    lo, hi = (length, length) if isinstance(length, int) else length
    n = draw(st.integers(lo, hi))
    out = np.zeros((n, size))
    level = np.zeros(size)
    k = 0
    finite = st.floats(-bound, bound, allow_nan=False, allow_infinity=False)
    while k < n:
        seg = draw(st.integers(1, max(1, n - k)))
        kind = draw(st.sampled_from(["hold", "step", "ramp", "noise"] if noise else ["hold", "step", "ramp"]))
        target = np.array(draw(st.lists(finite, min_size=size, max_size=size)))
        if kind == "hold":
            out[k:k + seg] = level
        elif kind == "step":
            level = target
            out[k:k + seg] = level
        elif kind == "ramp":
            w = np.linspace(0.0, 1.0, seg + 1)[1:, None]
            out[k:k + seg] = level + w * (target - level)
            level = target
        else:
            sigma = draw(st.floats(0.0, bound / 10))
            seed = draw(st.integers(0, 2**32 - 1))
            out[k:k + seg] = np.clip(level + sigma * np.random.default_rng(seed).standard_normal((seg, size)),
                                     -bound, bound)
        k += seg
    if wild and n:
        for _ in range(draw(st.integers(0, 3))):
            i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, size - 1))
            out[i, j] = draw(wild_floats())
    return out


# -- reference streams -------------------------------------------------------------------
def _twist(v: Sequence[float]) -> Twist:
    return Twist(linear=Vector3(float(v[0]), float(v[1]), 0.0), angular=Vector3(0.0, 0.0, float(v[2])))


@st.composite
def _command_streams(draw: Any, make: Any, limits: Sequence[float], duration: float, period: float,
                     start: float, gaps: bool, bursts: bool, out_of_range: bool, wild: bool,
                     max_gap: float) -> list[tuple[float, Any]]:
    limits = np.asarray(limits, dtype=float)
    n = limits.size
    out: list[tuple[float, Any]] = []
    t = start
    kinds = ["steady", "steady", "step"]
    if gaps:
        kinds.append("gap")
    if bursts:
        kinds.append("burst")

    def value() -> np.ndarray:
        scale = draw(st.sampled_from([0.3, 1.0, 1.0, *([3.0, 10.0] if out_of_range else [])]))
        v = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(n)]) * limits * scale
        if wild and draw(st.integers(0, 9)) == 0:
            v[draw(st.integers(0, n - 1))] = draw(wild_floats())
        return v

    current = value()
    while t < start + duration - 1e-12:
        kind = draw(st.sampled_from(kinds))
        if kind == "gap":
            t += draw(st.floats(period, max_gap))
            continue
        if kind == "step":
            current = value()
        if kind == "burst":
            for _ in range(draw(st.integers(2, 6))):
                out.append((round(t, 9), make(value())))
            t += period
            continue
        for _ in range(draw(st.integers(1, 30))):
            if t >= start + duration - 1e-12:
                break
            out.append((round(t, 9), make(current)))
            t += period
    return out


def twist_streams(max_vel: Sequence[float] = (1.8, 1.0, 3.0), duration: float = 2.0, period: float = 0.01,
                  start: float = 0.0, gaps: bool = True, bursts: bool = True, out_of_range: bool = True,
                  wild: bool = True, max_gap: float = 1.5) -> st.SearchStrategy[list[tuple[float, Twist]]]:
    """``cmd_vel`` streams ``[(t, Twist)]`` over ``duration`` s from ``start``: steady
    commands every ``period``, steps, silences up to ``max_gap`` s (``gaps``), several
    messages in one instant (``bursts``), values up to 10x ``max_vel`` (``out_of_range``)
    and NaN/inf/huge components (``wild``). ``max_vel``: (vx, vy, wz) in m/s, rad/s."""
    return _command_streams(_twist, max_vel, duration, period, start, gaps, bursts, out_of_range, wild, max_gap)


def joint_state_streams(names: Sequence[str], max_position: Sequence[float], duration: float = 2.0,
                        period: float = 0.01, start: float = 0.0, gaps: bool = True, bursts: bool = True,
                        out_of_range: bool = True, wild: bool = True, min_position: Sequence[float] | None = None,
                        max_gap: float = 1.5) -> st.SearchStrategy[list[tuple[float, JointState]]]:
    """``JointState`` goal streams for joints ``names``: positions around the range
    ``[min_position, max_position]`` (default ``[-max, max]``), with steps, gaps,
    bursts, out-of-range and NaN/inf positions as for ``twist_streams``."""
    hi = np.asarray(max_position, dtype=float)
    lo = -hi if min_position is None else np.asarray(min_position, dtype=float)
    mid, half = (hi + lo) / 2, (hi - lo) / 2

    def make(v: np.ndarray) -> JointState:
        # value() draws in [-1, 1] * half * scale: centre it on the range
        return JointState(name=list(names), position=mid + v, velocity=np.zeros(len(names)),
                          effort=np.zeros(len(names)))

    return _command_streams(make, half, duration, period, start, gaps, bursts, out_of_range, wild, max_gap)


# -- faults --------------------------------------------------------------------------------
#: The fault kinds and targets of SERGIO's simulated bus (sergio/bus.yaml), for drawing
#: schedules without deploying; ``Scenario.fault_kinds()`` gives them for any bus.
SERGIO_FAULTS: dict[str, list[str]] = {
    "frame_loss": ["bus"],
    "encoder_freeze": ["wheel1", "wheel2", "wheel3", "wheel4", "legs", "trunk"],
    "encoder_jump": ["wheel1", "wheel2", "wheel3", "wheel4", "legs", "trunk"],
    "motor_disconnected": ["wheel1", "wheel2", "wheel3", "wheel4", "legs", "trunk"],
    "amplifier_offset": ["wheel1", "wheel2", "wheel3", "wheel4", "legs", "trunk"],
    "heartbeat_loss": ["bus", "Slave_1001", "Slave_1002", "Slave_1003"],
    "calliper_wrong": ["legs", "trunk"],
    "brake_released": ["legs", "trunk"],
    "emergency_pressed": ["ebutton1", "ebutton2", "ebutton3", "ebutton4"],
    "wheel_blocked": ["wheel1", "wheel2", "wheel3", "wheel4"],
    "wheel_lifted": ["wheel1", "wheel2", "wheel3", "wheel4"],
}
#: SERGIO's base only: the faults whose targets are base parts (or the whole bus).
SERGIO_BASE_FAULTS: dict[str, list[str]] = {
    k: [t for t in v if t not in ("legs", "trunk", "Slave_1003")]
    for k, v in SERGIO_FAULTS.items() if k not in ("calliper_wrong", "brake_released")}


def frame_loss_bursts(max_frames: int = 3, dt: float = 0.001, start: tuple[float, float] = (0.0, 1.0),
                      target: str = "bus") -> st.SearchStrategy[FaultSpec]:
    """One burst of 1..``max_frames`` consecutive lost frames, starting on a tick."""
    return st.builds(lambda k, s: FaultSpec("frame_loss", target, round(s / dt) * dt, k * dt),
                     st.integers(1, max_frames), st.floats(*start))


@st.composite
def frame_loss_schedules(draw: Any, max_frames: int = 3, max_bursts: int = 4, start: float = 0.0,
                         min_gap: int = 10, max_gap: int = 300, dt: float = 0.001,
                         target: str = "bus") -> list[FaultSpec]:
    """Up to ``max_bursts`` bursts of 1..``max_frames`` lost frames from ``start`` on,
    separated by ``min_gap``..``max_gap`` received frames (so bursts never merge into a
    longer one)."""
    out: list[FaultSpec] = []
    k = round(start / dt)
    for _ in range(draw(st.integers(1, max_bursts))):
        k += draw(st.integers(min_gap, max_gap))
        n = draw(st.integers(1, max_frames))
        out.append(FaultSpec("frame_loss", target, k * dt, n * dt))
        k += n
    return out


def fault_schedules(kinds: dict[str, list[str]] | None = None, horizon: tuple[float, float] = (0.0, 2.0),
                    max_faults: int = 3, max_duration: float = 0.5, dt: float = 0.001,
                    magnitudes: dict[str, tuple[float, float]] | None = None
                    ) -> st.SearchStrategy[list[FaultSpec]]:
    """Lists of up to ``max_faults`` faults drawn from ``kinds`` (kind -> valid targets;
    default every kind of SERGIO's bus), each starting on a tick inside ``horizon`` and
    lasting one tick to ``max_duration`` s. ``magnitudes``: kind -> (lo, hi) range to
    draw the magnitude from (otherwise the bus default)."""
    table = kinds if kinds is not None else SERGIO_FAULTS
    pairs = sorted((k, t) for k, ts in table.items() for t in ts)
    if not pairs:
        raise ValueError("fault_schedules: no fault kind with a target to draw from")
    mags = magnitudes or {}

    @st.composite
    def one(draw: Any) -> FaultSpec:
        kind, target = draw(st.sampled_from(pairs))
        start = round(draw(st.floats(*horizon)) / dt) * dt
        duration = max(1, round(draw(st.floats(dt, max_duration)) / dt)) * dt
        mag = draw(st.floats(*mags[kind])) if kind in mags else math.nan
        return FaultSpec(kind, target, start, duration, mag)

    return st.lists(one(), max_size=max_faults)


# -- operators ---------------------------------------------------------------------------------
def dashboard_sequences(parts: Sequence[int] = (1,), horizon: tuple[float, float] = (0.0, 2.0),
                        max_length: int = 6, junk: bool = True
                        ) -> st.SearchStrategy[list[tuple[float, np.ndarray]]]:
    """``[(t, [part, command])]`` for ``Supervisor.dashboardCmd``: START, STOP, RESET,
    HOMING, RESTART on ``parts`` (and 0, every part); with ``junk``, unknown codes, parts
    that do not exist, fractions and NaN too."""
    good = st.tuples(st.sampled_from([*parts, 0]), st.sampled_from(DASHBOARD_CODES))
    bad = st.tuples(st.sampled_from([*parts, 99, 1.5, math.nan]), st.sampled_from([7, 22.5, -1, math.nan, 24]))
    cmd = st.one_of(good, good, good, bad) if junk else good
    item = st.tuples(st.floats(*horizon), cmd).map(lambda x: (x[0], np.array(x[1], dtype=float)))
    return st.lists(item, max_size=max_length).map(lambda xs: sorted(xs, key=lambda x: x[0]))


def emergency_sequences(lines: Sequence[str] = ("ebutton1", "ebutton2", "ebutton3", "ebutton4"),
                        horizon: tuple[float, float] = (0.0, 2.0), max_presses: int = 3,
                        max_hold: float = 0.5, dt: float = 0.001
                        ) -> st.SearchStrategy[list[tuple[str, float, float]]]:
    """``[(line, t_press, hold)]``: emergency buttons pressed at ``t_press`` for ``hold``
    s (for ``Scenario.press``), overlapping presses included."""
    press = st.tuples(st.sampled_from(list(lines)), st.floats(*horizon), st.floats(dt, max_hold)).map(
        lambda p: (p[0], round(p[1] / dt) * dt, max(1, round(p[2] / dt)) * dt))
    return st.lists(press, max_size=max_presses).map(lambda ps: sorted(ps, key=lambda p: p[1]))


__all__ = ["WILD_VALUES", "DASHBOARD_CODES", "SERGIO_FAULTS", "SERGIO_BASE_FAULTS", "wild_floats",
           "signal_values", "signal_vectors", "signal_streams", "twist_streams", "joint_state_streams",
           "frame_loss_bursts", "frame_loss_schedules", "fault_schedules", "dashboard_sequences", "emergency_sequences"]
