"""Running the comparison: every applicable solver on the targets (and hard targets) of every arm, the
records, the rows, the plots and the report, into one folder."""

from __future__ import annotations

import json
import os
import platform
from typing import Callable, List, Optional, Sequence

import numpy as np

from ... import _core
from ...io.progress import progress
from ..records import HardRecord, SkippedRecord, SolveRecord
from ...records import as_dicts
from .._output import prepare_output, write_folder, write_report
from ..pool import CONNECT_TIMEOUT, fan_out
from ..targets import reachable
from .cases import Case, hard_targets, make_case
from .report import render_markdown
from .rows import rows_from_records, summary_rows
from .scoring import geometric_optimum, score
from .solvers import SOLVERS, TORCHHD, check_solvers, installed
from .torchhd_timing import torchhd_timing

DEFAULT_SEGMENTS = (3, 4, 6, 8, 12)


def check_segments(values: Sequence[int]) -> List[int]:
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 1 <= int(v) <= 12:
            raise ValueError(f"segments: {v!r} is outside 1..12")
    return sorted(set(int(v) for v in values))

def versions() -> dict:
    out = {"cmlarm": _core.__version__, "python": platform.python_version(), "numpy": np.__version__,
           "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"}
    for mod, dist in (("roboticstoolbox", "roboticstoolbox-python"), ("ikpy", "ikpy"), ("pytracik", "pytracik"),
                      ("torchhd", "torch-hd"), ("torch", "torch")):
        try:
            from importlib.metadata import version

            out[dist] = version(dist)
        except Exception:
            pass
    return out


def run_case(case: Case, solvers: Sequence[str], targets: np.ndarray, seed: int, hard: bool,
             show_progress: bool = False) -> list:
    """Records of every applicable solver on the targets (and the hard targets) of one arm."""
    optimum = geometric_optimum(case, targets)
    records = []
    for name in solvers:
        spec = SOLVERS[name]
        why = spec.applies(case)
        if why:
            records.append(SkippedRecord(arm=case.name, solver=name, reason=why))
            continue
        solve = spec.make(case, seed, targets)
        for i in progress(range(len(targets)), f"{case.name}: {name}", enabled=show_progress, total=len(targets)):
            s = solve(targets[i], case.start)
            records.append(SolveRecord(
                arm=case.name, solver=name, target_index=i, target=[float(v) for v in targets[i]],
                start=list(case.start), lengths=[float(v) for v in case.lengths],
                optimum=None if optimum is None else float(optimum[i]),
                score=score(case, targets[i], s, case.start, None if optimum is None else optimum[i])))
        if hard and case.dims == 2 and not spec.batched:
            hsolve = spec.make(case, seed, [h["target"] for h in hard_targets(case)])
            for h in hard_targets(case):
                s = hsolve(h["target"], h["start"])
                records.append(HardRecord(
                    arm=case.name, solver=name, name=h["name"], target=[float(v) for v in h["target"]],
                    start=[float(v) for v in h["start"]], lengths=[float(v) for v in case.lengths],
                    score=score(case, np.asarray(h["target"]), s, h["start"], None)))
    return records


def arm_records(arm: str, solvers: Sequence[str], targets: int, seed: int, hard: bool,
                show_progress: bool = False) -> list:
    """The records of `solvers` on one arm of the comparison (its case and targets made here: a task that a
    Dask worker can run)."""
    case = make_case(arm, seed)
    pts = reachable(case.arm, targets, seed + 1, dims=case.dims)
    return run_case(case, solvers, pts, seed, hard=hard, show_progress=show_progress)


