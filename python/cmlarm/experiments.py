"""Experiments that produce the figures of the issues and of the paper, as plain JSON-able records.

Every function takes explicit seeds and returns a list of dicts (one per configuration), so that the
same records feed the command line, the plots and the reproduction tables.
"""

from __future__ import annotations

from typing import Iterable, List, Optional, Sequence

import numpy as np

from . import _core
from ._progress import progress


def _ring_distance(a: int, b: int, m: int) -> int:
    return min((a - b) % m, (b - a) % m)


def ring_plan_optimality(ms: Sequence[int] = (19, 23, 29), d: int = 1024, seed: int = 0,
                         show_progress: bool = False) -> List[dict]:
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
        out.append({"experiment": "ring_plan_optimality", "m": m, "d": d, "seed": seed, "pairs": len(pairs),
                    "arrived": arrived, "equal": equal, "equal_fraction": equal / len(pairs),
                    "worst_excess": worst})
    return out


def linear_range_check(m: int = 19, start: float = 0.0, stop: float = np.pi, d: int = 1024, seed: int = 0,
                       blocked: Iterable[int] = ()) -> dict:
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
    return {"experiment": "linear_range_check", "m": m, "start": start, "stop": stop, "blocked": blocked,
            "arrived": arrived, "unreachable": unreachable, "other_failures": other,
            "steps_outside_range": outside, "steps_into_blocked": entered_blocked}


def learned_cml_quality(graph: str, n: int, pairs: int = 1000, seed: int = 0, d: int = 1024,
                        epochs: int = 40, avoid_revisits: bool = True,
                        edges: Optional[np.ndarray] = None) -> dict:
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
    return {"experiment": "learned_cml_quality", "graph": graph, "n": n, "edges": int(len(edges)), "d": d,
            "epochs": epochs, "seed": seed, "avoid_revisits": avoid_revisits, "pairs": pairs,
            "success": arrived / pairs, "mean_length": mean_len, "mean_shortest": mean_opt,
            "length_ratio": mean_len / mean_opt if shortest else float("nan"), "statuses": statuses}


# ---- Arm workspace and factorization on the arm ----------------------------------------------------

def grid_cells(points: np.ndarray, cell: float = 0.1) -> np.ndarray:
    """The grid cell (i, j) of each point: the cell of grid point (i, j) * cell is the square of side
    `cell` centred on it, [i - 1/2, i + 1/2) x [j - 1/2, j + 1/2) in cell units."""
    return np.floor(np.asarray(points) / cell + 0.5).astype(np.int64)


def accessible_grid_points(points: np.ndarray, reach: float, cell: float = 0.1,
                           quadrant: bool = False) -> tuple:
    """Grid points strictly within `reach` of the origin (first quadrant only if `quadrant`), and the subset
    whose cell holds at least one attainable point. Returns (all_grid (G, 2), accessible (A, 2))."""
    k = int(np.floor(reach / cell + 1e-9))
    i, j = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1), indexing="ij")
    ij = np.stack([i.ravel(), j.ravel()], axis=1)
    k2 = (reach / cell) ** 2  # strictly inside the reach circle: 2,809 grid points for reach 3, as in the paper
    inside = ij[:, 0] ** 2 + ij[:, 1] ** 2 < k2 - 1e-9
    if quadrant:
        inside &= (ij[:, 0] >= 0) & (ij[:, 1] >= 0)
    ij = ij[inside]
    occupied = {tuple(c) for c in grid_cells(points, cell)}
    mask = np.array([tuple(c) in occupied for c in ij])
    return ij * cell, ij[mask] * cell


