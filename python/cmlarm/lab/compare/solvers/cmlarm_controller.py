"""``cmlarm-resonator``, ``cmlarm-hopfield``: the controller (factorize, plan, schedule), one target at a time."""

from __future__ import annotations

import time

import numpy as np

from ....arm.arm3d import Arm3D
from ....arm.controller import make_controller
from ..cases import Case, snap_indices
from ..solve import Solve


def make(method: str):
    """The solver factory of the controller with `method`: (case, seed, targets) -> solve(target, start)."""

    def make_solver(case: Case, seed: int, targets):
        if case.dims == 3:
            arm3 = Arm3D("constrained", base_states=len(case.base_angles), method=method, seed=seed, d=case.arm.spec.d)

            def solve3(target, start):
                arm3.reset()
                t0 = time.perf_counter()
                rec = arm3.reach(target)
                dt = time.perf_counter() - t0
                return Solve(rec.angles_rad, rec.success, dt, rec.trajectory_rad, True, rec.status)

            return solve3
        ctl = make_controller(case.preset, method=method, seed=seed, d=case.arm.spec.d)
        arm = ctl.arm

        def solve(target, start):
            ctl.set_current(snap_indices(case, start))
            t0 = time.perf_counter()
            r = ctl.reach(np.asarray(target, float))
            dt = time.perf_counter() - t0
            return Solve([float(a) for a in arm.angles(r.indices)], r.success, dt,
                         [[float(a) for a in arm.angles(i)] for i in r.trajectory], True, str(r.status))

        return solve

    return make_solver
