"""The lab's one module of target draws."""

import numpy as np

import cmlarm
from cmlarm.arm import kinematics
from cmlarm.lab import targets


def test_draws_are_seeded_and_without_replacement_while_enough():
    pts = np.arange(20.0).reshape(10, 2)
    a = targets.draw(pts, 10, np.random.default_rng(4))
    assert len({tuple(p) for p in a}) == 10
    np.testing.assert_array_equal(a, targets.draw(pts, 10, np.random.default_rng(4)))
    assert len(targets.draw(pts, 25, np.random.default_rng(4))) == 25


def test_accessible_targets_lie_on_the_grid_in_covered_cells():
    arm = cmlarm.Arm(cmlarm.preset("constrained", d=64))
    grid, acc = targets.arm_grid(arm)
    assert 0 < len(acc) <= len(grid) and np.all(grid >= 0)  # the constrained arm's quadrant
    pts = targets.accessible_targets(arm, 30, np.random.default_rng(1))
    cells = {tuple(c) for c in targets.grid_cells(acc)}
    assert all(tuple(c) in cells for c in targets.grid_cells(pts))


def test_reachable_targets_of_each_kind_of_arm():
    ring = cmlarm.Arm(cmlarm.preset("ring4", d=64))
    pts = targets.reachable(ring, 50, seed=3)
    r = np.linalg.norm(pts, axis=1)
    assert pts.shape == (50, 2) and np.all(r <= 0.9 * ring.reach + 1e-12) and np.all(r >= ring.bounds.inner_radius)
    arm = cmlarm.Arm(cmlarm.preset("constrained", d=64))
    plane = targets.reachable(arm, 20, seed=3)
    spatial = targets.reachable(arm, 20, seed=3, dims=3)
    _, back = kinematics.split(spatial)
    np.testing.assert_allclose(back, plane, atol=1e-12)  # the same plane points, turned to random azimuths
