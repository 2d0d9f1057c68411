"""The `diagnose` modes of this checkout, also when the installed metadata predates them.

An editable install records the entry points of pyproject.toml when it is made; one
made before the ``diagnose.modes`` group existed does not announce the SERGIO modes.
They are then named through ``DIAGNOSE_MODES`` (validate/cli.py), from pyproject.toml,
so that the tests run the checkout's own registration.
"""
import os
import tomllib
from importlib.metadata import entry_points
from pathlib import Path

from validate.cli import ENVIRONMENT, GROUP

if not entry_points(group=GROUP) and ENVIRONMENT not in os.environ:
    _project = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())
    _declared = _project["project"]["entry-points"][GROUP]
    os.environ[ENVIRONMENT] = ",".join(f"{k}={v}" for k, v in _declared.items())
