"""Running a sweep: the spec's cells that the store does not hold complete, on Dask's workers (or here),
each cell's line appended to the store as it finishes, the progress on stderr, the summary at the end."""

from __future__ import annotations

import dataclasses
import json
import os
from typing import Any, Dict, List, Optional, Union

from .. import pool
from .cells import execute
from .progress import Progress
from .spec import Spec, load_spec
from .store import STORE_FILE, Store, cell_key, code_version, now
from .summary import choices, write_summary

MANIFEST_FILE = "sweep.json"


@dataclasses.dataclass
class SweepResult:
    """What a run did: the sweep's cells, those complete before it (skipped), those it finished and failed,
    the summary's files."""

    out: str
    cells: int
    skipped: int
    done: int
    failed: int
    code_version: str
    files: Dict[str, str]

    @property
    def complete(self) -> bool:
        return self.skipped + self.done == self.cells


def check_out(out: str, create: bool = True) -> str:
    """The sweep's folder: new, empty, or one that holds a sweep's store; ValueError otherwise. Created
    unless `create` is false (a dry run writes nothing)."""
    out = os.path.abspath(out)
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"out: {out} exists and is not a folder")
    if os.path.isdir(out) and os.listdir(out) and not os.path.exists(os.path.join(out, STORE_FILE)):
        raise ValueError(f"out: {out} is not empty and holds no sweep ({STORE_FILE}); choose another folder")
    if not create:
        return out
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as err:
        raise ValueError(f"out: cannot create {out}: {err.strerror or err}") from None
    return out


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
    with pool.open_client(workers, scheduler, timeout) as client:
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
    of `workers` processes (None: one per core), on the Dask scheduler at `scheduler`, or with workers=0 here,
    one after the other. Writes out/cells.jsonl as cells finish, out/sweep.json, and out/summary.md with a plot
    of `figure` against the setting `by` (one line per value of `series`). With `dry_run`, runs nothing and
    writes nothing: the result counts the cells and those complete."""
    spec = load_spec(spec) if isinstance(spec, str) else spec
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise ValueError(f"workers: is {workers!r}; must be an integer >= 0 (0: this process, no Dask)")
    choices(spec, figure, by, series)  # the summary's settings (a figure's name is known once a record is)
    version = code_version()
    cells = spec.cells()
    keyed = [(cell_key(spec.experiment.name, c, version), c) for c in cells]
    if dry_run:
        from .store import read_lines

        out = check_out(out, create=False)
        latest = {line["key"]: line for line in read_lines(os.path.join(out, STORE_FILE))}
        skipped = sum(latest.get(k, {}).get("status") == "done" for k, _ in keyed)
        return SweepResult(os.path.abspath(out), len(cells), skipped, 0, 0, version, {})
    out = check_out(out)
    with Store(out) as store:
        complete = store.complete()
        todo = [(k, c) for k, c in keyed if k not in complete]
        _manifest(out, spec, version, len(cells))
        progress = Progress(len(cells), len(cells) - len(todo), lambda: 0, enabled=show_progress, stream=stream)
        if todo:
            _execute(spec, store, todo, workers, scheduler, timeout, progress, version)
        progress.close()
        lines = [store.latest[k] for k, _ in keyed if k in store.latest]
    files = {"store": os.path.join(out, STORE_FILE), "manifest": os.path.join(out, MANIFEST_FILE),
             **write_summary(out, spec, lines, len(cells), version, figure, by, series)}
    return SweepResult(out, len(cells), len(cells) - len(todo), progress.done, progress.failed, version, files)
