"""SERGIOCUSTOM::InitCalipherToSpindle: absolute torso position from the gas-spring callipers."""
from __future__ import annotations

import numpy as np

from deployer.core import Input, NewData, Output, Property, TaskContext, component
from deployer.core.msgs import Bool
from deployer.core.types import all_finite

from . import torso_kinematics as tk


@component("SERGIOCUSTOM::InitCalipherToSpindle")
class InitCalipherToSpindle(TaskContext):
    """Turn the two calliper readings into spindle lengths and initialise the encoders once.

    The board reports the callipers swapped, [trunk, leg], each wrapping at 0.65536 m (a
    reading below 0.1 m has wrapped). Gas-spring length ``x[i] = reading[i] + offset[i]``
    in that channel order (SERGIO's offsets (-0.22986, -0.22312): trunk, leg); leg
    ``q0 = acos((x^2 - 0.157277)/-0.102398) - C9``, trunk ``q2 = acos((x^2 -
    0.154980)/-0.060929) + 0.220697``, then the spindle lengths of ConversionSpindleAngle.
    The first valid reading after start goes to ``out_reset`` (ReadEncoders.in_init);
    ``out_safe`` is false until then and true afterwards.
    """

    offset_caliphers = Property("array", [0.0, 0.0], "gas-spring length minus calliper reading, per "
                                "in_calipher value (board order: trunk, leg)", unit="m")

    in_calipher = Input("AnalogMsg", event=True, doc="the board's 'caliphers': [trunk, leg] readings (m)")
    out = Output("doubles", size=2,
                 doc="spindle lengths [l1, l2] from the callipers (m), every valid reading")
    out_reset = Output("doubles", size=2, doc="spindle lengths [l1, l2] (m), written once after start")
    out_safe = Output("std_msgs/Bool", doc="true once out_reset was written")

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.reset_sent = False

    def start_hook(self) -> bool:
        off = self.offset_caliphers
        self.require(len(off) == 2 and bool(np.all(np.isfinite(off))),
                     f"{self.name}: property offset_caliphers needs 2 finite offsets (trunk, leg) in m, "
                     f"got {off.tolist()}")
        self.require(self.in_calipher.connected(),
                     f"{self.name}: input port 'in_calipher' is not connected")
        self.reset_sent = False
        return True

    def spindle_from_callipers(self, values: np.ndarray) -> np.ndarray | None:
        """Spindle lengths [l1, l2] from the board's readings, or None (logged) if invalid."""
        values = np.asarray(values, dtype=float)
        if values.shape != (2,) or not all_finite(values):
            self.report_once("msg", f"in_calipher carries {values.tolist()}, expected 2 "
                             "finite readings; encoders not initialised from it")
            return None
        # on floats (tk.scalar_*): the numpy versions' bits without a numpy call per scalar
        x_leg, x_trunk = tk.gas_springs_from_callipers(values.tolist(), self.offset_caliphers)
        q0 = tk.scalar_ankle_from_gas_spring(x_leg)
        q2 = tk.scalar_hip_from_gas_spring(x_trunk)
        # An impossible length is a broken or slipped calliper: initialising the encoders
        # from it would put the controller's idea of the torso somewhere else.
        if not (tk.Q0_MIN <= q0 <= tk.Q0_MAX and tk.Q2_MIN <= q2 <= tk.Q2_MAX):
            self.report_once("geom", f"calliper readings {values.tolist()} m give gas "
                             f"springs (leg {x_leg:.5f}, trunk {x_trunk:.5f}) m, q0={q0:.4g}, "
                             f"q2={q2:.4g} rad: outside the mechanism; encoders not initialised")
            return None
        l1, l2 = tk.scalar_spindle_lengths(q0, q2)
        return np.array([l1, l2])

    def update_hook(self) -> None:
        status, msg = self.in_calipher.read()
        if status == NewData:
            values = getattr(msg, "values", None)
            # All-zero readings are what the bus delivers before the board reports: wait.
            if values is not None and len(values) == 2 and _all_zero(values):
                pass
            else:
                lengths = self.spindle_from_callipers(values if values is not None else [])
                if lengths is not None:
                    self.out.write(lengths)
                    if not self.reset_sent:
                        self.out_reset.write(lengths.copy())
                        self.reset_sent = True
        self.out_safe.write(Bool(self.reset_sent))


def _all_zero(values: object) -> bool:
    """``not np.any(np.asarray(values, dtype=float))``, on floats for a vector (NaN is
    nonzero either way)."""
    a = np.asarray(values, dtype=float)
    return not any(a.tolist()) if a.ndim == 1 else not np.any(a)
