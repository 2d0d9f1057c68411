"""An in-process topic bus standing in for ROS topics (``stream(port, ros.topic(name))``)."""
from __future__ import annotations

from typing import Any

from .errors import ConnectionError_
from .ports import ConnPolicy, InputPort, OutputPort, Port, connect


class _TopicEnd:
    """Owner stand-in so a topic's port names itself in messages."""

    def __init__(self, name: str) -> None:
        self.name = f"topic {name}"


class Topic:
    """One named topic: publishers' samples reach every subscribed input port."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.type: str | None = None
        self.port: OutputPort | None = None
        self.publishers: list[OutputPort] = []

    def _bind_type(self, type_name: str) -> OutputPort:
        if self.port is None:
            self.type = type_name
            self.port = OutputPort("pub", type_name, _TopicEnd(self.name))  # type: ignore[arg-type]
        elif type_name != self.type:
            raise ConnectionError_(f"topic {self.name} carries {self.type}, not {type_name}")
        return self.port

    def push(self, sample: Any) -> None:
        """Publish one sample (what a streamed output port does on write)."""
        if self.port is not None:
            self.port.write(sample)

    @property
    def subscribers(self) -> list[InputPort]:
        """Input ports streamed from this topic."""
        return [ch.input for ch in self.port.channels] if self.port else []


class TopicBus:
    """All topics of one deployer."""

    def __init__(self) -> None:
        self.topics: dict[str, Topic] = {}

    def topic(self, name: str) -> Topic:
        """The topic ``name``, created on first use."""
        if name not in self.topics:
            self.topics[name] = Topic(name)
        return self.topics[name]

    def stream(self, port: Port, name: str, policy: ConnPolicy | None = None) -> None:
        """Bind a port to a topic: an output publishes to it, an input subscribes."""
        topic = self.topic(name)
        hub = topic._bind_type(port.type)
        if isinstance(port, OutputPort):
            if topic not in port.sinks:
                port.sinks.append(topic)
                topic.publishers.append(port)
        else:
            connect(hub, port, policy or ConnPolicy())

    def publish(self, name: str, sample: Any) -> None:
        """Publish from outside any component (tests, the console, an operator)."""
        topic = self.topic(name)
        if topic.port is None:
            raise ConnectionError_(f"topic {name} has no subscriber or publisher yet")
        topic.push(sample)
