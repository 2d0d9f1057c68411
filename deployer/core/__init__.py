"""The runtime core: types, ports, properties, operations, components, activities, engine."""
from .activity import Activity
from .component import TaskContext
from .engine import Engine
from .errors import (ConnectionError_, DeployerError, LifecycleError, LookupFailed,
                     PropertyTypeError, ScheduleError)
from .lifecycle import State
from .operations import operation
from .ports import (ConnPolicy, FlowStatus, Input, InputPort, NewData, NoData, OldData, Output,
                    OutputPort, connect)
from .properties import Property
from .registry import component, component_type, component_types

__all__ = [
    "Activity", "TaskContext", "Engine", "ConnectionError_", "DeployerError", "LifecycleError",
    "LookupFailed", "PropertyTypeError", "ScheduleError", "State", "operation", "ConnPolicy",
    "FlowStatus", "Input", "InputPort", "NewData", "NoData", "OldData", "Output", "OutputPort",
    "connect", "Property", "component", "component_type", "component_types",
]
