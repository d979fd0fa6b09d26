"""`cmlarm sweep`'s store and outputs: a damaged cells.jsonl survived line by line (each malformed line skipped
and counted, its cell run again, the count reported once), every path the sweep writes checked before any work,
the summary grouped in one pass. The cells here count their runs instead of running the experiment."""

import dataclasses
import json
import os
import subprocess
import sys

import pytest

from cmlarm import cli
from cmlarm.lab.sweep import STORE_FILE, Store, parse_spec, read_lines, run_sweep
from cmlarm.lab.sweep import cells as cells_module
from cmlarm.lab.sweep.store import MAX_LINE_BYTES, line_problem, scan_lines
from cmlarm.lab.sweep.summary import groups

SPEC = 'experiment = "reach"\n[grid]\narm = "ring3"\nd = 256\nseed = [0, 1]\n[targets]\ncount = 2\n'


@pytest.fixture
def runs(monkeypatch):
    """The reach experiment's cells replaced by one that counts its runs (same settings, same keys)."""
    calls = []

    def fake(settings):
        calls.append(settings)
        return [{"experiment": "segments", "within_tolerance": 0.5 + settings["seed"] / 4}]

    monkeypatch.setitem(cells_module.EXPERIMENTS, "reach",
                        dataclasses.replace(cells_module.EXPERIMENTS["reach"], run=fake))
    return calls


def spec_file(tmp_path, text=SPEC):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return str(path)


# ---- a damaged store ---------------------------------------------------------------------------------------------

def damaged_lines(key):
    """Lines that are no cell's line, most of them carrying the key of a real cell."""
    ok = {"key": key, "status": "done", "experiment": "reach", "settings": {}, "records": []}
    return [
        json.dumps({"key": "abc"}).encode(),                                  # a key of no form, no status
        json.dumps({"key": [key], "status": "done"}).encode(),                # a key that is a list
        json.dumps({"key": {"k": key}, "status": "done", "settings": {}, "records": []}).encode(),
        json.dumps({k: v for k, v in ok.items() if k != "records"}).encode(),  # done without records
        json.dumps({k: v for k, v in ok.items() if k != "settings"}).encode(),  # done without settings
        json.dumps({**ok, "records": {"a": 1}}).encode(),                     # records no list
        json.dumps({**ok, "records": [1, 2]}).encode(),                       # records no objects
        json.dumps({**ok, "settings": [1]}).encode(),                         # settings no object
        json.dumps({**ok, "status": "finished"}).encode(),                    # an unknown status
        json.dumps({**ok, "status": None}).encode(),
        json.dumps({**ok, "status": "failed"}).encode(),                      # failed without its error
        json.dumps({**ok, "key": key.upper()}).encode(),                      # no key cell_key makes
        json.dumps([ok]).encode(),                                            # no object
        b"[" * 100_000 + b"]" * 100_000,                                      # 100,000 deep
        b'{"key": "' + key.encode() + b'", "status": "done", "records": [' + b"[" * 40 + b"]" * 40
        + b'], "settings": {}}',                                              # 42 deep
        b"not json at all",
        b'{"key": "\x00\x00", "status": "done"}',
        b'{"key": "' + key.encode() + b'", "status": "done\xff"}',           # bad UTF-8
        b'{"key": "' + key.encode() + b'", "pad": "' + b"x" * (MAX_LINE_BYTES + 10) + b'"}',  # beyond the limit
    ]


def test_every_malformed_line_is_skipped_and_counted(tmp_path):
    key = "0123456789abcdef"
    store = tmp_path / STORE_FILE
    good = {"key": "fedcba9876543210", "status": "done", "settings": {"a": 1}, "records": [{"x": 1.0}]}
    bad = damaged_lines(key)
    store.write_bytes(b"\n".join([json.dumps(good).encode(), *bad, b""]) + b'{"key": "' + key.encode())
    scan = scan_lines(str(store))
    assert [line["key"] for line in scan.lines] == [good["key"]]
    assert scan.skipped == len(bad) + 1  # and the torn last line
    assert all(line_problem(json.loads(b)) for b in bad[:13])
    with Store(str(tmp_path)) as s:  # the torn line is cut, every other one kept as it is
        assert s.skipped == len(bad) + 1 and set(s.latest) == {good["key"]} and s.complete() == {good["key"]}
    assert store.read_bytes().endswith(bad[-1] + b"\n")


