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
import math
import os
from typing import Dict, List, Optional, Sequence

import numpy as np

from .. import _core
from .._progress import progress
from ..arm import FACTORIZE_METHODS, METHODS, Arm3D, make_controller
from ..kinematics import end_effector, lift, split
from ..records import ABSENT, Coverage, Factorization, Reach, ReachOutcome, ReportRow, as_dicts
from ..spec import SPEC_DEFAULTS
from ._output import prepare_output, write_folder, write_report
from .experiments import PAPER_COVERAGE, PAPER_FACTORIZER, coverage, trajectory_violations
from .targets import accessible_targets, arm_grid, turned, valid_attainable

#: The paper's Sec. IV.B figures for the constrained arm (the 3D arm's plane).
PAPER_CONSTRAINED = {
    "resonator": {"first_init": 0.15, "inits_mean": 13.5, "inits_std": 12.4, "displacement_mean": 0.082,
                  "displacement_std": 0.041, "solutions_mean": 6.74, "solutions_std": 3.22},
    "hopfield": {"first_init": 0.13, "inits_mean": 35.1, "inits_std": 29.9, "displacement_mean": 0.065,
                 "displacement_std": 0.026, "solutions_mean": 7.28, "solutions_std": 3.01},
}

#: Targets per row as in the paper, and the larger set that sharpens Fig. 7 (full run only).
PAPER_TARGETS, LARGE_TARGETS, QUICK_TARGETS = 100, 1000, 20
#: Initializations per target for the distinct configurations of Fig. 8c/f, as in the paper.
SOLUTION_INITS = 20
#: A lower threshold at which the distinct configurations are also counted (the paper's is not stated).
RELAXED_THRESHOLD = 0.98
#: States of the 3D arm's rotating base: 1 degree apart.
BASE_STATES = 360
D = SPEC_DEFAULTS.d
REPORT_FILES = ("report.md", "report.json", "records.jsonl")

_UNITS = {"found": "fraction", "targets": "targets", "first_init": "fraction", "first_round": "fraction", "inits_mean": "initializations",
          "inits_std": "initializations", "rounds_mean": "rounds", "displacement_mean": "length",
          "displacement_std": "length", "plane_displacement_mean": "length", "within_0.1": "fraction",
          "solutions_mean": "configurations", "solutions_std": "configurations",
          "displacement_similarity_correlation": "pearson r", "steps_mean": "steps",
          "floor_violations": "poses", "crossing_violations": "poses"}


def check_seed(seed) -> int:
    """The seed as an int in 0 .. 2**32 - 2 (S + 1 seeds the targets), or ValueError naming it."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) <= 2 ** 32 - 2:
        raise ValueError(f"seed: is {seed!r}; must be an integer in 0..{2 ** 32 - 2}")
    return int(seed)


# ---- Records -----------------------------------------------------------------------------------------

def _distinct(arm, p, cfg, admissible) -> int:
    """Distinct accepted (and admissible) configurations in SOLUTION_INITS initializations (Fig. 8c/f)."""
    sols = _core.factorize_solutions(arm.codebooks, p, SOLUTION_INITS, cfg)
    return len({tuple(s.indices) for s in sols if admissible is None or admissible(s.indices)})


def _factorization_records(section: str, arm, targets: np.ndarray, main: int, seed: int,
                           base=None, show_progress: bool = False) -> List[Factorization]:
    """One record per (method, target) for the resonator, Hopfield (default FactorizeConfig: the paper's
    threshold policy, 0.99 relaxed by 0.01 after 50 initializations) and the exhaustive optimum. 2D targets
    are plane points; 3D targets (x, y, z) are split into an azimuth, turned to by the base's nearest state,
    and the point (horizontal distance, height) of the arm's plane, which is factorized."""
    azimuth, plane = (np.zeros(len(targets)), targets) if base is None else split(targets)
    P = arm.encoder.encode(plane)
    admissible = arm.valid if arm.spec.constrained else None
    out = []
    for method in FACTORIZE_METHODS:
        for i in progress(range(len(targets)), f"{section} {method}: factorize", enabled=show_progress,
                          total=len(targets)):
            r = _core.factorize(arm.codebooks, P[i], _core.FactorizeConfig(method=method, seed=seed + i),
                                admissible=admissible)
            rec = _factorization(section, method, i, i < main, targets[i], arm, r)
            ee = end_effector(arm.lengths, rec.angles_rad) if rec.angles_rad else None  # None: none decoded
            if base is not None:
                k = int(base.nearest_node(float(azimuth[i])))
                phi = float(base.node_angles[k])
                rec.indices, rec.angles_rad = [k] + rec.indices, [phi] + rec.angles_rad
                rec.plane_target = [float(v) for v in plane[i]]
                rec.plane_displacement = None if ee is None else float(np.linalg.norm(ee - plane[i]))
                ee = None if ee is None else lift(ee, phi)
            rec.end_effector = None if ee is None else [float(v) for v in ee]
            rec.displacement = None if ee is None else float(np.linalg.norm(ee - targets[i]))
            if method != "exhaustive" and i < main:
                rec.solutions = _distinct(arm, P[i], _core.FactorizeConfig(method=method, seed=seed + i), admissible)
                relaxed = _core.FactorizeConfig(method=method, seed=seed + i, threshold=RELAXED_THRESHOLD)
                rec.relaxed = {f"solutions_{RELAXED_THRESHOLD}": _distinct(arm, P[i], relaxed, admissible)}
            if method == "exhaustive" and i < main and admissible is None:
                rec.above_099 = int(_core.exhaustive_search(arm.codebooks, P[i], 0.99, "magnitude").above_threshold)
            out.append(rec)
    return out


