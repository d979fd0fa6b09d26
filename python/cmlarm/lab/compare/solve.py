"""The one call shape of every solver: ``solve(target, start) -> Solve``, and how a solver is registered.

The target is a point (2D, or 3D for the 3D arm); the start and the answer are absolute segment
orientations in radians (the 3D arm's base azimuth first; see :mod:`cmlarm.arm` for the frames)."""

from __future__ import annotations

import dataclasses
from typing import Callable, List, Optional

from .cases import Case


@dataclasses.dataclass
class Solve:
    """One solver's answer: absolute angles (3D: azimuth first) or None, its own success claim, wall
    time in seconds, the executed trajectory (poses of absolute angles) if it plans one."""

    angles: Optional[List[float]]
    claimed: bool
    time_s: float
    trajectory: Optional[List[List[float]]] = None
    discrete: bool = False
    note: str = ""


@dataclasses.dataclass
class SolverSpec:
    name: str
    module: Optional[str]  # the optional package it needs
    hint: str
    applies: Callable[[Case], str]  # "" when it applies to the case, else why not
    make: Callable  # (case, seed, targets) -> solve(target, start) -> Solve
    batched: bool = False


def always(case: Case) -> str:
    """Applies to every arm."""
    return ""
