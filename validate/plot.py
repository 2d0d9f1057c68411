"""PNG of a diagnosis: measured vs nominal vs extended effort over time, and the residuals."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from validate.basis import predict
from validate.derivatives import States
from analysis.plots import pyplot, save
from validate.selection import Selection


def plot_diagnosis(path: str | Path, states: States, selection: Selection, title: str) -> None:
    """Write the two-panel figure; matplotlib is optional, so say how to get it if missing."""
    plt = pyplot()
    nominal = predict(selection.nominal, states)
    extended = predict(selection.extended, states)
    # Residuals of unused samples (segment edges, standstill, near reversals) are gaps:
    # they were not fitted, and friction there is not modelled.
    shown = np.where(states.usable, 1.0, np.nan)
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(11, 6.5))
    top.plot(states.t, states.u, color="0.6", lw=0.6, label="measured")
    top.plot(states.t, nominal, color="tab:red", lw=1.0, label="nominal model")
    top.plot(states.t, extended, color="tab:blue", lw=1.0, label="extended model")
    top.set_ylabel("effort")
    top.legend(loc="upper right", fontsize=8)
    top.set_title(title, fontsize=10)
    bottom.plot(states.t, (states.u - nominal) * shown, color="tab:red", lw=0.6, label="nominal residual")
    bottom.plot(states.t, (states.u - extended) * shown, color="tab:blue", lw=0.6,
                label="extended residual")
    bottom.axhline(0.0, color="k", lw=0.5)
    bottom.set_xlabel("t [s]")
    bottom.set_ylabel("residual (fitted samples)")
    bottom.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    save(fig, path, dpi=110)