def compare(out: str = "cmlarm-compare", solvers: Optional[Sequence[str]] = None,
            segments: Sequence[int] = DEFAULT_SEGMENTS, targets: Optional[int] = None, quick: bool = False,
            seed: int = 0, force: bool = False, show_progress: bool = False, command: str = "cmlarm compare",
            on_skip: Optional[Callable[[str], None]] = None, workers: Optional[int] = None,
            scheduler: Optional[str] = None, timeout: float = CONNECT_TIMEOUT) -> dict:
    """Runs every solver on every arm (paper, constrained, 3d, ring<N> for N in segments) and writes
    compare.md, compare.json, records.jsonl and the plots into `out`; returns compare.json's content.

    Before any work: a solver named in `solvers` that cannot run here is an error whose message says what to
    install; with `solvers` None (all of them), each one that cannot run is skipped, and `on_skip` hears why.
    With `workers` (a local Dask cluster) or `scheduler` (a running one's address), each (arm, solver) is a
    task on Dask's workers: the same records in the same order, but the times are measured beside the other
    workers' (one worker per core keeps them comparable)."""
    from ..reproduce import check_seed

    seed = check_seed(seed)
    names = check_solvers(solvers if solvers else list(SOLVERS) + [TORCHHD])
    segments = check_segments(segments)
    if targets is not None and (isinstance(targets, bool) or not isinstance(targets, (int, np.integer)) or targets < 1):
        raise ValueError(f"targets: is {targets!r}; must be an integer >= 1")
    n = int(targets) if targets is not None else (20 if quick else 100)
    skipped = [msg for msg in (installed(s) for s in names) if msg]
    if solvers and skipped:
        raise ValueError("solvers: " + "; ".join(skipped))
    out = prepare_output(out, force)
    for msg in skipped:
        (on_skip or (lambda _: None))(msg)
    runnable = [s for s in names if s in SOLVERS and not installed(s)]
    # ring3 is the paper's arm (m = 19, 23, 29, unit segments): its rows are the paper arm's
    arms = ["paper", "constrained", "3d"] + [f"ring{k}" for k in segments if k != 3]
    hard_arms = {"paper", "constrained", f"ring{max(segments)}"}

    here = not workers and not scheduler
    # here: one task per arm (its case and optimum made once); on workers: one per arm and solver
    tasks = [(arm, group, n, seed, arm in hard_arms, show_progress and here) for arm in arms
             for group in ([runnable] if here else [[s] for s in runnable])]

    def fill(stage: str) -> dict:
        done = fan_out(arm_records, tasks, workers, scheduler, timeout, label=f"compare: {len(tasks)} tasks",
                       show_progress=show_progress)
        records = as_dicts([r for part in done for r in part])
        with open(os.path.join(stage, "records.jsonl"), "w") as fh:
            for r in records:
                fh.write(json.dumps(r, allow_nan=False) + "\n")
        rows = as_dicts(rows_from_records(records))
        timing = torchhd_timing(seed=seed, targets=10 if quick else 100) if TORCHHD in names and not installed(TORCHHD) else None
        from ...plots.common import metadata
        from ..plots import plot_compare_segments, plot_compare_time_displacement

        figures, meta = [], metadata(command, data="compare.json")
        plot_compare_time_displacement(rows, os.path.join(stage, "time_displacement.png"), meta)
        figures.append("time_displacement.png")
        plot_compare_segments(rows, os.path.join(stage, "time_segments.png"), meta)
        figures.append("time_segments.png")
        report = {"seed": seed, "quick": bool(quick), "command": command, "targets": n, "segments": segments,
                  "solvers": runnable, "skipped": skipped, "versions": versions(), "rows": rows,
                  "skipped_cases": [{"arm": r["arm"], "solver": r["solver"], "reason": r["reason"]}
                                    for r in records if r["kind"] == "skipped"],
                  "hard": [{k: r[k] for k in ("arm", "solver", "name", "target", "displacement", "claimed", "valid",
                                              "time_s", "note")} for r in records if r["kind"] == "hard"],
                  "torchhd": timing, "figures": figures, "summary": as_dicts(summary_rows(rows))}
        return write_report(stage, "compare", report, render_markdown(report))

    return write_folder(out, fill, last=("compare.md", "compare.json"))
