"""The simulated EtherCAT bus behind ``soem_master::SoemMasterComponent``: slave
emulation (TUeES030, EL2008, a Dynamixel bridge stand-in), process-data delay and loss,
fault injection, and the built-in stand-in plant. Not a component family: it registers
no component types."""
from .bus import SimBus
from .faults import BUS_KINDS, PLANT_KINDS, Fault, FaultError
from .plants import InertiaPlant, PlantError, build_plant
from .spec import BusSpec, BusSpecError, load_bus_spec, parse_bus_spec

__all__ = ["SimBus", "BUS_KINDS", "PLANT_KINDS", "Fault", "FaultError", "InertiaPlant", "PlantError",
           "build_plant", "BusSpec", "BusSpecError", "load_bus_spec", "parse_bus_spec"]
