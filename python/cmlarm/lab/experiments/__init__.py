"""Experiments that produce the figures of the issues and of the paper, as typed records
(:mod:`cmlarm.records`; ``to_dict()`` is the JSON a command prints).

Every function takes explicit seeds, so that the same records feed the command line, the plots and the
reproduction tables: :mod:`.cml` (CMLs alone), :mod:`.factorizer` (codebooks, the engine), :mod:`.arm`
(coverage, reaching), :mod:`.segments` (ring<N> arms), and :mod:`.sweeps`, what ``cmlarm experiment`` runs.
"""

from .arm import PAPER_COVERAGE, coverage, reach_evaluation, trajectory_violations
from .cml import learned_cml_quality, linear_range_check, ring_plan_optimality
from .factorizer import (ENGINE_V1, FACTORIZER_VARIANTS, PAPER_FACTORIZER, factorizer_engine, factorizer_on_arm,
                         random_codebook_recovery)
from .segments import segments_scaling

__all__ = [
    "ENGINE_V1", "FACTORIZER_VARIANTS", "PAPER_COVERAGE", "PAPER_FACTORIZER",
    "coverage", "factorizer_engine", "factorizer_on_arm", "learned_cml_quality", "linear_range_check",
    "random_codebook_recovery", "reach_evaluation", "ring_plan_optimality", "segments_scaling",
    "trajectory_violations",
]
