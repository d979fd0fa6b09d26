"""`cmlarm experiment walk` (issue 21's evidence): its cases, records, table and bad input."""

import json

import pytest

from cmlarm.cli import main
from cmlarm.lab.experiments import walk as exp


def test_a_case_walks_both_controllers_and_the_table_shows_them(tmp_path, capsys):
    table = tmp_path / "walk.md"
    assert main(["experiment", "walk", "--cases", "trot-blocked-knee", "--seconds", "0.6", "--seed", "2",
                 "--table", str(table), "--quiet"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["case"] == "trot-blocked-knee" and rec["seed"] == 2 and rec["block"]["at"] == pytest.approx(0.3)
    walks = {w["controller"]: w for w in rec["walks"]}
    assert set(walks) == {"cml", "closed-form"}
    assert rec["compare"]["distance_ratio"] == pytest.approx(walks["cml"]["distance_m"] / walks["closed-form"]["distance_m"])
    assert walks["cml"]["after_block"]["blocked_states"] > 0 and walks["closed-form"]["after_block"]["blocked_states"] == 0
    text = table.read_text()
    assert text.count("| trot-blocked-knee") == 4 and f"{rec['compare']['distance_ratio']:.3f}" in text


def test_bad_input(capsys):
    for argv, message in ((["--cases", "gallop"], "unknown ['gallop']"), (["--seconds", "0"], "seconds: is 0"),
                          (["--d", "256"], "not among its options"), (["--table", "/no/such/dir/t.md"], "does not exist")):
        assert main(["experiment", "walk", "--quiet"] + argv) == 2
        assert message in capsys.readouterr().err
    with pytest.raises(ValueError, match="unknown"):
        exp.walk_cases(["nope"], 0, 1.0)