def _factorization(section: str, method: str, i: int, main: bool, target, arm, r) -> Factorization:
    """The record of one factorization of a plane arm (its 3D and per-target extras are added after)."""
    return Factorization(
        section=section, method=method, target_index=i, main=main, target=[float(v) for v in target],
        lengths=list(arm.lengths), indices=[int(v) for v in r.indices],
        angles_rad=[float(a) for a in arm.angles(r.indices)] if r.indices else [],
        similarity=float(r.similarity), threshold=float(r.threshold), converged=bool(r.converged),
        inits=int(r.inits), rounds=int(r.rounds), first_init=bool(r.first_init), first_round=bool(r.first_round),
        factor_similarities=[round(float(s), 6) for s in r.factor_similarities])


def _reach_records(section: str, targets: np.ndarray, seed: int, show_progress: bool = False) -> List[ReachOutcome]:
    """The whole controller (factorize, plan, schedule), chained over the targets from one start."""
    out = []
    for method in METHODS:
        if section == "3d":
            arm3 = Arm3D("constrained", base_states=BASE_STATES, method=method, seed=seed, d=D)
            one = lambda t: arm3.reach(t)  # noqa: E731
        else:
            ctl = make_controller("paper", method=method, seed=seed, d=D)
            one = lambda t: Reach.planar(ctl, ctl.reach(t), "paper", method, seed)  # noqa: E731
        for i in progress(range(len(targets)), f"{section} {method}: reach", enabled=show_progress,
                          total=len(targets)):
            rec = one(targets[i]).to_dict()
            v = trajectory_violations(rec, rec["lengths"])
            out.append(ReachOutcome(section=section, method=method, target_index=i, target=rec["target"],
                                    lengths=rec["lengths"], indices=rec["indices"], angles_rad=rec["angles_rad"],
                                    end_effector=rec["end_effector"], displacement=rec["displacement"],
                                    success=rec["success"], status=rec["status"], steps=rec["steps"],
                                    floor_violations=v["floor"], crossing_violations=v["crossing"]))
    return out


def _coverage_record(preset: str) -> Coverage:
    rec = coverage(preset)
    arm = _core.Arm(_core.preset(preset, d=256, seed=0))
    pts = valid_attainable(arm)
    grid, _ = arm_grid(arm)
    floor_cells = {tuple(c) for c in np.floor(pts / 0.1).astype(np.int64)}
    ij = np.round(grid / 0.1).astype(np.int64)
    rec.kind, rec.paper = "coverage", ABSENT
    rec.covered_floor_rule = float(np.mean([tuple(c) in floor_cells for c in ij]))
    return rec


def compute_records(seed: int = 0, targets: int = PAPER_TARGETS, large: int = 0,
                    show_progress: bool = False) -> list:
    """Every record of the report. `targets` per paper row; `large` (>= targets, or 0) targets in all for
    the factorization records that sharpen Fig. 7 (the first `targets` of them are the paper rows')."""
    seed = check_seed(seed)
    if not isinstance(targets, (int, np.integer)) or targets < 1:
        raise ValueError(f"targets: is {targets!r}; must be an integer >= 1")
    total = max(int(targets), int(large))
    rng = np.random.default_rng(seed + 1)
    records: list = [_coverage_record(p) for p in progress(["uniform29", "paper", "constrained"], "coverage (Fig. 6)",
                                                           enabled=show_progress)]
    arm2 = _core.Arm(_core.preset("paper", d=D, seed=seed))
    t2 = accessible_targets(arm2, total, rng)
    arm3 = _core.Arm(_core.preset("constrained", d=D, seed=seed))
    t3 = turned(accessible_targets(arm3, total, rng), rng)
    base = _core.circular_cml(D, BASE_STATES, seed=seed + 1)
    records += _factorization_records("2d", arm2, t2, targets, seed, show_progress=show_progress)
    records += _factorization_records("3d", arm3, t3, targets, seed, base=base, show_progress=show_progress)
    records += _reach_records("2d", t2[:targets], seed, show_progress)
    records += _reach_records("3d", t3[:targets], seed, show_progress)
    return records


