"""Bad input to a walk (cmlarm.legged.walk, cmlarm.legged.cpg, cmlarm walk) refused by name before any work, the walk's limits,
--out written whole (a device or a pipe in place), and a Ctrl-C that leaves no partial file. Every walk here is a
short kinematic one of the closed form (a CML build takes seconds); refusals come before the legs are built."""

import math
import os
import re
import stat
import threading

import numpy as np
import pytest

import cmlarm.io.progress
import cmlarm.legged.walk
from cmlarm.cli import main
from cmlarm.legged.cpg import Cpg, CpgConfig, config_for_duty
from cmlarm.legged.quadruped import CmlLegs
from cmlarm.legged.simulation import A1World, write_gif
from cmlarm.legged.walk import MAX_CONTROL_HZ, MAX_PHYSICS_HZ, MAX_SECONDS, MAX_STEPS, MAX_TICKS, Block, walk

#: A walk of two control ticks of the closed form, no physics.
QUICK = ["walk", "--sim", "kinematic", "--controller", "closed-form", "--seconds", "0.004", "--quiet"]


def run(argv, capsys):
    """cmlarm's exit status, stdout and stderr for argv (argparse's own refusals exit 2 too)."""
    try:
        code = main(argv)
    except SystemExit as exit:
        code = exit.code
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def no_walk(monkeypatch):
    """A walk that must not start: the refusal must come before any work."""
    def refuse(*args, **kwargs):
        raise AssertionError("the walk started before its input was refused")

    monkeypatch.setattr(cmlarm.legged.walk, "walk", refuse)


# 1. the limits, in walk() itself (the Python API) and so in the CLI: refused before the first tick

@pytest.mark.parametrize("kwargs, message", [
    (dict(seconds=1e9), "seconds: is 1000000000.0; must be finite and > 0, at most 3600 s"),
    (dict(seconds=MAX_SECONDS * 1.001, control_hz=50, physics_hz=100), "seconds: is"),
    (dict(control_hz=1e9, physics_hz=1e9, seconds=0.1), "control_hz: is 1000000000.0"),
    (dict(control_hz=2 * MAX_CONTROL_HZ, physics_hz=2 * MAX_CONTROL_HZ), "control_hz"),
    (dict(physics_hz=2 * MAX_PHYSICS_HZ), "physics_hz: is 20000.0; must be finite and > 0, at most 10000 Hz"),
    (dict(seconds=MAX_SECONDS), "control ticks; at most 300,000"),  # 1.8 million at 500 Hz
    (dict(seconds=400, control_hz=100, physics_hz=MAX_PHYSICS_HZ), "physics steps"),  # 4 million
    (dict(settle_s=1e9), "settle_s"), (dict(smooth_s=1e9), "smooth_s"),
])
def test_the_limits_of_a_walk(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        walk("closed-form", CpgConfig(), **{"sim": "kinematic", **kwargs})


def test_a_walk_at_the_limits_is_accepted():
    assert MAX_TICKS <= 10 ** 6 and MAX_STEPS <= 10 ** 7
    stream = walk("closed-form", CpgConfig(), seconds=MAX_SECONDS, control_hz=50, physics_hz=100, sim="kinematic")
    next(stream)  # built and checked; one tick, not the hour
    stream.close()


@pytest.mark.parametrize("argv, message", [
    (["--seconds", "1e9"], "seconds: is 1000000000.0"),
    (["--control-hz", "1e9", "--physics-hz", "1e9", "--seconds", "0.1"], "control_hz: is 1000000000.0"),
    (["--physics-hz", "1e6"], "physics_hz: is 1000000.0"),
    (["--seconds", "3000"], "control ticks"),
    (["--seconds", "200", "--video", "v.gif", "--sim", "pybullet"], "video: 200 s at 25 frames a second"),
])
def test_the_cli_refuses_a_walk_beyond_the_limits(argv, message, capsys):
    code, _, err = run(QUICK + argv, capsys)
    assert code == 2 and message in err, err


# 2. --out written whole, through a temporary file; a device or a pipe in place

@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="Linux's /dev/full")
def test_out_to_a_full_device_fails_naming_out_and_leaves_the_device(capsys):
    code, _, err = run(QUICK + ["--out", "/dev/full", "--force"], capsys)
    assert code == 2 and "out: cannot write /dev/full" in err, err
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)  # written in place, never replaced by a file


