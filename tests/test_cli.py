import json
import subprocess
import sys

import pytest

from cmlarm import cli


def run(*args):
    return subprocess.run([sys.executable, "-m", "cmlarm", *args], capture_output=True, text=True)


def test_encode_prints_similarities(capsys):
    assert cli.main(["encode", "1.5", "1.2", "--offsets", "0", "0.5"]) == 0
    out = capsys.readouterr().out
    assert "target (1.5, 1.2)" in out and "1.0000" in out


def test_encode_json(capsys):
    assert cli.main(["encode", "0", "0", "--json", "--offsets", "0", "0.25"]) == 0
    rec = json.loads(capsys.readouterr().out)
    zero = [r for r in rec["nearby"] if r["dx"] == 0 and r["dy"] == 0][0]
    assert zero["similarity"] == pytest.approx(1.0, abs=1e-5)


def test_bad_arguments_exit_nonzero():
    r = run("encode", "nan", "1")
    assert r.returncode == 2 and "points:" in r.stderr
    r = run("encode", "1", "1", "--d", "0")
    assert r.returncode == 2 and "must be >= 1" in r.stderr


def test_experiment_cml_small(capsys):
    assert cli.main(["experiment", "cml", "--m", "7", "--pairs", "20", "--graphs", "1", "--d", "256", "--quiet"]) == 0
    recs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    ring = [r for r in recs if r["experiment"] == "ring_plan_optimality"]
    assert ring[0]["m"] == 7 and ring[0]["equal_fraction"] == 1.0
    assert {r["experiment"] for r in recs} == {"ring_plan_optimality", "linear_range_check", "learned_cml_quality"}
