"""What a cell of a sweep computes: each experiment a plain function of its settings (one flat dict, the
factorizer's settings as ``factorize.NAME``, the target set's as ``targets.NAME``) that calls the lab's
experiment and returns JSON-able records; the settings each experiment takes, with their defaults; and
:func:`execute`, which runs one cell and never raises for the cell's own error (it is recorded instead).

The experiments (docs/guide/sweep.md lists every setting):

- ``reach``: the controller reaching random targets in reach (:func:`..experiments.segments.segments_run`);
  one record: share within the tolerance, displacement, initializations, time per reach.
- ``factorize``: one factorizer variant against the arm's codebooks with the controller's thresholds
  (:func:`..experiments.factorizer.factorizer_engine`); one record.
- ``track``: one follower on one path, tick by tick (:func:`..experiments.track.tracking`); one record.
"""

from __future__ import annotations

import dataclasses
import json
import platform
import time
import traceback
from typing import Any, Callable, Dict, List, Optional, Tuple

from ... import _core
from ...arm.controller import FACTORIZE_METHODS, METHODS, REACH_DEFAULTS
from ...arm.spec import MAX_D, MAX_SEED, SPEC_DEFAULTS

#: The most targets of a cell (``targets.count``) and ticks of a path (``targets.ticks``): a cell is one task, and
#: 10^6 reaches or ticks are hours of it already (a million targets' coordinates: 16 MB); more is a slip of the
#: keyboard whose arrays would take the worker's memory.
MAX_TARGETS = MAX_TICKS = 1_000_000


@dataclasses.dataclass(frozen=True)
class Setting:
    """One setting of an experiment: its default, its type (int, float, str or bool), for a name the values it
    may take (None: any, checked by the library when the cell runs), and for an integer its bounds (None: the
    library's, checked when the cell runs)."""

    default: Any
    kind: type
    choices: Optional[Tuple[str, ...]] = None
    doc: str = ""
    low: Optional[int] = None
    high: Optional[int] = None


@dataclasses.dataclass(frozen=True)
class Experiment:
    """An experiment a sweep can run: its cell function, its settings (``[grid]``) and those of its target
    set (``[targets]``, named ``targets.NAME`` in a cell), whether ``[grid.factorize]`` applies, the figures
    that measure time or memory (they differ from run to run: every other figure is a function of the
    settings), and the figure a summary shows unless told."""

    name: str
    run: Callable[[Dict[str, Any]], List[dict]]
    settings: Dict[str, Setting]
    targets: Dict[str, Setting]
    factorize: bool
    measured: Tuple[str, ...]
    figure: str


def factorize_settings() -> Dict[str, Setting]:
    """The FactorizeConfig settings a sweep may set under ``[grid.factorize]`` (method and seed are the
    cell's own ``method`` and ``seed``), with the C++ defaults."""
    values = _core.FactorizeConfig().to_dict()
    names = {"order": _core.ORDERS, "projection": _core.PROJECTIONS, "acceptance": _core.ACCEPTANCES}
    return {k: Setting(v, float if v is None else type(v), tuple(names[k]) if k in names else None)
            for k, v in values.items() if k not in ("method", "seed", "trace")}


def _factorize(s: Dict[str, Any]) -> Dict[str, Any]:
    return {k.split(".", 1)[1]: v for k, v in s.items() if k.startswith("factorize.")}


def reach_cell(s: Dict[str, Any]) -> List[dict]:
    """``targets.count`` random targets in reach of the arm, reached one after the other by one controller."""
    from ..experiments.segments import segments_run

    rec = segments_run(s["arm"], s["method"], s["targets.count"], s["d"], s["seed"], s["targets.seed"],
                       s["tolerance"], aim=s["aim"], factorize=_factorize(s))
    return [rec.to_dict()]


def factorize_cell(s: Dict[str, Any]) -> List[dict]:
    """One factorizer variant (``method`` and ``[grid.factorize]``; restarts seeded with ``seed``) on
    ``targets.count`` random accessible grid points of the arm."""
    from ..experiments.factorizer import factorizer_engine

    variant = {"method": s["method"], "seed": s["seed"], **_factorize(s)}
    recs = factorizer_engine(s["arm"], targets=s["targets.count"], d=s["d"], seed=s["seed"],
                             target_seed=s["targets.seed"], variants={s["method"]: variant},
                             tolerance=s["tolerance"], aim=s["aim"], exhaustive=False)
    return [r.to_dict() for r in recs]


