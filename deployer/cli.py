"""The ``deployer`` command: run Orocos deployment scripts on the simulated (or real) clock.

Exit status: 0 when the run ended cleanly; 1 when it ran but something failed (a
component went to Exception, a scheduled ``--at`` statement failed, the record could
not be written); 2 when nothing ran because the command line or a script was wrong;
130 after Ctrl-C and 143 after SIGTERM (the components were stopped either way).
"""
from __future__ import annotations

import argparse
import contextlib
import logging
import math
import signal
import sys
from pathlib import Path
from collections.abc import Iterator
from typing import Any

import yaml

from .core.errors import DeployerError, Terminated
from .core.files import describe_written
from .progress import Progress
from .session import Session

log = logging.getLogger("deployer")

EPILOG = """examples:
  deployer sergio/base.ops
  deployer HARDWARE -s soem.ops -s base_controller.ops -l Warning    (OCL's form: the name first)
  deployer -s soem.ops -s base_controller.ops --DeployerName HARDWARE
  deployer sergio/torso.ops --set Soem.seed=3 --record torso.csv --ports Controller.jointErrors
  deployer sergio/base.ops --at 2.0 'Supervisor.StopBodyPart("base")'
  deployer --list-scripts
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


def _seconds(what: str, allow_zero: bool = True):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} {text!r}: expected a number of seconds") from None
        if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
            raise argparse.ArgumentTypeError(
                f"{what} {text!r}: expected a finite number of seconds {'>= 0' if allow_zero else '> 0'}")
        return value
    return parse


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
    if len(args.scripts) > 1:
        p.error(f"{first!r} is not a file, so it reads as the deployer's name (OCL's 'deployer NAME -s "
                f"SCRIPT'); then give the scripts with -s ('deployer {first} -s {args.scripts[1]}'), "
                f"or, if {first!r} is a script, it does not exist here")
    if not args.more_scripts and not args.interactive:
        p.error(f"no script given: {first!r} is not a file, so it reads as the deployer's name (OCL's "
                f"'deployer NAME -s SCRIPT'); if it is a script, it does not exist here")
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
    p.add_argument("--duration", type=_seconds("--duration"),
                   help="simulated (or wall) seconds to run (default: until a component asks to end, "
                        "or Ctrl-C)")
    p.add_argument("--realtime", action="store_true", help="pace ticks on the wall clock and report jitter")
    p.add_argument("--no-jit", action="store_true",
                   help="run every component interpreted, never as a compiled kernel (for debugging; "
                        "also DEPLOYER_NO_JIT=1)")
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
    p.add_argument("--record-period", type=_seconds("--record-period", allow_zero=False), metavar="S",
                   help="recording period (default: every tick)")
    p.add_argument("--profile", nargs="?", const=15, type=int, metavar="N",
                   help="print the N components (default 15; 0: all) that take the most CPU time a tick")
    p.add_argument("--quiet", action="store_true", help="only warnings and errors")
    p.add_argument("--debug", action="store_true", help="debug log and Python tracebacks")
    p.add_argument("-i", "--interactive", action="store_true",
                   help="open a console after the scripts (with --realtime the deployment runs meanwhile)")
    p.add_argument("--list-scripts", action="store_true", help="list the scripts installed packages ship")
    p.add_argument("--version", action="store_true", help="print the version and exit")
    return p


def parse_value(text: str) -> Any:
    """A --set value in YAML: ``3``, ``0.5``, ``true``, ``[1.0, 2.0]``, ``[a, b]``, or a string.

    Numbers that YAML 1.1 reads as strings (``1e308``, ``1E-3``: no dot) are numbers here,
    as they are in YAML 1.2 and in the scripts."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    return text if value is None else _numbers(value)


def _numbers(value: Any) -> Any:
    if isinstance(value, list):
        return [_numbers(v) for v in value]
    if isinstance(value, str):
        try:
            return float(value) if value.strip().lower() not in ("nan", "inf", "-inf", "+inf", "infinity") \
                else value
        except ValueError:
            return value
    return value


def _validate(p: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """What can be refused before anything is deployed (exit 2)."""
    if args.DeployerName is not None:
        from .deployment import check_name
        try:
            check_name(args.DeployerName)
        except DeployerError as exc:
            p.error(f"--DeployerName: {exc}")
    for t, stmt in args.at:
        when = _at_time(p, t, stmt)
        if args.duration is not None and when > args.duration + 1e-9:
            p.error(f"--at {t} {stmt!r}: after the end of the run (--duration {args.duration:g})")
    for item in args.set:
        comp, _, rest = item.partition(".")
        prop, eq, _ = rest.partition("=")
        if not (comp and prop and eq):
            p.error(f"--set {item!r}: expected Comp.prop=VALUE")
    if args.record:
        path = Path(args.record)
        existed = path.exists()
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "a"):
                pass
            if not existed:
                path.unlink()     # so that the summary can say whether the run replaced a file
        except OSError as exc:
            p.error(f"--record {args.record}: cannot write there: {exc.strerror or exc}")


def _at_time(p: argparse.ArgumentParser, text: str, stmt: str) -> float:
    try:
        return _seconds("--at time")(text)
    except argparse.ArgumentTypeError as exc:
        p.error(f"{exc} (statement {stmt!r})")
    return 0.0


def _on_sigterm(signum: int, frame: Any) -> None:
    raise Terminated()


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """While the components are stopped and the bus closed, a second Ctrl-C or a SIGTERM
    (roslaunch escalates SIGINT to SIGTERM) waits: an interrupted shutdown could leave the
    boards enabled. It is raised when the shutdown is done."""
    if not _main_thread():
        yield
        return
    held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, held)


