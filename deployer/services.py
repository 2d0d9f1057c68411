"""Services a script can load: ``os``, ``print``, ``marshalling`` and ``ros``."""
from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from . import marshalling
from .core.component import TaskContext
from .core.ports import ConnPolicy
from .core.service import Service

if TYPE_CHECKING:
    from .deployment import Deployer

ROS_TRANSPORT = 3  # the transport id rtt_roscomm uses


from .script.values import to_string as _fmt  # the scripts' own number formatting


def os_service(owner: TaskContext, deployer: "Deployer") -> Service:
    """``os.setenv``/``os.getenv``, on a copy of the environment shared by all scripts."""
    s = Service("os", owner, "os")
    env = deployer.environment
    s.add_operation("setenv", lambda name, value: env.__setitem__(str(name), _fmt(value)) or True,
                    "set a variable shared by every script of this deployer")
    s.add_operation("getenv", lambda name: env.get(str(name), ""), "read a variable ('' if unset)")
    s.add_operation("isenv", lambda name: str(name) in env, "true when the variable is set")
    return s


def print_service(owner: TaskContext, deployer: "Deployer") -> Service:
    """``print.ln(...)`` writes its arguments, concatenated, to standard output."""
    s = Service("print", owner, "print")

    def ln(*args: Any) -> bool:
        deployer.out("".join(_fmt(a) for a in args))
        return True
    s.add_operation("ln", ln, "print a line")
    s.add_operation("log", ln, "print a line")
    return s


def marshalling_service(owner: TaskContext, deployer: "Deployer") -> Service:
    """Property files for one component: ``.cpf`` XML as Orocos writes them, or YAML."""
    s = Service("marshalling", owner, "marshalling")

    def path(p: str) -> Path:
        return deployer.resolve_path(p)

    def load(p: str) -> bool:
        marshalling.apply(owner, marshalling.read_file(path(p)), create=True, path=path(p))
        return True

    def update(p: str) -> bool:
        marshalling.apply(owner, marshalling.read_file(path(p)), create=False, path=path(p))
        return True

    def write(p: str) -> bool:
        marshalling.write_file(owner, path(p))
        return True
    for name, fn, doc in [("loadProperties", load, "read properties, creating unknown ones"),
                          ("updateProperties", update, "read properties; unknown names are an error"),
                          ("readProperties", update, "as updateProperties"),
                          ("writeProperties", write, "write every property to a file"),
                          ("storeProperties", write, "as writeProperties"),
                          ("updateFile", write, "as writeProperties")]:
        s.add_operation(name, fn, doc)
    return s


def ros_service(owner: TaskContext, deployer: "Deployer") -> Service:
    """``ros.import``, ``ros.topic`` and friends, bound to the in-process topic bus."""
    s = Service("ros", owner, "ros")

    def topic(name: str) -> ConnPolicy:
        return ConnPolicy(type=ConnPolicy.DATA, transport=ROS_TRANSPORT, name_id=str(name))

    def topic_buffer(name: str, size: int) -> ConnPolicy:
        return ConnPolicy(type=ConnPolicy.BUFFER, size=int(size), transport=ROS_TRANSPORT, name_id=str(name))
    s.add_operation("import", deployer.import_package, "import a package's component types")
    s.add_operation("topic", topic, "a connection policy naming a topic")
    s.add_operation("topicLatched", lambda name: ConnPolicy(type=ConnPolicy.DATA, init=True,
                                                            transport=ROS_TRANSPORT, name_id=str(name)))
    s.add_operation("topicBuffer", topic_buffer, "a buffered connection policy naming a topic")
    return s


SERVICES: dict[str, Callable[[TaskContext, "Deployer"], Service]] = {
    "os": os_service, "print": print_service, "marshalling": marshalling_service, "ros": ros_service,
}
