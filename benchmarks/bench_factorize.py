"""Factorizer speed: time per resonator iteration and per solved target, single and batched,
cmlarm (C++) against a numpy reference of the same algorithm, in one run; and the achieved GFLOP/s
against the machine's measured rate for complex products of the same shapes.

    python benchmarks/bench_factorize.py [--targets 40] [--out results/bench_factorize.json]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import cmlarm
from _timing import best_time, report


def numpy_factorize(books, weights, p, rng, max_iterations=50, check_every=10, max_inits=50,
                    threshold=0.99, step=0.01, floor=0.5):
    """The library's default resonator (sequential, B B^+ projection, magnitude acceptance, restarts)."""
    d = p.shape[0]
    n = len(books)
    best_s, inits, iters = -2.0, 0, 0
    level = 0
    while True:
        theta = threshold - level * step
        if theta < floor - 1e-12:
            return best_s, inits, iters
        if level > 0 and best_s >= theta:
            return best_s, inits, iters
        for _ in range(max_inits):
            if inits == 0:
                x = [np.exp(1j * np.angle(B.sum(axis=1))).astype(np.complex64) for B in books]
            else:
                draw = rng.random(n) < 0.5
                if not draw.any():
                    draw[rng.integers(n)] = True
                x = [np.exp(2j * np.pi * rng.random(d)).astype(np.complex64) if draw[k]
                     else np.exp(1j * np.angle(books[k].sum(axis=1))).astype(np.complex64) for k in range(n)]
            inits += 1
            last = [int(np.argmax(np.abs(B.conj().T @ xk))) for B, xk in zip(books, x)]
            for it in range(1, max_iterations + 1):
                iters += 1
                for k in range(n):
                    u = p.copy()
                    for j in range(n):
                        if j != k:
                            u *= np.conj(x[j])
                    z = books[k] @ (weights[k] @ u)
                    x[k] = z / np.abs(z)
                if it % check_every == 0:
                    now = [int(np.argmax(np.abs(B.conj().T @ xk))) for B, xk in zip(books, x)]
                    if now == last:
                        break
                    last = now
            idx = [int(np.argmax(np.abs(B.conj().T @ xk))) for B, xk in zip(books, x)]
            q = np.prod([B[:, i] for B, i in zip(books, idx)], axis=0)
            s = abs(np.vdot(p, q)) / d
            best_s = max(best_s, s)
            if s >= theta:
                return s, inits, iters
        level += 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--targets", type=int, default=40)
    ap.add_argument("--d", type=int, default=1024)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()

    enc = cmlarm.Encoder(d=args.d, seed=0)
    ms = (19, 23, 29)
    cmls = [cmlarm.ring_cml(enc, m) for m in ms]
    books = cmlarm.Codebooks([c.states for c in cmls])
    books_np = [c.states.T.copy() for c in cmls]  # d x m
    ridge = cmlarm.FactorizeConfig().ridge  # the library's projection B (B^H B + lambda I)^-1 B^H (B B^+ at 0)

    def projection_weights(B):
        B = B.astype(np.complex128)
        if ridge == 0:
            return np.linalg.pinv(B, rcond=1e-6).astype(np.complex64)
        G = B.conj().T @ B
        return np.linalg.solve(G + ridge * np.mean(np.real(np.diag(G))) * np.eye(len(G)), B.conj().T).astype(np.complex64)

    weights = [projection_weights(B) for B in books_np]
    rng = np.random.default_rng(1)
    pts = rng.uniform(-1.5, 1.5, size=(args.targets, 2))
    P = enc.encode(pts)

    # One iteration: a fixed-iteration run (no restarts, no early stop) divided by its iterations.
    # (readout_every_iteration off: the iteration alone, without the decoding that the read-out adds)
    one_iter = cmlarm.FactorizeConfig(max_iterations=50, check_every=1000, max_inits=1, threshold=1.0,
                                      threshold_floor=1.0, parallel=1, readout_every_iteration=False)
    t_lib = best_time(lambda: cmlarm.factorize(books, P[0], one_iter), repeat=5) / 50

    def np_fixed():
        x = [np.exp(1j * np.angle(B.sum(axis=1))).astype(np.complex64) for B in books_np]
        for _ in range(50):
            for k in range(3):
                u = P[0] * np.conj(x[(k + 1) % 3]) * np.conj(x[(k + 2) % 3])
                z = books_np[k] @ (weights[k] @ u)
                x[k] = z / np.abs(z)
    t_np = best_time(np_fixed, repeat=5) / 50

    # Solved targets, with the full policy.
    cfg = cmlarm.FactorizeConfig()
    t0 = time.perf_counter()
    single = [cmlarm.factorize(books, P[i], cmlarm.FactorizeConfig(seed=i)) for i in range(args.targets)]
    t_single = (time.perf_counter() - t0) / args.targets
    t0 = time.perf_counter()
    batch1 = cmlarm.factorize_batch(books, P, cfg, threads=1)
    t_batch1 = (time.perf_counter() - t0) / args.targets
    t0 = time.perf_counter()
    batch = cmlarm.factorize_batch(books, P, cfg, threads=0)
    t_batch = (time.perf_counter() - t0) / args.targets
    assert [r.indices for r in batch] == [r.indices for r in batch1] == [r.indices for r in single]
    n_np = max(5, args.targets // 4)
    t0 = time.perf_counter()
    np_stats = [numpy_factorize(books_np, weights, P[i], np.random.default_rng(i)) for i in range(n_np)]
    t_np_target = (time.perf_counter() - t0) / n_np
    lib_iters = np.mean([r.iterations for r in single])
    np_iters = np.mean([s[2] for s in np_stats])

    # FLOPs of one iteration: per factor, unbinding 2 complex products (6 flops each) of d, two
    # m_k x d complex matrix-vector products (8 flops per multiply-add), normalization (~4 d).
    d = args.d
    flops = sum(2 * 6 * d + 2 * 8 * m * d + 4 * d for m in ms)
    # The machine's rate for the same shapes: (m x d) @ (d,) in numpy, and a large GEMM for scale.
    mv = best_time(lambda: [w @ P[0] for w in weights], repeat=20, number=50)
    mv_rate = sum(8 * m * d for m in ms) / mv
    a = np.asarray(rng.standard_normal((512, 512)) + 1j * rng.standard_normal((512, 512)), np.complex64)
    gemm = best_time(lambda: a @ a, repeat=5)
    gemm_rate = 8 * 512 ** 3 / gemm

    # Batched: one iteration of a block of N estimates (a round of N initializations advanced together),
    # against the same block iteration in numpy ((m x d) @ (d x N) products).
    batched = []
    for N in (1, 8, 64, 512):
        block = cmlarm.FactorizeConfig(max_iterations=20, check_every=1000, max_inits=N, parallel=N, threshold=1.0,
                                       threshold_floor=1.0, readout_every_iteration=False)
        t_blk = best_time(lambda: cmlarm.factorize(books, P[0], block), repeat=3) / (20 * N)

        def np_block():
            X = [np.repeat(np.exp(1j * np.angle(B.sum(axis=1))).astype(np.complex64)[:, None], N, axis=1)
                 for B in books_np]
            for _ in range(20):
                for k in range(3):
                    U = P[0][:, None] * np.conj(X[(k + 1) % 3]) * np.conj(X[(k + 2) % 3])
                    Z = books_np[k] @ (weights[k] @ U)
                    X[k] = Z / np.abs(Z)
        t_npb = best_time(np_block, repeat=3) / (20 * N)
        batched.append({"op": f"iteration per estimate, block of {N}", "cmlarm_s": t_blk, "numpy_s": t_npb,
                        "speedup": t_npb / t_blk, "cmlarm_gflops": flops / t_blk / 1e9})

    records = [
        {"op": "one resonator iteration (3 factors)", "cmlarm_s": t_lib, "numpy_s": t_np, "speedup": t_np / t_lib,
         "cmlarm_gflops": flops / t_lib / 1e9, "numpy_gflops": flops / t_np / 1e9},
        {"op": "solved target, single calls", "cmlarm_s": t_single, "numpy_s": t_np_target,
         "speedup": t_np_target / t_single, "cmlarm_iterations": float(lib_iters), "numpy_iterations": float(np_iters)},
        {"op": "solved target, batch, 1 thread", "cmlarm_s": t_batch1},
        {"op": "solved target, batch, all threads", "cmlarm_s": t_batch, "speedup_vs_single": t_single / t_batch},
    ] + batched
    report(records, args.out)
    print(f"iterations per solved target: cmlarm {lib_iters:.0f}, numpy reference {np_iters:.0f} "
          f"(different random restarts, same policy)")
    print(f"achieved: cmlarm {flops / t_lib / 1e9:.2f} GFLOP/s per iteration, numpy {flops / t_np / 1e9:.2f}; "
          f"machine: {mv_rate / 1e9:.2f} GFLOP/s for the same (m x d) @ (d,) products in numpy, "
          f"{gemm_rate / 1e9:.1f} GFLOP/s for a 512^3 complex64 GEMM")
    print(f"cmlarm iteration at {flops / t_lib / mv_rate:.0%} of the matrix-vector rate, "
          f"{flops / t_lib / gemm_rate:.1%} of GEMM peak")
    for b in batched:
        print(f"{b['op']}: {b['cmlarm_gflops']:.1f} GFLOP/s, {b['cmlarm_gflops'] * 1e9 / gemm_rate:.0%} of the 512^3 GEMM rate, "
              f"{b['speedup']:.2f}x numpy's block iteration")


if __name__ == "__main__":
    main()
