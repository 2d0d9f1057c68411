"""SERGIOCUSTOM::InitCalipherToSpindle: absolute torso position from the gas-spring callipers."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.msgs import Bool
from deployer.core.samples import REFUSE, conform, invalid

from . import torso_kinematics as tk


def _two_offsets(comp: Any, off: np.ndarray) -> str | None:
    """Rule of offset_caliphers: one offset per calliper (board order: trunk, leg)."""
    return None if len(off) == 2 else f"needs 2 offsets (trunk, leg) in m, got {len(off)}: {off.tolist()}"


@component("SERGIOCUSTOM::InitCalipherToSpindle")
class InitCalipherToSpindle(TaskContext):
    """Turn the two calliper readings into spindle lengths and initialise the encoders once.

    The board reports the callipers swapped, [trunk, leg], each wrapping at 0.65536 m (a
    reading below 0.1 m has wrapped). Gas-spring length ``x[i] = reading[i] + offset[i]``
    in that channel order (SERGIO's offsets (-0.22986, -0.22312): trunk, leg); leg
    ``q0 = acos((x^2 - 0.157277)/-0.102398) - C9``, trunk ``q2 = acos((x^2 -
    0.154980)/-0.060929) + 0.220697``, then the spindle lengths of ConversionSpindleAngle.
    The first valid reading after start goes to ``out_reset`` (ReadEncoders.in_init);
    ``out_safe`` is false until then and true afterwards, written every update. All-zero
    readings are what the bus delivers before the board reports: they are waited out.

    Bad data: a reading that cannot give the torso's position — fewer than 2 values (a
    missing one is not read as 0 here: a zero reads as a wrapped calliper at a plausible
    length and would initialise the encoders at a wrong position), NaN or inf, not an
    AnalogMsg, or lengths the mechanism cannot take — writes NaN on ``out``, never
    reaches ``out_reset``, and is reported once; extra values are ignored (said once).
    """

    offset_caliphers = Property("array", [0.0, 0.0], "gas-spring length minus calliper reading, per "
                                "in_calipher value (board order: trunk, leg)", unit="m", check=_two_offsets)

    in_calipher = Input("AnalogMsg", event=True, doc="the board's 'caliphers': [trunk, leg] readings (m)")
    out = Output("doubles", size=2,
                 doc="spindle lengths [l1, l2] from the callipers (m), every reading (NaN if invalid)")
    out_reset = Output("doubles", size=2, doc="spindle lengths [l1, l2] (m), written once after start")
    out_safe = Output("std_msgs/Bool", doc="true once out_reset was written")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.reset_sent = False

    def start_hook(self) -> bool:
        self.require(self.in_calipher.connected(),
                     f"{self.name}: input port 'in_calipher' is not connected")
        self.reset_sent = False
        return True

    def spindle_from_callipers(self, values: Any) -> np.ndarray | None:
        """Spindle lengths [l1, l2] from the board's readings, or None (logged) if invalid."""
        x = conform(self, "in_calipher.values", values, 2, short=REFUSE)
        if x is None or not (math.isfinite(x[0]) and math.isfinite(x[1])):
            shown = np.asarray(values, dtype=float).ravel().tolist() if x is None else x.tolist()
            self.report_once("msg", f"in_calipher carries {shown}, expected 2 finite readings; "
                             "encoders not initialised from it")
            return None
        readings = x.tolist()
        # on floats (tk.scalar_*): the numpy versions' bits without a numpy call per scalar
        x_leg, x_trunk = tk.gas_springs_from_callipers(readings, self.offset_caliphers)
        q0 = tk.scalar_ankle_from_gas_spring(x_leg)
        q2 = tk.scalar_hip_from_gas_spring(x_trunk)
        # An impossible length is a broken or slipped calliper: initialising the encoders
        # from it would put the controller's idea of the torso somewhere else.
        if not (tk.Q0_MIN <= q0 <= tk.Q0_MAX and tk.Q2_MIN <= q2 <= tk.Q2_MAX):
            self.report_once("geom", f"calliper readings {readings} m give gas "
                             f"springs (leg {x_leg:.5f}, trunk {x_trunk:.5f}) m, q0={q0:.4g}, "
                             f"q2={q2:.4g} rad: outside the mechanism; encoders not initialised")
            return None
        l1, l2 = tk.scalar_spindle_lengths(q0, q2)
        return np.array([l1, l2])

    def update_hook(self) -> None:
        status, msg = self.in_calipher.read()
        if status == NewData:
            values = getattr(msg, "values", None)
            if values is None:
                self.report_once("type", f"in_calipher received a {type(msg).__name__}, not an "
                                 "AnalogMsg; encoders not initialised from it")
                self.out.write(invalid(2))
            elif not _all_zero(values):
                lengths = self.spindle_from_callipers(values)
                if lengths is None:
                    self.out.write(invalid(2))
                else:
                    self.out.write(lengths)
                    if not self.reset_sent:
                        self.out_reset.write(lengths.copy())
                        self.reset_sent = True
        self.out_safe.write(Bool(self.reset_sent))


def _all_zero(values: object) -> bool:
    """Both readings (at least) and every one 0: the bus has not had the board's report
    yet. NaN is nonzero; a short or unreadable reading is not this case."""
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        return False
    return a.size >= 2 and not any(a.ravel().tolist())