# ---- Rows, from the records alone ---------------------------------------------------------------------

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


# ---- The report ------------------------------------------------------------------------------------------

def _fmt(value, unit: str) -> str:
    if value is None:
        return ""
    if isinstance(value, float) and not math.isfinite(value):
        return "n/a"
    if unit == "fraction":
        return f"{100 * value:.1f} %"
    if unit in ("configurations", "targets", "poses") and float(value).is_integer():
        return f"{int(value):,}"
    return f"{value:.3f}" if abs(value) < 10 else f"{value:.1f}"


_LABELS = {
    "first_init": "accepted on the first initialization", "inits_mean": "initializations, mean",
    "inits_std": "initializations, std", "first_round": "accepted in the first round (of 8)",
    "rounds_mean": "rounds, mean", "displacement_mean": "displacement, mean", "displacement_std": "displacement, std",
    "plane_displacement_mean": "displacement in the arm's plane, mean", "within_0.1": "within 0.1",
    "solutions_mean": f"distinct configurations in {SOLUTION_INITS} initializations, mean",
    "solutions_std": f"distinct configurations in {SOLUTION_INITS} initializations, std",
    "displacement_similarity_correlation": "corr(displacement, similarity), Fig. 7",
    "steps_mean": "steps of the trajectory, mean", "floor_violations": "poses touching the floor",
    "crossing_violations": "poses crossing themselves", "found": "targets with an admissible configuration",
    "targets": "targets", f"solutions_{RELAXED_THRESHOLD}_mean":
        f"distinct configurations in {SOLUTION_INITS} initializations at threshold {RELAXED_THRESHOLD}, mean",
    "above_0.99_mean": "configurations with similarity >= 0.99, mean", "above_0.99_std":
        "configurations with similarity >= 0.99, std",
}


def _table(rows: List[dict], prefix: str, s_large: int = 0) -> List[str]:
    lines = ["| quantity | id | paper | cmlarm | exhaustive optimum |", "|---|---|---|---|---|"]
    for r in rows:
        if not r["id"].startswith(prefix):
            continue
        rest = r["id"][len(prefix):]
        key = next((k for k in _LABELS if rest == k or rest.endswith("." + k)), None)
        label = _LABELS[key] if key else rest.replace("_", " ")
        group = rest[: len(rest) - len(key) - 1] if key and rest != key else ""
        if group == "reach":
            label = f"controller: {label}"
        elif group == "large":
            label = f"{label}, all {s_large} targets"
        lines.append(f"| {label} | `{r['id']}` | {_fmt(r['paper'], r['unit'])} | {_fmt(r['cmlarm'], r['unit'])} | "
                     f"{_fmt(r.get('exhaustive'), r['unit'])} |")
    return lines


#: For rows with a paper value: +1 when larger is better, -1 when smaller is, 0 when neither.
_BETTER = {"coverage": +1, "first_init": +1, "inits_mean": -1, "displacement_mean": -1, "displacement_std": -1,
           "solutions_mean": +1, "inits_std": 0, "solutions_std": 0, "configurations": 0}


def _verdict(row: dict) -> str:
    if row["paper"] is None or row["cmlarm"] is None:
        return ""
    key = row["id"].split(".")[0] if row["id"].startswith(("coverage", "configurations")) else _quantity(row["id"])
    sign = _BETTER.get(key, 0)
    diff = row["cmlarm"] - row["paper"]
    if abs(diff) <= 1e-9 * max(1.0, abs(row["paper"])):
        return "same"
    return "" if sign == 0 else ("**better**" if sign * diff > 0 else "worse")


