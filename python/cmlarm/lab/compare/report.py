"""The comparison's report: compare.md, rendered from compare.json's content."""

from __future__ import annotations

from typing import List

from .cases import EXHAUSTIVE_LIMIT
from .scoring import TOLERANCE


def _f(v, kind: str = "") -> str:
    if v is None:
        return ""
    if kind == "%":
        return f"{100 * v:.0f} %"
    if kind == "ms":
        return f"{1e3 * v:.3g}"
    return f"{v:.3f}"


def _summary_table(summary: List[dict]) -> List[str]:
    rng = lambda v, kind="": "" if v is None else (f"{_f(v[0], kind)} - {_f(v[1], kind)}" if v[0] != v[1] else _f(v[0], kind))
    L = ["## Summary", "",
         "cmlarm's faster controller on each arm (one target at a time, the plan included) against the IK "
         "solvers (peers): their success as they return it "
         "(continuous joints) and snapped to the arm's discrete states (the same discrete arm as cmlarm's), and "
         "the share of targets whose path breaks the arm's limits.", "",
         "| arm | cmlarm: solver, success, displacement, median ms | fastest peer, median ms | cmlarm / fastest peer, "
         "time | peers' success as returned | peers' success, displacement snapped | path violations, cmlarm / "
         "peers |", "|---|---|---|---|---|---|---|"]
    for s in summary:
        peer = (f"{s['fastest_peer']}, {s['fastest_peer_ms']:.3g} | {s['speed_ratio']:.0f}x slower"
                if s.get("fastest_peer") else "no peer ran | (no peer)")
        L.append(f"| {s['arm']} | {s['cmlarm']}, {_f(s['cmlarm_success'], '%')}, {_f(s['cmlarm_displacement'])}, "
                 f"{s['cmlarm_ms']:.3g} | {peer} | {rng(s.get('peer_success'), '%')} | "
                 f"{rng(s.get('snapped_success'), '%')}, {rng(s.get('snapped_displacement'))} | "
                 + (f"{_f(s['cmlarm_path_violations'], '%')} / {rng(s.get('peer_path_violations'), '%')} |"
                    if s["arm"] in ("constrained", "3d") else "(no limits) |"))
    return L + [""]


def _arm_section(arm: str, rows: List[dict], skipped_cases: List[dict], recs_hard: List[dict]) -> List[str]:
    """The section of one arm: its table, the geometric optimum, the solvers that do not apply, the hard targets."""
    L = [f"## {arm}", "",
          "| solver | variant | success | within optimum | displacement mean | p95 | time median, ms | p95, ms "
          "| joint path | EE path | path violations |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in (r for r in rows if r["arm"] == arm):
        L.append(f"| {r['solver']} | {r['variant']} | {_f(r['success'], '%')} | {_f(r['within_optimum'], '%')} | "
                 f"{_f(r['displacement_mean'])} | {_f(r['displacement_p95'])} | {_f(r['time_median_s'], 'ms')} | "
                 f"{_f(r['time_p95_s'], 'ms')} | {_f(r['joint_path_mean'])} | {_f(r['ee_path_mean'])} | "
                 f"{_f(r['path_violations'], '%') if arm in ('constrained', '3d') else ''} |")
    opt = next((r["optimum_mean"] for r in rows if r["arm"] == arm and r["optimum_mean"] is not None), None)
    if opt is not None:
        L += ["", f"Best discrete configuration (geometric optimum over every configuration): mean displacement {opt:.3f}."]
    skipped = [s for s in skipped_cases if s["arm"] == arm]
    if skipped:
        L += ["", "Not applicable: " + "; ".join(f"{s['solver']} ({s['reason']})" for s in skipped) + "."]
    hard = [h for h in recs_hard if h["arm"] == arm]
    if hard:
        names = list(dict.fromkeys(h["name"] for h in hard))
        solvers = list(dict.fromkeys(h["solver"] for h in hard))
        L += ["", "Hard targets: displacement (as returned) / the solver's own success claim / valid pose "
              "(constrained) / time in ms.", "", "| target | " + " | ".join(solvers) + " |",
              "|---|" + "---|" * len(solvers)]
        for n in names:
            cells = []
            for s in solvers:
                h = next((h for h in hard if h["name"] == n and h["solver"] == s), None)
                if h is None or h["displacement"] is None:
                    cells.append("none" if h is not None else "")
                    continue
                valid = "" if arm != "constrained" else (" / valid" if h["valid"] else " / **invalid**")
                cells.append(f"{h['displacement']:.3f} / {'ok' if h['claimed'] else 'fail'}{valid} / "
                             f"{1e3 * h['time_s']:.2g}")
            L.append(f"| {n} | " + " | ".join(cells) + " |")
    L.append("")
    return L


def render_markdown(report: dict) -> str:
    rows, recs_hard = report["rows"], report["hard"]
    L = ["# cmlarm against inverse-kinematics solvers", "",
         f"Command: `{report['command']}`. Seed {report['seed']} (FPE basis and restarts; targets drawn with "
         f"seed + 1). {report['targets']} targets per arm, every solver from the same start (the controller's "
         f"default pose), tolerance {TOLERANCE}. Versions and machine: "
         + ", ".join(f"{k} {v}" for k, v in report["versions"].items()) + ". Times are wall clock in one run "
         "on a shared machine: compare them within a table, not across runs.", "",
         "Columns: success = within the tolerance and (constrained arms) a valid pose; within optimum = within "
         "0.01 of the best discrete configuration's displacement (arms of at most "
         f"{EXHAUSTIVE_LIMIT:,} configurations); joint path = sum of absolute motor-angle changes along the "
         "executed trajectory (IK solvers: the straight joint-space move); EE path = end-effector path length "
         "along it; path violations = share of targets whose path has a pose that touches the floor, crosses "
         "itself or leaves a joint range (constrained arms). `snapped`: a continuous solution moved to the "
         "arm's nearest discrete states, the comparison on the same discrete arm.", ""]
    if report["skipped"]:
        L += ["Not run: " + "; ".join(report["skipped"]), ""]
    L += _summary_table(report["summary"])
    for arm in dict.fromkeys(r["arm"] for r in rows):
        L += _arm_section(arm, rows, report["skipped_cases"], recs_hard)
    if report.get("torchhd"):
        t = report["torchhd"]
        L += ["## torchhd: the resonator loop a torchhd user writes, against cmlarm's", "",
              t["description"], "", "| batch | us per iteration and target, torchhd / cmlarm | ratio | ms per target, "
              "torchhd / cmlarm (its stopping rule) | cmlarm iterations per target | recovered exactly, torchhd / "
              "cmlarm |", "|---|---|---|---|---|---|"]
        for r in t["rows"]:
            L.append(f"| {r['batch']} | {r['torchhd_us']:.1f} / {r['cmlarm_us']:.1f} | {r['ratio']:.2f} | "
                     f"{r['torchhd_ms_per_target']:.2f} / {r['cmlarm_ms_per_target']:.2f} | "
                     f"{r['cmlarm_iterations_mean']:.1f} | {100 * r['torchhd_exact']:.0f} % / "
                     f"{100 * r['cmlarm_exact']:.0f} % |")
        L.append("")
    for name in report["figures"]:
        L += [f"![{name}]({name})", ""]
    return "\n".join(L) + "\n"
