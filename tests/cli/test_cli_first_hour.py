"""The command line as a new user meets it (issue 18): exit statuses, the version and the help, the 3D arm
made explicit, --plot refused where it cannot draw, and a missing matplotlib named before any work."""

import argparse
import json
import subprocess
import sys

import pytest

from cmlarm import _core, cli, plots
from cmlarm.cli import arm as cli_arm
from cmlarm.io.packages import MissingPackage


def run(*args):
    return subprocess.run([sys.executable, "-m", "cmlarm", *args], capture_output=True, text=True)


def test_version():
    r = run("--version")
    assert r.returncode == 0 and f"cmlarm {_core.__version__}" in r.stdout.splitlines()


def test_top_level_help_lists_every_command_with_a_line_and_the_exit_statuses():
    r = run("--help")
    assert r.returncode == 0
    for name in ("reach", "track", "presets", "encode", "experiment", "reproduce", "compare", "sweep"):
        line = next(l for l in r.stdout.splitlines() if l.strip().startswith(name + " "))
        assert len(line.split()) > 2, line  # the command, then its help line
    assert "exit status" in r.stdout and "130" in r.stdout and "--version" in r.stdout


def _options(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from ((f"{name} {opt}", h) for opt, h in _options(sub))
        elif not isinstance(action, argparse._HelpAction):
            yield "/".join(action.option_strings) or action.dest, action.help


def test_every_option_of_every_command_has_help():
    missing = [opt for opt, text in _options(cli.build_parser()) if not text]
    assert missing == []


def test_exit_status_1_for_a_reach_that_does_not_reach(capsys):
    assert cli.main(["reach", "4", "4", "--json"]) == cli.EXIT_MISSED == 1
    assert json.loads(capsys.readouterr().out)["status"] == "out_of_reach"
    assert cli.main(["reach", "1.5", "1.2", "--tolerance", "1e-9", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["status"] == "beyond_tolerance"
    r = run("reach", "4", "4")
    assert r.returncode == 1 and "out_of_reach (failure)" in r.stdout and "Traceback" not in r.stderr


def test_exit_status_follows_the_records_success(monkeypatch, capsys):
    for status, success, code in (("blocked", False, 1), ("reached", True, 0)):
        rec = {"success": success, "status": status}
        monkeypatch.setattr(cli_arm, "reacher", lambda args, dims: ((lambda t: rec), lambda: None))
        assert cli.main(["reach", "1", "1", "--json"]) == code
        assert json.loads(capsys.readouterr().out)["status"] == status


def test_a_batch_exits_1_when_any_target_misses_and_writes_every_row(tmp_path, capsys):
    csv = tmp_path / "t.csv"
    csv.write_text("x,y\n1.5,1.2\n9,9\n")
    out = tmp_path / "o.jsonl"
    assert cli.main(["reach", "--targets", str(csv), "--out", str(out), "--quiet"]) == 1
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["status"] for r in recs] == ["reached", "out_of_reach"]
    assert "1/2 targets reached" in capsys.readouterr().err


def test_plot_with_targets_is_refused_before_any_work(tmp_path, capsys):
    csv = tmp_path / "t.csv"
    csv.write_text("x,y\n1.5,1.2\n")
    for option in ("--plot", "--animate"):
        out = tmp_path / "o.jsonl"
        assert cli.main(["reach", "--targets", str(csv), "--out", str(out), option, str(tmp_path / "p.png")]) == 2
        assert f"{option[2:]}: draws one reach" in capsys.readouterr().err and not out.exists()


def test_the_3d_arm_names_its_base_and_both_distances(capsys):
    assert cli.main(["reach", "1.0", "0.5", "0.8", "--preset", "constrained"]) == 0
    out = capsys.readouterr().out
    assert f"in 3D, on a rotating base of {cli.CLI_BASE_STATES} states" in out
    assert "from the target in 3D (the tolerance 0.1 is judged on it)" in out
    assert "in the arm's plane" in out and "from the plane point" in out
    assert "the end effector is" in out  # the reason speaks of the 3D distance
    assert cli.main(["reach", "1.0", "0.5", "0.8", "--preset", "constrained", "--json", "--base-states", "64"]) == 0
    assert json.loads(capsys.readouterr().out)["base_states"] == 64


def test_base_states_is_refused_for_a_2d_target(capsys):
    assert cli.main(["reach", "1.5", "1.2", "--base-states", "64"]) == 2
    assert "base-states:" in capsys.readouterr().err


def test_the_3d_plot_draws_the_plane_and_a_top_view(tmp_path):
    from PIL import Image

    png = tmp_path / "r3.png"
    assert cli.main(["reach", "1.0", "0.5", "0.8", "--preset", "constrained", "--plot", str(png)]) == 0
    with Image.open(png) as im:
        assert im.size[0] > 1.8 * im.size[1]  # two panels side by side
        text = im.text
    assert text["cmlarm:command"].startswith("cmlarm reach 1.0 0.5 0.8 --preset constrained --plot ")
    assert text["cmlarm:version"] == _core.__version__
    assert json.loads(text["cmlarm:figures"])["indices"][0] >= 0


def _no_matplotlib(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "matplotlib" else real(name, *a))


def test_a_missing_matplotlib_is_named_before_any_work(monkeypatch, capsys, tmp_path):
    _no_matplotlib(monkeypatch)

    def no_work(*args):
        raise AssertionError("reached before checking for matplotlib")

    monkeypatch.setattr(cli_arm, "reacher", no_work)
    assert cli.main(["reach", "1.5", "1.2", "--plot", str(tmp_path / "a.png")]) == 2
    assert "plot: needs matplotlib" in capsys.readouterr().err
    assert cli.main(["reach", "1.5", "1.2", "--animate", str(tmp_path / "a.gif")]) == 2
    assert "pip install matplotlib" in capsys.readouterr().err
    out = tmp_path / "report"
    assert cli.main(["reproduce", "--quick", "--out", str(out), "--quiet"]) == 2
    assert "reproduce: needs matplotlib" in capsys.readouterr().err and not out.exists()
    assert cli.main(["compare", "--quick", "--out", str(out), "--quiet"]) == 2
    assert "compare: needs matplotlib" in capsys.readouterr().err and not out.exists()
    assert cli.main(["track", "--circle", "1,1,0.5", "--ticks", "3", "--plot", str(tmp_path / "t.png")]) == 2
    assert "plot: needs matplotlib" in capsys.readouterr().err
    with pytest.raises(MissingPackage):
        plots.pyplot()
