"""An interactive console in the spirit of the Orocos TaskBrowser."""
from __future__ import annotations

import sys
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from .core.component import TaskContext
from .core.errors import DeployerError
from .core.ports import Port
from .core.recorder import port_sample

if TYPE_CHECKING:
    from .session import Session

COMMANDS = ("ls", "cd", "run", "time", "help", "quit")

HELP = """commands:
  ls [Comp]        list components, or one component's interface and values
  cd Comp | cd ..  enter a component: bare names then resolve inside it
  run SECONDS      advance the activities (simulated time; live, they run anyway)
  time             the current time
  help, quit       this text; leave (components are stopped and cleaned up)
anything else is a script statement: Comp.prop = 3, Comp.start(), Comp.port, print.ln("x")"""


def describe_component(comp: TaskContext) -> str:
    """The TaskBrowser's view of one component, from its declared interface."""
    lines = [f"Component {comp.name} ({comp.type_name}), state {comp.state.name}",
             f"  activity: {comp.activity.describe() if comp.activity else 'none'}"]
    if comp.exception_message:
        lines.append(f"  exception: {comp.exception_message}")

    def section(title: str, rows: list[str]) -> None:
        if rows:
            lines.append(f"  {title}:")
            lines.extend(f"    {r}" for r in rows)

    section("properties", [f"{s.type:8s} {n} = {_show(s.get())}" + (f" [{s.decl.unit}]" if s.decl.unit else "")
                           + (f"   // {s.decl.doc}" if s.decl.doc else "")
                           for n, s in comp.properties.items()])
    section("ports", [_port_line(p) for p in comp.all_ports()])
    section("operations", [op.signature() + (f"   // {op.doc}" if op.doc else "")
                           for op in comp.operations.values()])
    section("services", list(comp.services))
    section("peers", list(comp.peers))
    return "\n".join(lines)


def _port_line(p: Port) -> str:
    kind = "in (event)" if getattr(p, "event", False) else p.direction
    conn = "connected" if p.connected() else "not connected"
    return f"{kind:10s} {p.type} {p.path} ({conn}) = {_show(port_sample(p))}"


def _show(v: Any) -> str:
    if hasattr(v, "tolist"):
        v = v.tolist()
    text = repr(v)
    return text if len(text) < 80 else text[:77] + "..."


