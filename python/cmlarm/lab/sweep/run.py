"""Running a sweep: the spec's cells that the store does not hold complete, on Dask's workers (or here),
each cell's line appended to the store as it finishes, the progress on stderr, the summary at the end.

Before any work: the spec (its cells counted, :data:`.spec.MAX_CELLS`), the workers (:data:`MAX_WORKERS`), the
summary's choices, and every path the sweep writes (the folder, its store, its manifest, its summary and plot)."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
import os
from typing import Any, Dict, List, Optional, Union

from .. import pool
from .cells import execute
from .command import MAX_WORKERS
from .progress import Progress
from .spec import Spec, load_spec
from .store import STORE_FILE, Store, cell_key, code_version, latest, now, scan_lines
from .summary import SUMMARY_FILE, choices, picture_name, write_summary

MANIFEST_FILE = "sweep.json"


@dataclasses.dataclass
class SweepResult:
    """What a run did: the sweep's cells, those complete before it (skipped), those it finished and failed,
    the summary's files, and the damaged lines of the store it skipped (their cells were not complete)."""

    out: str
    cells: int
    skipped: int
    done: int
    failed: int
    code_version: str
    files: Dict[str, str]
    damaged: int = 0

    @property
    def complete(self) -> bool:
        return self.skipped + self.done == self.cells


def check_out(out: str, create: bool = True) -> str:
    """The sweep's folder: new, empty, or one that holds a sweep's store; ValueError naming --out otherwise
    (a regular file, a folder in a file, one that cannot be written). Created unless `create` is false (a dry
    run writes nothing)."""
    out = os.path.abspath(out)
    if os.path.lexists(out) and not os.path.isdir(out):
        raise ValueError(f"out: {out} exists and is not a folder; --out is the sweep's folder")
    parent = out
    while not os.path.lexists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise ValueError(f"out: {parent} is not a folder; --out {out} cannot be created in it")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"out: cannot write in {parent}; give --out a folder of yours")
    if os.path.isdir(out) and os.listdir(out) and not os.path.lexists(os.path.join(out, STORE_FILE)):
        raise ValueError(f"out: {out} is not empty and holds no sweep ({STORE_FILE}); choose another folder")
    if not create:
        return out
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as err:
        raise ValueError(f"out: cannot create {out}: {err.strerror or err}") from None
    return out


def check_files(out: str, picture: str) -> None:
    """Every file the sweep writes in its folder, before any work: absent, or a regular file (a folder, a pipe
    or a device there is refused; a pipe would block the store's reading). ValueError naming --out."""
    for name, what in ((STORE_FILE, "its records"), (MANIFEST_FILE, "the spec as run"),
                       (f".{MANIFEST_FILE}.tmp", "the spec as run"), (SUMMARY_FILE, "its summary"),
                       (picture, "its plot")):
        path = os.path.join(out, name)
        if os.path.lexists(path) and not os.path.isfile(path):
            kind = "a folder" if os.path.isdir(path) else "not a regular file"
            raise ValueError(f"out: {path} is {kind}; the sweep writes {what} there: move it, or choose another --out")


def check_workers(workers: Optional[int]) -> None:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise ValueError(f"workers: is {workers!r}; must be an integer >= 0 (0: this process, no Dask)")
    if workers is not None and workers > MAX_WORKERS:
        raise ValueError(f"workers: is {workers}; a local cluster has at most {MAX_WORKERS} worker processes "
                         "(a larger one: a Dask cluster of your own, --scheduler)")


def _manifest(out: str, spec: Spec, version: str, cells: int) -> None:
    data = {"experiment": spec.experiment.name, "spec": os.path.abspath(spec.path), "description": spec.description,
            "values": spec.values, "cells": cells, "code_version": version, "updated": now()}
    tmp = os.path.join(out, f".{MANIFEST_FILE}.tmp")
    with open(tmp, "w") as fh:
        json.dump(data, fh, indent=1)
    os.replace(tmp, os.path.join(out, MANIFEST_FILE))


def _line(spec: Spec, key: str, settings: dict, ok: bool, value: Any, version: str) -> dict:
    """The store's line of a cell's outcome (a Dask error, or a record of other code, is a failure)."""
    line: Dict[str, Any] = {"key": key, "status": "failed", "experiment": spec.experiment.name, "settings": settings,
                            "code_version": version}
    if not ok:
        line.update(error=f"{type(value).__name__}: {value}", traceback="")
    elif value["code_version"] != version:
        line.update(error=f"the worker on {value['host']} runs cmlarm {value['code_version']}, this sweep "
                          f"{version}: install the same cmlarm on every worker", traceback="")
    else:
        line.update({k: v for k, v in value.items() if k != "code_version"})
    line["finished"] = now()
    return line


#: The loggers of this process quieted while a local cluster shuts down.
QUIET_LOGGERS = ("distributed", "tornado", "asyncio")


def _silence_worker() -> None:
    """On a local worker about to be shut down: no more log lines (the shutdown's own noise: a heartbeat that
    the worker's closing connections cut, logged as CommClosedError with its traceback)."""
    logging.disable(logging.CRITICAL)


