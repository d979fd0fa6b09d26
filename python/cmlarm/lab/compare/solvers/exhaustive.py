"""``exhaustive``: cmlarm's exhaustive similarity scan (``method="exhaustive"``), arms of at most
``EXHAUSTIVE_LIMIT`` configurations."""

from __future__ import annotations

import time

from .... import _core
from ....arm.controller import reach_factorize_config
from ..cases import EXHAUSTIVE_LIMIT, Case, nearest_base
from ..scoring import TOLERANCE, target_plane
from ..solve import Solve


def small(case: Case) -> str:
    """Applies to arms of at most EXHAUSTIVE_LIMIT configurations."""
    return "" if case.configurations <= EXHAUSTIVE_LIMIT else (
        f"{case.configurations:.3g} configurations, above the limit {EXHAUSTIVE_LIMIT:,}")


def make(case: Case, seed: int, targets):
    arm = case.arm
    cfg = _core.FactorizeConfig(method="exhaustive", exhaustive_limit=float(EXHAUSTIVE_LIMIT))
    admissible = arm.valid if case.constrained else None
    # its claim: the best configuration is as similar as one at the tolerance (the controller's floor)
    floor = reach_factorize_config(arm, _core.ReachConfig(factorize=cfg, tolerance=TOLERANCE)).threshold_floor

    def solve(target, start):
        t0 = time.perf_counter()
        az, plane = target_plane(case, target)
        r = _core.factorize(arm.codebooks, arm.encoder.encode(plane), cfg, admissible=admissible)
        angles = [float(a) for a in arm.angles(r.indices)] if r.indices else None
        if angles is not None and case.dims == 3:
            angles = [nearest_base(case, az)] + angles
        return Solve(angles, bool(r.indices) and r.similarity >= floor, time.perf_counter() - t0, None, True,
                     f"similarity {r.similarity:.4f}")

    return solve