def _summary(rows: List[dict]) -> List[str]:
    paper_rows = [r for r in rows if r["paper"] is not None and "floor_rule" not in r["id"]]
    L = ["## cmlarm against the paper", "",
         "Every row with a paper value; `better` / `worse` by the row's sense (coverage, first-initialization share "
         "and distinct configurations: larger is better; initializations and displacement: smaller is better).", "",
         "| id | paper | cmlarm | |", "|---|---|---|---|"]
    for r in paper_rows:
        L.append(f"| `{r['id']}` | {_fmt(r['paper'], r['unit'])} | {_fmt(r['cmlarm'], r['unit'])} | {_verdict(r)} |")
    worse = [r["id"] for r in paper_rows if _verdict(r) == "worse"]
    better = [r["id"] for r in paper_rows if _verdict(r) == "**better**"]
    L += ["", f"Better on {len(better)} rows, worse on {len(worse)}" + (f": {', '.join(f'`{w}`' for w in worse)}."
                                                                      if worse else ".")]
    if any(w.startswith("coverage") for w in worse):
        L += ["", "Coverage: see the coverage section; the grid and the configuration counts match the paper's, the "
              "share of covered cells does not, under either cell rule we tried."]
    if any("solutions_mean" in w for w in worse):
        L += ["", f"Distinct configurations per point: fewer than the paper's. The `above_0.99` rows count, by "
              "exhaustive search, the configurations whose similarity reaches 0.99, the upper bound at that "
              f"threshold; at threshold {RELAXED_THRESHOLD} (the `solutions_{RELAXED_THRESHOLD}_mean` rows) the same "
              f"{SOLUTION_INITS} initializations find more. A one-off trial on the tuning seeds (0 / 1) without the pair "
              "ascent, with one initialization at a time, with the read-out every 10 iterations, or re-drawing every "
              "factor at each restart did not bring the count near the paper's."]
    if any("inits_mean" in w for w in worse):
        L += ["", "Initializations: a round counts all K of its initializations, even when its first member is "
              "accepted, so cmlarm's counts are multiples of K; the `rounds_mean` rows give the rounds."]
    if any("first_init" in w for w in worse):
        L += ["", "First initialization: where its share is below the paper's, the first round of K initializations "
              "(advanced together, one block of matrix products) is accepted far more often (the `first_round` rows)."]
    return L


def _coverage_section(rows: List[dict]) -> List[str]:
    by_id = {r["id"]: r for r in rows}
    L = ["## Coverage (Fig. 6)", "",
         "Grid points (i, j) * 0.1 strictly inside the reach (radius 3; for the constrained arm 2.5 and the first "
         "quadrant); a grid point's cell is the 0.1 x 0.1 square centred on it; covered when the end effector of "
         "a configuration that respects the arm's limits falls in it.", "",
         "| quantity | id | paper | cmlarm |", "|---|---|---|---|"]
    for r in rows:
        if r["id"].startswith(("coverage.", "configurations.")):
            L.append(f"| {r['id'].replace('.', ' ')} | `{r['id']}` | {_fmt(r['paper'], r['unit'])} | "
                     f"{_fmt(r['cmlarm'], r['unit'])} |")
    if "coverage.paper" in by_id:
        gap = [100 * (by_id[f"coverage.{p}"]["paper"] - by_id[f"coverage.{p}"]["cmlarm"])
               for p in ("uniform29", "paper", "constrained") if f"coverage.{p}" in by_id]
        L += ["", f"cmlarm's coverage is {min(gap):.1f}-{max(gap):.1f} points below the paper's although the grid "
              "has the paper's 2,809 points and the configuration counts match. Tried: cells by rounding "
              "(the table's rule) and by floor (the `floor_rule` rows); neither reproduces the paper's figures, so "
              "its cell rule differs in a way we could not infer from the text.", "",
              "![Fig. 6](fig6.png)"]
    return L