class _QuietShutdown:
    """Quiets a local cluster's shutdown: its workers' logging (:func:`_silence_worker`) and this process's
    Dask, tornado and asyncio loggers, until :meth:`restore` (after the cluster is closed)."""

    def __init__(self) -> None:
        self.saved: Dict[str, int] = {}

    def quiet(self, client) -> None:
        try:
            client.run(_silence_worker)
        except Exception:  # a worker gone already: nothing of it to quiet
            pass
        for name, lg in list(logging.root.manager.loggerDict.items()):
            if isinstance(lg, logging.Logger) and name.split(".")[0] in QUIET_LOGGERS:
                self.saved[name] = lg.level
                lg.setLevel(logging.CRITICAL + 1)
        for name in QUIET_LOGGERS:
            lg = logging.getLogger(name)
            self.saved.setdefault(name, lg.level)
            lg.setLevel(logging.CRITICAL + 1)

    def restore(self) -> None:
        for name, level in self.saved.items():
            logging.getLogger(name).setLevel(level)
        self.saved.clear()


@contextlib.contextmanager
def _client(workers: Optional[int], scheduler: Optional[str], timeout: float):
    """pool.open_client; a local cluster's shutdown (the work done, or interrupted) quieted by _QuietShutdown."""
    with contextlib.ExitStack() as stack:
        quiet = _QuietShutdown()
        stack.callback(quiet.restore)  # last: after the cluster is closed
        client = stack.enter_context(pool.open_client(workers, scheduler, timeout))
        if not scheduler:
            stack.callback(quiet.quiet, client)  # first: before the client and the cluster close
        yield client


def _execute(spec: Spec, store: Store, todo: List[tuple], workers: Optional[int], scheduler: Optional[str],
             timeout: float, progress: Progress, version: str) -> None:
    """Runs the cells `todo` ((key, settings) pairs) and appends each line as its cell finishes."""
    tasks = [(spec.experiment.name, settings) for _, settings in todo]

    def record(i: int, ok: bool, value: Any) -> None:
        line = _line(spec, todo[i][0], todo[i][1], ok, value, version)
        store.append(line)
        progress.update(line["status"] == "done")

    if not scheduler and workers == 0:
        progress.running = lambda: 1
        for i, ok, value in pool.serial_outcomes(execute, tasks):
            record(i, ok, value)
        progress.running = lambda: 0
        return
    if not scheduler:  # no more local workers than cells to run: the others would only start and stop
        workers = min(pool.default_workers() if workers is None else workers, len(todo))
    with _client(workers, scheduler, timeout) as client:
        progress.running = lambda: sum(client.nthreads().values())
        progress.draw(force=True)
        keys = [f"cmlarm-cell-{key}" for key, _ in todo]
        try:
            for i, ok, value in pool.outcomes(client, execute, tasks, keys):
                record(i, ok, value)
        finally:
            progress.running = lambda: 0


def run_sweep(spec: Union[Spec, str], out: str, workers: Optional[int] = None, scheduler: Optional[str] = None,
              timeout: float = pool.CONNECT_TIMEOUT, show_progress: bool = False, figure: Optional[str] = None,
              by: Optional[str] = None, series: Optional[str] = None, dry_run: bool = False,
              stream=None) -> SweepResult:
    """Runs the cells of `spec` (a Spec or a TOML file) that `out` does not hold complete: on a LocalCluster
    of `workers` processes (None: one per core; never more than the cells to run), on the Dask scheduler at
    `scheduler`, or with workers=0 here, one after the other. Writes out/cells.jsonl as cells finish,
    out/sweep.json, and out/summary.md with a plot of `figure` against the setting `by` (one line per value of
    `series`). With `dry_run`, runs nothing and writes nothing: the result counts the cells and those complete.
    Everything is checked before any work: the spec, `workers`, the summary's choices, the paths it writes."""
    spec = load_spec(spec) if isinstance(spec, str) else spec
    check_workers(workers)
    chosen = choices(spec, figure, by, series)  # the summary's settings (a figure's name is known once a record is)
    out = check_out(out, create=False)
    if os.path.isdir(out):
        check_files(out, picture_name(chosen[0], chosen[1]))
    version = code_version()
    keyed = [(cell_key(spec.experiment.name, c, version), c) for c in spec.cells()]
    keys = {k for k, _ in keyed}
    if dry_run:
        scan = scan_lines(os.path.join(out, STORE_FILE), keys)
        newest = latest(scan.lines)
        skipped = sum(newest[k]["status"] == "done" for k in keys if k in newest)
        return SweepResult(out, len(keyed), skipped, 0, 0, version, {}, scan.skipped)
    out = check_out(out)
    with Store(out, keys) as store:
        complete = store.complete()
        todo = [(k, c) for k, c in keyed if k not in complete]
        _manifest(out, spec, version, len(keyed))
        progress = Progress(len(keyed), len(keyed) - len(todo), lambda: 0, enabled=show_progress, stream=stream)
        if todo:
            _execute(spec, store, todo, workers, scheduler, timeout, progress, version)
        progress.close()
        # each cell's newest line, with the cell's own settings (those its key was made of)
        lines = [{**store.latest[k], "settings": c} for k, c in keyed if k in store.latest]
        damaged = store.skipped
    files = {"store": os.path.join(out, STORE_FILE), "manifest": os.path.join(out, MANIFEST_FILE),
             **write_summary(out, spec, lines, len(keyed), version, figure, by, series)}
    return SweepResult(out, len(keyed), len(keyed) - len(todo), progress.done, progress.failed, version, files,
                       damaged)
