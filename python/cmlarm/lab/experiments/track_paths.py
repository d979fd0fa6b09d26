"""The paths of the tracking experiment, per arm: a circle, a figure eight, a straight line through the
workspace, a random walk, and a line that leaves the reach and comes back. Their geometry is drawn from
the path seed (so held-out paths are other paths, not only other targets); every path moves its point
0.05 per tick, as the issue's measurement did."""

from __future__ import annotations

from typing import Dict

import numpy as np

from ...io import paths

SPEED = 0.05
TICKS = 300
NAMES = ("circle", "eight", "line", "walk", "leave")


def _unit(angle: float) -> np.ndarray:
    return np.array([np.cos(angle), np.sin(angle)])


def planar_paths(reach: float, rng: np.random.Generator, ticks: int, speed: float) -> Dict[str, np.ndarray]:
    """Paths for an arm of full rings (the workspace is the disk of radius `reach`)."""
    c = rng.uniform(0, 0.15 * reach) * _unit(rng.uniform(0, 2 * np.pi))
    radius = rng.uniform(0.3, 0.55) * reach
    a = rng.uniform(0, 2 * np.pi)
    return {
        "circle": paths.circle(c, radius, speed, ticks),
        "eight": paths.figure_eight(c, rng.uniform(0.9, 1.3) * reach, rng.uniform(0.4, 0.6) * reach, speed, ticks),
        "line": paths.line(0.8 * reach * _unit(a), 0.8 * reach * _unit(a + np.pi + rng.uniform(-0.5, 0.5)), speed, ticks),
        "walk": paths.random_walk(0.4 * reach * _unit(rng.uniform(0, 2 * np.pi)), speed, ticks,
                                  seed=int(rng.integers(2 ** 31)), within=0.4 * reach),
        "leave": paths.line(0.6 * reach * _unit(a), 1.25 * reach * _unit(a), speed, ticks),
    }


def constrained_paths(reach: float, rng: np.random.Generator, ticks: int, speed: float) -> Dict[str, np.ndarray]:
    """Paths in the constrained arm's quadrant (above the floor, x > 0)."""
    c = np.array([1.2, 1.0]) + rng.uniform(-0.15, 0.15, 2)
    a = rng.uniform(0.2, 1.3)
    return {
        "circle": paths.circle(c, rng.uniform(0.35, 0.55), speed, ticks),
        "eight": paths.figure_eight(c, rng.uniform(0.9, 1.2), rng.uniform(0.4, 0.6), speed, ticks),
        "line": paths.line(np.array([0.5, 0.35]) + rng.uniform(0, 0.2, 2), np.array([1.9, 1.3]) + rng.uniform(-0.2, 0.2, 2),
                           speed, ticks),
        "walk": paths.random_walk(c, speed, ticks, seed=int(rng.integers(2 ** 31)), within=0.5),
        "leave": paths.line(0.55 * reach * _unit(a), 1.25 * reach * _unit(a), speed, ticks),
    }


def spatial_paths(reach: float, rng: np.random.Generator, ticks: int, speed: float) -> Dict[str, np.ndarray]:
    """Paths for the 3D arm (the constrained arm on a rotating base): its plane point (horizontal distance
    u, height z) stays within the constrained arm's quadrant."""
    z = rng.uniform(0.6, 1.1)
    u = rng.uniform(0.9, 1.4)
    a = rng.uniform(0, 2 * np.pi)
    start = np.array([1.0 * np.cos(a), 1.0 * np.sin(a), 0.5])
    stop = np.array([1.5 * np.cos(a + 1.5), 1.5 * np.sin(a + 1.5), 1.2])
    eight = paths.figure_eight((u * np.cos(a), u * np.sin(a)), u, 0.5 * u, speed, ticks)
    radial = np.array([np.cos(a), np.sin(a), 0.0])
    return {
        "circle": paths.circle((0.0, 0.0, z), u, speed, ticks),
        "eight": np.column_stack([eight, np.full(ticks, z)]),
        "line": paths.line(start, stop, speed, ticks),
        "walk": paths.random_walk(np.array([u * np.cos(a), u * np.sin(a), z]), speed, ticks,
                                  seed=int(rng.integers(2 ** 31)), within=0.4),
        "leave": paths.line(0.5 * reach * radial + [0, 0, 0.6], 1.2 * reach * radial + [0, 0, 0.6], speed, ticks),
    }


def arm_paths(case_name: str, reach: float, seed: int, ticks: int = TICKS, speed: float = SPEED) -> Dict[str, np.ndarray]:
    """The five paths of an arm of the experiment ("paper", "constrained", "3d", "ring<N>"), drawn from `seed`."""
    rng = np.random.default_rng(seed)
    if case_name == "3d":
        return spatial_paths(reach, rng, ticks, speed)
    if case_name == "constrained":
        return constrained_paths(reach, rng, ticks, speed)
    return planar_paths(reach, rng, ticks, speed)
