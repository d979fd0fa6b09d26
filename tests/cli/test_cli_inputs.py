"""The command line's reach and track under odd input, as a fuzzing tester found it: every error exit 2 naming the
argument, every output checked before the work, finite records for any finite target, a closed pipe quiet."""

import json
import os
import stat
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from cmlarm import cli

SCENE = {"link_radius": 0.05, "obstacles": [{"type": "circle", "center": [0.0, 2.5], "radius": 0.2}]}


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text if isinstance(text, str) else json.dumps(text))
    return str(p)


def fails(capsys, argv, match):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert match in err, err
    assert "Traceback" not in err


@pytest.mark.parametrize("scene, match", [
    ("[" * 100_000, "nests lists and objects more than 32 deep"),
    ('{"link_radius": ' + "9" * 400 + ', "obstacles": []}', "link_radius is an integer of 400 digits"),
    ({"link_radius": 0.05, "obstacles": [{"type": ["circle"], "center": [0, 2], "radius": 0.2}]},
     "obstacles[0].type: is ['circle']"),
], ids=["deep", "huge-int", "list-type"])
def test_bad_scene_files_are_named(tmp_path, capsys, scene, match):
    fails(capsys, ["reach", "-1.5", "1.0", "--scene", write(tmp_path, "s.json", scene)], match)


def test_bad_spec_file_is_named(tmp_path, capsys):
    spec = '{"segments": [{"graph": "ring", "states": 19, "length": ' + "1" * 400 + "}]}"
    fails(capsys, ["reach", "1", "0", "--spec", write(tmp_path, "a.json", spec)], "segments[0].length is an integer of 400 digits")
    fails(capsys, ["reach", "1", "0", "--spec", write(tmp_path, "b.json", "[" * 100_000)], "nests lists and objects")


@pytest.mark.parametrize("option", ["--scene", "--spec", "--preset", "--urdf", "--robot"])
def test_an_empty_option_is_refused(capsys, option):
    fails(capsys, ["reach", "1.5", "1.2", option, ""], f"{option[2:]}: is empty")


def test_abbreviations_are_refused_and_misspellings_answered(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["reach", "1.5", "1.2", "--tol", "0.05"])
    assert e.value.code == 2 and "unrecognized arguments: --tol" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["reach", "1.5", "1.2", "--tolerence", "0.05"])
    err = capsys.readouterr().err
    assert "did you mean --tolerance?" in err and "usage: cmlarm reach" in err


