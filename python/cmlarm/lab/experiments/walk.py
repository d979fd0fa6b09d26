"""``cmlarm experiment walk``: the A1 in PyBullet walking by a CPG, the twelve CMLs against the closed-form leg IK
in the same run, over gaits, gait parameters and a blocked shank; one record per case with both walks' figures
(:func:`cmlarm.legged.walk.summary`) and their comparison.
"""

from __future__ import annotations

import dataclasses
from typing import Dict, List, Optional, Sequence

import numpy as np

from ...io.progress import progress
from ...legged.cpg import LEGS, CpgConfig
from ...legged.walk import Block, compare, summary, walk

#: The cases: a gait and its CPG settings (the defaults: the trot the A1 walks at some 0.5 m/s), and a block.
CASES: Dict[str, dict] = {
    "trot": {"cpg": {}},
    "trot-slow": {"cpg": {"f_swing": 4.0, "f_stance": 2.0}},
    "trot-short": {"cpg": {"d_step": 0.035, "h": 0.28, "g_c": 0.05}},
    # the walk gait at the trot's 6 cm clearance fell at 0.4 s with both controllers (tuning, seed 0); at 4 cm it walks
    "walk": {"cpg": {"gait": "walk", "g_c": 0.04}},
    "walk-6cm": {"cpg": {"gait": "walk"}},
    "pace": {"cpg": {"gait": "pace"}},
    "bound": {"cpg": {"gait": "bound"}},
    "trot-blocked-knee": {"cpg": {}, "block": ("FR", "lower", -1.0, 0.0)},
}
DEFAULT_CASES = ("trot", "trot-slow", "trot-short", "walk", "trot-blocked-knee")


@dataclasses.dataclass
class WalkCase:
    """One case: its settings and both controllers' figures (JSON-able)."""

    case: str
    seed: int
    seconds: float
    cpg: dict
    block: Optional[dict]
    walks: List[dict]
    compare: dict

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def walk_cases(cases: Sequence[str], seed: int, seconds: float, show: bool = False) -> List[WalkCase]:
    """Each case walked by both controllers (the CMLs seeded `seed`), a block at half the walk."""
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        raise ValueError(f"cases: unknown {unknown}; use any of {', '.join(CASES)}")
    out = []
    for name in cases:
        spec = CASES[name]
        cfg = CpgConfig(**spec["cpg"])
        block = Block(*spec["block"], at=seconds / 2) if "block" in spec else None
        walks = []
        for controller in ("cml", "closed-form"):
            recs = list(progress(walk(controller, cfg, seconds=seconds, sim="pybullet", seed=seed, block=block, gc_off=True),
                                 f"{name} {controller}", enabled=show, total=int(round(seconds * 500))))
            s = summary(recs)
            if block is not None:  # the walk after the block, and the blocked leg's feet
                after = [r for r in recs if r["t"] >= block.at - 1e-12]
                a = summary(after)
                s["after_block"] = {k: a[k] for k in ("distance_m", "fell", "max_roll_deg", "max_pitch_deg",
                                                      "foot_error_p95_m", "latency_p99_s")}
                leg = LEGS.index(block.leg)
                s["after_block"]["blocked_leg_foot_error_p95_m"] = float(np.percentile([r["foot_error"][leg] for r in after], 95))
                s["after_block"]["blocked_states"] = next((r["blocked_states"] for r in recs if "blocked_states" in r), 0)
            walks.append(s)
        out.append(WalkCase(name, seed, seconds, dataclasses.asdict(cfg),
                            dataclasses.asdict(block) if block is not None else None, walks, compare(walks)))
    return out


def table(records: Sequence[dict]) -> str:
    """The cases as a markdown table: per controller distance, tilt, fall, foot error and tick time."""
    lines = ["| case | controller | forward (m) | CML / closed form | max roll / pitch (deg) | fell | foot error p95 "
             "(mm) | tick p50 / p99 (ms) |", "|---|---|---|---|---|---|---|---|"]
    for r in records:
        for w in r["walks"]:
            ratio = f"{r['compare']['distance_ratio']:.3f}" if w["controller"] == "cml" and "distance_ratio" in r["compare"] else ""
            fell = f"at {w['fell_at_s']:.2f} s" if w["fell"] else "no"
            lines.append(f"| {r['case']} | {w['controller']} | {w['distance_m']:.2f} | {ratio} | "
                         f"{w['max_roll_deg']:.1f} / {w['max_pitch_deg']:.1f} | {fell} | "
                         f"{w['foot_error_p95_m'] * 1e3:.2f} | {w['latency_p50_s'] * 1e3:.3f} / "
                         f"{w['latency_p99_s'] * 1e3:.3f} |")
            if "after_block" in w:
                a = w["after_block"]
                lines.append(f"| {r['case']}, after the block | {w['controller']} | {a['distance_m']:.2f} | | "
                             f"{a['max_roll_deg']:.1f} / {a['max_pitch_deg']:.1f} | {'yes' if a['fell'] else 'no'} | "
                             f"blocked leg {a['blocked_leg_foot_error_p95_m'] * 1e3:.1f}, all {a['foot_error_p95_m'] * 1e3:.2f} | "
                             f"- / {a['latency_p99_s'] * 1e3:.3f} |")
    return "\n".join(lines) + "\n"
