"""The report's markdown (report.md), rendered from report.json's content."""

from __future__ import annotations

import math
from typing import List

from ...arm.controller import METHODS
from .rows import _quantity
from .settings import RELAXED_THRESHOLD, SOLUTION_INITS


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
