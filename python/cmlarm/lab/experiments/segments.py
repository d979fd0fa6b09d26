"""Arms of many segments (ring<N>): reaching random targets without the workspace table, each arm in a
process of its own so that its peak memory is its own."""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time
from typing import List, Optional, Sequence

import numpy as np

from ...io.progress import progress
from ...arm.controller import METHODS, REACH_DEFAULTS, make_controller
from ...arm.kinematics import end_effector
from ..records import Segments
from ...arm.spec import SPEC_DEFAULTS
from ..targets import reachable


def segments_run(preset: str, method: str, targets: int, d: int, seed: int, target_seed: int,
                 tolerance: float, aim: Optional[float] = None, factorize: Optional[dict] = None) -> Segments:
    """One arm in this process: reach `targets` random reachable targets (chained), time each reach. `aim` and
    `factorize` (FactorizeConfig keywords but method and seed) are the controller's (None: the defaults)."""
    ctl = make_controller(preset, method=method, seed=seed, d=d, tolerance=tolerance, aim=aim, **(factorize or {}))
    pts = reachable(ctl.arm, targets, target_seed)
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
    return Segments(preset=preset, segments=ctl.arm.num_segments, method=method, d=d, seed=seed,
                    target_seed=target_seed, targets=targets, tolerance=tolerance,
                    configurations=ctl.arm.codebooks.configurations,
                    within_tolerance=float(np.mean(disp <= tolerance)), within_01=float(np.mean(disp <= 0.1)),
                    displacement_mean=float(disp.mean()), displacement_std=float(disp.std()),
                    inits_mean=float(np.mean(inits)), time_median_s=float(np.median(times)),
                    time_p95_s=float(np.percentile(times, 95)), statuses=statuses,
                    peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)


def baseline_rss() -> dict:
    """Peak RSS of a fresh process that has imported cmlarm and numpy, and nothing more."""
    return {"peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def _fresh_process(call: str) -> dict:
    """Runs `call` (an expression of this module returning a record or a JSON-able dict) in a fresh
    interpreter and returns its JSON form: a process of its own, so that its peak memory is its own."""
    code = ("import json; from cmlarm.lab.experiments import segments as e; from cmlarm.records import as_dicts; "
            f"print(json.dumps(as_dicts([e.{call}])[0]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"experiment process failed: {done.stderr.strip()[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def segments_scaling(segments: Sequence[int] = tuple(range(3, 13)), methods: Sequence[str] = METHODS,
                     targets: int = 100, d: int = SPEC_DEFAULTS.d, seed: int = 0, target_seed: int = 1, tolerance: float = REACH_DEFAULTS.tolerance,
                     show_progress: bool = False) -> List[Segments]:
    """ring<N> arms: share of random targets within 0.9 of the reach reached within the tolerance, mean
    displacement, median time per reach, and the peak resident memory (ru_maxrss) of a fresh process
    that builds the arm and runs the reaches; `baseline_rss_mb` is that of a fresh process that only
    imports cmlarm."""
    base = _fresh_process("baseline_rss()")["peak_rss_mb"]
    out = []
    jobs = [(f"ring{n}", m) for n in segments for m in methods]
    for preset, method in progress(jobs, f"ring arms, {targets} targets each", enabled=show_progress):
        rec = Segments.from_dict(_fresh_process(f"segments_run({preset!r}, {method!r}, {int(targets)}, {int(d)}, "
                                                f"{int(seed)}, {int(target_seed)}, {float(tolerance)!r})"))
        rec.baseline_rss_mb = base
        out.append(rec)
    return out
