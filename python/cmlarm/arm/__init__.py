"""The arm: its specification (presets, spec files), its kinematics, the rotating base of a 3D arm, the
controller's factory (:func:`make_controller`, the factorizer methods) and the 3D arm (:class:`Arm3D`)."""

from .controller import BASE_STATES, FACTORIZE_METHODS, METHODS, REACH_DEFAULTS, make_controller, reach_factorize_config
from .arm3d import Arm3D

__all__ = ["Arm3D", "BASE_STATES", "FACTORIZE_METHODS", "METHODS", "REACH_DEFAULTS", "make_controller",
           "reach_factorize_config"]
