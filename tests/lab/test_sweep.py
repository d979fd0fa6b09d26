"""`cmlarm sweep` (issue 23): specs and their errors, the store, and runs on a distributed.LocalCluster of two
worker processes: the same records as a serial run, a killed worker that costs no record, a finished sweep
that runs nothing again; `reproduce` and `compare` fanned out the same way."""

import json
import logging
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

try:
    import distributed
except ImportError:  # a skip would test nothing: the sweep's engine is part of what is tested
    raise ImportError("tests/lab/test_sweep.py needs Dask distributed: pip install '.[sweep]' "
                      "(scripts/run-tests.sh installs it)") from None

from cmlarm import cli
from cmlarm.lab.pool import local_cluster
from cmlarm.lab.sweep import EXPERIMENTS, STORE_FILE, load_spec, parse_spec, read_lines, run_sweep
from cmlarm.lab.sweep.run import _line

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "sweep-small.toml"
#: A small reach sweep: 2 x 2 x 3 = 12 cells of 30 targets, d = 256.
SMALL = {"experiment": "reach", "grid": {"arm": ["ring3", "ring5"], "method": ["resonator", "hopfield"], "d": 256,
                                         "seed": {"start": 0, "stop": 3}},
         "targets": {"count": 30}}


@pytest.fixture(scope="module")
def cluster():
    with local_cluster(2) as c:
        yield c


@pytest.fixture(scope="module")
def client(cluster):
    with distributed.Client(cluster, set_as_default=False) as c:
        yield c


def comparable(lines, experiment="reach"):
    """Each cell's status, settings and records without the figures that measure time or memory."""
    measured = set(EXPERIMENTS[experiment].measured)
    return {line["key"]: (line["status"], line["settings"],
                          [{k: v for k, v in r.items() if k not in measured} for r in line.get("records", [])])
            for line in lines}


def write_spec(path, text):
    path.write_text(text)
    return str(path)


# ---- specs -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("text, message", [
    ('experiment = "reach"\nfoo = 1\n[grid]\narm = "paper"\n', "unknown key 'foo'"),
    ('experiment = "reach"\n[grid]\narms = ["paper"]\n', "grid: unknown key 'arms'"),
    ('experiment = "reach"\n[grid.factorize]\nbetaa = [1.0]\n', "grid.factorize: unknown key 'betaa'"),
    ('experiment = "reach"\n[grid]\narm = "paper"\n[targets]\nnumber = 3\n', "targets: unknown key 'number'"),
    ('experiment = "reach"\n[grid]\narm = "paper"\n[report]\nby = "colour"\n', "report.by: 'colour'"),
    ('experiment = "reach"\n[grid]\n', "grid: is empty"),
    ('experiment = "reach"\n', "grid: missing"),
    ('experiment = "reach"\n[grid]\narm = []\n', "grid.arm: has no values"),
    ('experiment = "reach"\n[grid]\nseed = {start = 3, stop = 3}\n', "grid.seed: has no values"),
    ('experiment = "reach"\n[grid]\nseed = {start = 0, stop = 3, step = 0}\n', "grid.seed.step: is 0"),
    ('experiment = "reach"\n[grid]\nseed = {begin = 0}\n', "grid.seed: unknown key 'begin'"),
    ('experiment = "reach"\n[grid]\nd = 1.5\n', "grid.d: is 1.5; must be an integer"),
    ('experiment = "reach"\n[grid]\nd = [256, 256]\n', "grid.d: lists the value 256 twice"),
    ('experiment = "reach"\n[grid]\nmethod = "newton"\n', "grid.method: is 'newton'"),
    ('experiment = "reach"\n[grid]\narm = "ring13"\n', "grid.arm: 'ring13'"),
    ('experiment = "walk"\n[grid]\narm = "paper"\n', "experiment: is 'walk'"),
    ('experiment = ["reach"]\n[grid]\narm = "paper"\n', "experiment: is ['reach']"),
    ('experiment = "reach"\n[grid]\narm = {start = 1, stop = 3}\n', "grid.arm: a range table is for numbers"),
    ('experiment = "reach"\n[grid]\nd = {start = 1, stop = 3, num = 2}\n', "grid.d: num spaces numbers"),
    ('experiment = "track"\n[grid.factorize]\nbeta = 1.0\n', "grid: unknown key 'factorize'"),
    ('experiment = "reach"\n[grid\n', "not TOML"),
])
def test_bad_specs_name_the_file_and_the_key(tmp_path, text, message):
    path = write_spec(tmp_path / "bad.toml", text)
    with pytest.raises(ValueError) as err:
        load_spec(path)
    assert message in str(err.value) and "bad.toml" in str(err.value)


