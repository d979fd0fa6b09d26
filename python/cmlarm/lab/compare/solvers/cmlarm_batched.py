"""``cmlarm-resonator-batched``, ``cmlarm-hopfield-batched``: ``factorize_batch`` over all targets at once,
the controller's thresholds, no planning (time per target = batch time / targets)."""

from __future__ import annotations

import time

import numpy as np

from .... import _core
from ....arm.controller import reach_factorize_config
from ..cases import Case, nearest_base
from ..scoring import TOLERANCE, target_plane
from ..solve import Solve


def make(method: str):
    """The solver factory of the batched factorizer with `method`."""

    def make_solver(case: Case, seed: int, targets):
        """Factorizes every target in one factorize_batch call when first asked; then hands them out."""
        arm = case.arm
        config = _core.ReachConfig(factorize=_core.FactorizeConfig(method=method, seed=seed), tolerance=TOLERANCE)
        cfg = reach_factorize_config(arm, config)
        splits = [target_plane(case, t) for t in targets]
        P = arm.encoder.encode(np.array([p for _, p in splits]))
        t0 = time.perf_counter()
        results = _core.factorize_batch(arm.codebooks, P, cfg)
        per_target = (time.perf_counter() - t0) / len(targets)
        answers = {}
        for (az, _), t, r in zip(splits, targets, results):
            angles = [float(a) for a in arm.angles(r.indices)] if r.indices else None
            if angles is not None and case.dims == 3:
                angles = [nearest_base(case, az)] + angles
            answers[tuple(np.round(t, 12))] = Solve(angles, bool(r.converged), per_target, None, True, r.reason[:80])

        def solve(target, start):
            return answers[tuple(np.round(np.asarray(target, float), 12))]

        return solve

    return make_solver