def factorizer_on_arm(ms: Sequence[int] = (19, 23, 29), targets: int = 100, d: int = 1024, seed: int = 0,
                      target_seed: int = 1, configs: Optional[dict] = None, exhaustive: bool = True,
                      threads: int = 0, solutions: int = 0) -> List[dict]:
    """The paper's Sec. IV.A factorization figures on the unconstrained arm (unit ring segments):
    `targets` random accessible grid points; for each factorizer configuration the share solved on
    the first initialization, initializations (mean, std), displacement of the decoded configuration
    (mean, std) and the share within 0.1; and the exhaustive-search reference. With `solutions` > 0,
    also the number of distinct accepted configurations per target in that many initializations
    (the paper's Fig. 8c: 20 initializations)."""
    arm = _core.Arm(_core.ArmSpec([_core.Segment(states=m) for m in ms], d=d, seed=seed))
    enc, books = arm.encoder, arm.codebooks
    _, acc = accessible_grid_points(arm.attainable(), reach=arm.reach)
    rng = np.random.default_rng(target_seed)
    pts = acc[rng.choice(len(acc), size=min(targets, len(acc)), replace=False)]
    p = enc.encode(pts)
    configs = configs or {"resonator": {}}

    def summarize(name, cfg, indices, extra):
        ee = np.array([arm.end_effector(idx) for idx in indices])
        disp = np.linalg.norm(ee - pts, axis=1)
        return {"experiment": "factorizer_on_arm", "name": name, "ms": list(ms), "d": d, "seed": seed,
                "target_seed": target_seed, "targets": len(pts), **cfg,
                "displacement_mean": float(disp.mean()), "displacement_std": float(disp.std()),
                "within_0.1": float(np.mean(disp < 0.1)), **extra}

    out = []
    for name, kw in configs.items():
        cfg = _core.FactorizeConfig(**kw)
        res = _core.factorize_batch(books, p, cfg, threads=threads)
        inits = np.array([r.inits for r in res])
        out.append(summarize(name, cfg.to_dict(), [r.indices for r in res], {
            "first_init": float(np.mean([r.first_init for r in res])),
            "inits_mean": float(inits.mean()), "inits_std": float(inits.std()),
            "iterations_mean": float(np.mean([r.iterations for r in res])),
            "threshold_mean": float(np.mean([r.threshold for r in res])),
            "similarity_mean": float(np.mean([r.similarity for r in res])),
            "converged": float(np.mean([r.converged for r in res]))}))
        if solutions:
            counts = np.array([len(_core.factorize_solutions(books, p[i], solutions, cfg)) for i in range(len(pts))])
            out[-1].update({"solutions_inits": solutions, "solutions_mean": float(counts.mean()),
                            "solutions_std": float(counts.std())})
    if exhaustive:
        ex = [_core.exhaustive_search(books, p[i]) for i in range(len(pts))]
        out.append(summarize("exhaustive", {"method": "exhaustive"}, [r.indices for r in ex], {
            "similarity_mean": float(np.mean([r.similarity for r in ex])),
            "above_0.99_mean": float(np.mean([r.above_threshold for r in ex]))}))
    return out


def _settings(cfg) -> dict:
    """A FactorizeConfig's record with its seed as factorizer_seed, so that it does not overwrite the
    experiment's own seed (the basis seed) in the record."""
    settings = cfg.to_dict()
    settings["factorizer_seed"] = settings.pop("seed")
    return settings


def random_codebook_recovery(sizes: Sequence[int] = (19, 23, 29), trials: int = 1000, d: int = 1024,
                             seed: int = 0, configs: Optional[dict] = None, threads: int = 0) -> List[dict]:
    """Random, uncorrelated codebooks and exact products: the share recovered exactly, and the
    iterations and initializations each method needs."""
    rng = np.random.default_rng(seed)
    books = _core.Codebooks([_core.random_phasors(d, m, seed=seed * 100 + k) for k, m in enumerate(sizes)])
    truth = np.stack([rng.integers(0, m, trials) for m in sizes], axis=1)
    targets = np.stack([books.product([int(v) for v in t]) for t in truth])
    configs = configs or {"resonator": {}, "hopfield": {"method": "hopfield"}}
    out = []
    for name, kw in configs.items():
        cfg = _core.FactorizeConfig(**kw)
        res = _core.factorize_batch(books, targets, cfg, threads=threads)
        exact = np.array([r.indices == [int(v) for v in t] for r, t in zip(res, truth)])
        its = np.array([r.iterations for r in res])
        out.append({"experiment": "random_codebook_recovery", "name": name, "sizes": list(sizes), "d": d,
                    "trials": trials, **_settings(cfg), "seed": seed, "exact": float(exact.mean()),
                    "first_init": float(np.mean([r.first_init for r in res])),
                    "first_init_iterations_mean": float(np.mean([r.first_init_iterations for r in res])),
                    "iterations_mean": float(its.mean()), "iterations_std": float(its.std()),
                    "inits_mean": float(np.mean([r.inits for r in res]))})
    return out


#: The factorizer settings compared in `cmlarm experiment factorize`.
FACTORIZER_VARIANTS = {
    "resonator": {},
    "resonator (Eq. 16 as printed: B B^H, real acceptance)": {"projection": "adjoint", "acceptance": "real"},
    "resonator, real acceptance": {"acceptance": "real"},
    "resonator, synchronous": {"order": "synchronous"},
    "hopfield": {"method": "hopfield"},
    "hopfield, real acceptance": {"method": "hopfield", "acceptance": "real"},
}