class Console:
    """Read-eval-print loop over the deployer's script interpreter.

    ``live``: the deployment runs in a thread of its own (``deployer -i --realtime``)
    while the console inspects it; each command runs between two ticks, in the engine's
    thread (``Engine.call_soon``), so a reading is never torn by a tick half done.
    """

    #: Wait this long (wall seconds) for the engine to run a command before giving up.
    TIMEOUT_S = 10.0

    def __init__(self, session: "Session", stdin: TextIO | None = None, stdout: TextIO | None = None,
                 live: bool = False) -> None:
        self.session = session
        self.cwd: TaskContext | None = None
        self.stdin = stdin or sys.stdin
        self.stdout = stdout or sys.stdout
        self.live = live
        self._runner: threading.Thread | None = None
        self._run_error: BaseException | None = None
        self._said_stopped = False

    def say(self, text: str) -> None:
        print(text, file=self.stdout)

    def loop(self) -> None:
        """Read commands until quit or end of input."""
        name = self.session.deployer.name
        self.say(f"{name} console; 'help' for help" + ("; the deployment runs meanwhile" if self.live else ""))
        interactive = self.stdin is sys.stdin and sys.stdin.isatty()
        if interactive:
            _readline(self)
        if self.live:
            self._start_live()
        try:
            while True:
                self._say_if_stopped()
                prompt = f"{self.cwd.name if self.cwd else name} [t={self.session.engine.now():.3f}]> "
                if interactive:
                    try:
                        line = input(prompt)
                    except EOFError:
                        break
                else:
                    line = self.stdin.readline()
                    if not line:
                        break
                if not self.handle(line.strip()):
                    break
        finally:   # Ctrl-C or SIGTERM: the deployment is stopped, the command says how it ended
            self._stop_live()

    # -- the live deployment -------------------------------------------------------------
    def _start_live(self) -> None:
        def run() -> None:
            try:
                self.session.run(None)
            except BaseException as exc:   # shown when the console ends
                self._run_error = exc
        self._runner = threading.Thread(target=run, name="deployment", daemon=True)
        self._runner.start()

    def _say_if_stopped(self) -> None:
        """Say it once when the live deployment ended by itself (finished, failed)."""
        runner = self._runner
        if runner is not None and not runner.is_alive() and not self._said_stopped:
            self._said_stopped = True
            why = self._run_error or self.session.engine.finish_reason
            self.say(f"the deployment stopped: {why}")

    def _stop_live(self) -> None:
        if self._runner is None:
            return
        self.session.engine.request_finish("console", "quit")
        self._runner.join(timeout=self.TIMEOUT_S)
        self._runner = None
        if self._run_error is not None and not isinstance(self._run_error, KeyboardInterrupt):
            raise self._run_error

    def _in_engine(self, fn: Any) -> None:
        """Run ``fn`` between two ticks when live (now otherwise); errors come back here."""
        if self._runner is None or not self._runner.is_alive():
            fn()
            return
        done = threading.Event()
        box: list[BaseException] = []

        def call() -> None:
            try:
                fn()
            except BaseException as exc:
                box.append(exc)
            finally:
                done.set()
        self.session.engine.call_soon(call)
        if not done.wait(self.TIMEOUT_S):
            raise DeployerError("the deployment did not reach its next tick within "
                                f"{self.TIMEOUT_S:g} s")
        if box:
            raise box[0]

    # -- commands --------------------------------------------------------------------------
    def handle(self, line: str) -> bool:
        """Execute one console line; False to quit."""
        if not line:
            return True
        word, _, rest = line.partition(" ")
        rest = rest.strip()
        try:
            if word in ("quit", "exit"):
                return False
            if word == "help":
                self.say(HELP)
            elif word == "cd":
                self.cwd = None if rest in ("", "..") else self.session.deployer.get_component(rest)
            elif word == "time":
                self.say(f"{self.session.engine.now():.6f} s")
            elif word == "run":
                if self.live:
                    self.say("the deployment runs live already (quit ends it)")
                else:
                    self.session.run(float(rest or "1"))
            elif word == "ls":
                self._in_engine(lambda: self.ls(rest))
            else:
                self._in_engine(lambda: self.statement(line))
        except (DeployerError, ValueError) as exc:
            self.say(str(exc))
        return True

    def completions(self, text: str) -> list[str]:
        """What ``text`` may complete to: commands, component names, and after ``Comp.``
        the component's ports, properties, operations and services."""
        deployer = self.session.deployer
        if "." not in text:
            names = [*COMMANDS, *self.session.engine.components, *deployer.operations,
                     *self.session.interpreter.builtins]
            if self.cwd is not None:
                names += list(self.cwd.member_names())
            return sorted({n for n in names if n.startswith(text)})
        head, _, tail = text.rpartition(".")
        try:
            obj: Any = deployer.get_component(head.split(".")[0])
            for part in head.split(".")[1:]:
                obj = obj.services[part]
        except (DeployerError, KeyError):
            return []
        return sorted(f"{head}.{m}" for m in set(obj.member_names()) if m.startswith(tail))

    def ls(self, name: str) -> None:
        if name or self.cwd is not None:
            self.say(describe_component(self.session.deployer.get_component(name) if name else self.cwd))
            return
        for comp in self.session.engine.components.values():
            act = comp.activity.describe() if comp.activity else ""
            self.say(f"  {comp.name:24s} {comp.type_name:36s} {comp.state.name:14s} {act}")

    def statement(self, line: str) -> None:
        text = line
        if self.cwd is not None and not line.startswith(self.cwd.name + "."):
            head = line.split("(")[0].split("=")[0].split(".")[0].strip()
            if head in self.cwd.member_names():
                text = f"{self.cwd.name}.{line}"
        value = self.session.statement(text)
        if isinstance(value, Port):
            self.say(f"{value.full_name} = {_show(port_sample(value))}")
        elif value is not None:
            self.say(_show(value))


HISTORY = Path.home() / ".deployer_history"


def _readline(console: Console) -> None:
    """History across sessions and tab completion of names, where readline exists."""
    try:
        import readline
    except ImportError:   # not on every platform
        return
    try:
        readline.read_history_file(HISTORY)
    except OSError:
        pass
    import atexit

    def save() -> None:
        try:
            readline.set_history_length(1000)
            readline.write_history_file(HISTORY)
        except OSError:
            pass
    atexit.register(save)
    matches: list[str] = []

    def complete(text: str, state: int) -> str | None:
        nonlocal matches
        if state == 0:
            matches = console.completions(text)
        return matches[state] if state < len(matches) else None
    readline.set_completer_delims(" \t\n()=,\"'")
    readline.set_completer(complete)
    readline.parse_and_bind("tab: complete")
