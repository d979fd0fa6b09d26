"""CML planning speed: one step (Eq. 3-4), one full plan, and a block (the pseudo-inverse of the open
actions) with a plan round it, cmlarm (C++) against a numpy reference of the same step, in one run.

    python benchmarks/bench_cml.py [--m 29] [--d 1024] [--out results/bench_cml.json]
"""

from __future__ import annotations

import argparse

import numpy as np

import cmlarm
from _timing import compare, report


class NumpyCml:
    """The reference: u = Re(A^+ (s_d - s_t)), gate by G, argmax, s + a, cleanup by cosine."""

    def __init__(self, cml):
        self.S = cml.states.T.copy()  # d x n
        self.A = cml.actions.T.copy()  # d x e
        self.P = np.linalg.pinv(self.A.astype(np.complex128), rcond=1e-6).astype(np.complex64)
        self.G = cml.gating
        self.norms = np.linalg.norm(self.S, axis=0)
        self.ends = np.array([(e[0], e[1]) for e in cml.edges])  # e x 2: from, to

    def step(self, cur: int, goal: int) -> int:
        u = np.real(self.P @ (self.S[:, goal] - self.S[:, cur]))
        e = int(np.argmax(np.where(self.G[:, cur] > 0, u, -np.inf)))
        pred = self.S[:, cur] + self.A[:, e]
        return int(np.argmax(np.real(self.S.conj().T @ pred) / self.norms))

    def plan(self, start: int, goal: int, max_steps: int = 1000) -> list:
        nodes = [start]
        while nodes[-1] != goal and len(nodes) <= max_steps:
            nodes.append(self.step(nodes[-1], goal))
        return nodes

    def plan_tables(self, start: int, goal: int, max_steps: int = 1000) -> list:
        """The same plan with the library's precomputation: U = Re(A^+ S), S^H S, S^H A."""
        if not hasattr(self, "U"):
            self.U = np.real(self.P @ self.S)
            self.K = np.real(self.S.conj().T @ self.S)
            self.SA = np.real(self.S.conj().T @ self.A)
            self.pn = np.linalg.norm(self.S[:, self._from()] + self.A, axis=0)
        nodes = [start]
        while nodes[-1] != goal and len(nodes) <= max_steps:
            cur = nodes[-1]
            u = self.U[:, goal] - self.U[:, cur]
            e = int(np.argmax(np.where(self.G[:, cur] > 0, u, -np.inf)))
            nodes.append(int(np.argmax((self.K[:, cur] + self.SA[:, e]) / self.norms / self.pn[e])))
        return nodes

    def _from(self):
        return np.argmax(self.G, axis=1)

    def plan_blocked(self, start: int, goal: int, blocked: list) -> list:
        """Block nodes (an SVD pseudo-inverse of the actions open both ways round them), plan, unblock."""
        full_p, full_g = self.P, self.G
        shut = np.isin(self.ends[:, 0], blocked) | np.isin(self.ends[:, 1], blocked)
        open_a = np.where(shut[None, :], 0, self.A).astype(np.complex128)
        self.P = np.linalg.pinv(open_a, rcond=1e-5).astype(np.complex64)  # the library's cut for blocks
        self.G = np.where(np.isin(self.ends[:, 1], blocked)[:, None], 0, full_g)
        try:
            return self.plan(start, goal)
        finally:
            self.P, self.G = full_p, full_g


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--m", type=int, default=29)
    ap.add_argument("--d", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    enc = cmlarm.Encoder(d=args.d, seed=0)
    cml = cmlarm.ring_cml(enc, args.m)
    ref = NumpyCml(cml)
    far = args.m // 2
    assert ref.plan(0, far) == cml.plan(0, far).nodes == ref.plan_tables(0, far), "reference and library disagree"
    pairs = [(s, g) for s in range(args.m) for g in range(args.m) if s != g]
    blocked = [3, 4, 5]

    def cml_blocked():
        cml.block_nodes(blocked)
        try:
            return cml.plan(0, far).nodes
        finally:
            cml.unblock_all()

    assert cml_blocked() == ref.plan_blocked(0, far, blocked), "reference and library disagree round a block"
    records = compare(
        {
            "one step x1000": {
                "cmlarm": lambda: [cml.choose_edge(i % args.m, (i + 5) % args.m) for i in range(1000)],
                "numpy": lambda: [ref.step(i % args.m, (i + 5) % args.m) for i in range(1000)],
            },
            f"plan 0 -> {far} ({far} steps) x100": {
                "cmlarm": lambda: [cml.plan(0, far) for _ in range(100)],
                "numpy": lambda: [ref.plan(0, far) for _ in range(100)],
                "numpy_tables": lambda: [ref.plan_tables(0, far) for _ in range(100)],
            },
            f"all {len(pairs)} ordered pairs": {
                "cmlarm": lambda: [cml.plan(s, g) for s, g in pairs],
                "numpy": lambda: [ref.plan(s, g) for s, g in pairs],
                "numpy_tables": lambda: [ref.plan_tables(s, g) for s, g in pairs],
            },
            f"block {blocked}, plan 0 -> {far} the other way round, unblock x100": {
                "cmlarm": lambda: [cml_blocked() for _ in range(100)],
                "numpy": lambda: [ref.plan_blocked(0, far, blocked) for _ in range(100)],
            },
        },
        repeat=args.repeat,
    )
    steps = sum(cml.plan(s, g).steps for s, g in pairs)
    for r in records:
        if r["op"].startswith("all"):
            r["steps"] = steps
            print(f"per step over all pairs: cmlarm {r['cmlarm_s'] / steps * 1e6:.1f} us, "
                  f"numpy {r['numpy_s'] / steps * 1e6:.1f} us")
    report(records, args.out)
    for r in records:
        if "numpy_tables_s" in r:
            print(f"{r['op']}: numpy with the same precomputed tables {r['numpy_tables_s'] * 1e3:.3f}ms, "
                  f"ratio {r['numpy_tables_s'] / r['cmlarm_s']:.1f}x")


if __name__ == "__main__":
    main()
