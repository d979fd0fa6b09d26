"""The report's rows, from the records alone (anyone can recompute a row from ``records.jsonl``)."""

from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence

import numpy as np

from ...arm.controller import METHODS
from ..records import ReportRow
from ...records import as_dicts
from ..experiments import PAPER_COVERAGE, PAPER_FACTORIZER
from .settings import _UNITS, PAPER_CONSTRAINED, RELAXED_THRESHOLD


def _pearson(x: Sequence[float], y: Sequence[float]) -> float:
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 3 or x.std() == 0 or y.std() == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def _quantity(id_: str) -> str:
    """The quantity an id ends with: "2d.resonator.reach.within_0.1" -> "within_0.1"."""
    return next(k for k in sorted(_UNITS, key=len, reverse=True) if id_ == k or id_.endswith("." + k))


def _disp(recs: List[dict], key: str = "displacement") -> np.ndarray:
    """Displacements, NaN where no admissible configuration was decoded (null in the records)."""
    return np.array([np.nan if r[key] is None else r[key] for r in recs], float)


class _Rows(list):
    """The report's rows in order, each added with its unit (by default the quantity's)."""

    def add(self, id_: str, value, paper=None, unit: Optional[str] = None, exhaustive=None) -> None:
        finite = value is not None and math.isfinite(float(value))
        row = ReportRow(id=id_, paper=paper, cmlarm=float(value) if finite else None,
                        unit=unit or _UNITS[_quantity(id_)])
        if exhaustive is not None and math.isfinite(float(exhaustive)):
            row.exhaustive = float(exhaustive)
        self.append(row)


def rows_from_records(records) -> List[ReportRow]:
    """The report's rows: {"id", "paper", "cmlarm", "unit"}; "exhaustive" where the optimum applies. From the
    records alone (typed, or their JSON form read back from records.jsonl)."""
    records = as_dicts(records)
    rows = _Rows()
    _coverage_rows(rows, {r["preset"]: r for r in records if r["kind"] == "coverage"})
    fac = [r for r in records if r["kind"] == "factorization"]
    for section, paper_values in (("2d", PAPER_FACTORIZER), ("3d", PAPER_CONSTRAINED)):
        main = lambda m: [r for r in fac if r["section"] == section and r["method"] == m and r["main"]]  # noqa: E731
        ex = main("exhaustive")
        for method in METHODS:
            recs = main(method)
            if recs:
                every = [r for r in fac if r["section"] == section and r["method"] == method]
                _factorizer_rows(rows, f"{section}.{method}", recs, every, paper_values[method], _disp(ex))
        _exhaustive_rows(rows, section, ex)
        for method in METHODS:
            recs = [r for r in records if r["kind"] == "reach" and r["section"] == section and r["method"] == method]
            if recs:
                _reach_rows(rows, f"{section}.{method}.reach", recs, section == "3d")
    return list(rows)


def _coverage_rows(rows: _Rows, cov: Dict[str, dict]) -> None:
    for preset in ("uniform29", "paper", "constrained"):
        if preset in cov:
            rows.add(f"coverage.{preset}", cov[preset]["coverage"], PAPER_COVERAGE[preset]["coverage"], "fraction")
            rows.add(f"coverage.{preset}.floor_rule", cov[preset]["covered_floor_rule"], None, "fraction")
    for preset in ("uniform29", "paper"):
        if preset in cov:
            rows.add(f"configurations.{preset}", cov[preset]["configurations"], PAPER_COVERAGE[preset]["points"],
                     "configurations")


def _factorizer_rows(rows: _Rows, p: str, recs: List[dict], every: List[dict], paper: dict, ex_d: np.ndarray) -> None:
    """A factorizer's rows of a section (`p` = "2d.resonator"): its main targets `recs`, all its targets
    `every` (the large rows), the exhaustive optimum's displacements `ex_d` beside."""
    disp = _disp(recs)
    inits = np.array([r["inits"] for r in recs])
    sols = np.array([r["solutions"] for r in recs])
    rows.add(f"{p}.first_init", np.mean([r["first_init"] for r in recs]), paper["first_init"])
    rows.add(f"{p}.inits_mean", inits.mean(), paper["inits_mean"])
    rows.add(f"{p}.inits_std", inits.std(), paper["inits_std"])
    rows.add(f"{p}.first_round", np.mean([r["first_round"] for r in recs]))
    rows.add(f"{p}.rounds_mean", np.mean([r["rounds"] for r in recs]))
    if np.isnan(disp).any():  # means below are over the targets with a configuration
        rows.add(f"{p}.found", np.mean(~np.isnan(disp)), unit="fraction")
    rows.add(f"{p}.displacement_mean", np.nanmean(disp), paper["displacement_mean"],
             exhaustive=np.nanmean(ex_d) if len(ex_d) else None)
    rows.add(f"{p}.displacement_std", np.nanstd(disp), paper["displacement_std"],
             exhaustive=np.nanstd(ex_d) if len(ex_d) else None)
    if p.startswith("3d."):
        rows.add(f"{p}.plane_displacement_mean", np.nanmean(_disp(recs, "plane_displacement")))
    rows.add(f"{p}.within_0.1", np.mean(disp <= 0.1), exhaustive=np.mean(ex_d <= 0.1) if len(ex_d) else None)
    rows.add(f"{p}.solutions_mean", sols.mean(), paper["solutions_mean"])
    rows.add(f"{p}.solutions_std", sols.std(), paper["solutions_std"])
    rows.add(f"{p}.solutions_{RELAXED_THRESHOLD}_mean", np.mean([r[f"solutions_{RELAXED_THRESHOLD}"] for r in recs]),
             unit="configurations")
    d_all = _disp(every)
    ok = ~np.isnan(d_all)
    rows.add(f"{p}.displacement_similarity_correlation",
             _pearson(d_all[ok], np.array([r["similarity"] for r in every])[ok]))
    if len(every) > len(recs):
        rows.add(f"{p}.large.targets", len(every), unit="targets")
        rows.add(f"{p}.large.displacement_mean", np.nanmean(d_all), unit="length")
        rows.add(f"{p}.large.within_0.1", np.mean(d_all <= 0.1), unit="fraction")
        rows.add(f"{p}.large.first_init", np.mean([r["first_init"] for r in every]), unit="fraction")


def _exhaustive_rows(rows: _Rows, section: str, ex: List[dict]) -> None:
    ex_d = _disp(ex)
    if len(ex_d):
        rows.add(f"{section}.exhaustive.displacement_mean", np.nanmean(ex_d))
        rows.add(f"{section}.exhaustive.displacement_std", np.nanstd(ex_d))
        if "above_0.99" in ex[0]:
            above = np.array([r["above_0.99"] for r in ex])
            rows.add(f"{section}.exhaustive.above_0.99_mean", above.mean(), unit="configurations")
            rows.add(f"{section}.exhaustive.above_0.99_std", above.std(), unit="configurations")


def _reach_rows(rows: _Rows, p: str, recs: List[dict], limits: bool) -> None:
    """The controller's rows of a section (`p` = "2d.resonator.reach"); `limits`: the poses' violations too."""
    disp = _disp(recs)
    rows.add(f"{p}.within_0.1", np.mean(disp <= 0.1))
    rows.add(f"{p}.displacement_mean", np.nanmean(disp))
    rows.add(f"{p}.steps_mean", np.mean([r["steps"] for r in recs]))
    if limits:
        rows.add(f"{p}.floor_violations", sum(r["floor_violations"] for r in recs))
        rows.add(f"{p}.crossing_violations", sum(r["crossing_violations"] for r in recs))
