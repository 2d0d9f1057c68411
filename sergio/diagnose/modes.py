"""The ``diagnose torso`` and ``diagnose base`` subcommands (entry points of ``diagnose.modes``).

Light on purpose: `diagnose --help` loads this module; the diagnosis itself is imported
when a mode runs.
"""

from __future__ import annotations

import argparse
import sys

from analysis.command import write_json
from analysis.errors import InputError
from validate.cli import Mode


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
            raise InputError(f"--set {item!r}: expected PARAM=VALUE")
        out[key.strip()] = value.strip()
    return out


def _run_torso(args: argparse.Namespace) -> int:
    from sergio.diagnose.log import actuators, read_log
    from sergio.diagnose.report import format_sergio_report
    from sergio.diagnose.torso import diagnose_torso, nominal_plant, read_torso

    overrides = _overrides(args.set)
    plant = nominal_plant(args.model, overrides)
    chain = actuators(("legs", "trunk"))
    torso = read_torso(read_log(args.log), chain, plant, args.columns)
    other = read_torso(read_log(args.validate), chain, plant, args.columns) if args.validate else None
    report = diagnose_torso(torso, plant, chain, other, overrides)
    sys.stdout.write(format_sergio_report(report))
    if args.json:
        write_json(args.json, report, indent=2)
    return 0


def _run_base(args: argparse.Namespace) -> int:
    from sergio.diagnose.base import diagnose_base, nominal_base, read_base
    from sergio.diagnose.log import actuators, read_log
    from sergio.diagnose.report import format_sergio_report

    plant = nominal_base(_overrides(args.set))
    chain = actuators(("wheel1", "wheel2", "wheel3", "wheel4"))
    base = read_base(read_log(args.log), chain, plant, args.columns)
    other = read_base(read_log(args.validate), chain, plant, args.columns) if args.validate else None
    report = diagnose_base(base, plant, chain, other)
    sys.stdout.write(format_sergio_report(report))
    if args.json:
        write_json(args.json, report, indent=2)
    return 0


TORSO = Mode("diagnose a SERGIO torso log against the nominal torso model", _add_torso, _run_torso)
BASE = Mode("diagnose a SERGIO base log against the nominal base model", _add_base, _run_base)
