"""SERGIO's own diagnosis modes, ``diagnose torso`` and ``diagnose base``: the generic axis
diagnosis (validate/) and a model of the mecanum base applied to deployer logs of SERGIO,
with its bus's actuator chain. They register as entry points of ``diagnose.modes``
(modes.py)."""
