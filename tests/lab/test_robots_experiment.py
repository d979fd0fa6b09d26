"""`cmlarm experiment robots` (issue 20's evidence): the A1 leg's closed-form IK it compares against, its targets,
its rows (FK by PyBullet agreeing with the records), its table and its bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from cmlarm.lab.experiments import robots as exp
from cmlarm.robots.models import robot


def test_targets_are_the_trot_box_under_the_hip():
    arm = robot("a1-fl")
    g = arm.geometry
    t = exp.draw_targets("a1-fl", 400, seed=1) - np.array(g.origin)
    forward, down = t @ np.array(g.axis), t @ np.array(g.reference)
    side = np.abs(t @ np.cross(g.axis, g.reference))
    assert forward.min() >= -0.06 and forward.max() <= 0.06 and forward.max() - forward.min() > 0.1
    assert down.min() >= 0.22 and down.max() <= 0.32
    assert side.min() >= abs(g.offset) - 0.05 and side.max() <= abs(g.offset) + 0.05


def test_rows_recompute_every_reach_with_pybullet(monkeypatch):
    monkeypatch.setitem(exp.STATES, "a1-fr", [[64, 128]])
    rows = [r.to_dict() for r in exp.robots_evaluation(["a1-fr"], 6, seed=5, target_seed=6)]
    assert [r["solver"] for r in rows] == ["cml", "closed-form"]
    for r in rows:
        assert r["targets"] == 6 and r["fk_error_pybullet_max"] < 1e-7
        assert 0 <= r["within"] <= 1 and r["displacement_median"] <= r["displacement_max"]
        json.dumps(r, allow_nan=False)
    assert rows[1]["within"] == 1.0 and rows[1]["displacement_max"] < 1e-9
    assert rows[0]["codebook_bytes"] == (64 + 128 + 256) * rows[0]["settings"]["d"] * 8
    assert rows[0]["settings"]["seed"] == 5 and rows[0]["settings"]["states"] == [64, 128]
    text = exp.table(rows)
    assert text.count("\n") == 4 and "| a1-fr | closed-form |" in text


def test_bad_input():
    with pytest.raises(ValueError, match="unknown model 'ur10'"):
        exp.robots_evaluation(["ur10"], 3, 0, 1)
    p = subprocess.run([sys.executable, "-m", "cmlarm", "experiment", "robots", "--models", "a1-fr", "--targets", "2",
                        "--table", "/nonexistent/folder/t.md", "--quiet"], capture_output=True, text=True)
    assert p.returncode == 2 and "table: the folder of /nonexistent/folder/t.md does not exist" in p.stderr
    p = subprocess.run([sys.executable, "-m", "cmlarm", "experiment", "robots", "--models", "a1-fr", "--targets", "2",
                        "--d", "256", "--quiet"], capture_output=True, text=True)
    assert p.returncode == 2 and "--d, --tolerance and --methods are not among its options" in p.stderr
