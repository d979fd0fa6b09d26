"""Experiments on the factorizer: random codebooks, the arm's codebooks beside the paper's Sec. IV.A
figures, and the engine's variants against the exhaustive search with the controller's thresholds."""

from __future__ import annotations

import time
from typing import List, Optional, Sequence

import numpy as np

from ... import _core
from ...io.progress import progress
from ...arm.controller import reach_factorize_config
from ...arm.kinematics import end_effector
from ..records import FactorizerEngine, FactorizerOnArm, RandomCodebookRecovery
from ...arm.spec import SPEC_DEFAULTS
from ..targets import accessible_targets, arm_grid, draw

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

#: The engine of the previous version (one initialization at a time, decoded every 10 iterations,
#: Hopfield beta 40 converged at 0.75), for comparison with the defaults.
ENGINE_V1 = {"parallel": 1, "readout_every_iteration": False, "beta": 40.0, "hopfield_converged": 0.75}


def settings_record(cfg) -> dict:
    """A FactorizeConfig's record with its seed as factorizer_seed, so that it does not overwrite the
    experiment's own seed (the basis seed) in the record."""
    settings = cfg.to_dict()
    settings["factorizer_seed"] = settings.pop("seed")
    return settings


def factorizer_on_arm(ms: Sequence[int] = (19, 23, 29), targets: int = 100, d: int = SPEC_DEFAULTS.d, seed: int = 0,
                      target_seed: int = 1, configs: Optional[dict] = None, exhaustive: bool = True,
                      threads: int = 0, solutions: int = 0) -> List[FactorizerOnArm]:
    """The paper's Sec. IV.A factorization figures on the unconstrained arm (unit ring segments):
    `targets` random accessible grid points; for each factorizer configuration the share solved on
    the first initialization, initializations (mean, std), displacement of the decoded configuration
    (mean, std) and the share within 0.1; and the exhaustive-search reference. With `solutions` > 0,
    also the number of distinct accepted configurations per target in that many initializations
    (the paper's Fig. 8c: 20 initializations)."""
    arm = _core.Arm(_core.ArmSpec([_core.Segment(states=m) for m in ms], d=d, seed=seed))
    books = arm.codebooks
    _, acc = arm_grid(arm)
    pts = draw(acc, min(targets, len(acc)), np.random.default_rng(target_seed))
    p = arm.encoder.encode(pts)
    configs = configs or {"resonator": {}}

    def summarize(name, settings, indices, outcome) -> FactorizerOnArm:
        disp = np.linalg.norm(np.array([arm.end_effector(idx) for idx in indices]) - pts, axis=1)
        return FactorizerOnArm(name=name, ms=list(ms), d=d, seed=seed, target_seed=target_seed, targets=len(pts),
                               settings=settings, displacement_mean=float(disp.mean()),
                               displacement_std=float(disp.std()), within_01=float(np.mean(disp < 0.1)),
                               outcome=outcome)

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
            out[-1].solutions_inits, out[-1].solutions_mean = solutions, float(counts.mean())
            out[-1].solutions_std = float(counts.std())
    if exhaustive:
        ex = [_core.exhaustive_search(books, p[i]) for i in range(len(pts))]
        out.append(summarize("exhaustive", {"method": "exhaustive"}, [r.indices for r in ex], {
            "similarity_mean": float(np.mean([r.similarity for r in ex])),
            "above_0.99_mean": float(np.mean([r.above_threshold for r in ex]))}))
    return out


def random_codebook_recovery(sizes: Sequence[int] = (19, 23, 29), trials: int = 1000, d: int = SPEC_DEFAULTS.d,
                             seed: int = 0, configs: Optional[dict] = None,
                             threads: int = 0) -> List[RandomCodebookRecovery]:
    """Random, uncorrelated codebooks and exact products: the share recovered exactly, and the
    iterations and initializations each method needs."""
    rng = np.random.default_rng(seed)
    books = _core.Codebooks([_core.random_phasors(d, m, seed=seed * 100 + k) for k, m in enumerate(sizes)])
    truth = np.stack([rng.integers(0, m, trials) for m in sizes], axis=1)
    products = np.stack([books.product([int(v) for v in t]) for t in truth])
    configs = configs or {"resonator": {}, "hopfield": {"method": "hopfield"}}
    out = []
    for name, kw in configs.items():
        cfg = _core.FactorizeConfig(**kw)
        res = _core.factorize_batch(books, products, cfg, threads=threads)
        exact = np.array([r.indices == [int(v) for v in t] for r, t in zip(res, truth)])
        its = np.array([r.iterations for r in res])
        out.append(RandomCodebookRecovery(
            name=name, sizes=list(sizes), d=d, trials=trials, settings=settings_record(cfg), seed=seed,
            exact=float(exact.mean()), first_init=float(np.mean([r.first_init for r in res])),
            first_init_iterations_mean=float(np.mean([r.first_init_iterations for r in res])),
            iterations_mean=float(its.mean()), iterations_std=float(its.std()),
            inits_mean=float(np.mean([r.inits for r in res]))))
    return out


def factorizer_engine(preset: str = "paper", targets: int = 300, d: int = SPEC_DEFAULTS.d, seed: int = 0, target_seed: int = 1,
                      variants: Optional[dict] = None, tolerance: Optional[float] = None, aim: Optional[float] = None,
                      show_progress: bool = False, exhaustive: bool = True) -> List[FactorizerEngine]:
    """Each variant (name -> FactorizeConfig keywords, "method" among them) on the same random accessible
    grid targets, with the thresholds the controller derives from `tolerance` and `aim` (None: the
    ReachConfig defaults), one record per variant: share accepted in the first round, rounds and
    initializations, displacement (recomputed from the indices), share within the tolerance, median and p95
    time per target; and (unless not `exhaustive`) the exhaustive search (method "exhaustive") in the same run."""
    arm = _core.Arm(_core.preset(preset, d=d, seed=seed))
    pts = accessible_targets(arm, targets, np.random.default_rng(target_seed))
    P = arm.encoder.encode(pts)
    variants = variants if variants is not None else {
        "resonator (previous engine)": {"method": "resonator", **ENGINE_V1}, "resonator": {"method": "resonator"},
        "hopfield (previous engine)": {"method": "hopfield", **ENGINE_V1}, "hopfield": {"method": "hopfield"}}
    variants = {"exhaustive": {"method": "exhaustive"}, **variants} if exhaustive else dict(variants)
    admissible = arm.valid if arm.spec.constrained else None
    reach = {k: v for k, v in (("tolerance", tolerance), ("aim", aim)) if v is not None}
    out = []
    for name, kw in progress(list(variants.items()), f"{preset}: factorizer variants", enabled=show_progress):
        kw = dict(kw)
        method = kw.pop("method", "resonator")
        config = _core.ReachConfig(factorize=_core.FactorizeConfig(method=method, seed=kw.pop("seed", 1), **kw), **reach)
        cfg = reach_factorize_config(arm, config)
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
        out.append(FactorizerEngine(
            preset=preset, variant=name, d=d, seed=seed, target_seed=target_seed, targets=targets,
            tolerance=config.tolerance, aim=config.aim, settings=settings_record(cfg),
            first_round=float(np.mean(first)), rounds_mean=float(np.mean(rounds)), rounds_std=float(np.std(rounds)),
            inits_mean=float(np.mean(inits)), inits_std=float(np.std(inits)), displacement_mean=float(disp.mean()),
            displacement_std=float(disp.std()), within_tolerance=float(np.mean(disp <= config.tolerance)),
            time_median_s=float(np.median(times)), time_p95_s=float(np.percentile(times, 95))))
    return out