def test_out_to_dev_null_is_written_in_place(capsys):
    code, _, err = run(QUICK + ["--out", os.devnull], capsys)
    assert code == 0, err
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


def test_out_to_a_fifo_is_written_in_place(tmp_path, capsys):
    fifo = tmp_path / "walk.fifo"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo).read()), daemon=True)
    reader.start()
    try:
        code, _, err = run(QUICK + ["--out", str(fifo)], capsys)
    finally:
        try:  # a reader still waiting (the walk never opened the pipe): let it go
            os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        except OSError:
            pass
        reader.join(10)
    assert code == 0, err
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and not (tmp_path / "walk.fifo.part").exists()
    assert len(got) == 1 and len(got[0].splitlines()) == 2  # one line per control tick


# 3. every output checked before any work

@pytest.mark.parametrize("option, where, message", [
    ("--out", "folder", "out: {} is a folder"),
    ("--plot", "missing/w.png", "plot: the folder of {} does not exist"),
    ("--video", "missing/w.gif", "video: the folder of {} does not exist"),
    ("--out", "", "out: is "), ("--plot", "", "plot: is "),  # '' or empty: the command's check or the CLI's
])
def test_outputs_are_checked_before_the_walk(option, where, message, tmp_path, capsys, no_walk):
    (tmp_path / "folder").mkdir()
    path = str(tmp_path / where) if where else ""
    sim = ["--sim", "pybullet"] if option == "--video" else []
    code, _, err = run(QUICK + sim + [option, path, "--force"], capsys)
    assert code == 2 and message.format(path) in err, err


def test_one_file_for_two_outputs_is_refused(tmp_path, capsys, no_walk):
    path = str(tmp_path / "w.png")
    code, _, err = run(QUICK + ["--out", path, "--plot", path], capsys)
    assert code == 2 and "plot: " in err and "another option's output" in err, err


# 4. rates of the library's functions

@pytest.mark.parametrize("fps", [0, -1.0, math.nan, math.inf, True, "25"])
def test_a_video_rate_that_is_no_rate_is_refused(fps):
    with pytest.raises(ValueError, match="^video_fps: is"):
        walk("closed-form", CpgConfig(), seconds=0.1, sim="kinematic", frames=[], video_fps=fps)
    with pytest.raises(ValueError, match="^fps: is"):
        write_gif([np.zeros((2, 2, 3), np.uint8)], os.devnull, fps)


@pytest.mark.parametrize("value", [0, -500.0, math.nan, math.inf, True, "500", None, 10 ** 400])
def test_physics_and_cpg_rates_are_numbers(value):
    with pytest.raises(ValueError, match="^physics_hz: is"):
        A1World([], physics_hz=value)
    with pytest.raises(ValueError, match="^dt: is"):
        Cpg().step(value)


# 5. CpgConfig's numbers are numbers: a bool is not

NUMERIC = ["f_swing", "f_stance", "mu", "alpha", "coupling", "d_step", "h", "g_c", "g_p"]


@pytest.mark.parametrize("field", NUMERIC)
@pytest.mark.parametrize("value", [True, False, "5", None, [1.0], complex(1, 0), 10 ** 400, math.nan, -math.inf, -1.0])
def test_cpg_config_refuses_what_is_no_number_naming_the_field(field, value):
    with pytest.raises(ValueError, match=f"^{field}: is"):
        CpgConfig(**{field: value})


@pytest.mark.parametrize("field", ["f_swing", "f_stance", "mu", "d_step", "h", "g_c", "g_p"])
def test_cpg_config_bounds_its_rates_and_lengths(field):
    with pytest.raises(ValueError, match=f"^{field}: is 1e\\+308; must be finite and >=? 0, at most"):
        CpgConfig(**{field: 1e308})  # alpha and the coupling are bounded by the step (below)


def test_cpg_config_takes_numpy_numbers_and_refuses_a_bad_gait():
    cfg = CpgConfig(f_swing=np.float64(4.0), f_stance=np.int64(2), g_c=0)
    assert cfg.duty_factor == pytest.approx(4 / 6)
    for gait in ("", None, ["trot"], 1):
        with pytest.raises(ValueError, match="^gait: is"):
            CpgConfig(gait=gait)