def test_a_tiny_link_radius_is_bounded(tmp_path, capsys):
    """Motions were sampled every link radius: 1e-12 asked for some 10^12 checks a motion (a hang)."""
    scene = dict(SCENE, link_radius=1e-12)
    assert cli.main(["reach", "-1.5", "1.0", "--scene", write(tmp_path, "s.json", scene), "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["status"]


def test_far_targets_give_finite_records_or_a_named_error(tmp_path, capsys):
    assert cli.main(["reach", "1e200", "0", "0", "--json"]) == 1
    rec = json.loads(capsys.readouterr().out)
    assert np.isfinite(rec["displacement"]) and rec["displacement"] > 1e199
    fails(capsys, ["reach", "1e301", "0", "0"], "farther than 1e300 from the base")
    targets = write(tmp_path, "t.csv", "x,y,z\n1,0,0.5\n1e301,0,0\n0,1,0.5\n")
    out = str(tmp_path / "o.jsonl")
    fails(capsys, ["reach", "--targets", targets, "--out", out], "line 3")
    assert not os.path.exists(out)  # refused before the first reach


def test_a_long_csv_field_is_named(tmp_path, capsys):
    path = write(tmp_path, "p.csv", "t,x,y\n0," + "1" * 200_000 + ",0\n")
    fails(capsys, ["track", "--path", path], "line 2 is longer than 10000 characters")
    path = write(tmp_path, "q.csv", "t,x,y\n0," + "1" * 5_000 + ",0\n")
    fails(capsys, ["track", "--path", path], "line 2: field larger than field limit")


def test_track_limits_and_fast_paths(capsys, tmp_path):
    fails(capsys, ["track", "--circle", "0,0,1.2", "--ticks", "1000000000000"], "ticks: is 1000000000000")
    out = str(tmp_path / "t.jsonl")
    assert cli.main(["track", "--circle", "0,0,1.2", "--speed", "1e308", "--ticks", "5", "--out", out, "--quiet"]) in (0, 1)
    recs = [json.loads(line) for line in open(out)]
    assert len(recs) == 5 and all(np.all(np.isfinite(r["target"])) for r in recs)
    capsys.readouterr()


def test_track_summary_is_text(capsys):
    assert cli.main(["track", "--circle", "0,0,1.2", "--ticks", "5", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "found by local 5" in out and "{" not in out


def test_outputs_are_checked_before_the_work(tmp_path, capsys):
    fails(capsys, ["track", "--circle", "0,0,1.2", "--ticks", "3", "--plot", str(tmp_path / "x.xyz")],
          "plot: " + str(tmp_path / "x.xyz") + " is of an unknown format .xyz")
    fails(capsys, ["track", "--circle", "0,0,1.2", "--ticks", "3", "--out", str(tmp_path), "--force"], "is a folder")
    fails(capsys, ["reach", "1.5", "1.2", "--animate", str(tmp_path / "no" / "a.gif")], "animate: the folder of")
    fails(capsys, ["track", "--circle", "0,0,1.2", "--ticks", "3", "--animate", str(tmp_path / "a.mp3")], "unknown format")


def test_a_device_is_written_in_place(capsys):
    assert cli.main(["track", "--circle", "0,0,1.2", "--ticks", "3", "--out", "/dev/null", "--quiet"]) == 0
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    fails(capsys, ["track", "--circle", "0,0,1.2", "--ticks", "3", "--out", "/dev/full", "--force", "--quiet"],
          "out: cannot write /dev/full")
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_a_closed_pipe_is_quiet():
    """`cmlarm reach --json | head -c 20`: the reader leaves before the record is written."""
    script = textwrap.dedent("""
        import os, sys
        r, w = os.pipe()
        os.close(r)  # nobody reads: the first write raises BrokenPipeError
        os.dup2(w, 1)
        from cmlarm import cli
        code = cli.main(["reach", "1.5", "1.2", "--json"])
        os.write(2, b"exit %d" % code)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert "exit 141" in done.stderr and "Traceback" not in done.stderr and "Broken pipe" not in done.stderr


def _peak_rss_of_track(tmp_path, rows):
    path = tmp_path / f"p{rows}.csv"
    t = np.arange(rows)
    a = 0.05 / 1.2 * t
    np.savetxt(path, np.column_stack([t, 1.2 * np.cos(a), 1.2 * np.sin(a)]), delimiter=",", header="t,x,y",
               comments="", fmt="%.9g")
    script = ("import resource, sys; from cmlarm import cli; code = cli.main(['track', '--path', sys.argv[1], "
              "'--quiet', '--json']); print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    done = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True, text=True)
    assert done.returncode in (0, 1), done.stderr
    return int(done.stdout.split()[-1]) / 1024  # MB


def test_a_long_path_is_streamed(tmp_path):
    """A track kept every tick's record (some 5 KB): 20,000 ticks held some 100 MB more than 1,000."""
    grown = _peak_rss_of_track(tmp_path, 20_000) - _peak_rss_of_track(tmp_path, 1_000)
    assert grown < 20, f"{grown:.1f} MB more for 19,000 more ticks"


def test_a_deadline_beyond_the_clock_is_refused(capsys):
    """A budget of 1e12 s overflowed the clock's time point: every tick counted as past its deadline."""
    fails(capsys, ["track", "--circle", "0,0,1.2", "--ticks", "2", "--deadline", "1e12"],
          "deadline: is 1000000000000; a tick's budget must be > 0 seconds, at most 1000000")
    import cmlarm

    with pytest.raises(ValueError, match="^deadline: is 10000000; must be > 0 seconds, at most 1000000"):
        cmlarm.TrackConfig(deadline=1e7)
    with pytest.raises(ValueError, match="^deadline: is 10000000; must be > 0 seconds, at most 1000000"):
        cmlarm.FactorizeConfig(deadline=1e7)
    assert cmlarm.make_controller("paper").track([1.5, 1.2], deadline=float("inf")).success


def test_printed_angles_are_directions_and_tolerances_short(capsys):
    import re

    for x, y in ((1.5, 1.2), (-1.0, 0.5), (0.3, 2.0)):
        cli.main(["reach", str(x), str(y), "--preset", "constrained"])
        out = capsys.readouterr().out
        angles = [float(v) for v in re.findall(r"angle +(-?[0-9.]+) deg", out)]
        assert len(angles) == 3 and all(-180 <= a <= 180 for a in angles), out
    data = os.path.join(os.path.dirname(__file__), "..", "data", "arm3.urdf")
    cli.main(["reach", "0.5", "0.6", "1.2", "--urdf", data, "--tip", "tool", "--lock", "wrist=0", "--states", "48"])
    tol = re.search(r"the tolerance (\S+) is judged", capsys.readouterr().out).group(1)
    assert len(tol.replace("0.", "").lstrip("0")) <= 4, tol


def test_indistinguishable_states_name_the_segment(tmp_path, capsys):
    spec = {"segments": [{"length": 1.0, "states": 19}, {"length": 1e-300, "states": 19}]}
    fails(capsys, ["reach", "1", "0", "--spec", write(tmp_path, "tiny.json", spec)],
          "segments[1].states: nodes 0 and 1 are indistinguishable")


def test_endless_and_huge_inputs_are_refused(capsys, tmp_path):
    """--targets /dev/zero read one endless line (8 GB in 15 s); 2,001 --offsets asked for 4 million points."""
    fails(capsys, ["reach", "--targets", "/dev/zero", "--out", str(tmp_path / "z.jsonl")], "targets: /dev/zero line 1 is longer")
    fails(capsys, ["track", "--path", "/dev/zero"], "path: /dev/zero line 1 is longer")
    fails(capsys, ["encode", "0", "0", "--offsets"] + [str(k / 1000) for k in range(2001)], "offsets: 2001 given")
    import cmlarm

    for args, name in (((0, 0), "reach"), ((float("nan"), 1), "link_radius"), ((1, float("inf")), "reach")):
        with pytest.raises(ValueError, match=f"^{name}: "):
            cmlarm.sample_step(*args)
    with pytest.raises(TypeError, match=r"^obstacles\[1\]: is 2; must be a cmlarm.Shape"):
        cmlarm.Scene(0.1, [cmlarm.Shape("circle", [0, 2], radius=0.1), 2])
    with pytest.raises(TypeError, match="^obstacles: must be a list"):
        cmlarm.Scene(0.1, None)
    with pytest.raises(ValueError, match="^stop: is start"):
        cmlarm.io.paths.line((0, 0), (0, 0))


def test_options_that_do_nothing_alone_are_refused(capsys, tmp_path):
    fails(capsys, ["reach", "1", "1", "--out", str(tmp_path / "o.jsonl")], "out: goes with --targets")
    fails(capsys, ["reach", "1", "1", "--chain"], "chain: goes with --targets")
    gif = str(tmp_path / "same.gif")
    fails(capsys, ["reach", "1", "1", "--plot", gif, "--animate", gif], "animate: " + gif + " is --plot's file too")


def test_negative_exponents_are_numbers(capsys):
    assert cli.main(["reach", "-1e-1", "1.5", "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["target"] == [-0.1, 1.5]
    fails(capsys, ["reach", "-inf", "1"], "target: coordinates must be finite")


def test_a_closed_pipe_as_out_is_quiet(tmp_path):
    script = textwrap.dedent("""
        import os, sys
        r, w = os.pipe()
        os.close(r)
        from cmlarm import cli
        code = cli.main(["track", "--circle", "0,0,1.2", "--ticks", "3", "--quiet", "--out", "/dev/fd/%d" % w])
        os.write(2, b"exit %d" % code)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert "exit 141" in done.stderr and "Traceback" not in done.stderr, done.stderr
