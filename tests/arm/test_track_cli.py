"""``cmlarm track``: a record per tick, the 3D circle, the pictures, path files and their refusals, the exit
status, no overwrite without --force."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from cmlarm import cli
from cmlarm.io import paths
from track_oracle import REQUIRED, geometry


def read_jsonl(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_cli_circle_writes_a_record_per_tick(tmp_path, capsys):
    out = tmp_path / "t.jsonl"
    assert cli.main(["track", "--circle", "0,0,1.2", "--speed", "0.05", "--ticks", "30", "--out", str(out),
                     "--quiet", "--json"]) == 0
    fig = json.loads(capsys.readouterr().out)
    assert fig["ticks"] == 30 and fig["reached"] == 30 and fig["within_tolerance"] == 1.0
    recs = read_jsonl(out)
    assert len(recs) == 30
    g = geometry("paper")
    points = paths.circle((0.0, 0.0), 1.2, speed=0.05, ticks=30)
    for k, (rec, t) in enumerate(zip(recs, points)):
        assert all(key in rec for key in REQUIRED), set(REQUIRED) - set(rec)
        assert rec["tick"] == k and rec["status"] == "reached"
        np.testing.assert_allclose(rec["target"], t)
        ee = g.end_effector(rec["indices"])
        np.testing.assert_allclose(rec["end_effector"], ee, atol=1e-9)
        assert rec["displacement"] == pytest.approx(float(np.linalg.norm(ee - t)), abs=1e-9) and rec["displacement"] <= 0.1
        assert rec["state_steps"] == g.steps(rec["start"], rec["indices"])
        assert rec["max_jump"] == g.jump(rec["start"], rec["indices"])
        assert rec["latency_s"] > 0
        assert 0 <= rec["cpu_s"] <= rec["latency_s"] + 1e-3  # the thread's CPU time within the tick's wall time
        if k:
            assert rec["start"] == recs[k - 1]["indices"]


def test_cli_3d_circle(tmp_path, capsys):
    out = tmp_path / "t.jsonl"
    status = cli.main(["track", "--circle", "0.3,0.2,1.3,0.8", "--ticks", "20", "--preset", "constrained",
                       "--out", str(out), "--quiet"])
    g = geometry("constrained")
    recs = read_jsonl(out)
    assert len(recs) == 20
    for rec in recs:
        m = rec["base_states"]
        assert m == 360  # the command line's 3D base (the README's, the 3D results')
        phi = 2 * math.pi * rec["indices"][0] / m
        u, v = g.end_effector(rec["indices"][1:])
        ee = np.array([u * math.cos(phi), u * math.sin(phi), v])
        np.testing.assert_allclose(rec["end_effector"], ee, atol=1e-9)
        assert rec["success"] == (np.linalg.norm(ee - np.array(rec["target"])) <= 0.1)
    assert status == (0 if all(r["success"] for r in recs) else 1)
    assert sum(r["success"] for r in recs) >= 18


def test_cli_plot_and_animation(tmp_path, capsys):
    png, gif = tmp_path / "t.png", tmp_path / "t.gif"
    assert cli.main(["track", "--circle", "0,0,1.2", "--ticks", "6", "--quiet", "--plot", str(png),
                     "--animate", str(gif)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and gif.read_bytes()[:3] == b"GIF"


def test_cli_path_file_and_exit_status(tmp_path, capsys):
    inside = tmp_path / "in.csv"
    inside.write_text("t,x,y\n" + "".join(f"{0.1 * k},{1.2 * math.cos(0.04 * k)},{1.2 * math.sin(0.04 * k)}\n"
                                          for k in range(10)))
    out = tmp_path / "in.jsonl"
    assert cli.main(["track", "--path", str(inside), "--out", str(out), "--quiet"]) == 0
    assert [r["tick"] for r in read_jsonl(out)] == list(range(10))
    # a path that leaves the reach (3): every tick runs, the ones outside fail, the exit status is 1
    leaving = tmp_path / "out.csv"
    leaving.write_text("t,x,y\n0,2.7,0\n1,2.8,0\n2,3.2,0\n3,3.4,0\n")
    out = tmp_path / "out.jsonl"
    assert cli.main(["track", "--path", str(leaving), "--out", str(out), "--quiet"]) == 1
    recs = read_jsonl(out)
    assert len(recs) == 4 and [r["status"] for r in recs[2:]] == ["out_of_reach"] * 2
    # 3D path file
    three = tmp_path / "three.csv"
    three.write_text("t,x,y,z\n0,1.0,0.5,0.8\n0.5,1.0,0.55,0.8\n")
    out = tmp_path / "three.jsonl"
    assert cli.main(["track", "--path", str(three), "--preset", "constrained", "--out", str(out), "--quiet"]) == 0
    assert all(len(r["end_effector"]) == 3 for r in read_jsonl(out))


BAD_PATHS = {
    "header": ("t,x\n0,1\n", 1, "header"),
    "header_names": ("x,y,t\n0,1,2\n", 1, "header"),
    "equal_t": ("t,x,y\n0,1.2,0\n0,1.2,0.05\n", 3, "t must increase"),
    "decreasing_t": ("t,x,y\n0,1.2,0\n1,1.2,0.05\n0.5,1.2,0.1\n", 4, "t must increase"),
    "nan": ("t,x,y\n0,1.2,0\n1,nan,0.05\n", 3, "finite"),
    "inf": ("t,x,y\n0,1.2,0\n1,1.2,inf\n", 3, "finite"),
    "text": ("t,x,y\n0,1.2,0\n1,one,0.05\n", 3, ""),
    "too_many": ("t,x,y\n0,1.2,0\n1,1.2,0.05,7\n", 3, "values"),
    "too_few": ("t,x,y,z\n0,1.2,0,1\n1,1.2,0.05\n", 3, "values"),
    "blank_line_then_equal_t": ("t,x,y\n0,1.2,0\n1,1.2,0.05\n\n1,1.2,0.1\n", 5, "t must increase"),
}


@pytest.mark.parametrize("case", list(BAD_PATHS))
def test_cli_a_bad_path_file_is_refused_before_any_tick(case, tmp_path, capsys):
    text, line, words = BAD_PATHS[case]
    path = tmp_path / f"{case}.csv"
    path.write_text(text)
    out = tmp_path / "o.jsonl"
    assert cli.main(["track", "--path", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and words in err, err
    if line > 1:
        assert f"line {line}:" in err, err
    assert not out.exists()


@pytest.mark.parametrize("args,words", [
    (["--circle", "0,0,1.2", "--deadline", "0"], "deadline"),
    (["--circle", "0,0,1.2", "--deadline", "nan"], "deadline"),
    (["--circle", "0,0,1.2", "--speed", "0"], "speed"),
    (["--circle", "0,0,-1"], "radius"),
    (["--circle", "0,0"], "circle"),
    (["--circle", "0,0,1.2", "--tolerance", "0"], "tolerance"),
    ([], "path"),
    (["--circle", "0,0,1.2", "--path", "x.csv"], "path"),
    (["--path", "missing.csv"], "missing.csv"),
    (["--path", "p.csv", "--speed", "0.1"], "shape a --circle"),
    (["--path", "p.csv", "--ticks", "10"], "shape a --circle"),
    (["--circle", "0,0,1.2", "--plot", "no/such/folder/t.png"], "plot: the folder of"),
])
def test_cli_bad_arguments_exit_2_and_write_nothing(args, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.csv").write_text("t,x,y\n0,1.2,0.5\n0.1,1.2,0.6\n")
    assert cli.main(["track", *args, "--out", "o.jsonl", "--quiet"]) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "o.jsonl").exists()


def test_cli_does_not_overwrite_without_force(tmp_path, capsys):
    out = tmp_path / "o.jsonl"
    out.write_text("keep\n")
    assert cli.main(["track", "--circle", "0,0,1.2", "--ticks", "3", "--out", str(out), "--quiet"]) == 2
    assert out.read_text() == "keep\n"
    assert cli.main(["track", "--circle", "0,0,1.2", "--ticks", "3", "--out", str(out), "--quiet", "--force"]) == 0
    assert len(read_jsonl(out)) == 3
