"""The `diagnose` command: compare measured effort with a model and name what is missing.

Its subcommands are *modes*. `axis`, the generic single-axis diagnosis, is this
module's own; other modes (SERGIO's `torso` and `base`, in sergio/diagnose/)
announce themselves as entry points of the group ``diagnose.modes``, each a
``Mode``, so that this package names none of them. A mode from a checkout that
is not installed can be given as ``DIAGNOSE_MODES=name=module:attribute,...``.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import Path
from typing import Callable

from analysis.command import run_guarded, write_json
from analysis.errors import InputError

GROUP = "diagnose.modes"
ENVIRONMENT = "DIAGNOSE_MODES"


@dataclass(frozen=True)
class Mode:
    """A `diagnose` subcommand: its help line, its arguments and what it runs (returning
    the exit status). Keep the module that defines it light: `diagnose --help` loads
    every mode, so heavy imports belong inside ``run``."""

    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def _add_axis(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("data", metavar="DATA.csv", help="log with t, u and q and/or qd (optional r)")
    parser.add_argument("--model", metavar="MODEL.yaml", required=True, help="nominal effort model")
    parser.add_argument("--validate", metavar="OTHER.csv",
                        help="validate on this log (default: held-out blocks of DATA)")
    parser.add_argument("--columns", metavar="t=NAME,q=NAME,...",
                        help="map logical names t, q, qd, u, r to CSV header names")
    parser.add_argument("--effort", choices=("command", "measured"), default="command",
                        help="the effort column is a command held until the next sample "
                             "(default: it acts half a sample after it is logged, which the model "
                             "is not asked to have as a delay), or a measurement sampled with the "
                             "motion")
    parser.add_argument("--json", metavar="REPORT.json", help="also write the report as JSON")
    parser.add_argument("--plot", metavar="REPORT.png",
                        help="plot effort and residuals (needs matplotlib)")


def _run_axis(args: argparse.Namespace) -> int:
    # Imported here so that `diagnose --help` stays fast and scipy-free.
    from validate.axis import diagnose_axis
    from validate.data import hold_of, parse_columns, read_axis_csv
    from validate.model import load_model
    from validate.report import format_report

    columns = parse_columns(args.columns)
    model = load_model(args.model)
    keep = _top_level_keys(args.model)
    data = read_axis_csv(args.data, columns)
    other = read_axis_csv(args.validate, columns) if args.validate else None
    report, selection, states = diagnose_axis(data, model, other, keep, hold_of(data, args.effort))
    sys.stdout.write(format_report(report))
    if args.json:
        write_json(args.json, report, indent=2)
    if args.plot:
        from validate.plot import plot_diagnosis
        plot_diagnosis(args.plot, states, selection, f"diagnose axis {data.name}")
    return 0


def _top_level_keys(path: str) -> frozenset[str]:
    import yaml
    data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    return frozenset(data) if isinstance(data, dict) else frozenset()


AXIS = Mode("diagnose one actuated axis against an effort model", _add_axis, _run_axis)


def _load(spec: str, where: str) -> Mode:
    module, _, attribute = spec.partition(":")
    try:
        mode = getattr(importlib.import_module(module.strip()), attribute.strip())
    except (ImportError, AttributeError, ValueError) as exc:
        raise InputError(f"{where}: cannot load the mode {spec!r}: {exc}") from None
    if not isinstance(mode, Mode):
        raise InputError(f"{where}: {spec!r} is a {type(mode).__name__}, not a validate.cli.Mode")
    return mode


def modes() -> dict[str, Mode]:
    """Every mode: `axis`, the entry points of ``diagnose.modes``, then ``$DIAGNOSE_MODES``."""
    found: dict[str, Mode] = {"axis": AXIS}
    for ep in entry_points(group=GROUP):
        if ep.name not in found:
            found[ep.name] = _load(ep.value, f"entry point {ep.name} of {GROUP}")
    for item in filter(None, (s.strip() for s in os.environ.get(ENVIRONMENT, "").split(","))):
        name, eq, spec = item.partition("=")
        if not eq:
            raise InputError(f"{ENVIRONMENT}: expected NAME=MODULE:ATTRIBUTE, got {item!r}")
        found.setdefault(name.strip(), _load(spec, ENVIRONMENT))
    return found


def build_parser(available: dict[str, Mode] | None = None) -> argparse.ArgumentParser:
    """The argument parser with one subparser per mode."""
    parser = argparse.ArgumentParser(
        prog="diagnose", description="Find what a model misses by comparing it with measurements.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, mode in (modes() if available is None else available).items():
        child = sub.add_parser(name, help=mode.help, description=mode.help)
        mode.add_arguments(child)
        child.set_defaults(run=mode.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run `diagnose`; return 0 on success, 2 on bad input (one line on stderr, no traceback)."""
    try:
        parser = build_parser()
    except InputError as exc:
        print(f"diagnose: error: {exc}", file=sys.stderr)
        return 2
    args = parser.parse_args(argv)
    return run_guarded(lambda: args.run(args), "diagnose", bool(os.environ.get("DIAGNOSE_DEBUG")),
                       "set DIAGNOSE_DEBUG=1 for a traceback", bad_input="error: ")


if __name__ == "__main__":
    # `python -m validate.cli`: run the imported module, whose Mode the modes' modules use
    from validate.cli import main as _main
    raise SystemExit(_main())
