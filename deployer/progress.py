"""Live progress of a run: simulated time, the real-time factor and, when the end is
known, an ETA. A bar (tqdm) on a terminal, a plain line every few seconds otherwise (a
log file, CI); nothing for a run shorter than a few seconds of wall time."""
from __future__ import annotations

import sys
import time
from typing import IO, Any

#: No output before this much wall time: short runs stay quiet.
QUIET_FOR_S = 2.0
#: A plain line (not a terminal) at most this often.
LINE_EVERY_S = 10.0


class Progress:
    """``update(sim_time, end)`` from the engine's loop; ``close()`` at the end of the run.

    ``end`` is the simulated time the run ends at when known: the ``--duration``, or what
    a component announced (``Engine.expected_end``, e.g. a trajectory player)."""

    def __init__(self, stream: IO[str] | None = None, tty: bool | None = None) -> None:
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.t0_wall = time.monotonic()
        self.t0_sim: float | None = None
        self._bar: Any = None
        self._last_line = -1e9

    def update(self, sim: float, end: float | None) -> None:
        """Show where the run is (cheap to call: it looks at the clock first)."""
        wall = time.monotonic() - self.t0_wall
        if self.t0_sim is None:
            self.t0_sim = sim
        if wall < QUIET_FOR_S:
            return
        done = sim - self.t0_sim
        factor = done / wall if wall > 0 else 0.0
        if self.tty:
            self._show_bar(sim, end, factor)
        elif wall - self._last_line >= LINE_EVERY_S:
            self._last_line = wall
            self.stream.write(f"[deployer] {self._text(sim, end, factor)}\n")
            self.stream.flush()

    def _text(self, sim: float, end: float | None, factor: float) -> str:
        text = f"simulated {sim:.1f} s" + (f" of {end:.1f} s" if end is not None else "")
        text += f", {factor:.1f}x real time"
        if end is not None and factor > 0:
            left = max(end - sim, 0.0) / factor
            text += f", about {left:.0f} s to go" if left >= 10 else f", about {left:.1f} s to go"
        return text

    def _show_bar(self, sim: float, end: float | None, factor: float) -> None:
        if self._bar is None:
            try:
                from tqdm import tqdm
            except ImportError:   # a broken install: a plain line instead
                self.tty = False
                return
            self._bar = tqdm(total=None if end is None else round(end, 3), unit="s sim",
                             file=self.stream, dynamic_ncols=True, leave=False,
                             bar_format="{desc} {bar} {n:.1f}/{total_fmt} s simulated, {postfix}"
                             if end is not None else "{desc} {n:.1f} s simulated, {postfix}")
            self._bar.set_description("[deployer]")
        if end is not None and self._bar.total != round(end, 3):
            self._bar.total = round(end, 3)
        self._bar.n = round(sim, 3)
        remaining = f", ETA {max(end - sim, 0.0) / factor:.0f} s" if end is not None and factor > 0 else ""
        self._bar.set_postfix_str(f"{factor:.1f}x real time{remaining}", refresh=False)
        self._bar.refresh()

    def close(self) -> None:
        """Remove the bar (a finished run reports itself in its own lines)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
