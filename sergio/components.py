"""SERGIO's own component types (SERGIOCUSTOM::...): importing this registers them."""
from importlib import import_module

for _module in ("sergio.custom", "sergio.trajectories"):
    try:
        import_module(_module)
    except ModuleNotFoundError as _exc:
        if _exc.name != _module:
            raise