def main(argv: list[str] | None = None, setup: Any = None) -> int:
    """Entry point of the ``deployer`` command; returns the exit status. ``setup`` is
    called with the Session before the scripts run (a tool adding a tick hook, say)."""
    p = _parser()
    args = p.parse_args(argv)
    if args.version:
        from . import __version__
        print(f"deployer {__version__}")
        return 0
    if args.list_scripts:
        from .scripts import installed_scripts
        print("\n".join(installed_scripts()) or "no installed scripts")
        return 0
    _name_first(p, args)
    _validate(p, args)
    level = logging.DEBUG if args.debug else logging.WARNING if args.quiet else logging.INFO
    if args.log_level is not None:
        level = args.log_level
    logging.basicConfig(level=level,
                        format="[%(name)s] %(levelname)s: %(message)s" if args.debug else "[deployer] %(message)s")
    # also where logging was set up before (an embedding program, pytest); restored after
    saved = log.level
    log.setLevel(level)
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if _main_thread() else None
    try:
        return _main(args, setup)
    finally:
        log.setLevel(saved)
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main_thread() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()


def _main(args: argparse.Namespace, setup: Any = None) -> int:
    scripts = [*args.scripts, *args.more_scripts]
    if not scripts and not args.interactive:
        print("deployer: no script given (see deployer --help)", file=sys.stderr)
        return 2
    from .script.errors import ScriptError
    session = Session(args.DeployerName or "Deployer", seed=args.seed, realtime=args.realtime,
                      jit=False if args.no_jit else None, wait_duration=args.duration)
    if args.profile is not None:
        session.engine.start_profile()
    if not args.quiet:
        session.progress = Progress
    if setup is not None:
        setup(session)
    interrupted: KeyboardInterrupt | None = None
    try:
        for item in args.set:
            target, _, value = item.partition("=")
            session.set(target, parse_value(value))
        for t, stmt in args.at:
            session.at(float(t), stmt)
        if args.record:
            session.on_run.append(lambda: _start_recording(session, args))
        live = args.interactive and args.realtime
        for path in scripts:
            session.load(path)
            if session.waiting and not live:   # as OCL: a script's waitForInterrupt() runs it there
                session.run(args.duration)
                if isinstance(session.engine.interrupted, Terminated):
                    break                      # SIGTERM ends the command, not only the run
        if args.interactive and not isinstance(session.engine.interrupted, Terminated):
            from .console import Console
            # on the wall clock the deployment runs while the console reads (TaskBrowser),
            # and what the scripts say after their wait runs when it quits; on the simulated
            # clock it waits for `run SECONDS`
            if live:
                session.progress = None        # a bar would draw over the prompt
            Console(session, live=live).loop()
        elif not session.ran:
            if args.duration is None and not any(c.activity.period > 0 for c in session.engine.components.values()):
                log.info("nothing periodic to run")
            else:
                session.run(args.duration)
    except ScriptError as exc:
        print(str(exc), file=sys.stderr)
        return _fail(session, args, 1 if session.ran else 2)   # after the run: it did run
    except DeployerError as exc:
        print(f"deployer: {exc}", file=sys.stderr)
        return _fail(session, args, 1 if session.ran else 2)
    except KeyboardInterrupt as exc:
        interrupted = exc
    try:
        with _signals_held():
            session.close()
    except DeployerError as exc:   # the record's last rows could not be written
        print(f"deployer: {exc}", file=sys.stderr)
        return 1
    report(session, args)
    interrupted = interrupted or session.engine.interrupted
    if interrupted is not None:
        print("terminated (SIGTERM)" if isinstance(interrupted, Terminated) else "interrupted", file=sys.stderr)
        return 143 if isinstance(interrupted, Terminated) else 130
    if session.failures:
        print(f"deployer: {len(session.failures)} scheduled statement(s) failed:", file=sys.stderr)
        for t, stmt, msg in session.failures:
            print(f"  t={t:.4f} s: {stmt}: {msg}", file=sys.stderr)
    return 1 if session.engine.exceptions or session.failures else 0


def _fail(session: Session, args: argparse.Namespace, status: int) -> int:
    try:
        with _signals_held():
            session.close()
    except Exception as exc:  # already failing: say it, keep the first error's status
        print(f"deployer: while shutting down: {exc}", file=sys.stderr)
    if args.debug:
        raise
    return status


def _start_recording(session: Session, args: argparse.Namespace) -> None:
    if not session.records:   # at the first run: the scripts have made the ports by then
        session.record_to(args.record, args.ports.split(",") if args.ports else None, args.record_period)


def report(session: Session, args: argparse.Namespace) -> None:
    """What the run did: time, real-time factor, jitter, profile, the files written."""
    engine = session.engine
    sim = engine.now()
    if session.wall > 0 and not args.quiet:
        log.info("simulated %.3f s in %.3f s wall (%.1f x real time)", sim, session.wall, sim / session.wall)
    if engine.clock.realtime:
        print(engine.clock.report())
    if engine.profile is not None:
        print(engine.profile.report(args.profile, engine.clock.dt))
    for rec in session.records:
        log.info("recorded %d rows to %s", rec.log.rows, rec.log.path)
    written = describe_written(engine)
    if written and not args.quiet:
        log.info("wrote %s", "; ".join(written))
    for t, comp, msg in engine.exceptions:
        print(f"component {comp} failed at t={t:.4f} s: {msg}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