def test_spec_values_ranges_and_cells():
    spec = parse_spec({"experiment": "reach", "grid": {"arm": ["ring3", "ring4"], "seed": {"start": 0, "stop": 6,
                                                                                           "step": 2},
                                                       "tolerance": {"start": 0.05, "stop": 0.15, "num": 3},
                                                       "factorize": {"max_inits": 20}}})
    assert spec.values["seed"] == [0, 2, 4] and spec.values["tolerance"] == pytest.approx([0.05, 0.1, 0.15])
    assert spec.swept == ["arm", "seed", "tolerance"] and spec.size == 18
    cells = spec.cells()
    assert len(cells) == 18 and len({json.dumps(c, sort_keys=True) for c in cells}) == 18
    # every setting in every cell, the defaults filled in; the factorizer's only when given
    assert set(cells[0]) == {"arm", "method", "d", "seed", "tolerance", "aim", "factorize.max_inits", "targets.count",
                             "targets.seed"}
    assert cells[0]["method"] == "resonator" and cells[0]["factorize.max_inits"] == 20


def test_example_spec_loads():
    spec = load_spec(str(EXAMPLE))
    assert spec.size >= 8 and spec.swept


# ---- the store -----------------------------------------------------------------------------------------------

def test_failing_cell_is_recorded_and_the_others_go_on(tmp_path):
    spec = parse_spec({"experiment": "reach", "grid": {"arm": "ring3", "d": 256, "tolerance": [0.1, -1.0]},
                       "targets": {"count": 5}})
    res = run_sweep(spec, str(tmp_path / "f"), workers=0)
    lines = read_lines(str(tmp_path / "f" / STORE_FILE))
    assert (res.done, res.failed, res.complete) == (1, 1, False)
    bad = next(line for line in lines if line["status"] == "failed")
    assert bad["settings"]["tolerance"] == -1.0 and "tolerance" in bad["error"] and "Traceback" in bad["traceback"]
    assert "## Failed cells" in (tmp_path / "f" / "summary.md").read_text()
    again = run_sweep(spec, str(tmp_path / "f"), workers=0)  # a failed cell runs again; the done one does not
    assert (again.skipped, again.done, again.failed) == (1, 0, 1)


def test_a_torn_last_line_is_cut_and_its_cell_runs_again(tmp_path):
    spec = parse_spec({**SMALL, "grid": {**SMALL["grid"], "seed": 0}, "targets": {"count": 5}})
    out = tmp_path / "t"
    first = run_sweep(spec, str(out), workers=0)
    store = out / STORE_FILE
    data = store.read_bytes()
    cut = data[: data.rfind(b"\n", 0, len(data) - 1) + 1]
    store.write_bytes(cut + data[len(cut):len(cut) + 40])  # the last cell's line, interrupted mid-write
    res = run_sweep(spec, str(out), workers=0)
    assert (first.done, res.skipped, res.done) == (4, 3, 1)
    assert store.read_bytes().startswith(cut) and len(read_lines(str(store))) == 4


def test_a_record_of_other_code_is_refused():
    spec = parse_spec(SMALL)
    line = _line(spec, "k", {}, True, {"code_version": "0.0.1+other", "host": "h", "status": "done", "records": []},
                 "0.1.0+this")
    assert line["status"] == "failed" and "0.0.1+other" in line["error"]


def test_out_that_is_no_sweep_is_refused(tmp_path):
    (tmp_path / "x.txt").write_text("mine")
    with pytest.raises(ValueError, match="holds no sweep"):
        run_sweep(parse_spec(SMALL), str(tmp_path), workers=0)


# ---- on a LocalCluster ------------------------------------------------------------------------------------------

def test_cluster_records_equal_a_serial_run_and_a_rerun_runs_nothing(cluster, tmp_path):
    spec = parse_spec(SMALL)
    serial = run_sweep(spec, str(tmp_path / "serial"), workers=0)
    par = run_sweep(spec, str(tmp_path / "par"), scheduler=cluster.scheduler_address)
    a, b = (read_lines(str(tmp_path / d / STORE_FILE)) for d in ("serial", "par"))
    assert serial.done == par.done == spec.size == len(a) == len(b)
    assert comparable(a) == comparable(b)
    assert {line["host"] for line in b} and all(line["code_version"] == par.code_version for line in b)
    before = (tmp_path / "par" / STORE_FILE).read_bytes()
    again = run_sweep(spec, str(tmp_path / "par"), scheduler=cluster.scheduler_address)
    assert (again.skipped, again.done, again.failed) == (spec.size, 0, 0)
    assert (tmp_path / "par" / STORE_FILE).read_bytes() == before
    assert (tmp_path / "par" / "within_tolerance-by-arm.png").stat().st_size > 5000


