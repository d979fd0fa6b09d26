"""cmlarm: move a multi-jointed robot arm to a target point with no inverse kinematics.

Targets are encoded as phasor hypervectors by fractional power encoding (FPE), factorized into one
angle state per segment, and each segment's cognitive map learner (CML) plans its way there.
The numerical core is C++ (``cmlarm._core``); this package names its public part, and adds the 3D arm,
the reach record and the spec helpers. The lab (experiments, reproduction, comparison) is
``cmlarm.lab``, which this package never imports.

Hypervectors are numpy arrays: one vector is ``(d,)``, a set of vectors is ``(N, d)`` (rows are
vectors, as in numpy and torchhd). complex64 is the default dtype; the array functions also take
complex128, the CMLs, codebooks and the arm are complex64 only.
"""

from . import _core
from ._core import (
    ACCEPTANCES,
    ORDERS,
    PROJECTIONS,
    Arm,
    ArmSpec,
    Bounds,
    Cml,
    Codebooks,
    Controller,
    Encoder,
    Candidate,
    ExhaustiveResult,
    FactorizeConfig,
    FactorizeResult,
    Follow,
    LocalSearchConfig,
    LocalSearchResult,
    Match,
    Plan,
    PlanConfig,
    ReachConfig,
    ReachResult,
    ReachStatus,
    TrackConfig,
    TrackResult,
    Rng,
    RotatingBase,
    BaseAim,
    BaseSplit,
    Segment,
    Scene,
    Shape,
    sample_step,
    MAX_TARGET_DISTANCE,
    bfs_hops,
    bind,
    bundle,
    circular_cml,
    circular_states,
    circular_step,
    cleanup,
    closest_configuration,
    exhaustive_search,
    factorize,
    factorize_batch,
    factorize_solutions,
    largest_step,
    learn_cml,
    local_search,
    linear_cml,
    linear_edges,
    normalize,
    preset,
    preset_names,
    random_connected_graph,
    random_phasors,
    range_angles,
    ring_angles,
    ring_cml,
    ring_edges,
    segment_cml,
    similarity,
    similarity_all,
    similarity_magnitude,
    state_steps,
    unbind,
)
from .arm.controller import FACTORIZE_METHODS, METHODS, make_controller, reach_factorize_config
from .arm.arm3d import Arm3D
from .records import Reach
from .scenes.spatial import Box3D, Scene3D, Sphere
from .arm.spec import arm_spec, preset_record, spec_from_record, spec_record
from .robots.models import robot
from .robots.urdf_arm import from_urdf

__version__ = _core.__version__  # the CMake project version, the package metadata's too

__all__ = [
    "__version__",
    # hypervectors (Sec. II)
    "Rng",
    "random_phasors",
    "bind",
    "unbind",
    "bundle",
    "normalize",
    "similarity",
    "similarity_magnitude",
    "similarity_all",
    "Match",
    "cleanup",
    # the fractional power encoder (Eq. 7-8, 20) and circular encoding (Eq. 21-24)
    "Encoder",
    "circular_states",
    "circular_step",
    # cognitive map learners (Eq. 3-4)
    "Cml",
    "Plan",
    "PlanConfig",
    "ring_cml",
    "linear_cml",
    "segment_cml",
    "circular_cml",
    "learn_cml",
    "ring_edges",
    "linear_edges",
    "random_connected_graph",
    "bfs_hops",
    "ring_angles",
    "range_angles",
    # factorization (Eq. 16, 19) and the exhaustive reference
    "Codebooks",
    "FactorizeConfig",
    "FactorizeResult",
    "ExhaustiveResult",
    "FACTORIZE_METHODS",
    "ORDERS",
    "PROJECTIONS",
    "ACCEPTANCES",
    "factorize",
    "factorize_batch",
    "factorize_solutions",
    "exhaustive_search",
    "closest_configuration",
    # the local factorization: the fewest state steps from a configuration (the tracking tick's search)
    "LocalSearchConfig",
    "LocalSearchResult",
    "Candidate",
    "local_search",
    "state_steps",
    "largest_step",
    # the arm and its specification
    "Segment",
    "ArmSpec",
    "Bounds",
    "Arm",
    "preset",
    "preset_names",
    "arm_spec",
    "spec_from_record",
    "spec_record",
    "preset_record",
    # the controller, its reach record, the 3D arm (Sec. III.E)
    "ReachConfig",
    "ReachStatus",
    "ReachResult",
    "Controller",
    # the tracking tick (Controller.track, Controller.follow)
    "TrackConfig",
    "TrackResult",
    "Follow",
    "METHODS",
    "make_controller",
    "reach_factorize_config",
    "Reach",
    "Arm3D",
    # the 3D arm's base, stated generally: any axis, an origin, a plane at an offset, a range
    "RotatingBase",
    "BaseAim",
    "BaseSplit",
    # obstacles in a planar arm's plane: the capsule test of a pose (cmlarm.scenes.planar reads and writes the JSON)
    "Scene",
    "Shape",
    "sample_step",
    "MAX_TARGET_DISTANCE",
    # obstacles about a 3D arm: spheres and boxes (Arm3D.scene)
    "Scene3D",
    "Box3D",
    "Sphere",
    # arms read from URDF (the robots extra), and the named models (UR5, Panda, the A1's legs)
    "from_urdf",
    "robot",
]


def __dir__():
    return __all__
