"""The comparison's rows, from the records alone: one per (arm, solver, variant), and a summary per arm."""

from __future__ import annotations

from typing import List, Optional

import numpy as np

from ..records import CompareRow, SummaryRow
from ...records import as_dicts

#: The IK solvers cmlarm's controller is summarized against.
PEERS = ("analytic-3r", "rtb-lm", "ikpy", "trac-ik")


def _stat(values, fn) -> Optional[float]:
    v = [x for x in values if x is not None]
    return float(fn(np.array(v, float))) if v else None


def rows_from_records(records) -> List[CompareRow]:
    """One row per (arm, solver, variant "as returned" / "snapped"): the table's figures, from the records
    alone (typed, or their JSON form read back from records.jsonl)."""
    records = as_dicts(records)
    rows = []
    keys = list(dict.fromkeys((r["arm"], r["solver"]) for r in records if r["kind"] == "solve"))
    for arm, solver in keys:
        recs = [r for r in records if r["kind"] == "solve" and r["arm"] == arm and r["solver"] == solver]
        discrete = all(r["discrete"] for r in recs)
        for variant in (("as returned",) if discrete else ("as returned", "snapped")):
            p = "" if variant == "as returned" else "snapped_"
            disp = [r[f"{p}displacement"] for r in recs]
            within = [r[f"{p}within_optimum"] for r in recs]
            rows.append(CompareRow(
                arm=arm, solver=solver, variant=variant, targets=len(recs),
                success=float(np.mean([r[f"{p}success"] for r in recs])),
                valid=float(np.mean([r[f"{p}valid"] for r in recs])),
                within_optimum=None if any(w is None for w in within) else float(np.mean(within)),
                displacement_mean=_stat(disp, np.mean),
                displacement_p95=_stat(disp, lambda a: np.percentile(a, 95)),
                time_median_s=float(np.median([r["time_s"] for r in recs])),
                time_p95_s=float(np.percentile([r["time_s"] for r in recs], 95)),
                joint_path_mean=_stat([r["joint_path"] for r in recs], np.mean),
                ee_path_mean=_stat([r["ee_path"] for r in recs], np.mean),
                path_violations=float(np.mean([bool(r["path_violations"]) for r in recs])),
                optimum_mean=_stat([r["optimum"] for r in recs], np.mean)))
    return rows


def summary_rows(rows) -> List[SummaryRow]:
    """Per arm: cmlarm's faster controller (resonator or Hopfield, one target at a time, planning included)
    against the peers (IK solvers), from the table's rows."""
    rows = as_dicts(rows)
    out = []
    for arm in dict.fromkeys(r["arm"] for r in rows):
        mine = [r for r in rows if r["arm"] == arm and r["solver"] in ("cmlarm-resonator", "cmlarm-hopfield")]
        peers = [r for r in rows if r["arm"] == arm and r["solver"] in PEERS]
        if not mine:
            continue
        best = min(mine, key=lambda r: r["time_median_s"])
        rec = SummaryRow(arm=arm, cmlarm=best["solver"], cmlarm_success=best["success"],
                         cmlarm_displacement=best["displacement_mean"], cmlarm_ms=1e3 * best["time_median_s"],
                         cmlarm_path_violations=best["path_violations"])
        as_is = [r for r in peers if r["variant"] == "as returned"]
        snapped = [r for r in peers if r["variant"] == "snapped"]
        if as_is:
            fast = min(as_is, key=lambda r: r["time_median_s"])
            rec.fastest_peer, rec.fastest_peer_ms = fast["solver"], 1e3 * fast["time_median_s"]
            rec.speed_ratio = best["time_median_s"] / fast["time_median_s"]
            rec.peer_success = [min(r["success"] for r in as_is), max(r["success"] for r in as_is)]
            rec.peer_path_violations = [min(r["path_violations"] for r in as_is), max(r["path_violations"] for r in as_is)]
        if snapped:
            rec.snapped_success = [min(r["success"] for r in snapped), max(r["success"] for r in snapped)]
            rec.snapped_displacement = [min(r["displacement_mean"] for r in snapped),
                                        max(r["displacement_mean"] for r in snapped)]
        out.append(rec)
    return out
