"""The SERGIO deployer: an Orocos-RTT-like runtime for deployment scripts.

``Session`` runs a deployment from Python (the ``deployer`` command uses it too);
``deployer.testing`` is the harness for testing one component.
"""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("sergio-deployer")
except PackageNotFoundError:  # a checkout that was never installed
    __version__ = "0+unknown"


def __getattr__(name: str):  # Session imports the script interpreter: only when asked for
    if name in ("Session", "RunLog"):
        from . import session
        return getattr(session, name)
    raise AttributeError(f"module 'deployer' has no attribute {name!r}")


__all__ = ["Session", "RunLog", "__version__"]
