"""cmlarm: move a multi-jointed robot arm to a target point with no inverse kinematics.

Targets are encoded as phasor hypervectors by fractional power encoding (FPE), factorized into one
angle state per segment, and each segment's cognitive map learner (CML) plans its way there.
The numerical core is C++ (``cmlarm._core``); this package re-exports it.

Hypervectors are numpy arrays: one vector is ``(d,)``, a set of vectors is ``(N, d)`` (rows are
vectors, as in numpy and torchhd). complex64 is the default dtype; the array functions also take
complex128, the CMLs, codebooks and the arm are complex64 only.
"""

from . import _core
from ._core import *  # noqa: F401,F403  (every public name of the compiled core; typed in _core.pyi)

__version__ = _core.__version__  # the CMake project version, the package metadata's too

from .arm import Arm3D, Reach, make_controller  # noqa: E402  (the Python layer: one reach record, the 3D arm)

__all__ = [name for name in dir(_core) if not name.startswith("_")] + ["Arm3D", "Reach", "make_controller"]