@pytest.mark.parametrize("duty, stride, message", [
    (True, 2.0, "duty_factor: is True"), ("0.5", 2.0, "duty_factor: is '0.5'"), (math.nan, 2.0, "duty_factor"),
    (10 ** 400, 2.0, "duty_factor: is too large"), (0.999999, 900.0, "duty_factor: 0.999999 at 900"),
    (0.5, True, "stride_hz: is True"), (0.5, 1e308, "stride_hz: is 1e+308"), (0.5, -1, "stride_hz: is -1"),
])
def test_config_for_duty_refuses_odd_numbers(duty, stride, message):
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        config_for_duty(duty, stride)


def test_the_cpg_step_bound_holds_the_coupling_and_the_start():
    with pytest.raises(ValueError, match="coupling 1000 makes the CPG's phases oscillate"):
        Cpg(CpgConfig(coupling=1000.0)).step(0.002)  # 4 x 1000 x 0.002 = 8: the phases would blow up
    with pytest.raises(ValueError, match="r0 9"):
        Cpg(r0=9.0).step(0.002)  # alpha r0^2 dt = 8.1: the amplitude would overshoot below zero
    for r0 in (0, True, math.nan, 100.0):
        with pytest.raises(ValueError, match="^r0: is"):
            Cpg(r0=r0)


# 6. --block, and Block.parse

@pytest.mark.parametrize("text", ["", " ", ":::", "FR:lower:-1", "FR::-1:0", "FR:lower:nan:0", "FR:lower:-inf:0",
                                  "FR:lower:0:-1", "FR:lower:1e309:2", None, 5])
def test_bad_block_text_is_refused_naming_block(text):
    with pytest.raises(ValueError, match="^block: is"):
        Block.parse(text, 1.0)


@pytest.mark.parametrize("at", [True, "1", math.nan, math.inf, -1.0])
def test_a_bad_block_time_is_refused(at):
    with pytest.raises(ValueError, match="^block-at: is"):
        Block.parse("FR:lower:-1:0", at)


def test_an_empty_block_option_is_refused(capsys, no_walk):
    code, _, err = run(QUICK + ["--block", ""], capsys)
    assert code == 2 and "block: is " in err, err  # '' (Block.parse) or empty (the CLI's check of every option)


# 7. the help says what --out holds

def test_the_help_of_out_says_one_line_per_tick_per_controller(capsys):
    code, out, _ = run(["walk", "--help"], capsys)
    text = " ".join(out.split())
    assert code == 0 and "one JSON object per control tick per controller" in text and '"controller"' in text


# 8. a kinematic walk has no physics to report

def test_a_kinematic_walk_prints_no_physics_rate(capsys):
    code, out, err = run(QUICK, capsys)
    assert code == 0, err
    assert "control 500 Hz" in out and not re.search(r"physics [\d.]+ Hz", out)


# 10. Ctrl-C: exit 130, no partial --out, an older --out kept

def test_ctrl_c_during_a_walk_leaves_no_partial_out(tmp_path, capsys, monkeypatch):
    def interrupted(items, *args, **kwargs):
        for k, item in enumerate(items):
            if k == 1:
                raise KeyboardInterrupt
            yield item

    monkeypatch.setattr(cmlarm.io.progress, "progress", interrupted)
    out = tmp_path / "w.jsonl"
    code, _, err = run(QUICK + ["--out", str(out)], capsys)
    assert code == 130 and "interrupted" in err
    assert not out.exists() and not (tmp_path / "w.jsonl.part").exists()
    out.write_text("the last walk\n")
    code, _, _ = run(QUICK + ["--out", str(out), "--force"], capsys)
    assert code == 130 and out.read_text() == "the last walk\n"  # replaced only by a finished walk
    assert os.listdir(tmp_path) == ["w.jsonl"]


# the rest of the surface, as a fuzzing tester would try it

