"""The SOEM EtherCAT master family: ``soem_master::SoemMasterComponent``."""
from . import soem_master_component  # noqa: F401  (registers the component type)
