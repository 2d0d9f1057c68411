"""The SERGIO deployer: an Orocos-RTT-like runtime for deployment scripts.

``Session`` runs a deployment from Python (the ``deployer`` command uses it too);
``deployer.testing`` is the harness for testing one component.
"""


def __getattr__(name: str):  # each only when asked for: Session imports the interpreter
    if name in ("Session", "RunLog"):
        from . import session
        return getattr(session, name)
    if name == "__version__":   # reading the installed metadata costs milliseconds
        from importlib.metadata import PackageNotFoundError, version
        try:
            return version("sergio-deployer")
        except PackageNotFoundError:  # a checkout that was never installed
            return "0+unknown"
    raise AttributeError(f"module 'deployer' has no attribute {name!r}")


__all__ = ["Session", "RunLog", "__version__"]