#: The paper's Sec. IV.A figures for the unconstrained arm, m = [19, 23, 29].
PAPER_FACTORIZER = {
    "resonator": {"first_init": 0.14, "inits_mean": 15.0, "inits_std": 12.1, "displacement_mean": 0.071,
                  "displacement_std": 0.036, "solutions_mean": 5.1, "solutions_std": 2.3},
    "hopfield": {"first_init": 0.10, "inits_mean": 31.6, "inits_std": 25.9, "displacement_mean": 0.061,
                 "displacement_std": 0.030, "solutions_mean": 5.8, "solutions_std": 2.2},
}


# ---- The arm: coverage (Fig. 6) and reaching ------------------------------------------------------

#: The paper's Fig. 6 figures.
PAPER_COVERAGE = {"uniform29": {"points": 24389, "coverage": 0.745}, "paper": {"points": 12673, "coverage": 0.988},
                  "constrained": {"coverage": 0.994}}


def _valid_attainable(arm) -> np.ndarray:
    return arm.attainable()[arm.valid_mask()]


def coverage(preset: str, d: int = 256, seed: int = 0, cell: float = 0.1, plot: Optional[str] = None) -> dict:
    """Fig. 6: attainable end-effector points and the share of grid cells they cover.

    Cell rule: the grid points are (i, j) * cell with |(i, j)| * cell < reach (the sum of the
    lengths; for the constrained arm also i, j >= 0, the first quadrant); the cell of a grid point is the
    square of side `cell` centred on it; a cell is covered when at least one attainable point (of a
    configuration that respects the arm's limits) falls in it. Coverage = covered / grid points."""
    arm = _core.Arm(_core.preset(preset, d=d, seed=seed))
    pts = _valid_attainable(arm)
    grid, acc = accessible_grid_points(pts, reach=arm.reach, cell=cell, quadrant=arm.spec.constrained)
    distinct = len({tuple(c) for c in np.round(pts, 9)})
    if plot:
        from .plots import plot_coverage

        plot_coverage(pts, grid, acc, cell, f"{preset}: coverage of 0.1 x 0.1 cells", plot)
    return {"experiment": "coverage", "preset": preset, "configurations": int(len(arm.attainable())),
            "valid_configurations": int(len(pts)), "distinct_points": distinct, "grid_points": int(len(grid)),
            "covered": int(len(acc)), "coverage": len(acc) / len(grid), "cell": cell,
            "paper": PAPER_COVERAGE.get(preset)}


def trajectory_violations(record: dict, lengths: Sequence[float]) -> dict:
    """Independent analytic check of a reach record: floor contacts and self-crossings at every step."""
    from .kinematics import below_floor, joint_positions, self_crossing

    traj = np.asarray(record["trajectory_rad"], float)
    if len(record["target"]) == 3:
        traj = traj[:, 1:]
    floor = crossing = 0
    for angles in traj:
        j = joint_positions(lengths, angles)
        floor += below_floor(j)
        rel = np.diff(angles)
        folded = np.any(np.abs(np.abs((rel + np.pi) % (2 * np.pi) - np.pi) - np.pi) < 1e-9)
        crossing += bool(self_crossing(j) or folded)
    return {"floor": int(floor), "crossing": int(crossing), "steps": int(len(traj))}


