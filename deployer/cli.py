"""The ``deployer`` command: run Orocos deployment scripts on the simulated (or real) clock."""
from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from .core.engine import Engine
from .core.errors import DeployerError
from .core.recorder import Reporter
from .deployment import Deployer

log = logging.getLogger("deployer")

EPILOG = """examples:
  deployer sergio/base.ops
  deployer HARDWARE -s soem.ops -s base_controller.ops -l Warning    (OCL's form: the name first)
  deployer -s soem.ops -s base_controller.ops --DeployerName HARDWARE
  deployer sergio/torso.ops --set Soem.seed=3 --record torso.csv --ports Controller.jointErrors
  deployer sergio/base.ops --at 2.0 'Supervisor.StopBodyPart("base")'
"""


#: File extensions that make a first positional argument a script, never a name.
SCRIPT_EXTENSIONS = (".ops", ".osd", ".cpf", ".xml", ".lua", ".yaml", ".yml")
#: OCL's ``-l``/``--log-level`` names and the logging level each stands for.
LOG_LEVELS = {"never": logging.CRITICAL + 10, "fatal": logging.CRITICAL, "critical": logging.CRITICAL,
              "error": logging.ERROR, "warning": logging.WARNING, "info": logging.INFO,
              "debug": logging.DEBUG, "realtime": logging.DEBUG}


def _log_level(text: str) -> int:
    try:
        return LOG_LEVELS[text.lower()]
    except KeyError:
        raise argparse.ArgumentTypeError(
            f"unknown log level {text!r}: one of Never, Fatal, Critical, Error, Warning, Info, Debug, "
            "Realtime") from None


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line, as documented in the README, and OCL's form of it: a first
    positional argument that is not a file and has no script extension is the deployer's
    name (``deployer HARDWARE -s soem.ops``), ``-l LEVEL`` OCL's log level."""
    p = _parser()
    args = p.parse_args(argv)
    _name_first(p, args)
    return args


def _name_first(p: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    if not args.scripts:
        return
    first = args.scripts[0]
    if first.lower().endswith(SCRIPT_EXTENSIONS):
        return
    is_file = Path(first).is_file()
    if is_file and not args.more_scripts:
        return                      # a script without an extension, and no -s: as before
    if is_file:
        p.error(f"{first!r} is a file here and also reads as the deployer's name (OCL's "
                f"'deployer NAME -s SCRIPT'): rename the file, or give the name with --DeployerName")
    if args.DeployerName is not None and args.DeployerName != first:
        p.error(f"two names for the deployer: {first!r} (first argument) and {args.DeployerName!r} "
                "(--DeployerName)")
    if Path(first).suffix or "/" in first or "\\" in first:
        p.error(f"{first}: no such script")
    args.DeployerName = first
    args.scripts = args.scripts[1:]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="deployer", description=__doc__, epilog=EPILOG,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scripts", nargs="*", metavar="SCRIPT",
                   help=".ops deployment scripts, run in order; a first argument that is not a file "
                        "and has no script extension is the deployer's name, as in OCL")
    p.add_argument("-s", "--start", dest="more_scripts", action="append", default=[], metavar="SCRIPT",
                   help="a script to run (Orocos deployer style; may repeat)")
    p.add_argument("--duration", type=float, help="simulated (or wall) seconds to run after the scripts")
    p.add_argument("--realtime", action="store_true", help="pace ticks on the wall clock and report jitter")
    p.add_argument("--seed", type=int, default=0, help="seed of every random source and of the simulation")
    p.add_argument("--DeployerName", default=None, metavar="NAME",
                   help="name of the deployer component (default Deployer; SERGIO's launch files use HARDWARE)")
    p.add_argument("-l", "--log-level", type=_log_level, metavar="LEVEL",
                   help="OCL's log level: Never, Fatal, Critical, Error, Warning, Info, Debug, Realtime")
    p.add_argument("--set", action="append", default=[], metavar="Comp.prop=VALUE",
                   help="override a property; wins over the scripts")
    p.add_argument("--at", nargs=2, action="append", default=[], metavar=("TIME", "STATEMENT"),
                   help="run a script statement at a simulated time")
    p.add_argument("--record", metavar="FILE.csv", help="record ports to a CSV file")
    p.add_argument("--ports", metavar="A.p,B.q", help="ports to record (default: every output port)")
    p.add_argument("--record-period", type=float, metavar="S", help="recording period (default: every tick)")
    p.add_argument("--profile", nargs="?", const=15, type=int, metavar="N",
                   help="print the N components (default 15; 0: all) that take the most CPU time a tick")
    p.add_argument("--quiet", action="store_true", help="only warnings and errors")
    p.add_argument("--debug", action="store_true", help="debug log and Python tracebacks")
    p.add_argument("-i", "--interactive", action="store_true", help="open a console after the scripts")
    return p


