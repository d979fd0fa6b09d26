"""`cmlarm sweep`'s spec: cells counted before any list is built and refused beyond the limit, the spec read with
files.read_toml, odd values in every key refused naming the file and the key (the CLI exits 2, no traceback),
and the example sweep varying what its figure depends on. No cluster: the spec is checked before any work."""

import os
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest

from cmlarm import cli
from cmlarm.lab.sweep import load_spec, parse_spec, run_sweep
from cmlarm.lab.sweep.cells import MAX_TARGETS, execute
from cmlarm.lab.sweep.spec import MAX_CELLS

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "sweep-small.toml"


def reach(**grid):
    return {"experiment": "reach", "grid": grid}


def peak_bytes(fn):
    """The peak of Python's allocations while fn() runs (its exception, if any, returned beside it)."""
    tracemalloc.start()
    try:
        try:
            fn()
            err = None
        except ValueError as e:
            err = e
        return tracemalloc.get_traced_memory()[1], err
    finally:
        tracemalloc.stop()


# ---- counting the cells --------------------------------------------------------------------------------------

# Sizes a run of the old code survives too (it built the lists: 2,000,000 integers are some 70 MB, and 10^8 of
# them were 5.7 GB before its MemoryError); 2^200 is refused before its count would overflow a list.
@pytest.mark.parametrize("grid, message", [
    ({"seed": {"start": 0, "stop": 2_000_000}}, "2,000,000 cells (seed: 2,000,000 values)"),
    ({"tolerance": {"start": 0.01, "stop": 1.0, "num": 2_000_000}}, "2,000,000 cells (tolerance: 2,000,000 values)"),
    ({"factorize": {"max_inits": {"start": 0, "stop": 2 ** 200}}}, "about 10^60 cells"),
    ({"seed": {"start": 0, "stop": 2000}, "d": {"start": 1, "stop": 1001}},
     "2,000,000 cells (d: 1,000 values, seed: 2,000 values)"),
    ({"seed": {"start": 0, "stop": 50_000}, "tolerance": [0.1, 0.2, 0.3]}, "150,000 cells"),
])
def test_a_spec_over_the_limit_is_refused_before_any_list_is_built(grid, message):
    peak, err = peak_bytes(lambda: parse_spec(reach(**grid), "big.toml"))
    assert err is not None and message in str(err) and f"more than {MAX_CELLS:,}" in str(err)
    assert str(err).startswith("big.toml: grid:")
    assert peak < 200_000  # no list of the range's values