def reach_evaluation(preset: str, targets: int = 1000, method: str = "resonator", d: int = 1024, seed: int = 0,
                     target_seed: int = 1, show_progress: bool = False, keep_records: bool = False,
                     aim: Optional[float] = None) -> dict:
    """Reach `targets` random accessible grid points (cells holding a valid attainable point), chained
    from one controller: share within 0.1, displacement, and the independent check of every step."""
    from .arm import make_controller, preset_record, reach_record

    ctl = make_controller(preset, method=method, seed=seed, d=d, aim=aim)
    lengths = preset_record(preset)["lengths"]
    _, acc = accessible_grid_points(_valid_attainable(ctl.arm), reach=ctl.arm.reach, quadrant=ctl.arm.spec.constrained)
    rng = np.random.default_rng(target_seed)
    pts = acc[rng.choice(len(acc), size=targets, replace=targets > len(acc))]
    recs, disp, inits, ok, floor, crossing, statuses = [], [], [], 0, 0, 0, {}
    for t in progress(list(pts), f"{preset}/{method}", enabled=show_progress):
        rec = reach_record(ctl, ctl.reach(t), preset, method, seed)
        inits.append(rec["inits"])
        v = trajectory_violations(rec, lengths)
        floor += v["floor"]
        crossing += v["crossing"]
        ok += rec["success"]
        disp.append(rec["displacement"])
        statuses[rec["status"]] = statuses.get(rec["status"], 0) + 1
        if keep_records:
            recs.append(rec)
    disp = np.array(disp)
    out = {"experiment": "reach_evaluation", "preset": preset, "method": method, "d": d, "seed": seed,
           "aim": ctl.config.aim, "inits_mean": float(np.mean(inits)),
           "target_seed": target_seed, "targets": targets, "accessible_grid_points": int(len(acc)),
           "within_0.1": float(np.mean(disp <= 0.1)), "success": ok / targets,
           "displacement_mean": float(disp.mean()), "displacement_std": float(disp.std()),
           "floor_violations": floor if ctl.arm.spec.constrained else None,
           "crossing_violations": crossing if ctl.arm.spec.constrained else None, "statuses": statuses}
    if keep_records:
        out["records"] = recs
    return out


# ---- Arms of many segments: reaching without the workspace table --------------------------------------


