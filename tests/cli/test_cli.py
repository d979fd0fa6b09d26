import json
import subprocess
import sys

import pytest

from cmlarm import cli
from cmlarm.cli import arm as cli_arm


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


def test_reach_json(capsys):
    assert cli.main(["reach", "1.5", "1.2", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["preset"] == "paper" and rec["method"] == "resonator" and len(rec["indices"]) == 3
    assert rec["success"] and rec["displacement"] <= 0.1


def test_reach_text_plot_and_animation(tmp_path, capsys):
    png, gif = tmp_path / "r.png", tmp_path / "r.gif"
    assert cli.main(["reach", "1.0", "0.8", "--preset", "constrained", "--method", "hopfield",
                     "--plot", str(png), "--animate", str(gif)]) == 0
    out = capsys.readouterr().out
    assert "segment 2" in out and "displacement" in out
    assert png.stat().st_size > 1000 and gif.read_bytes()[:3] == b"GIF"


def test_reach_3d(capsys):
    assert cli.main(["reach", "1.0", "0.5", "0.8", "--preset", "constrained", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert len(rec["indices"]) == 4 and len(rec["end_effector"]) == 3


def test_reach_csv_batch_and_chain(tmp_path):
    csv = tmp_path / "t.csv"
    csv.write_text("x,y\n1.5,1.2\n-1.0,0.5\n0.2,2.4\n")
    out = tmp_path / "o.jsonl"
    assert cli.main(["reach", "--targets", str(csv), "--out", str(out), "--quiet"]) == 0
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(recs) == 3 and all(r["start"] == recs[0]["start"] for r in recs)
    assert cli.main(["reach", "--targets", str(csv), "--out", str(out), "--chain", "--quiet", "--force"]) == 0
    chained = [json.loads(line) for line in out.read_text().splitlines()]
    assert chained[1]["start"] == chained[0]["indices"] and chained[2]["start"] == chained[1]["indices"]


def test_reach_batch_file_safety(tmp_path, capsys):
    csv = tmp_path / "t.csv"
    csv.write_text("x,y\n1.5,1.2\n")
    out = tmp_path / "o.jsonl"
    out.write_text("keep me\n")
    # an existing --out is never truncated without --force, and the input is never the output
    assert cli.main(["reach", "--targets", str(csv), "--out", str(out), "--quiet"]) == 2
    assert "out:" in capsys.readouterr().err and out.read_text() == "keep me\n"
    assert cli.main(["reach", "--targets", str(csv), "--out", str(csv), "--quiet", "--force"]) == 2
    assert "input file" in capsys.readouterr().err and csv.read_text().startswith("x,y")
    # the whole file is validated before the first reach; the error names the file and the line
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n" + "1,1\n" * 50 + "nan,1\n")
    assert cli.main(["reach", "--targets", str(bad), "--out", str(tmp_path / "n.jsonl"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "bad.csv line 52" in err and not (tmp_path / "n.jsonl").exists()
    bad.write_text("x,y\n1,1,1\n")
    assert cli.main(["reach", "--targets", str(bad), "--out", str(tmp_path / "n.jsonl"), "--quiet"]) == 2
    assert "line 2: 3 values" in capsys.readouterr().err
    # a byte-order mark is fine; bytes that are not UTF-8 are named as such
    bom = tmp_path / "bom.csv"
    bom.write_bytes("\ufeffx,y\n1.5,1.2\n".encode("utf-8"))
    assert cli.main(["reach", "--targets", str(bom), "--out", str(tmp_path / "b.jsonl"), "--quiet"]) == 0
    latin = tmp_path / "latin.csv"
    latin.write_bytes(b"x,y\n1.5,1.2\xe9\n")
    assert cli.main(["reach", "--targets", str(latin), "--out", str(tmp_path / "l.jsonl"), "--quiet"]) == 2
    assert "not UTF-8" in capsys.readouterr().err


def test_seeds_are_checked_by_the_command_line(capsys):
    for bad in ("-1", str(2 ** 64), "x"):
        with pytest.raises(SystemExit) as exc:
            cli.main(["reach", "1", "1", "--seed", bad])
        assert exc.value.code == 2 and "--seed" in capsys.readouterr().err


def test_interrupt_exits_130_without_a_traceback(monkeypatch, capsys):
    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_arm, "reacher", interrupted)
    assert cli.main(["reach", "1", "1"]) == 130
    assert "interrupted" in capsys.readouterr().err


def test_reach_errors(tmp_path):
    assert run("reach", "nan", "1").returncode == 2
    r = run("reach", "1")
    assert r.returncode == 2 and "target:" in r.stderr
    r = run("reach", "1", "1", "--preset", "octopus")
    assert r.returncode == 2 and "preset:" in r.stderr
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    r = run("reach", "--targets", str(bad), "--out", str(tmp_path / "o.jsonl"))
    assert r.returncode == 2 and "header" in r.stderr
    r = run("reach", "--targets", str(tmp_path / "missing.csv"), "--out", str(tmp_path / "o.jsonl"))
    assert r.returncode == 2
    r = run("reach", "--targets", str(bad))
    assert r.returncode == 2 and "out:" in r.stderr


def test_presets_json(capsys):
    assert cli.main(["presets", "--json"]) == 0
    recs = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in recs] == ["paper", "uniform29", "constrained"] + [f"ring{n}" for n in range(1, 13)]


def test_reach_csv_3d_resets_base_and_arm(tmp_path):
    csv = tmp_path / "t3.csv"
    csv.write_text("x,y,z\n1.0,0.5,0.8\n-0.5,1.0,1.2\n")
    out = tmp_path / "o.jsonl"
    assert cli.main(["reach", "--targets", str(csv), "--out", str(out), "--preset", "constrained", "--quiet"]) == 0
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(recs[0]["start"]) == 4 and recs[0]["start"] == recs[1]["start"]
    assert cli.main(["reach", "--targets", str(csv), "--out", str(out), "--preset", "constrained", "--chain",
                     "--quiet", "--force"]) == 0
    chained = [json.loads(line) for line in out.read_text().splitlines()]
    assert chained[1]["start"] == chained[0]["indices"]


def test_progress_bar_draws_final_state_once():
    import io

    from cmlarm.io.progress import progress

    buf = io.StringIO()
    assert list(progress(range(3), "x", stream=buf)) == [0, 1, 2]
    assert buf.getvalue().count("3/3") == 1 and buf.getvalue().endswith("\n")


def test_reach_any_ring_arm_and_a_custom_spec(tmp_path, capsys):
    assert cli.main(["reach", "2.0", "1.5", "--preset", "ring6", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["status"] == "reached" and len(rec["indices"]) == 6 and rec["lengths"] == [1.0] * 6
    spec = tmp_path / "arm.json"
    spec.write_text(json.dumps({"name": "two", "segments": [{"length": 1.5, "states": 31}, {"length": 1.0, "states": 29}]}))
    code = cli.main(["reach", "1.2", "1.4", "--spec", str(spec), "--json", "--tolerance", "0.05"])
    rec = json.loads(capsys.readouterr().out)
    assert rec["preset"] == "two" and rec["lengths"] == [1.5, 1.0] and rec["tolerance"] == 0.05
    assert rec["success"] == (rec["displacement"] <= 0.05) and code == (0 if rec["success"] else 1)


def test_reach_tolerance_and_spec_errors(tmp_path):
    for bad in ("0", "-1", "nan"):
        r = run("reach", "1", "1", "--tolerance", bad)
        assert r.returncode == 2 and "tolerance:" in r.stderr, r.stderr
    r = run("reach", "1", "1", "1", "--tolerance", "0")
    assert r.returncode == 2 and "tolerance:" in r.stderr
    r = run("reach", "1", "1", "--preset", "ring13")
    assert r.returncode == 2 and "preset:" in r.stderr
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    r = run("reach", "1", "1", "--spec", str(bad))
    assert r.returncode == 2 and "spec:" in r.stderr
    bad.write_text(json.dumps({"segments": [{"states": 19}] * 13}))
    r = run("reach", "1", "1", "--spec", str(bad))
    assert r.returncode == 2 and "segments:" in r.stderr
    r = run("reach", "1", "1", "1", "--base-states", "0")
    assert r.returncode == 2


def test_reach_3d_honours_tolerance(capsys):
    assert cli.main(["reach", "1.0", "0.5", "0.8", "--preset", "constrained", "--json", "--tolerance", "0.25"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["tolerance"] == 0.25 and rec["success"] == (rec["displacement"] <= 0.25)




def test_progress_off_a_terminal_writes_lines_not_redraws(monkeypatch):
    """A log (a CI job) got a redrawn bar ten times a second: one ever-growing line."""
    import io

    from cmlarm.io import progress as _progress

    clock = iter(range(0, 1000, 10))  # each item 10 s later
    monkeypatch.setattr(_progress.time, "monotonic", lambda: float(next(clock)))
    buf = io.StringIO()
    assert list(_progress.progress(range(9), "x", stream=buf)) == list(range(9))
    lines = buf.getvalue().splitlines()
    assert "\r" not in buf.getvalue() and 2 <= len(lines) <= 4 and lines[-1].startswith("x [") and "9/9" in lines[-1]