def track_cell(s: Dict[str, Any]) -> List[dict]:
    """One follower (``solver``; cmlarm's with ``method``) on one path of the arm, ``targets.ticks`` ticks."""
    from ..experiments.track import tracking

    recs = tracking([s["arm"]], [s["method"]], [s["solver"]], seed=s["seed"], path_seed=s["targets.seed"],
                    ticks=s["targets.ticks"], paths=[s["targets.path"]])
    return [r.to_dict() for r in recs]


def _common(d: bool = True) -> Dict[str, Setting]:
    out = {"arm": Setting("paper", str, doc="a preset: paper, uniform29, constrained, ring<N>"),
           "method": Setting("resonator", str, METHODS)}
    if d:
        out["d"] = Setting(SPEC_DEFAULTS.d, int, doc="hypervector dimension", low=1, high=MAX_D)
    out["seed"] = Setting(0, int, doc="the FPE basis and the factorizer's restarts", low=0, high=MAX_SEED)
    return out


def _experiments() -> Dict[str, Experiment]:
    from ..experiments.track import SOLVERS
    from ..experiments.track_paths import NAMES, TICKS

    reach_like = {**_common(), "tolerance": Setting(REACH_DEFAULTS.tolerance, float),
                  "aim": Setting(REACH_DEFAULTS.aim, float)}
    targets = {"count": Setting(100, int, doc="targets per cell", low=1, high=MAX_TARGETS),
               "seed": Setting(1, int, doc="seed of the draw", low=0, high=MAX_SEED)}
    factorize = dict(reach_like, method=Setting("resonator", str, FACTORIZE_METHODS))
    track = {**_common(d=False), "arm": Setting("paper", str, doc="paper, constrained, 3d, ring<N>"),
             "solver": Setting("track", str, SOLVERS)}
    return {
        "reach": Experiment("reach", reach_cell, reach_like, targets, True, ("time_median_s", "time_p95_s",
                                                                             "peak_rss_mb"), "within_tolerance"),
        "factorize": Experiment("factorize", factorize_cell, factorize, dict(targets), True,
                                ("time_median_s", "time_p95_s"), "within_tolerance"),
        "track": Experiment("track", track_cell, track,
                            {"path": Setting("circle", str, NAMES),
                             "seed": Setting(1, int, doc="seed of the paths", low=0, high=MAX_SEED),
                             "ticks": Setting(TICKS, int, low=1, high=MAX_TICKS)}, False,
                            ("latency_ms_p50", "latency_ms_p99", "latency_ms_max"), "within_reachable"),
    }


#: Every experiment a sweep runs, by name.
EXPERIMENTS: Dict[str, Experiment] = _experiments()


def execute(experiment: str, settings: Dict[str, Any]) -> Dict[str, Any]:
    """Runs one cell here (a Dask worker, or this process) and returns its outcome: ``status`` "done" with
    its ``records``, or "failed" with the ``error`` and its ``traceback``; with its wall time ``elapsed_s``, the
    CPU time of its thread ``cpu_s``, the ``host`` and the ``code_version`` of the code that ran it. Only KeyboardInterrupt and SystemExit pass."""
    from .._output import json_safe
    from .store import code_version

    started, cpu = time.perf_counter(), time.thread_time()
    out: Dict[str, Any] = {"code_version": code_version(), "host": platform.node()}
    try:
        records = json_safe(EXPERIMENTS[experiment].run(dict(settings)))
        json.dumps(records, allow_nan=False)  # a record that is no JSON fails its cell here, not the sweep
        out.update(status="done", records=records)
    except Exception as err:  # the cell's own failure: recorded, and the sweep goes on
        out.update(status="failed", error=f"{type(err).__name__}: {err}", traceback=traceback.format_exc())
    out["elapsed_s"], out["cpu_s"] = time.perf_counter() - started, time.thread_time() - cpu
    return out