def test_a_killed_worker_costs_no_completed_record(cluster, client, tmp_path):
    spec = parse_spec({**SMALL, "grid": {**SMALL["grid"], "arm": ["ring6", "ring8"]}, "targets": {"count": 40}})
    out = tmp_path / "k"
    store = out / STORE_FILE
    killed = {}

    def kill_a_busy_worker():
        stop = time.monotonic() + 120
        while time.monotonic() < stop and not killed:
            if store.exists() and store.read_bytes().count(b"\n") >= 2:
                busy = {w: keys for w, keys in client.processing().items() if keys}
                if busy:
                    worker, keys = next(iter(busy.items()))
                    pid = client.run(os.getpid, workers=[worker])[worker]
                    before = store.read_bytes()
                    os.kill(pid, signal.SIGKILL)
                    killed.update(keys=[k.replace("cmlarm-cell-", "") for k in keys], before=before)
            time.sleep(0.02)

    killer = threading.Thread(target=kill_a_busy_worker)
    killer.start()
    res = run_sweep(spec, str(out), scheduler=cluster.scheduler_address)
    killer.join()
    client.wait_for_workers(2, timeout=60)
    assert killed, "no worker was busy while the sweep ran"
    after = store.read_bytes()
    assert after.startswith(killed["before"])  # every line written before the kill is intact
    lines = read_lines(str(store))
    assert res.complete and len(lines) == spec.size and all(line["status"] == "done" for line in lines)
    assert len({line["key"] for line in lines}) == spec.size
    assert set(killed["keys"]) <= {line["key"] for line in lines}  # the lost cells ran again


