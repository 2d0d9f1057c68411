"""SERGIO's own components (SERGIOCUSTOM::...), for the torso: importing registers them."""
from . import conversion_spindle_angle, init_calipher_to_spindle, torso_feed_forward  # noqa: F401
from . import torso_kinematics  # noqa: F401