def parse_value(text: str) -> Any:
    """A --set value in YAML: ``3``, ``0.5``, ``true``, ``[1.0, 2.0]``, ``[a, b]``, or a string."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    return text if value is None else value


class Run:
    """One deployer invocation: scripts, run, shutdown, report."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.engine = Engine(realtime=args.realtime)
        self.engine.seed = args.seed
        if getattr(args, "profile", None) is not None:
            self.engine.start_profile()
        self.deployer = Deployer(args.DeployerName or "Deployer", self.engine)
        self.deployer.on_wait = self.run_engine
        self.ran = False
        self.reporter: Reporter | None = None
        self.wall = 0.0
        from .script.interpreter import Interpreter
        self.interp = Interpreter(self.deployer, on_wait=self.run_engine)
        for item in args.set:
            comp, _, rest = item.partition(".")
            prop, eq, value = rest.partition("=")
            if not (comp and prop and eq):
                raise DeployerError(f"--set {item!r}: expected Comp.prop=VALUE")
            self.deployer.overrides.setdefault(comp, {})[prop] = parse_value(value)

    def schedule_at(self) -> None:
        for t, stmt in self.args.at:
            try:
                when = float(t)
            except ValueError:
                raise DeployerError(f"--at {t!r}: expected a time in seconds") from None
            self.engine.at(when, lambda s=stmt: self._statement(s))

    def _statement(self, stmt: str) -> None:
        try:
            self.interp.eval_statement(stmt)
        except DeployerError as exc:
            log.error("--at statement %r at t=%.4f s failed: %s", stmt, self.engine.now(), exc)

    def start_recording(self) -> None:
        if not self.args.record or self.reporter is not None:
            return
        if self.args.ports:
            ports = [self.deployer.find_port(p.strip()) for p in self.args.ports.split(",") if p.strip()]
        else:
            ports = [p for c in self.engine.components.values() for p in c.all_ports() if p.direction == "out"]
        self.engine._build_plan()
        every = 1
        if self.args.record_period:
            every = max(1, round(self.args.record_period / self.engine.clock.dt))
        self.reporter = Reporter(self.args.record, ports, every)
        self.engine.tick_hooks.append(self.reporter.sample)
        self.engine.exit_hooks.append(self.reporter.close)

    def run_engine(self) -> None:
        """What waitForInterrupt does: run until the duration, a finish request or Ctrl-C."""
        self.ran = True
        self.start_recording()
        t0 = time.perf_counter()
        reason = self.engine.run(self.args.duration, progress=not self.args.quiet)
        self.wall += time.perf_counter() - t0
        log.info("run ended at t=%.3f s: %s", self.engine.now(), reason)

    def report(self) -> None:
        sim = self.engine.now()
        if self.wall > 0 and not self.args.quiet:
            log.info("simulated %.3f s in %.3f s wall (%.1f x real time)", sim, self.wall, sim / self.wall)
        if self.engine.clock.realtime:
            print(self.engine.clock.report())
        if self.engine.profile is not None:
            print(self.engine.profile.report(self.args.profile, self.engine.clock.dt))
        if self.reporter is not None:
            log.info("recorded %d rows to %s", self.reporter.log.rows, self.args.record)
        for t, comp, msg in self.engine.exceptions:
            print(f"component {comp} failed at t={t:.4f} s: {msg}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``deployer`` command; returns the exit status."""
    args = parse_args(argv)
    level = logging.DEBUG if args.debug else logging.WARNING if args.quiet else logging.INFO
    if args.log_level is not None:
        level = args.log_level
    logging.basicConfig(level=level,
                        format="[%(name)s] %(levelname)s: %(message)s" if args.debug else "[deployer] %(message)s")
    # also where logging was set up before (an embedding program, pytest); restored after
    saved = log.level
    log.setLevel(level)
    try:
        return _main(args)
    finally:
        log.setLevel(saved)


def _main(args: argparse.Namespace) -> int:
    scripts = [*args.scripts, *args.more_scripts]
    if not scripts and not args.interactive:
        print("deployer: no script given (see deployer --help)", file=sys.stderr)
        return 2
    from .script.errors import ScriptError
    run: Run | None = None
    try:
        run = Run(args)
        run.schedule_at()
        for path in scripts:
            if not Path(path).exists():
                raise DeployerError(f"{path}: no such script")
            run.interp.run_file(path)
        if args.interactive:
            from .console import Console
            Console(run).loop()
        elif not run.ran:
            if args.duration is None and not any(c.activity.period > 0 for c in run.engine.components.values()):
                log.info("nothing periodic to run")
            else:
                run.run_engine()
    except ScriptError as exc:
        print(str(exc), file=sys.stderr)
        _shutdown(run)
        if args.debug:
            raise
        return 2
    except DeployerError as exc:
        print(f"deployer: {exc}", file=sys.stderr)
        _shutdown(run)
        if args.debug:
            raise
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        if run is None:
            return 130
    _shutdown(run)
    run.report()
    return 1 if run.engine.exceptions else 0


def _shutdown(run: Run | None) -> None:
    if run is not None:
        run.engine.shutdown()


if __name__ == "__main__":
    sys.exit(main())
