"""``cmlarm compare``: cmlarm against the inverse-kinematics solvers roboticists use, on the same arms,
targets and start, with kinematics of its own.

Every solver has one call shape, ``solve(target, start) -> Solve`` (:mod:`.solve`): the target point (2D,
or 3D for the 3D arm) and the start configuration as absolute segment orientations in radians (the 3D
arm's base azimuth first; see :mod:`cmlarm.arm` for the frames), and back the configuration in the same
frame, the solver's own claim of success, the wall time, and, for cmlarm, the trajectory it executes.
Scoring is done by :mod:`.scoring`, never by a solver. The arms are :mod:`.cases`; the table's rows
:mod:`.rows`; the report :mod:`.report`; running it all :mod:`.run`.

Solvers, one module each under :mod:`.solvers` (an optional one that is not installed is skipped with its
install hint, the rest still run): ``cmlarm-resonator``, ``cmlarm-hopfield`` (the controller, one target at
a time); ``cmlarm-resonator-batched``, ``cmlarm-hopfield-batched`` (``factorize_batch`` over all targets,
the controller's thresholds, no planning); ``exhaustive``; ``analytic-3r`` (closed-form planar 3R);
``rtb-lm`` (roboticstoolbox-python's ``ik_LM``); ``ikpy``; ``trac-ik`` (pytracik).
"""

from .cases import EXHAUSTIVE_LIMIT, Case, hard_targets, make_case
from .rows import rows_from_records, summary_rows
from .run import DEFAULT_SEGMENTS, compare, run_case
from .scoring import TOLERANCE, geometric_optimum, path_metrics, score, snap, straight_path, violation
from .solve import Solve, SolverSpec
from .solvers import SOLVERS, TORCHHD, UNAVAILABLE, check_solvers, installed

__all__ = [
    "DEFAULT_SEGMENTS", "EXHAUSTIVE_LIMIT", "SOLVERS", "TOLERANCE", "TORCHHD", "UNAVAILABLE",
    "Case", "Solve", "SolverSpec",
    "check_solvers", "compare", "geometric_optimum", "hard_targets", "installed", "make_case", "path_metrics",
    "rows_from_records", "run_case", "score", "snap", "straight_path", "summary_rows", "violation",
]
