"""SERGIO's default simulated EtherCAT bus (announced to the SOEM master through the
entry point ``deployer.simulated_buses: default = "sergio.bus:DEFAULT_BUS"``)."""
from pathlib import Path

#: Path of the bus description the simulated SOEM master uses when ``Soem.bus`` is empty.
DEFAULT_BUS = str(Path(__file__).with_name("bus.yaml"))
