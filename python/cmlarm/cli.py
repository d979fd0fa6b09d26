"""The ``cmlarm`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

import numpy as np

from ._progress import progress

from . import _core


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _cmd_encode(args: argparse.Namespace) -> int:
    enc = _core.Encoder(d=args.d, axes=2, seed=args.seed, bandwidth=args.bandwidth)
    target = np.array([args.x, args.y], dtype=float)
    p = enc.encode(target)
    offsets = np.array([[dx, dy] for dx in args.offsets for dy in args.offsets])
    near = enc.encode(target + offsets)
    sims = _core.similarity_all(p, near)
    rows = [
        {"dx": float(o[0]), "dy": float(o[1]), "similarity": float(s), "kernel": enc.kernel(o)}
        for o, s in zip(offsets, sims)
    ]
    if args.json:
        print(json.dumps({"target": target.tolist(), "d": args.d, "seed": args.seed, "nearby": rows}))
        return 0
    print(f"target ({args.x:g}, {args.y:g}) encoded with d={args.d}, seed={args.seed}")
    print(f"{'dx':>6} {'dy':>6} {'similarity':>11} {'expected':>9}")
    for r in rows:
        print(f"{r['dx']:6.2f} {r['dy']:6.2f} {r['similarity']:11.4f} {r['kernel']:9.4f}")
    return 0


def _cmd_experiment(args: argparse.Namespace) -> int:
    from . import experiments

    records: list = []
    if args.name == "cml":
        records += experiments.ring_plan_optimality(args.m, d=args.d, seed=args.seed, show_progress=not args.quiet)
        for start, stop in ((0.0, np.pi), (1.5 * np.pi, 2.5 * np.pi), (15 * np.pi / 8, 19 * np.pi / 8)):
            records.append(experiments.linear_range_check(19, start, stop, d=args.d, seed=args.seed))
            records.append(experiments.linear_range_check(19, start, stop, d=args.d, seed=args.seed, blocked=[6, 13]))
        for n in (19, 23, 29):
            records.append(experiments.learned_cml_quality("ring", n, pairs=args.pairs, d=args.d, seed=args.seed))
        for g in range(args.graphs):
            for memory in (True, False):
                records.append(experiments.learned_cml_quality("graph", 32, pairs=args.pairs, d=args.d,
                                                               seed=args.seed + g, avoid_revisits=memory))
    elif args.name == "factorize":
        records += experiments.random_codebook_recovery(trials=args.trials, d=args.d, seed=args.seed)
        variants = experiments.FACTORIZER_VARIANTS if args.variants == "all" else {
            k: experiments.FACTORIZER_VARIANTS[k] for k in ("resonator", "hopfield")}
        for name, kw in progress(list(variants.items()), "factorizer variants", enabled=not args.quiet):
            recs = experiments.factorizer_on_arm(targets=args.targets, d=args.d, seed=args.seed,
                                                 target_seed=args.target_seed, configs={name: kw},
                                                 exhaustive=False)
            for r in recs:
                r["paper"] = experiments.PAPER_FACTORIZER.get(name)
            records += recs
        records += experiments.factorizer_on_arm(targets=args.targets, d=args.d, seed=args.seed,
                                                 target_seed=args.target_seed, configs={}, exhaustive=True)[-1:]
    for r in records:
        print(json.dumps(r))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cmlarm", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    enc = sub.add_parser("encode", help="encode a point and print its similarity to nearby points")
    enc.add_argument("x", type=float)
    enc.add_argument("y", type=float)
    enc.add_argument("--d", type=_positive_int, default=1024, help="hypervector dimension (default 1024)")
    enc.add_argument("--seed", type=int, default=0, help="seed of the encoder's bases (default 0)")
    enc.add_argument("--bandwidth", type=float, default=1.0, help="length scale L (default 1)")
    enc.add_argument("--offsets", type=float, nargs="+", default=[-0.5, -0.1, 0.0, 0.1, 0.5])
    enc.add_argument("--json", action="store_true", help="print one JSON object")
    enc.set_defaults(func=_cmd_encode)

    exp = sub.add_parser("experiment", help="run an experiment and print one JSON record per line")
    exp.add_argument("name", choices=["cml", "factorize"],
                     help="cml: ring optimality, linear ranges, learned CMLs; "
                          "factorize: random codebooks and the arm's codebooks, beside the paper")
    exp.add_argument("--d", type=_positive_int, default=1024)
    exp.add_argument("--seed", type=int, default=0)
    exp.add_argument("--m", type=_positive_int, nargs="+", default=[19, 23, 29], help="ring sizes")
    exp.add_argument("--pairs", type=_positive_int, default=1000, help="random pairs per learned CML")
    exp.add_argument("--graphs", type=_positive_int, default=5, help="random 32-node graphs")
    exp.add_argument("--trials", type=_positive_int, default=1000, help="random-codebook trials")
    exp.add_argument("--targets", type=_positive_int, default=100, help="arm targets")
    exp.add_argument("--target-seed", type=int, default=1, help="seed of the arm targets")
    exp.add_argument("--variants", choices=["main", "all"], default="all", help="factorizer variants")
    exp.add_argument("--quiet", action="store_true", help="no progress bar")
    exp.set_defaults(func=_cmd_experiment)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as err:
        print(f"cmlarm: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
