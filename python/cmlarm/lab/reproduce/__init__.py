"""``cmlarm reproduce``: the paper's Sec. IV regenerated beside the paper's numbers.

One call, :func:`reproduce`, computes every per-target record (``records.jsonl``), derives every row of
the report from those records alone (:func:`rows_from_records`, so that anyone can recompute a row),
draws the figures (:mod:`cmlarm.lab.figures`) and writes ``report.md`` and ``report.json`` into a folder.

Seeds: with ``seed = S``, the FPE bases are seeded with S, the targets are drawn with numpy's generator
seeded with S + 1, the factorizer's restarts with S (target i of a batch uses S + i) and the 3D arm's base
CML with S + 1. The same seed gives the same records and the same report, number for number: nothing in
them depends on time or on the thread count.
"""

from __future__ import annotations

import json
import os
from typing import Dict, List, Optional

import numpy as np

from ... import _core
from ...records import as_dicts
from .._output import prepare_output, write_folder, write_report
from ..pool import CONNECT_TIMEOUT
from .records import compute_records
from .report import render_markdown
from .rows import rows_from_records
from .settings import (BASE_STATES, D, LARGE_TARGETS, PAPER_CONSTRAINED, PAPER_TARGETS, QUICK_TARGETS,
                       RELAXED_THRESHOLD, REPORT_FILES, SOLUTION_INITS, check_seed)

__all__ = ["BASE_STATES", "D", "LARGE_TARGETS", "PAPER_CONSTRAINED", "PAPER_TARGETS", "QUICK_TARGETS",
           "RELAXED_THRESHOLD", "REPORT_FILES", "SOLUTION_INITS", "check_seed", "compute_records", "render_markdown",
           "reproduce", "rows_from_records"]


def _figures(records: List[dict], seed: int, directory: str, command: str) -> Dict[str, str]:
    from ...plots.common import metadata
    from .. import figures  # matplotlib, only when a report is drawn

    return figures.draw_all(records, seed=seed, d=D, directory=directory, meta=metadata(command, data="records.jsonl"))


def reproduce(out: str = "cmlarm-report", seed: int = 0, quick: bool = False, targets: Optional[int] = None,
              force: bool = False, show_progress: bool = False, command: str = "cmlarm reproduce",
              workers: Optional[int] = None, scheduler: Optional[str] = None, timeout: float = CONNECT_TIMEOUT) -> dict:
    """Writes report.md, report.json, records.jsonl and one PNG per figure into `out` and returns the
    report (the content of report.json). Written through `cmlarm.lab._output.write_folder`: an interrupted run
    leaves no report. `workers` / `scheduler`: the records' parts run on Dask's workers (:func:`compute_records`)."""
    seed = check_seed(seed)
    if targets is not None and (isinstance(targets, bool) or not isinstance(targets, (int, np.integer)) or targets < 1):
        raise ValueError(f"targets: is {targets!r}; must be an integer >= 1")
    n = int(targets) if targets is not None else (QUICK_TARGETS if quick else PAPER_TARGETS)
    large = 0 if quick else max(n, LARGE_TARGETS)
    out = prepare_output(out, force)

    def fill(stage: str) -> dict:
        records = as_dicts(compute_records(seed, n, large, show_progress, workers, scheduler, timeout))
        with open(os.path.join(stage, "records.jsonl"), "w") as fh:
            for r in records:
                fh.write(json.dumps(r, allow_nan=False) + "\n")
        captions = _figures(records, seed, stage, command)
        report = {"seed": seed, "quick": bool(quick), "command": command, "version": _core.__version__,
                  "settings": {"d": D, "targets": n, "large": large, "base_states": BASE_STATES,
                               "solution_inits": SOLUTION_INITS, "factorize": _core.FactorizeConfig().to_dict(),
                               "seeds": {"basis": seed, "targets": seed + 1, "restarts": seed, "base": seed + 1}},
                  "rows": as_dicts(rows_from_records(records)), "figures": sorted(captions), "figure_captions": captions}
        return write_report(stage, "report", report, render_markdown(report))

    return write_folder(out, fill, last=("report.md", "report.json"))