def test_the_limit_itself_and_a_large_spec_counted_without_its_cells():
    spec = parse_spec(reach(seed={"start": 0, "stop": 100}, d={"start": 1, "stop": 1 + MAX_CELLS // 100}))
    assert spec.size == MAX_CELLS == 100_000 and len(spec.values["d"]) == 1000
    with pytest.raises(ValueError, match="100,001 cells"):
        parse_spec(reach(seed={"start": 0, "stop": MAX_CELLS + 1}))
    # counting is arithmetic: the values lists are built, never the cells
    peak, err = peak_bytes(lambda: parse_spec(reach(seed={"start": 0, "stop": 100}, d={"start": 1, "stop": 1001})))
    assert err is None and peak < 2_000_000


def test_a_range_counts_as_pythons_range():
    for start, stop, step in ((0, 10, 3), (10, 0, -3), (7, 9, 5), (-4, 4, 2), (2 ** 70, 2 ** 70 + 9, 4)):
        spec = parse_spec(reach(seed=0, factorize={"max_inits": {"start": start, "stop": stop, "step": step}}))
        assert spec.values["factorize.max_inits"] == list(range(start, stop, step))
    for start, stop, step in ((5, 5, 1), (5, 0, 1), (0, 5, -1)):
        with pytest.raises(ValueError, match="grid.factorize.max_inits: has no values"):
            parse_spec(reach(factorize={"max_inits": {"start": start, "stop": stop, "step": step}}))
    spec = parse_spec(reach(tolerance={"start": -1e308, "stop": 1e308, "num": 3}))  # b - a overflows; no value does
    assert spec.values["tolerance"] == [-1e308, 0.0, 1e308]


# ---- reading the file ----------------------------------------------------------------------------------------

def test_the_spec_file_is_read_within_the_limits(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text('experiment = "reach"\n[grid]\narm = ' + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ValueError, match="deep.toml nests arrays and tables more than 32 deep"):
        load_spec(str(deep))
    bad = tmp_path / "bad-utf8.toml"
    bad.write_bytes(b'experiment = "reach"\n[grid]\narm = "ring3\xff"\n')
    with pytest.raises(ValueError, match=r"bad-utf8.toml is not UTF-8"):
        load_spec(str(bad))
    with pytest.raises(ValueError, match="spec: cannot read"):
        load_spec(str(tmp_path))
    os.mkfifo(tmp_path / "pipe.toml")  # opened, it would wait for a writer
    with pytest.raises(ValueError, match="pipe.toml is not a regular file"):
        load_spec(str(tmp_path / "pipe.toml"))
    huge = tmp_path / "huge.toml"
    huge.write_text('experiment = "reach"\n[grid]\ntolerance = ' + "9" * 309 + "\n")  # no float holds it
    with pytest.raises(ValueError, match="huge.toml: grid.tolerance is an integer of 309 digits"):
        load_spec(str(huge))


# ---- odd values in every key ---------------------------------------------------------------------------------

ODD = [
    ("[grid]\nd = 0\n", "grid.d: is 0; must be an integer in 1..1048576"),
    ("[grid]\nd = -256\n", "grid.d: is -256"),
    ("[grid]\nd = 99999999999999999999999\n", "grid.d: is 99999999999999999999999"),
    ("[grid]\nd = true\n", "grid.d: is True; must be an integer"),
    ("[grid]\nd = nan\n", "grid.d: is nan; must be an integer"),
    ("[grid]\nd = {}\n", "grid.d: a range is {start, stop}"),
    ("[grid]\nseed = -1\n", "grid.seed: is -1; must be an integer in 0..4294967294"),
    ("[grid]\nseed = {start = -2, stop = 2}\n", "grid.seed: runs from -2 to 1"),
    ("[grid]\nseed = {start = 0, stop = 99999999999999999999}\n", "grid.seed: runs from 0 to 99999999999999999998"),
    ("[grid]\nseed = {start = 0, stop = 9, step = 1.5}\n", "grid.seed.step: is 1.5; must be an integer"),
    ("[grid]\nseed = {start = 0, stop = 9, step = true}\n", "grid.seed.step: is True"),
    ("[grid]\ntolerance = nan\n", "grid.tolerance: is nan; must be finite"),
    ("[grid]\ntolerance = -inf\n", "grid.tolerance: is -inf; must be finite"),
    ("[grid]\ntolerance = " + str(2 ** 1024 - 1) + "\n", "grid.tolerance: is an integer of 309 digits"),
    ("[grid]\ntolerance = [0.1, 0.1]\n", "grid.tolerance: lists the value 0.1 twice"),
    ("[grid]\ntolerance = {start = 0.1, stop = inf, num = 3}\n", "grid.tolerance.stop: is inf"),
    ("[grid]\ntolerance = {start = 0.1, stop = 0.2, num = 0}\n", "grid.tolerance.num: is 0; must be an integer >= 1"),
    ("[grid]\ntolerance = {start = 0.1, stop = 0.2, num = -5}\n", "grid.tolerance.num: is -5"),
    ("[grid]\ntolerance = {start = 0.1, stop = 0.2, num = 2.0}\n", "grid.tolerance.num: is 2.0"),
    ("[grid]\naim = true\n", "grid.aim: is True; must be a number"),
    ("[grid]\narm = 3\n", "grid.arm: is 3; must be a string"),
    ("[grid]\narm = \"\"\n", "grid.arm: ''"),
    ("[grid]\narm = [[\"ring3\"]]\n", "grid.arm[0]: is ['ring3']; must be a string"),
    ("[grid]\nmethod = [\"resonator\", {start = 1, stop = 2}]\n", "grid.method[1]: is {'start': 1, 'stop': 2}"),
    ("[grid]\nfactorize = 3\n", "grid.factorize: must be a table"),
    ("[grid]\nfactorize = {}\n", "grid: is empty"),
    ("[grid.factorize]\npolish = 1\n[grid]\narm = \"ring3\"\n", "grid.factorize.polish: is 1; must be true or false"),
    ("[grid.factorize]\norder = \"random\"\n", "grid.factorize.order: is 'random'"),
    ("[grid]\nd = 256\n[targets]\ncount = 0\n", f"targets.count: is 0; must be an integer in 1..{MAX_TARGETS}"),
    ("[grid]\nd = 256\n[targets]\ncount = 1000000000000\n", "targets.count: is 1000000000000"),
    ("[grid]\nd = 256\n[targets]\nseed = -3\n", "targets.seed: is -3"),
    ("[grid]\nd = 256\n[targets]\nseed = []\n", "targets.seed: has no values"),
    ("[grid]\nd = 256\ntargets = 3\n", "grid: unknown key 'targets'"),
    ("[grid]\nd = 256\n[report]\nfigure = 3\n", "report.figure: is 3"),
    ("[grid]\nd = 256\n[report]\nby = [\"arm\"]\n", "report.by: is ['arm']"),
    ("[grid]\nd = 256\n[report]\nseries = \"\"\n", "report.series: is ''"),
    ("description = 3\n[grid]\nd = 256\n", "description: must be a string"),
    ("grid = []\n", "grid: must be a table"),
    ("grid = {}\n", "grid: is empty"),
]


@pytest.mark.parametrize("text, message", ODD)
def test_odd_values_are_refused_naming_the_file_and_the_key(tmp_path, text, message):
    path = tmp_path / "odd.toml"
    path.write_text('experiment = "reach"\n' + text)
    with pytest.raises(ValueError) as err:
        load_spec(str(path))
    assert message in str(err.value) and str(err.value).startswith(str(path))


def test_track_settings_bounds_and_an_odd_spec_on_the_command_line(tmp_path):
    with pytest.raises(ValueError, match="targets.ticks: is 0"):
        parse_spec({"experiment": "track", "grid": {"arm": "paper"}, "targets": {"ticks": 0}}, "t.toml")
    with pytest.raises(ValueError, match="a spec is a table"):
        parse_spec(["reach"], "t.toml")
    path = tmp_path / "odd.toml"
    path.write_text('experiment = "reach"\n[grid]\nseed = {start = 0, stop = 2000000}\n')
    for extra in ([], ["--dry-run"]):  # refused at once, as bad input, with no traceback
        args = ["sweep", str(path), "--out", str(tmp_path / "o"), *extra]
        done = subprocess.run([sys.executable, "-m", "cmlarm", *args], capture_output=True, text=True, timeout=60)
        assert done.returncode == 2 and "Traceback" not in done.stderr
        assert "grid: 2,000,000 cells (seed: 2,000,000 values), more than 100,000" in done.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("option, value, message", [
    ("--workers", "100000000", "--workers: must be in 0..256"),
    ("--workers", "-1", "--workers: must be in 0..256"),
    ("--workers", "2.5", "--workers: must be an integer"),
    ("--timeout", "1e300", "--timeout: must be > 0 and at most 3600 s"),
    ("--timeout", "inf", "--timeout"),
    ("--timeout", "0", "--timeout"),
])
def test_fan_out_options_are_bounded(tmp_path, capsys, option, value, message):
    path = tmp_path / "s.toml"
    path.write_text('experiment = "reach"\n[grid]\nd = 256\n')
    with pytest.raises(SystemExit) as stop:  # a dry run: code that took the value would start no cluster either
        cli.main(["sweep", str(path), "--out", str(tmp_path / "o"), option, value, "--dry-run"])
    assert stop.value.code == 2 and message in capsys.readouterr().err


def test_run_sweep_bounds_its_workers(tmp_path):
    spec = parse_spec({"experiment": "reach", "grid": {"d": 256}})
    for bad in (-1, 257, 10 ** 8, True, 2.0):
        with pytest.raises(ValueError, match="workers: is"):
            run_sweep(spec, str(tmp_path / "o"), workers=bad, dry_run=True)


# ---- the example ---------------------------------------------------------------------------------------------

def test_the_example_sweeps_a_setting_its_figure_depends_on():
    """The example's figure, the share within 0.03, is set by the arm's resolution and the targets: two seeds of
    the basis and restarts gave the same share in every row (std 0). Its swept seed is the target set's, and the
    two sets give ring3 different shares (ring3's cells of hopfield, the faster: 0.4 s each)."""
    spec = load_spec(str(EXAMPLE))
    assert spec.size == 16 and "targets.seed" in spec.swept and "seed" not in spec.swept
    figure = spec.report["figure"]
    cells = [c for c in spec.cells() if c["arm"] == "ring3" and c["method"] == "hopfield"]
    assert len(cells) == 2
    shares = [execute("reach", c)["records"][0][figure] for c in cells]
    assert shares[0] != shares[1]
