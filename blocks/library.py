"""The TU/e component library: importing this module registers every component type."""
from importlib import import_module

#: One subpackage per family; each imports its component modules in its __init__.
FAMILIES = ("sources", "math", "filters", "soem", "supervisory", "ros", "signal", "soem_master")

for _family in FAMILIES:
    try:
        import_module(f"blocks.{_family}")
    except ModuleNotFoundError as _exc:  # a family still being written is simply absent
        if _exc.name != f"blocks.{_family}":
            raise