def render_markdown(report: dict) -> str:
    rows, s = report["rows"], report["settings"]
    cfg = s["factorize"]
    L: List[str] = [
        "# The paper's Sec. IV, regenerated by cmlarm", "",
        f"Command: `{report['command']}` (cmlarm {report['version']}). "
        f"{'Quick run: fewer targets than the paper. ' if report['quick'] else ''}"
        f"Seed S = {report['seed']}: FPE bases seeded with S, targets drawn with seed S + 1, restarts with S "
        f"(target i of a row with S + i), the 3D base CML with S + 1. d = {s['d']}. "
        f"{s['targets']} targets per row (the paper: 100)"
        + (f"; Fig. 7 and the `large` rows use {s['large']} targets (the first {s['targets']} are the rows')." if s['large'] > s['targets'] else ".")
        + " Every row is computed from `records.jsonl` alone (`cmlarm.lab.reproduce.rows_from_records`).", "",
        "Factorizer settings of every factorization row (the library's defaults: the paper's acceptance policy "
        f"with cmlarm's engine): threshold {cfg['threshold']} relaxed by {cfg['threshold_step']} after "
        f"{cfg['max_inits']} failed initializations down to {cfg['threshold_floor']}; acceptance {cfg['acceptance']}; "
        f"resonator order {cfg['order']}, projection {cfg['projection']} with ridge {cfg['ridge']}; Hopfield beta "
        f"annealed from {cfg['beta_start']} to {cfg['beta']} over {cfg['anneal_iterations']} iterations, converged at "
        f"{cfg['hopfield_converged']}; rounds of K = {cfg['parallel']} initializations advanced together (the first "
        "from the superposition, the others with a random subset re-drawn); a read-out of every iteration; "
        f"pair ascent of the returned configuration: {cfg['polish']} (from {cfg['polish_candidates']} decodings). "
        "Because a round counts all K of its "
        "initializations, `inits` is a multiple of K (the paper's count is of one initialization at a time); "
        "`first_init` is the first initialization itself accepted, as in the paper.", "",
        *_summary(rows), "", *_coverage_section(rows)]
    for section, title, arm in (
            ("2d", "2D unconstrained arm (Sec. IV.A)", "m = [19, 23, 29], unit ring segments; targets are random "
                                                      "accessible grid points"),
            ("3d", "Constrained 3D arm (Sec. IV.B)", "the constrained arm (linear segments, no floor contact, no "
                                                     "self-crossing) on a rotating base of "
                                                     f"{s['base_states']} states; 3D targets (x, y, z) are "
                                                     "accessible grid points of the arm's plane turned to a random "
                                                     "azimuth; the base turns to its nearest state and the plane "
                                                     "point is factorized; displacement in 3D")):
        L += ["", f"## {title}", "", f"Arm: {arm}.", ""]
        for method in METHODS:
            L += [f"### {method}", ""] + _table(rows, f"{section}.{method}.", s["large"]) + [""]
        L += [f"### exhaustive optimum (every configuration{', the valid ones' if section == '3d' else ''})", ""]
        L += _table(rows, f"{section}.exhaustive.")
    L += ["", "Rows `reach.*`: the whole controller (factorize with its tolerance-derived thresholds, plan, "
          "schedule), chained over the same targets; floor and self-crossing checked at every pose by an "
          "independent analytic check. The 3D arm's steps are mostly the base's: its circular CML turns one of its "
          f"{s['base_states']} states per step.", "", "## Figures", ""]
    for name, caption in report["figure_captions"].items():
        L += [f"**{name}**: {caption}", "", f"![{name}]({name})", ""]
    return "\n".join(L) + "\n"


def _figures(records: List[dict], seed: int, directory: str) -> Dict[str, str]:
    from . import figures  # matplotlib, only when a report is drawn

    return figures.draw_all(records, seed=seed, d=D, directory=directory)


def reproduce(out: str = "cmlarm-report", seed: int = 0, quick: bool = False, targets: Optional[int] = None,
              force: bool = False, show_progress: bool = False, command: str = "cmlarm reproduce") -> dict:
    """Writes report.md, report.json, records.jsonl and one PNG per figure into `out` and returns the
    report (the content of report.json). Written through `cmlarm.lab._output.write_folder`: an interrupted run
    leaves no report."""
    seed = check_seed(seed)
    if targets is not None and (isinstance(targets, bool) or not isinstance(targets, (int, np.integer)) or targets < 1):
        raise ValueError(f"targets: is {targets!r}; must be an integer >= 1")
    n = int(targets) if targets is not None else (QUICK_TARGETS if quick else PAPER_TARGETS)
    large = 0 if quick else max(n, LARGE_TARGETS)
    out = prepare_output(out, force)

    def fill(stage: str) -> dict:
        records = as_dicts(compute_records(seed, n, large, show_progress))
        with open(os.path.join(stage, "records.jsonl"), "w") as fh:
            for r in records:
                fh.write(json.dumps(r, allow_nan=False) + "\n")
        captions = _figures(records, seed, stage)
        report = {"seed": seed, "quick": bool(quick), "command": command, "version": _core.__version__,
                  "settings": {"d": D, "targets": n, "large": large, "base_states": BASE_STATES,
                               "solution_inits": SOLUTION_INITS, "factorize": _core.FactorizeConfig().to_dict(),
                               "seeds": {"basis": seed, "targets": seed + 1, "restarts": seed, "base": seed + 1}},
                  "rows": as_dicts(rows_from_records(records)), "figures": sorted(captions), "figure_captions": captions}
        return write_report(stage, "report", report, render_markdown(report))

    return write_folder(out, fill, last=("report.md", "report.json"))
