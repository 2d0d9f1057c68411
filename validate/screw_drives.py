"""Load the screw-drive measurements (EPOS-Studio exports) as axis logs in SI units.

The data (shared/data/screw-drives, see its PROVENANCE.md) are motor velocity
in rpm and motor torque in percent of the nominal 9.84 mNm, `;`-separated
after a block of header lines. As in the authors' loader both signals are
negated. A first data row carrying a hand edit (`-1200,,was -8.9`) is dropped.
Steady-state runs are concatenated with a time gap between runs, which the
diagnosis treats as separate segments.

    python -m validate.screw_drives driveNo3 -o drive3.csv
    python -m validate.screw_drives driveNo3 --start-stop 200 -o drive3_ss200.csv
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import numpy as np

from validate.data import AxisData, write_axis_csv
from analysis.errors import InputError

NOMINAL_TORQUE = 9.84e-3            # N m per 100 %
RPM = 2.0 * math.pi / 60.0          # rad/s per rpm
GAP = 1.0                           # s of extra time between concatenated runs
DEFAULT_PAYLOAD = "0.096kg"
DRIVES = ("driveNo1", "driveNo2", "driveNo3")


def default_root() -> Path:
    """The data directory beside the repository: <repo>/../shared/data/screw-drives."""
    return Path(__file__).resolve().parents[1].parent / "shared" / "data" / "screw-drives"


def _cell(text: str) -> tuple[float, bool]:
    # A hand edit appends ",,was <old value>"; plain rows may carry bare trailing commas.
    head, _, tail = text.strip().partition(",")
    return float(head), bool(tail.strip(", "))


def read_epos(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read one export: time [s], motor velocity [rad/s], motor torque [N m], both negated."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="latin-1").splitlines()
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        start = next(i for i, line in enumerate(lines) if line.strip().lower().startswith("ms;")) + 1
    except StopIteration:
        raise InputError(f"{path}: no 'ms;rpm;%' column header; not an EPOS-Studio export") from None
    rows = []
    for line_no, line in enumerate(lines[start:], start=start + 1):
        cells = line.split(";")
        if len(cells) < 3 or not line.strip():
            continue
        try:
            parsed = [_cell(c) for c in cells[:3]]
        except ValueError:
            raise InputError(f"{path}: line {line_no}: not a number: {line.strip()!r}") from None
        if any(edited for _, edited in parsed):
            if rows or line_no != start + 1:
                raise InputError(f"{path}: line {line_no}: hand-edited value {line.strip()!r}")
            continue  # the known hand-edited first sample
        rows.append([value for value, _ in parsed])
    if len(rows) < 2:
        raise InputError(f"{path}: fewer than two samples")
    table = np.asarray(rows)
    return table[:, 0] * 1e-3, -table[:, 1] * RPM, -table[:, 2] * 0.01 * NOMINAL_TORQUE


def _speed(path: Path) -> float:
    match = re.fullmatch(r"(n?)(\d+(?:\.\d+)?)", path.stem)
    if not match:
        return math.inf
    return -float(match.group(2)) if match.group(1) else float(match.group(2))


def concatenate(paths: list[Path], name: str) -> AxisData:
    """Join runs into one log, each run after the previous one plus a time gap."""
    ts, qds, us = [], [], []
    end = 0.0
    for path in paths:
        t, qd, u = read_epos(path)
        t = t - t[0] + end
        ts.append(t)
        qds.append(qd)
        us.append(u)
        end = t[-1] + GAP + 5.0 * float(np.max(np.diff(t)))
    return AxisData(t=np.concatenate(ts), u=np.concatenate(us), qd=np.concatenate(qds), name=name)


def steady_state(drive: str, root: str | Path | None = None,
                 payload: str = DEFAULT_PAYLOAD) -> AxisData:
    """All constant-speed runs of a drive, ordered from the most negative to the most positive speed."""
    folder = Path(root or default_root()) / "experiments" / drive / "steady_state" / payload
    paths = sorted(folder.glob("*.csv"), key=_speed)
    if not paths:
        raise InputError(f"{folder}: no steady-state runs")
    return concatenate(paths, f"{drive}/steady_state/{payload}")


def start_stop(drive: str, rpm: str, root: str | Path | None = None) -> AxisData:
    """One start-stop run of a drive (standstill, one direction, the other, standstill)."""
    path = Path(root or default_root()) / "experiments" / drive / "start_stop" / f"{rpm}.csv"
    return concatenate([path], f"{drive}/start_stop/{rpm}")


def main(argv: list[str] | None = None) -> int:
    """Convert a drive's runs to an axis CSV with columns t [s], qd [rad/s], u [N m]."""
    parser = argparse.ArgumentParser(prog="python -m validate.screw_drives",
                                     description=main.__doc__)
    parser.add_argument("drive", choices=DRIVES)
    parser.add_argument("--start-stop", metavar="RPM", help="convert this start-stop run instead")
    parser.add_argument("--payload", default=DEFAULT_PAYLOAD, help="steady-state payload folder")
    parser.add_argument("--root", type=Path, default=None, help="data directory (default: %(default)s "
                        "= <repo>/../shared/data/screw-drives)")
    parser.add_argument("-o", "--output", type=Path, required=True)
    args = parser.parse_args(argv)
    try:
        if args.start_stop:
            data = start_stop(args.drive, args.start_stop, args.root)
        else:
            data = steady_state(args.drive, args.root, args.payload)
    except InputError as exc:
        print(f"screw_drives: error: {exc}", file=sys.stderr)
        return 2
    write_axis_csv(args.output, {"t": data.t, "qd": data.qd, "u": data.u})
    print(f"{args.output}: {data.t.size} samples from {data.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
