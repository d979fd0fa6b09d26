"""Every target draw of the lab: accessible grid points (the paper's targets), random points in reach
(arms too large for the workspace table), and the 3D targets made of them by a random azimuth.

Randomness is explicit: each draw takes numpy's generator (or a seed for one), so that a caller that draws
several sets from one generator gets the same sets in the same order every time.
"""

from __future__ import annotations

from typing import Tuple

import numpy as np

from ..arm.kinematics import lift


def grid_cells(points: np.ndarray, cell: float = 0.1) -> np.ndarray:
    """The grid cell (i, j) of each point: the cell of grid point (i, j) * cell is the square of side
    `cell` centred on it, [i - 1/2, i + 1/2) x [j - 1/2, j + 1/2) in cell units."""
    return np.floor(np.asarray(points) / cell + 0.5).astype(np.int64)


def accessible_grid_points(points: np.ndarray, reach: float, cell: float = 0.1,
                           quadrant: bool = False) -> tuple:
    """Grid points strictly within `reach` of the origin (first quadrant only if `quadrant`), and the subset
    whose cell holds at least one attainable point. Returns (all_grid (G, 2), accessible (A, 2))."""
    k = int(np.floor(reach / cell + 1e-9))
    i, j = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1), indexing="ij")
    ij = np.stack([i.ravel(), j.ravel()], axis=1)
    k2 = (reach / cell) ** 2  # strictly inside the reach circle: 2,809 grid points for reach 3, as in the paper
    inside = ij[:, 0] ** 2 + ij[:, 1] ** 2 < k2 - 1e-9
    if quadrant:
        inside &= (ij[:, 0] >= 0) & (ij[:, 1] >= 0)
    ij = ij[inside]
    occupied = {tuple(c) for c in grid_cells(points, cell)}
    mask = np.array([tuple(c) in occupied for c in ij])
    return ij * cell, ij[mask] * cell


def valid_attainable(arm) -> np.ndarray:
    """End effectors of every configuration that respects the arm's limits (the workspace table)."""
    return arm.attainable()[arm.valid_mask()]


def arm_grid(arm, cell: float = 0.1) -> Tuple[np.ndarray, np.ndarray]:
    """(grid, accessible) of an arm: its grid points within the reach (the constrained arm's first
    quadrant only) and those whose cell holds a valid attainable point (Fig. 6's cell rule)."""
    return accessible_grid_points(valid_attainable(arm), reach=arm.reach, cell=cell, quadrant=arm.spec.constrained)


def draw(points: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """`count` rows of `points` drawn uniformly (without replacement while there are enough)."""
    return points[rng.choice(len(points), size=count, replace=count > len(points))]


def accessible_targets(arm, count: int, rng: np.random.Generator) -> np.ndarray:
    """`count` random accessible grid points of the arm (the paper's targets, Sec. IV)."""
    return draw(arm_grid(arm)[1], count, rng)


def turned(plane: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """3D targets: points (N, 2) of the arm's plane, each turned to a random azimuth in [-pi, pi)."""
    return lift(plane, rng.uniform(-np.pi, np.pi, len(plane)))


def in_reach(arm, count: int, seed: int, fraction: float = 0.9) -> np.ndarray:
    """`count` points uniform in area over the annulus between the arm's inner radius and `fraction`
    of its reach (the plane of an unconstrained arm), from numpy's generator seeded with `seed`."""
    rng = np.random.default_rng(seed)
    lo, hi = arm.bounds.inner_radius, fraction * arm.reach
    if hi <= lo:
        lo = hi = arm.reach  # a one-segment ring reaches only its circle
    r = np.sqrt(rng.uniform(lo ** 2, hi ** 2, count))
    a = rng.uniform(0, 2 * np.pi, count)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def reachable(arm, count: int, seed: int, dims: int = 2) -> np.ndarray:
    """Random reachable targets: in the annulus up to 0.9 of the reach (unconstrained arms); accessible grid
    points of the constrained arm, turned to a random azimuth for its 3D form (dims 3)."""
    if not arm.spec.constrained:
        return in_reach(arm, count, seed)
    rng = np.random.default_rng(seed)
    plane = accessible_targets(arm, count, rng)
    return plane if dims == 2 else turned(plane, rng)