def test_a_scheduler_that_does_not_answer_is_named(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    with pytest.raises(ValueError, match=f"scheduler: no Dask scheduler answers at {address}"):
        run_sweep(parse_spec(SMALL), str(tmp_path / "s"), scheduler=address, timeout=2)
    with pytest.raises(ValueError, match="'nowhere' is not a scheduler address"):
        run_sweep(parse_spec(SMALL), str(tmp_path / "s"), scheduler="nowhere", timeout=2)
    with pytest.raises(ValueError, match="only tcp:// schedulers are supported"):
        run_sweep(parse_spec(SMALL), str(tmp_path / "s"), scheduler="inproc://foo", timeout=2)


def test_a_dry_run_refuses_the_folders_a_run_refuses_and_writes_nothing(tmp_path, capsys):
    path = write_spec(tmp_path / "s.toml", 'experiment = "reach"\n[grid]\narm = ["ring3"]\nd = 256\n[targets]\ncount = 3\n')
    taken = tmp_path / "taken"
    taken.mkdir()
    (taken / "notes.txt").write_text("mine\n")
    assert cli.main(["sweep", path, "--out", str(taken), "--dry-run"]) == 2
    assert "is not empty and holds no sweep" in capsys.readouterr().err
    assert cli.main(["sweep", path, "--out", path, "--dry-run"]) == 2
    assert "is not a folder" in capsys.readouterr().err
    assert cli.main(["sweep", path, "--out", str(tmp_path / "new"), "--dry-run"]) == 0
    assert not (tmp_path / "new").exists()
    for bad in ("-1", "nan", "soon"):
        with pytest.raises(SystemExit) as stop:
            cli.main(["sweep", path, "--out", str(tmp_path / "new"), "--timeout", bad])
        assert stop.value.code == 2
        assert "--timeout" in capsys.readouterr().err


def test_cli_sweep_on_a_scheduler_and_on_its_own_local_cluster(cluster, tmp_path, capsys):
    path = write_spec(tmp_path / "s.toml", 'experiment = "factorize"\n[grid]\nmethod = ["resonator", "hopfield"]\n'
                                           'd = 256\n[grid.factorize]\nmax_inits = [5, 50]\n[targets]\ncount = 4\n')
    out = str(tmp_path / "o")
    assert cli.main(["sweep", path, "--out", out, "--dry-run"]) == 0
    assert "4 cells, 0 complete" in capsys.readouterr().err
    assert cli.main(["sweep", path, "--out", out, "--scheduler", cluster.scheduler_address, "--quiet",
                     "--by", "factorize.max_inits", "--series", "method"]) == 0
    text = (Path(out) / "summary.md").read_text()
    assert "## within_tolerance by factorize.max_inits and method" in text and "| 50 | hopfield | 1 | 0 | 1 |" in text
    assert (Path(out) / "within_tolerance-by-factorize.max_inits.png").exists()
    assert cli.main(["sweep", path, "--out", out, "--figure", "colour", "--workers", "0"]) == 2
    assert "figure: 'colour' is no numeric figure" in capsys.readouterr().err
    own = str(tmp_path / "own")
    levels = {name: logging.getLogger(name).level for name in ("distributed", "distributed.worker", "asyncio")}
    assert cli.main(["sweep", path, "--out", own, "--workers", "2", "--quiet"]) == 0
    # its shutdown quieted this process's loggers, and only while the cluster closed
    assert levels == {name: logging.getLogger(name).level for name in levels}
    assert comparable(read_lines(os.path.join(out, STORE_FILE)), "factorize") == \
        comparable(read_lines(os.path.join(own, STORE_FILE)), "factorize")


#: A worker preload that makes the shutdown's noise certain: each worker logs, as its closing begins, the error that
#: distributed's own race logs now and then (a heartbeat in flight when the closing worker cuts its connections:
#: "Failed to communicate with scheduler during heartbeat", a CommClosedError with its traceback).
NOISY_SHUTDOWN = """
import logging
from distributed import Worker
_close = Worker.close
async def close(self, *args, **kwargs):
    try:
        raise OSError("in <TCP (closed) ConnectionPool.heartbeat_worker>: Stream is closed")
    except OSError:
        logging.getLogger("distributed.worker").exception("Failed to communicate with scheduler during heartbeat.")
    return await _close(self, *args, **kwargs)
Worker.close = close
"""


def test_a_successful_sweep_on_more_workers_than_cells_prints_no_traceback(tmp_path):
    preload = tmp_path / "noisy_shutdown.py"
    preload.write_text(NOISY_SHUTDOWN)
    path = write_spec(tmp_path / "s.toml", 'experiment = "reach"\n[grid]\narm = "ring3"\nd = 256\n[targets]\ncount = 2\n')
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__PRELOAD": json.dumps([str(preload)])}
    done = subprocess.run([sys.executable, "-m", "cmlarm", "sweep", path, "--out", str(tmp_path / "o"), "--workers", "4",
                           "--quiet"], capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Traceback" not in done.stderr and "CommClosedError" not in done.stderr and "heartbeat" not in done.stderr
    assert "1 cells: 0 complete before, 1 done now, 0 failed" in done.stderr


# ---- reproduce and compare, fanned out ------------------------------------------------------------------------

def test_reproduce_records_fanned_out_equal_the_serial_ones(cluster):
    from cmlarm.lab.reproduce import compute_records
    from cmlarm.records import as_dicts

    serial = as_dicts(compute_records(seed=3, targets=2))
    fanned = as_dicts(compute_records(seed=3, targets=2, scheduler=cluster.scheduler_address))
    assert serial == fanned


def _untimed(value):
    if isinstance(value, dict):
        return {k: _untimed(v) for k, v in value.items() if "time" not in k}
    return [_untimed(v) for v in value] if isinstance(value, list) else value


def test_compare_fanned_out_by_the_cli_equals_the_serial_run(cluster, tmp_path):
    args = ["compare", "--solvers", "cmlarm-resonator", "exhaustive", "--segments", "3", "--targets", "2", "--quiet"]
    assert cli.main(args + ["--out", str(tmp_path / "a")]) == 0
    assert cli.main(args + ["--out", str(tmp_path / "b"), "--scheduler", cluster.scheduler_address]) == 0
    a, b = ([json.loads(line) for line in open(tmp_path / d / "records.jsonl")] for d in ("a", "b"))
    assert len(a) > 4 and _untimed(a) == _untimed(b)


def test_progress_counts_and_estimates():
    import io

    from cmlarm.lab.sweep.progress import Progress

    stream = io.StringIO()
    p = Progress(10, 3, lambda: 2, stream=stream)
    assert p.eta() is None and "eta -" in p.line()
    p.update(True)
    p.update(False, force=True)
    assert "sweep 4/10 done (3 before), 1 failed, 2 running, 3 waiting" in stream.getvalue()
    assert p.eta() is not None and p.eta() >= 0


def test_cli_options_are_checked(tmp_path, capsys):
    path = write_spec(tmp_path / "s.toml", 'experiment = "reach"\n[grid]\nd = 256\n')
    for bad in (["--workers", "-1"], ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]):
        with pytest.raises(SystemExit) as err:
            cli.main(["sweep", path, "--out", str(tmp_path / "o"), *bad])
        assert err.value.code == 2
    assert cli.main(["sweep", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")]) == 2
    assert "cannot read" in capsys.readouterr().err
