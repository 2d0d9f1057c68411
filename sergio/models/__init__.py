"""Physical models of SERGIO for the simulated bus: the mecanum base and the lead-screw torso.

Both follow the bus's plant interface (``blocks/sim/plants.py``): built as
``Class(params_path, rng, overrides)`` from ``sergio/params/<name>.yaml``, torques in
at the motor shafts, motor angles out. See ``docs/sergio-models.md``.
"""
from sergio.models.base import MecanumBase
from sergio.models.params import ParameterError, Params, load_params
from sergio.models.torso import Torso

__all__ = ["MecanumBase", "Torso", "ParameterError", "Params", "load_params"]
