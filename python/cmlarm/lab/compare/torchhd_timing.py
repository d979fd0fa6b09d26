"""Not a solver: the resonator loop a torchhd user writes (FHRR tensors, torch matrix products) against
cmlarm's engine with the same settings, timed in one run (``cmlarm compare``'s torchhd section)."""

from __future__ import annotations

import time
from typing import List, Optional

import numpy as np

from ... import _core
from .cases import D


def torchhd_timing(targets: int = 100, iterations: int = 50, d: int = D, seed: int = 0) -> Optional[dict]:
    """Random phasor codebooks of 19, 23 and 29 entries and exact products of random entries; Eq. 16 as
    printed (coefficients B^H u, estimate B (B^H u), phasor normalization; synchronous) for `iterations`
    iterations from the superposition, written with torchhd's FHRR tensors (bind, inverse) and torch
    matrix products, against cmlarm's engine with the same settings; one thread each.

    (One measurement, kept whole beyond 60 lines: both sides' settings, the torch loop and the timing are
    read in one place, and torch is an optional import that only this function makes.)"""
    try:
        import torch
        import torchhd
    except Exception:
        return None

    sizes = (19, 23, 29)
    books = [np.asarray(_core.random_phasors(d, m, seed=seed * 100 + k), np.complex64) for k, m in enumerate(sizes)]
    cb = _core.Codebooks(books)
    rng = np.random.default_rng(seed + 1)
    truth = np.stack([rng.integers(0, m, targets) for m in sizes], axis=1)
    P = np.stack([cb.product([int(v) for v in t]) for t in truth]).astype(np.complex64)
    settings = dict(projection="adjoint", order="synchronous", max_iterations=iterations, max_inits=1, parallel=1,
                    threshold=0.99, threshold_floor=0.99, polish=False)
    # every iteration run (no read-out, no check before the last) for the time per iteration; and the
    # default stopping rule (stable decoding) for the time per target
    fixed = _core.FactorizeConfig(readout_every_iteration=False, check_every=iterations + 1, **settings)
    stopping = _core.FactorizeConfig(**settings)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    B = [torchhd.FHRRTensor(torch.from_numpy(b)) for b in books]
    Bh = [torch.conj(torch.as_tensor(b)).T.contiguous() for b in B]

    def torch_loop(p: np.ndarray) -> List[List[int]]:
        x = torchhd.FHRRTensor(torch.from_numpy(p))  # (N, d)
        est = []
        for b in B:
            s = torch.sum(torch.as_tensor(b), dim=0)
            est.append(torchhd.FHRRTensor((s / torch.abs(s)).expand(x.shape[0], -1).clone()))
        for _ in range(iterations):
            new = []
            for k, b in enumerate(B):
                others = est[(k + 1) % 3].bind(est[(k + 2) % 3])
                u = torch.as_tensor(x.bind(others.inverse()))
                v = (u @ Bh[k]) @ torch.as_tensor(b)  # B (B^H u), rows
                new.append(torchhd.FHRRTensor(v / torch.abs(v).clamp_min(1e-30)))
            est = new
        sims = [torch.abs(torch.as_tensor(e) @ Bh[k]) for k, e in enumerate(est)]
        return [[int(torch.argmax(s[i]).item()) for s in sims] for i in range(x.shape[0])]

    rows = []
    try:
        for batch in (1, targets):
            t0 = time.perf_counter()
            if batch == 1:
                torch_idx = [torch_loop(P[i:i + 1])[0] for i in range(targets)]
            else:
                torch_idx = torch_loop(P)
            t_torch = time.perf_counter() - t0
            runs = {}
            for name, cfg in (("fixed", fixed), ("stopping", stopping)):
                t0 = time.perf_counter()
                if batch == 1:
                    res = [_core.factorize(cb, P[i], cfg) for i in range(targets)]
                else:
                    res = _core.factorize_batch(cb, P, cfg, threads=1)
                runs[name] = (time.perf_counter() - t0, res)
            t_fixed, res_fixed = runs["fixed"]
            t_stop, res_stop = runs["stopping"]
            its = sum(r.iterations for r in res_fixed)
            exact = lambda idx: float(np.mean([list(i) == list(t) for i, t in zip(idx, truth.tolist())]))
            rows.append({"batch": batch, "torchhd_us": 1e6 * t_torch / (targets * iterations),
                         "cmlarm_us": 1e6 * t_fixed / its, "ratio": (t_torch / (targets * iterations)) / (t_fixed / its),
                         "cmlarm_fixed_iterations": its / targets,
                         "torchhd_ms_per_target": 1e3 * t_torch / targets,
                         "cmlarm_ms_per_target": 1e3 * t_stop / targets,
                         "cmlarm_iterations_mean": sum(r.iterations for r in res_stop) / targets,
                         "torchhd_exact": exact(torch_idx), "cmlarm_exact": exact([r.indices for r in res_stop])})
    finally:
        torch.set_num_threads(threads)
    return {"description": f"{targets} exact products of random phasor codebooks of 19, 23 and 29 entries (d = {d}); "
                           f"the resonator of Eq. 16 as printed (B (B^H u), synchronous) from the superposition; "
                           f"torchhd FHRRTensor bind / inverse with torch matrix products in a Python loop of "
                           f"{iterations} iterations (batch 1: one target at a time; batch N: the targets as one "
                           "(N, d) tensor) against cmlarm's `factorize` / `factorize_batch(threads=1)` with the same "
                           "settings; torch limited to one thread. Per iteration: cmlarm runs every iteration too "
                           "(no read-out, no convergence check before the last). Per target: torchhd's loop runs its "
                           f"{iterations} iterations, cmlarm stops a target once its decoding is stable (its "
                           "default).", "rows": rows}
