"""`cmlarm experiment`: the lab's command (moved here from test_cli.py)."""

import json
import subprocess
import sys

from cmlarm import cli


def run(*args):
    return subprocess.run([sys.executable, "-m", "cmlarm", *args], capture_output=True, text=True)


def test_experiment_cml_small(capsys):
    assert cli.main(["experiment", "cml", "--m", "7", "--pairs", "20", "--graphs", "1", "--d", "256", "--quiet"]) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    ring = [r for r in recs if r["experiment"] == "ring_plan_optimality"]
    assert ring[0]["m"] == 7 and ring[0]["equal_fraction"] == 1.0
    assert {r["experiment"] for r in recs} == {"ring_plan_optimality", "linear_range_check", "learned_cml_quality"}


def test_experiment_segments_small(capsys, tmp_path):
    assert cli.main(["experiment", "segments", "--segments", "2", "4", "--targets", "3", "--methods", "hopfield",
                     "--quiet", "--plots", str(tmp_path)]) == 0
    assert (tmp_path / "segments.png").stat().st_size > 5000
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["segments"] for r in recs] == [2, 4] and all(r["targets"] == 3 for r in recs)
    for r in recs:
        assert 0 <= r["within_tolerance"] <= 1 and r["peak_rss_mb"] >= r["baseline_rss_mb"] > 0
        assert sum(r["statuses"].values()) == 3


def test_experiment_engine_small(capsys):
    assert cli.main(["experiment", "engine", "--presets", "paper", "--targets", "4", "--d", "256", "--quiet",
                     "--variant", '{"method": "hopfield", "parallel": 4}']) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["variant"] for r in recs] == ["exhaustive", '{"method": "hopfield", "parallel": 4}']
    ex, hop = recs
    assert hop["parallel"] == 4 and hop["method"] == "hopfield" and ex["method"] == "exhaustive"
    assert ex["inits_mean"] == 0 and ex["first_round"] == 1.0 and hop["inits_mean"] >= 4
    assert 0 <= hop["first_round"] <= 1 and hop["time_median_s"] > 0
    r = run("experiment", "engine", "--variant", "{not json")
    assert r.returncode == 2 and "variant:" in r.stderr


def test_experiment_track_refuses_what_it_would_ignore_or_lose(tmp_path, capsys):
    base = ["experiment", "track", "--arms", "paper", "--solvers", "optimum", "--ticks", "3", "--quiet"]
    assert cli.main([*base, "--table", str(tmp_path / "no" / "t.md")]) == 2
    assert "table: the folder of" in capsys.readouterr().err
    assert cli.main([*base, "--d", "512"]) == 2
    assert "--d and --tolerance are not among its options" in capsys.readouterr().err
    assert cli.main([*base, "--tolerance", "0.05"]) == 2
    capsys.readouterr()
    assert cli.main([*base, "--table", str(tmp_path / "t.md")]) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(recs) == 5 and {r["path"] for r in recs} == {"circle", "eight", "line", "walk", "leave"}
    assert (tmp_path / "t.md").read_text().count("| optimum |") == 5


def test_experiment_track_names_a_missing_roboticstoolbox_before_any_work(capsys, monkeypatch):
    """rtb-lm, a default follower, needs the compare extra: without it the run stops at once, exit 2, saying what
    to install (a traceback after the other followers had run, before)."""
    import importlib.util

    from cmlarm.lab.experiments import sweeps

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "roboticstoolbox" else real(name, *a))
    monkeypatch.setattr(sweeps, "track_sweep", lambda *a, **k: (_ for _ in ()).throw(AssertionError("ran")))
    assert cli.main(["experiment", "track", "--ticks", "3", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "solvers: rtb-lm needs roboticstoolbox-python" in err and "pip install 'cmlarm[compare]'" in err


def test_every_experiments_table_is_checked_before_its_work(tmp_path, capsys, monkeypatch):
    """robots, obstacles and walk wrote --table after all their work (obstacles did not check its folder)."""
    from cmlarm.lab.experiments import obstacles

    monkeypatch.setattr(obstacles, "obstacle_reaches", lambda *a, **k: (_ for _ in ()).throw(AssertionError("ran")))
    for name in ("obstacles", "robots", "walk"):
        assert cli.main(["experiment", name, "--table", str(tmp_path / "no" / "t.md"), "--quiet"]) == 2
        assert "table: the folder of" in capsys.readouterr().err
    assert cli.main(["experiment", "obstacles", "--table", str(tmp_path), "--quiet"]) == 2
    assert "is a folder" in capsys.readouterr().err