@pytest.mark.parametrize("kwargs, message", [
    (dict(seconds=True), "seconds: is True"), (dict(seconds="1"), "seconds: is '1'"), (dict(seconds=None), "seconds"),
    (dict(seconds=10 ** 400), "seconds: is too large"), (dict(seconds=-math.inf), "seconds"),
    (dict(control_hz=1e308), "control_hz"), (dict(physics_hz=0), "physics_hz: is 0"),
    (dict(sim=""), "sim: is ''"), (dict(sim=None), "sim"), (dict(sim=["kinematic"]), "sim"),
    (dict(controller=""), "controller: is ''"), (dict(controller=["cml"]), "controller"), (dict(controller=None), "controller"),
    (dict(cpg=None), "cpg: is None"), (dict(cpg={"gait": "trot"}), "cpg"),
    (dict(block="FR:lower:-1:0"), "block: is 'FR:lower:-1:0'; must be a Block"),
    (dict(block=Block("FR", "lower", -1.0, 0.0, True)), "block-at: is True"),
    (dict(block=Block("FR", "lower", True, 2.0, 0.05)), "range"), (dict(block=Block(["FR"], "lower", -1, 0, 0.05)), "leg"),
    (dict(block=Block("FR", None, -1, 0, 0.05)), "link"), (dict(block=Block("FR", "lower", -1, 10 ** 400, 0.05)), "range"),
    (dict(frames=()), "frames: is tuple"), (dict(gc_off="yes"), "gc_off"), (dict(settle_s=math.inf), "settle_s"),
    (dict(smooth_s=True), "smooth_s: is True"), (dict(seed=True), "seed: is True"), (dict(seed=-1), "seed: is -1"),
    (dict(seed=2 ** 70), "seed"),
])
def test_odd_walk_arguments_are_refused_by_name(kwargs, message):
    args = {"controller": "closed-form", "cpg": CpgConfig(), "sim": "kinematic", "seconds": 0.1, **kwargs}
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        walk(**args)


@pytest.mark.parametrize("kwargs, message", [
    (dict(tolerance=True), "tolerance: is True"), (dict(tolerance=0), "tolerance: is 0"),
    (dict(tolerance=1e308), "tolerance: is 1e+308"), (dict(deadline=0), "deadline: is 0"),
    (dict(deadline=True), "deadline: is True"), (dict(deadline=1e12), "deadline: is 1000000000000.0"),
    (dict(deadline=math.nan), "deadline: is nan"),
])
def test_odd_cml_settings_are_refused_before_the_legs_are_built(kwargs, message):
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        CmlLegs(**kwargs)


@pytest.mark.parametrize("argv, message", [
    (["--seconds", ""], "--seconds: is ''"), (["--seconds", "1e999"], "finite"), (["--seconds", "-0"], "seconds: is -0.0"),
    (["--control-hz", "0"], "control_hz: is 0.0"), (["--physics-hz", "1e308"], "physics_hz"),
    (["--smooth", "nan"], "finite"), (["--smooth", "1e308"], "smooth_s"), (["--f-swing", "True"], "need a number"),
    (["--f-swing", "1e9"], "f_swing: is 1000000000.0"), (["--height", "1e308"], "h: is 1e+308"),
    (["--duty", "0.5", "--stride-hz", "1e308"], "stride_hz"), (["--duty", "nan", "--stride-hz", "2"], "finite"),
    (["--block", "FR:lower:-1:0", "--block-at", "-1"], "block-at: is -1.0"),
    (["--block", "FR:lower:nan:0"], "block: is 'FR:lower:nan:0'"),
    (["--controller", "cml", "--tolerance", "0"], "tolerance: is 0.0"),
    (["--controller", "cml", "--tolerance", "1e308"], "tolerance: is 1e+308"),
    (["--controller", "cml", "--deadline", "1e12"], "deadline: is 1000000000000.0"),
    (["--seed", "-1"], "--seed"), (["--seed", "1.5"], "--seed"), (["--video", ""], "video"),
])
def test_odd_options_exit_2_naming_the_option(argv, message, capsys):
    code, _, err = run(QUICK + argv, capsys)
    assert code == 2 and message in err, err


def test_a_pictures_format_is_checked_before_the_walk(capsys, tmp_path):
    """--plot w.txt failed after the walk with matplotlib's message; --plot /dev/full printed "wrote"."""
    for path in (str(tmp_path / "w.txt"), "/dev/full"):
        assert main(["walk", "--sim", "kinematic", "--seconds", "0.05", "--quiet", "--plot", path]) == 2
        assert "plot: " + path + " is of an unknown format" in capsys.readouterr().err