def test_a_resume_over_damaged_lines_runs_their_cells_again(tmp_path, runs, capsys):
    path, out = spec_file(tmp_path), tmp_path / "o"
    assert cli.main(["sweep", path, "--out", str(out), "--workers", "0", "--quiet"]) == 0
    assert len(runs) == 2
    first, second = (out / STORE_FILE).read_bytes().splitlines()
    key = json.loads(second)["key"]
    bad = damaged_lines(key)
    (out / STORE_FILE).write_bytes(b"\n".join([first, *bad, b""]))  # the second cell's line lost, damage instead
    capsys.readouterr()
    assert cli.main(["sweep", path, "--out", str(out), "--dry-run"]) == 0
    err = capsys.readouterr().err
    assert "2 cells, 1 complete" in err and err.count(f"skipped {len(bad)} damaged lines") == 1
    assert cli.main(["sweep", path, "--out", str(out), "--workers", "0", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert err.count(f"skipped {len(bad)} damaged lines") == 1 and "1 complete before, 1 done now" in err
    assert len(runs) == 3 and runs[-1]["seed"] == 1  # only the lost cell ran again
    assert read_lines(str(out / STORE_FILE))[-1]["key"] == key
    assert "2 cells: 2 done, 0 failed" in (out / "summary.md").read_text()


def test_a_done_line_of_odd_settings_is_summarised_with_its_cells_own(tmp_path, runs):
    spec = parse_spec({"experiment": "reach", "grid": {"arm": ["ring3", "ring4"], "d": 256}, "targets": {"count": 2}})
    out = tmp_path / "o"
    run_sweep(spec, str(out), workers=0)
    lines = read_lines(str(out / STORE_FILE))
    odd = [{**line, "settings": {"arm": [["x"]], "d": {"y": 1}}} for line in lines]  # keys kept, settings not
    (out / STORE_FILE).write_text("".join(json.dumps(line) + "\n" for line in odd))
    res = run_sweep(spec, str(out), workers=0)
    assert (res.skipped, res.done, len(runs)) == (2, 0, 2)
    text = (out / "summary.md").read_text()
    assert "| ring3 | 1 | 0 | 1 |" in text and "| ring4 | 1 | 0 | 1 |" in text


# ---- outputs, before any work ----------------------------------------------------------------------------------

@pytest.mark.parametrize("where", ["out", "under", "summary.md", STORE_FILE, "sweep.json",
                                   "within_tolerance-by-seed.png"])
def test_every_output_is_checked_before_any_work(tmp_path, runs, capsys, where):
    path = spec_file(tmp_path)
    out = tmp_path / "o"
    if where == "out":
        out.write_text("mine\n")  # a regular file where the folder goes
    elif where == "under":
        (tmp_path / "file").write_text("mine\n")
        out = tmp_path / "file" / "o"
    else:  # a sweep's folder, with a folder where the sweep writes a file
        out.mkdir()
        if where != STORE_FILE:
            (out / STORE_FILE).write_text("")
        (out / where).mkdir()
    for extra in (["--dry-run"], ["--workers", "0"]):
        assert cli.main(["sweep", path, "--out", str(out), "--quiet", *extra]) == 2
        err = capsys.readouterr().err
        assert "cmlarm: error: out: " in err and "--out" in err and "Traceback" not in err
    assert runs == []
    assert not (tmp_path / "o" / "sweep.json").is_file() and not (tmp_path / "o" / "summary.md").is_file()


def test_a_pipe_for_the_store_is_refused_not_waited_on(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    os.mkfifo(out / STORE_FILE)  # reading it would wait for a writer forever
    path = spec_file(tmp_path)
    for extra in (["--dry-run"], ["--workers", "0"]):
        done = subprocess.run([sys.executable, "-m", "cmlarm", "sweep", path, "--out", str(out), *extra],
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 2 and "is not a regular file" in done.stderr and "--out" in done.stderr


def test_the_experiments_outputs_are_checked_before_their_work(tmp_path, monkeypatch):
    from cmlarm.lab.experiments import segments, sweeps, track

    work = []
    monkeypatch.setattr(track, "tracking", lambda *a, **k: work.append(a) or [])
    monkeypatch.setattr(segments, "segments_scaling", lambda *a, **k: work.append(a) or [])
    (tmp_path / "file").write_text("mine\n")
    with pytest.raises(ValueError, match="table: .* is a folder"):
        sweeps.track_sweep(["paper"], ["resonator"], ["optimum"], 0, 1, 3, str(tmp_path), False)
    with pytest.raises(ValueError, match="table: the folder of"):
        sweeps.track_sweep(["paper"], ["resonator"], ["optimum"], 0, 1, 3, str(tmp_path / "no" / "t.md"), False)
    with pytest.raises(ValueError, match="plots: .*file is not a folder"):
        sweeps.segments_sweep([3], ["resonator"], 2, 256, 0, 1, 0.1, str(tmp_path / "file"), False)
    with pytest.raises(ValueError, match="plots: .* does not exist"):
        sweeps.segments_sweep([3], ["resonator"], 2, 256, 0, 1, 0.1, str(tmp_path / "none"), False)
    (tmp_path / "segments.png").mkdir()
    with pytest.raises(ValueError, match="plots: .*segments.png is a folder"):
        sweeps.segments_sweep([3], ["resonator"], 2, 256, 0, 1, 0.1, str(tmp_path), False)
    with pytest.raises(ValueError, match="plots: .* is not a folder"):
        sweeps.arm_sweep(["paper"], ["resonator"], 2, 256, 0, 1, None, str(tmp_path / "file"), False)
    assert work == []


# ---- the summary ---------------------------------------------------------------------------------------------

class Counting(dict):
    """A cell's settings that count how often a setting is looked up."""

    looked_up = 0

    def __getitem__(self, key):
        Counting.looked_up += 1
        return super().__getitem__(key)

    def get(self, key, default=None):
        Counting.looked_up += 1
        return super().get(key, default)


def test_the_summary_puts_each_cell_in_its_group_in_one_pass():
    n = 3000
    spec = parse_spec({"experiment": "reach", "grid": {"tolerance": {"start": 0.01, "stop": 0.5, "num": n}}})
    lines = [{"key": f"{i:016x}", "status": "done", "settings": Counting(c), "records": [{"within_tolerance": 0.5}]}
             for i, c in enumerate(spec.cells())]
    Counting.looked_up = 0
    gs = groups(spec, lines, "within_tolerance", "tolerance", None)
    assert len(gs) == n and all(g.cells == 1 and g.values == [0.5] for g in gs)
    assert Counting.looked_up <= 4 * n  # a lookup or two per cell, not one per cell and group (9 million)