def random_targets_in_reach(arm, count: int, seed: int, fraction: float = 0.9) -> np.ndarray:
    """`count` points uniform in area over the annulus between the arm's inner radius and `fraction`
    of its reach (the plane of an unconstrained arm), from numpy's generator seeded with `seed`."""
    rng = np.random.default_rng(seed)
    lo, hi = arm.bounds.inner_radius, fraction * arm.reach
    if hi <= lo:
        lo = hi = arm.reach  # a one-segment ring reaches only its circle
    r = np.sqrt(rng.uniform(lo ** 2, hi ** 2, count))
    a = rng.uniform(0, 2 * np.pi, count)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def _segments_run(preset: str, method: str, targets: int, d: int, seed: int, target_seed: int,
                  tolerance: float) -> dict:
    """One arm in this process: reach `targets` random targets (chained), time each reach."""
    import resource
    import time

    from .arm import make_controller
    from .kinematics import end_effector

    ctl = make_controller(preset, method=method, seed=seed, d=d, tolerance=tolerance)
    pts = random_targets_in_reach(ctl.arm, targets, target_seed)
    disp, times, inits, statuses = [], [], [], {}
    for t in pts:
        t0 = time.perf_counter()
        r = ctl.reach(t)
        times.append(time.perf_counter() - t0)
        # displacement recomputed here from the final configuration's angles (independent kinematics)
        disp.append(float(np.linalg.norm(end_effector(ctl.arm.lengths, ctl.arm.angles(r.indices)) - t)))
        inits.append(r.factorization.inits)
        statuses[str(r.status)] = statuses.get(str(r.status), 0) + 1
    disp, times = np.array(disp), np.array(times)
    return {"experiment": "segments", "preset": preset, "segments": ctl.arm.num_segments, "method": method,
            "d": d, "seed": seed, "target_seed": target_seed, "targets": targets, "tolerance": tolerance,
            "configurations": ctl.arm.codebooks.configurations,
            "within_tolerance": float(np.mean(disp <= tolerance)), "within_0.1": float(np.mean(disp <= 0.1)),
            "displacement_mean": float(disp.mean()), "displacement_std": float(disp.std()),
            "inits_mean": float(np.mean(inits)), "time_median_s": float(np.median(times)),
            "time_p95_s": float(np.percentile(times, 95)), "statuses": statuses,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def _fresh_process(call: str) -> dict:
    """Runs `call` (an expression of cmlarm.experiments returning a JSON-able dict) in a fresh
    interpreter and returns its value: a process of its own, so that its peak memory is its own."""
    import json
    import subprocess
    import sys

    code = f"import json; from cmlarm import experiments as e; print(json.dumps(e.{call}))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"experiment process failed: {done.stderr.strip()[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def _baseline_rss() -> dict:
    """Peak RSS of a fresh process that has imported cmlarm and numpy, and nothing more."""
    import resource

    return {"peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def segments_scaling(segments: Sequence[int] = tuple(range(3, 13)), methods: Sequence[str] = ("resonator", "hopfield"),
                     targets: int = 100, d: int = 1024, seed: int = 0, target_seed: int = 1, tolerance: float = 0.1,
                     show_progress: bool = False) -> List[dict]:
    """ring<N> arms: share of random targets within 0.9 of the reach reached within the tolerance, mean
    displacement, median time per reach, and the peak resident memory (ru_maxrss) of a fresh process
    that builds the arm and runs the reaches; `baseline_rss_mb` is that of a fresh process that only
    imports cmlarm."""
    base = _fresh_process("_baseline_rss()")["peak_rss_mb"]
    out = []
    jobs = [(f"ring{n}", m) for n in segments for m in methods]
    for preset, method in progress(jobs, f"ring arms, {targets} targets each", enabled=show_progress):
        rec = _fresh_process(f"_segments_run({preset!r}, {method!r}, {int(targets)}, {int(d)}, {int(seed)}, "
                             f"{int(target_seed)}, {float(tolerance)!r})")
        rec["baseline_rss_mb"] = base
        out.append(rec)
    return out


# ---- The factorizer engine: rounds of parallel restarts against the exhaustive search ----------------

#: The engine of the previous version (one initialization at a time, decoded every 10 iterations,
#: Hopfield beta 40 converged at 0.75), for comparison with the defaults.
ENGINE_V1 = {"parallel": 1, "readout_every_iteration": False, "beta": 40.0, "hopfield_converged": 0.75}


def factorizer_engine(preset: str = "paper", targets: int = 300, d: int = 1024, seed: int = 0, target_seed: int = 1,
                      variants: Optional[dict] = None, tolerance: float = 0.1, aim: float = 0.75,
                      show_progress: bool = False) -> List[dict]:
    """Each variant (name -> FactorizeConfig keywords, "method" among them) on the same random accessible
    grid targets, with the thresholds the controller derives from `tolerance` and `aim`, one record per
    variant: share accepted in the first round, rounds and initializations, displacement (recomputed from
    the indices), share within the tolerance, median and p95 time per target; and the exhaustive search
    (method "exhaustive") in the same run."""
    import time

    from .kinematics import end_effector

    arm = _core.Arm(_core.preset(preset, d=d, seed=seed))
    _, acc = accessible_grid_points(_valid_attainable(arm), reach=arm.reach, quadrant=arm.spec.constrained)
    rng = np.random.default_rng(target_seed)
    pts = acc[rng.choice(len(acc), size=targets, replace=targets > len(acc))]
    P = arm.encoder.encode(pts)
    variants = variants if variants is not None else {
        "resonator (previous engine)": {"method": "resonator", **ENGINE_V1}, "resonator": {"method": "resonator"},
        "hopfield (previous engine)": {"method": "hopfield", **ENGINE_V1}, "hopfield": {"method": "hopfield"}}
    variants = {"exhaustive": {"method": "exhaustive"}, **variants}
    admissible = arm.valid if arm.spec.constrained else None
    out = []
    for name, kw in progress(list(variants.items()), f"{preset}: factorizer variants", enabled=show_progress):
        kw = dict(kw)
        method = kw.pop("method", "resonator")
        cfg = _core.FactorizeConfig(method=method, seed=kw.pop("seed", 1),
                                    threshold=arm.similarity_at(aim * tolerance), threshold_floor=arm.similarity_at(tolerance), **kw)
        times, disp, first, rounds, inits = [], [], [], [], []
        for p, t in zip(P, pts):
            t0 = time.perf_counter()
            r = _core.factorize(arm.codebooks, p, cfg, admissible=admissible)
            times.append(time.perf_counter() - t0)
            ee = end_effector(arm.lengths, arm.angles(r.indices)) if r.indices else np.array([np.inf, np.inf])
            disp.append(float(np.linalg.norm(ee - t)))
            first.append(r.first_round)
            rounds.append(r.rounds)
            inits.append(r.inits)
        disp, times = np.array(disp), np.array(times)
        out.append({"experiment": "factorizer_engine", "preset": preset, "variant": name, "d": d, "seed": seed,
                    "target_seed": target_seed, "targets": targets, "tolerance": tolerance, "aim": aim, **_settings(cfg),
                    "first_round": float(np.mean(first)), "rounds_mean": float(np.mean(rounds)),
                    "rounds_std": float(np.std(rounds)), "inits_mean": float(np.mean(inits)),
                    "inits_std": float(np.std(inits)), "displacement_mean": float(disp.mean()),
                    "displacement_std": float(disp.std()), "within_tolerance": float(np.mean(disp <= tolerance)),
                    "time_median_s": float(np.median(times)), "time_p95_s": float(np.percentile(times, 95))})
    return out
