"""The reproduction's settings beside the paper's own figures: targets per row, the base's states, the
relaxed threshold, the units of the rows, and the seed check."""

from __future__ import annotations

import numpy as np

from ...arm.spec import SPEC_DEFAULTS

#: The paper's Sec. IV.B figures for the constrained arm (the 3D arm's plane).
PAPER_CONSTRAINED = {
    "resonator": {"first_init": 0.15, "inits_mean": 13.5, "inits_std": 12.4, "displacement_mean": 0.082,
                  "displacement_std": 0.041, "solutions_mean": 6.74, "solutions_std": 3.22},
    "hopfield": {"first_init": 0.13, "inits_mean": 35.1, "inits_std": 29.9, "displacement_mean": 0.065,
                 "displacement_std": 0.026, "solutions_mean": 7.28, "solutions_std": 3.01},
}

#: Targets per row as in the paper, and the larger set that sharpens Fig. 7 (full run only).
PAPER_TARGETS, LARGE_TARGETS, QUICK_TARGETS = 100, 1000, 20
#: Initializations per target for the distinct configurations of Fig. 8c/f, as in the paper.
SOLUTION_INITS = 20
#: A lower threshold at which the distinct configurations are also counted (the paper's is not stated).
RELAXED_THRESHOLD = 0.98
#: States of the 3D arm's rotating base: 1 degree apart.
BASE_STATES = 360
D = SPEC_DEFAULTS.d
REPORT_FILES = ("report.md", "report.json", "records.jsonl")

_UNITS = {"found": "fraction", "targets": "targets", "first_init": "fraction", "first_round": "fraction", "inits_mean": "initializations",
          "inits_std": "initializations", "rounds_mean": "rounds", "displacement_mean": "length",
          "displacement_std": "length", "plane_displacement_mean": "length", "within_0.1": "fraction",
          "solutions_mean": "configurations", "solutions_std": "configurations",
          "displacement_similarity_correlation": "pearson r", "steps_mean": "steps",
          "floor_violations": "poses", "crossing_violations": "poses"}


def check_seed(seed) -> int:
    """The seed as an int in 0 .. 2**32 - 2 (S + 1 seeds the targets), or ValueError naming it."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) <= 2 ** 32 - 2:
        raise ValueError(f"seed: is {seed!r}; must be an integer in 0..{2 ** 32 - 2}")
    return int(seed)
