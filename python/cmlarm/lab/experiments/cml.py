"""Experiments on cognitive map learners alone: plans of ring CMLs, range-limited (linear) CMLs with
blocked nodes, and learned CMLs against breadth-first shortest paths."""

from __future__ import annotations

from typing import Iterable, List, Optional, Sequence

import numpy as np

from ... import _core
from ...io.progress import progress
from ..records import LearnedCmlQuality, LinearRangeCheck, RingPlanOptimality
from ...arm.spec import SPEC_DEFAULTS


def _ring_distance(a: int, b: int, m: int) -> int:
    return min((a - b) % m, (b - a) % m)


def ring_plan_optimality(ms: Sequence[int] = (19, 23, 29), d: int = SPEC_DEFAULTS.d, seed: int = 0,
                         show_progress: bool = False) -> List[RingPlanOptimality]:
    """Explicit ring CMLs: over all ordered pairs of states, how many plans are shortest.

    Returns one record per m: pairs, arrived, equal (plans whose length is the ring distance),
    equal_fraction, worst_excess (longest plan minus ring distance, over arrived plans).
    """
    enc = _core.Encoder(d=d, seed=seed)
    out = []
    for m in ms:
        cml = _core.ring_cml(enc, m)
        arrived = equal = worst = 0
        pairs = [(s, g) for s in range(m) for g in range(m) if s != g]
        for s, g in progress(pairs, f"ring m={m}", enabled=show_progress):
            p = cml.plan(s, g)
            if not p.arrived:
                continue
            arrived += 1
            excess = p.steps - _ring_distance(s, g, m)
            equal += excess == 0
            worst = max(worst, excess)
        out.append(RingPlanOptimality(m=m, d=d, seed=seed, pairs=len(pairs), arrived=arrived, equal=equal,
                                      equal_fraction=equal / len(pairs), worst_excess=worst))
    return out


def linear_range_check(m: int = 19, start: float = 0.0, stop: float = np.pi, d: int = SPEC_DEFAULTS.d, seed: int = 0,
                       blocked: Iterable[int] = ()) -> LinearRangeCheck:
    """A linear (range-limited) CML: plans between all pairs never leave [start, stop] and never
    enter a blocked node; pairs cut off by a block are reported unreachable."""
    enc = _core.Encoder(d=d, seed=seed)
    cml = _core.linear_cml(enc, m, 1.0, start, stop)
    blocked = list(blocked)
    for b in blocked:
        cml.block_node(b)
    angles = cml.node_angles
    outside = entered_blocked = arrived = unreachable = other = 0
    for s in range(m):
        for g in range(m):
            if s == g or s in blocked:
                continue
            p = cml.plan(s, g)
            a = angles[p.nodes]
            outside += int(np.sum((a < start - 1e-12) | (a > stop + 1e-12)))
            entered_blocked += sum(n in blocked for n in p.nodes[1:])
            if p.arrived:
                arrived += 1
            elif p.status == "unreachable":
                unreachable += 1
            else:
                other += 1
    return LinearRangeCheck(m=m, start=start, stop=stop, blocked=blocked, arrived=arrived, unreachable=unreachable,
                            other_failures=other, steps_outside_range=outside, steps_into_blocked=entered_blocked)


def learned_cml_quality(graph: str, n: int, pairs: int = 1000, seed: int = 0, d: int = SPEC_DEFAULTS.d,
                        epochs: int = 40, avoid_revisits: bool = True,
                        edges: Optional[np.ndarray] = None) -> LearnedCmlQuality:
    """Train a CML on a ring of n nodes or a random connected graph of n nodes, then plan between
    `pairs` random ordered pairs and compare with breadth-first shortest paths."""
    if edges is None:
        edges = _core.ring_edges(n) if graph == "ring" else _core.random_connected_graph(n, 2, 5, seed)
    cml = _core.learn_cml(n, edges, d=d, epochs=epochs, seed=seed)
    rng = np.random.default_rng(seed)
    arrived = 0
    lengths, shortest = [], []
    statuses: dict = {}
    hops = [cml.hops_from(s) for s in range(n)]
    for _ in range(pairs):
        s, g = (int(v) for v in rng.choice(n, 2, replace=False))
        p = cml.plan(s, g, _core.PlanConfig(avoid_revisits=avoid_revisits))
        statuses[p.status] = statuses.get(p.status, 0) + 1
        if p.arrived:
            arrived += 1
            lengths.append(p.steps)
            shortest.append(hops[s][g])
    mean_len = float(np.mean(lengths)) if lengths else float("nan")
    mean_opt = float(np.mean(shortest)) if shortest else float("nan")
    return LearnedCmlQuality(graph=graph, n=n, edges=int(len(edges)), d=d, epochs=epochs, seed=seed,
                             avoid_revisits=avoid_revisits, pairs=pairs, success=arrived / pairs, mean_length=mean_len,
                             mean_shortest=mean_opt, length_ratio=mean_len / mean_opt if shortest else float("nan"),
                             statuses=statuses)
