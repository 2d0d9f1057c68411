"""A tiny fake deployer for the script tests: a TaskContext whose operations are the verbs."""
from __future__ import annotations

from typing import Any

import pytest

from deployer.core.component import TaskContext
from deployer.core.errors import LifecycleError, LookupFailed
from deployer.core.operations import operation
from deployer.core.ports import ConnPolicy, Input, Output, connect
from deployer.core.properties import Property
from deployer.script import Interpreter, to_string


class Gain(TaskContext):
    """A gain with an array property checked at configure."""
    type_name = "TEST::Gain"
    vectorsize = Property("int", 1, "vector size")
    gain = Property("array", [1.0], "gain per element")
    Nj = Property("int", 0, "joints", aliases=("NJ",))
    names = Property("strings", [], "names")
    label = Property("string", "", "label")
    in_ = Input("doubles", event=True)
    out = Output("doubles")

    def configure_hook(self) -> bool:
        self.require(len(self.gain) == self.vectorsize,
                     f"gain has {len(self.gain)} entries, vectorsize is {self.vectorsize}")
        return True


class Bus(TaskContext):
    """A bus exposing a nested service per slave after configure."""
    type_name = "TEST::Bus"
    ifname = Property("string", "eth0", "interface")

    def configure_hook(self) -> bool:
        slave = self.provides("Slave_1001")
        slave.add_output("encoder1", "doubles")
        slave.add_input("analogOuts", "doubles")
        return True


class Supervisor(TaskContext):
    """Operations with arguments, one that raises a Python error."""
    type_name = "TEST::Supervisor"

    def __init__(self, name: str) -> None:
        self.parts: list[tuple] = []
        super().__init__(name)

    @operation(name="AddBodyPart")
    def add_body_part(self, nr: int, name: str, homeable: bool, homingmandatory: bool,
                      resettable: bool) -> bool:
        """Register a body part."""
        self.parts.append((nr, name, homeable, homingmandatory, resettable))
        return True

    @operation(name="Refuse")
    def refuse(self) -> bool:
        """Fail with a reason."""
        self.last_error = "no body parts"
        return False

    @operation(name="Crash")
    def crash(self) -> bool:
        """A bug in a component."""
        return {}["missing"]

    @operation(name="Echo")
    def echo(self, value: Any) -> Any:
        """Return the argument."""
        return value


TYPES = {c.type_name: c for c in (Gain, Bus, Supervisor)}


class FakeDeployer(TaskContext):
    """The deployer component: its operations are the script verbs."""
    type_name = "OCL::DeploymentComponent"

    def __init__(self, name: str = "HARDWARE") -> None:
        super().__init__(name)
        self.log: list[tuple] = []
        self.printed: list[str] = []
        self.activities: dict[str, tuple] = {}
        self.streams: list[tuple] = []
        self.env: dict[str, str] = {}
        for verb in ("loadComponent", "setActivity", "connect", "stream", "addPeer",
                     "loadService", "import", "require"):
            self.add_operation(verb, getattr(self, "op_" + verb))

    def find(self, name: str) -> TaskContext:
        if name == self.name:
            return self
        if name not in self.peers:
            raise LookupFailed(f"no component '{name}'")
        return self.peers[name]

    def op_loadComponent(self, name: str, type: str) -> bool:
        if type not in TYPES:
            self.last_error = f"unknown component type '{type}'"
            return False
        self.peers[name] = TYPES[type](name)
        return True

    def op_setActivity(self, name: str, period: float, priority: int, scheduler: int) -> bool:
        self.find(name)
        self.activities[name] = (period, priority, scheduler)
        return True

    def find_port(self, path: str):  # "Comp.port" or "Comp.service.port"
        comp, *rest = path.split(".")
        svc: Any = self.find(comp)
        for seg in rest[:-1]:
            svc = svc.services[seg]
        return svc.port(rest[-1])

    def op_connect(self, a: str, b: str, policy: ConnPolicy) -> bool:
        connect(self.find_port(a), self.find_port(b), policy)
        self.log.append(("connect", a, b, policy))
        return True

    def op_stream(self, port: str, topic: Any) -> bool:
        self.streams.append((port, topic))
        return True

    def op_addPeer(self, a: str, b: str) -> bool:
        self.find(a).peers[b] = self.find(b)
        return True

    def op_loadService(self, comp: str, service: str) -> bool:
        target = self.find(comp)
        svc = target.provides(service)
        if service == "os":
            svc.add_operation("setenv", lambda name, value: self.env.__setitem__(name, value) or True)
            svc.add_operation("getenv", lambda name: self.env.get(name, ""))
        elif service == "marshalling":
            svc.add_operation("loadProperties", lambda f: self.log.append(("load", comp, f)) or True)
        return True

    def op_import(self, package: str) -> bool:
        self.log.append(("import", package))
        if package == "rtt_ros":
            ros = self.provides("ros")
            ros.add_operation("import", lambda p: self.log.append(("ros.import", p)) or True)
            ros.add_operation("topic", lambda name: ("topic", name))
        return True

    def op_require(self, service: str) -> bool:
        if service == "print":
            svc = self.provides("print")
            svc.add_operation("ln", lambda *a: self.printed.append("".join(to_string(x) for x in a)))
        return True


@pytest.fixture
def deployer() -> FakeDeployer:
    """A fresh fake deployer."""
    return FakeDeployer()


@pytest.fixture
def interp(deployer: FakeDeployer) -> Interpreter:
    """An interpreter on the fake deployer; waitForInterrupt counts calls."""
    it = Interpreter(deployer, on_wait=lambda: deployer.log.append(("wait",)))
    return it


@pytest.fixture
def run(interp: Interpreter):
    """Run script text as file ``t.ops`` in the shared interpreter."""
    def _run(text: str, filename: str = "t.ops") -> Interpreter:
        interp.run_text(text, filename)
        return interp
    return _run


@pytest.fixture
def fails(interp: Interpreter):
    """Run script text that must fail; return the ScriptError."""
    from deployer.script import ScriptError

    def _fails(text: str, filename: str = "t.ops") -> ScriptError:
        with pytest.raises(ScriptError) as info:
            interp.run_text(text, filename)
        return info.value
    return _fails


@pytest.fixture
def make_interp():
    """A factory of fresh interpreters (for property tests, where fixtures cannot be reused)."""
    def _make(max_iterations: int = 200) -> Interpreter:
        it = Interpreter(FakeDeployer(), on_wait=lambda: None)
        it.max_iterations = max_iterations
        return it
    return _make
