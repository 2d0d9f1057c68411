"""An interactive console in the spirit of the Orocos TaskBrowser."""
from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Any, TextIO

from .core.component import TaskContext
from .core.errors import DeployerError
from .core.ports import Port
from .core.recorder import port_sample

if TYPE_CHECKING:
    from .session import Session

HELP = """commands:
  ls [Comp]        list components, or one component's interface and values
  cd Comp | cd ..  enter a component: bare names then resolve inside it
  run SECONDS      advance the activities (simulated time)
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
    """Read-eval-print loop over the deployer's script interpreter."""

    def __init__(self, session: "Session", stdin: TextIO | None = None, stdout: TextIO | None = None) -> None:
        self.session = session
        self.cwd: TaskContext | None = None
        self.stdin = stdin or sys.stdin
        self.stdout = stdout or sys.stdout

    def say(self, text: str) -> None:
        print(text, file=self.stdout)

    def loop(self) -> None:
        """Read commands until quit or end of input."""
        self.say(f"{self.session.deployer.name} console; 'help' for help")
        while True:
            prompt = f"{self.cwd.name if self.cwd else self.session.deployer.name} [t={self.session.engine.now():.3f}]> "
            if self.stdin is sys.stdin and sys.stdin.isatty():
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
            elif word == "ls":
                self.ls(rest)
            elif word == "cd":
                self.cwd = None if rest in ("", "..") else self.session.deployer.get_component(rest)
            elif word == "time":
                self.say(f"{self.session.engine.now():.6f} s")
            elif word == "run":
                self.session.run(float(rest or "1"))
            else:
                self.statement(line)
        except (DeployerError, ValueError) as exc:
            self.say(str(exc))
        return True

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
