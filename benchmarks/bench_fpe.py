"""Encode 10,000 2D points, bind and similarity on them: cmlarm (C++) against numpy, in one run.

    python benchmarks/bench_fpe.py [--n 10000] [--d 1024] [--out results/bench_fpe.json]

Prints each operation's best time and the ratio numpy / cmlarm (> 1: cmlarm is faster).
"""

from __future__ import annotations

import argparse

import numpy as np

import cmlarm
from _timing import compare, report


def numpy_encode(u: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Reference FPE: rows exp(j 2 pi points @ U), complex64."""
    return np.exp(2j * np.pi * (points @ u)).astype(np.complex64)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--d", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()

    enc = cmlarm.Encoder(d=args.d, seed=0)
    u = enc.phases
    points = np.random.default_rng(0).uniform(-3, 3, size=(args.n, 2))
    p = enc.encode(points)
    q = enc.encode(points[::-1].copy())
    ref = numpy_encode(u, points)
    assert np.max(np.abs(ref - p)) < 1e-3, "reference and library disagree"
    codebook = p[:29].copy()

    records = compare(
        {
            f"encode {args.n} points": {"cmlarm": lambda: enc.encode(points), "numpy": lambda: numpy_encode(u, points)},
            f"bind {args.n} x {args.d}": {"cmlarm": lambda: cmlarm.bind(p, q), "numpy": lambda: p * q},
            f"unbind {args.n} x {args.d}": {"cmlarm": lambda: cmlarm.unbind(p, q), "numpy": lambda: p * np.conj(q)},
            "similarity (one pair) x1000": {
                "cmlarm": lambda: [cmlarm.similarity(p[i], q[i]) for i in range(1000)],
                "numpy": lambda: [np.real(np.vdot(p[i], q[i])) / args.d for i in range(1000)],
            },
            f"similarity_all {args.n} rows": {
                "cmlarm": lambda: cmlarm.similarity_all(p[0], p),
                "numpy": lambda: np.real(p.conj() @ p[0]) / args.d,
            },
            "cleanup vs 29 x1000": {
                "cmlarm": lambda: [cmlarm.cleanup(p[i], codebook, 0.5) for i in range(1000)],
                "numpy": lambda: [np.argmax(np.real(codebook.conj() @ p[i])) for i in range(1000)],
            },
        },
        repeat=args.repeat,
    )
    report(records, args.out)


if __name__ == "__main__":
    main()
