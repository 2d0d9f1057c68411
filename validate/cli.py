"""The `diagnose` command: compare measured effort with a model and name what is missing.

Subcommands register themselves in SUBCOMMANDS; `axis` is the generic
single-axis diagnosis, `torso` and `base` diagnose SERGIO's own logs
(``deployer sergio/*.ops --record``) against the nominal SERGIO model.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any, Callable

from validate.errors import DiagnoseError


def _add_axis(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("data", metavar="DATA.csv", help="log with t, u and q and/or qd (optional r)")
    parser.add_argument("--model", metavar="MODEL.yaml", required=True, help="nominal effort model")
    parser.add_argument("--validate", metavar="OTHER.csv",
                        help="validate on this log (default: held-out blocks of DATA)")
    parser.add_argument("--columns", metavar="t=NAME,q=NAME,...",
                        help="map logical names t, q, qd, u, r to CSV header names")
    parser.add_argument("--json", metavar="REPORT.json", help="also write the report as JSON")
    parser.add_argument("--plot", metavar="REPORT.png",
                        help="plot effort and residuals (needs matplotlib)")


def _finite(value: Any) -> Any:
    # JSON has no inf or nan; a report must stay parseable by the tools reading it.
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value


def _run_axis(args: argparse.Namespace) -> int:
    # Imported here so that `diagnose --help` stays fast and scipy-free.
    from validate.axis import diagnose_axis
    from validate.data import parse_columns, read_axis_csv
    from validate.model import load_model
    from validate.report import format_report

    columns = parse_columns(args.columns)
    model = load_model(args.model)
    keep = _top_level_keys(args.model)
    data = read_axis_csv(args.data, columns)
    other = read_axis_csv(args.validate, columns) if args.validate else None
    report, selection, states = diagnose_axis(data, model, other, keep)
    sys.stdout.write(format_report(report))
    if args.json:
        try:
            Path(args.json).write_text(json.dumps(_finite(report), indent=2) + "\n", encoding="utf-8")
        except OSError as exc:
            raise DiagnoseError(f"{args.json}: cannot write: {exc.strerror or exc}") from None
    if args.plot:
        from validate.plot import plot_diagnosis
        plot_diagnosis(args.plot, states, selection, f"diagnose axis {data.name}")
    return 0


def _top_level_keys(path: str) -> frozenset[str]:
    import yaml
    data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    return frozenset(data) if isinstance(data, dict) else frozenset()


def _add_sergio(parser: argparse.ArgumentParser, part: str) -> None:
    parser.add_argument("log", metavar="LOG.csv", help=f"a log of deployer sergio/{part}.ops --record")
    parser.add_argument("--validate", metavar="OTHER.csv",
                        help="validate on this log (default: held-out blocks of LOG)")
    parser.add_argument("--columns", metavar="SIGNAL=PORT,...",
                        help="ports of the logical signals (position, command) if the script "
                             "names them differently")
    parser.add_argument("--set", action="append", default=[], metavar="PARAM=VALUE",
                        help=f"override a parameter of the nominal model (sergio/params/{part}.yaml "
                             "dotted names); may repeat")
    parser.add_argument("--json", metavar="REPORT.json", help="also write the report as JSON")


def _add_torso(parser: argparse.ArgumentParser) -> None:
    _add_sergio(parser, "torso")
    parser.add_argument("--model", choices=("design", "identified"), default="design",
                        help="nominal torso model: the design estimate (thesis 3.4.1, default) "
                             "or the identified one (3.4.3-3.4.5)")


def _add_base(parser: argparse.ArgumentParser) -> None:
    _add_sergio(parser, "base")


def _overrides(items: list[str]) -> dict[str, str]:
    out = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise DiagnoseError(f"--set {item!r}: expected PARAM=VALUE")
        out[key.strip()] = value.strip()
    return out


def _write_json(path: str | None, report: dict[str, Any]) -> None:
    if not path:
        return
    try:
        Path(path).write_text(json.dumps(_finite(report), indent=2) + "\n", encoding="utf-8")
    except OSError as exc:
        raise DiagnoseError(f"{path}: cannot write: {exc.strerror or exc}") from None


def _run_torso(args: argparse.Namespace) -> int:
    from validate.sergio_log import actuators, read_log
    from validate.sergio_report import format_sergio_report
    from validate.sergio_torso import diagnose_torso, nominal_plant, read_torso

    overrides = _overrides(args.set)
    plant = nominal_plant(args.model, overrides)
    chain = actuators(("legs", "trunk"))
    torso = read_torso(read_log(args.log), chain, plant, args.columns)
    other = read_torso(read_log(args.validate), chain, plant, args.columns) if args.validate else None
    report = diagnose_torso(torso, plant, chain, other, overrides)
    sys.stdout.write(format_sergio_report(report))
    _write_json(args.json, report)
    return 0


def _run_base(args: argparse.Namespace) -> int:
    from validate.sergio_base import diagnose_base, nominal_base, read_base
    from validate.sergio_log import actuators, read_log
    from validate.sergio_report import format_sergio_report

    plant = nominal_base(_overrides(args.set))
    chain = actuators(("wheel1", "wheel2", "wheel3", "wheel4"))
    base = read_base(read_log(args.log), chain, plant, args.columns)
    other = read_base(read_log(args.validate), chain, plant, args.columns) if args.validate else None
    report = diagnose_base(base, plant, chain, other)
    sys.stdout.write(format_sergio_report(report))
    _write_json(args.json, report)
    return 0


#: name -> (help, add arguments, run).
SUBCOMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None],
                             Callable[[argparse.Namespace], int]]] = {
    "axis": ("diagnose one actuated axis against an effort model", _add_axis, _run_axis),
    "torso": ("diagnose a SERGIO torso log against the nominal torso model", _add_torso, _run_torso),
    "base": ("diagnose a SERGIO base log against the nominal base model", _add_base, _run_base),
}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with one subparser per registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="diagnose", description="Find what a model misses by comparing it with measurements.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (help_text, add, run) in SUBCOMMANDS.items():
        child = sub.add_parser(name, help=help_text, description=help_text)
        add(child)
        child.set_defaults(run=run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run `diagnose`; return 0 on success, 2 on bad input (one line on stderr, no traceback)."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except DiagnoseError as exc:
        print(f"diagnose: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # a bug, not bad input: still one line unless asked for more
        if os.environ.get("DIAGNOSE_DEBUG"):
            raise
        print(f"diagnose: internal error: {type(exc).__name__}: {exc} "
              f"(set DIAGNOSE_DEBUG=1 for a traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
