"""The ``cmlarm`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

import numpy as np

from ._progress import progress

from . import _core


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if not 0 <= value < 2 ** 32 - 1:
        raise argparse.ArgumentTypeError(f"must be in 0..{2 ** 32 - 2}, got {value}")
    return value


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
                                                 exhaustive=False,
                                                 solutions=20 if name in experiments.PAPER_FACTORIZER else 0)
            for r in recs:
                r["paper"] = experiments.PAPER_FACTORIZER.get(name)
            records += recs
        records += experiments.factorizer_on_arm(targets=args.targets, d=args.d, seed=args.seed,
                                                 target_seed=args.target_seed, configs={}, exhaustive=True)[-1:]
    elif args.name == "engine":
        variants = None
        if args.variant:
            try:
                variants = {v: json.loads(v) for v in args.variant}
            except json.JSONDecodeError as err:
                raise ValueError(f"variant: not a JSON object: {err}") from None
        for preset in args.presets:
            records += experiments.factorizer_engine(preset, targets=args.targets, d=args.d, seed=args.seed,
                                                     target_seed=args.target_seed, variants=variants,
                                                     tolerance=args.tolerance, aim=args.aim or 0.75,
                                                     show_progress=not args.quiet)
    elif args.name == "segments":
        records += experiments.segments_scaling(segments=args.segments, methods=args.methods, targets=args.targets,
                                                d=args.d, seed=args.seed, target_seed=args.target_seed,
                                                tolerance=args.tolerance, show_progress=not args.quiet)
        if args.plots:
            from .plots import plot_segments

            plot_segments(records, f"{args.plots}/segments.png")
            print(f"wrote {args.plots}/segments.png", file=sys.stderr)
    elif args.name == "arm":
        if args.aim is None:  # coverage does not depend on the controller's settings
            for preset in [p for p in ("uniform29", "paper", "constrained") if p in args.presets]:
                plot = f"{args.plots}/coverage_{preset}.png" if args.plots else None
                records.append(experiments.coverage(preset, plot=plot))
        for preset in [p for p in ("paper", "uniform29", "constrained") if p in args.presets]:
            for method in args.methods:
                records.append(experiments.reach_evaluation(preset, targets=args.targets, method=method, d=args.d,
                                                            seed=args.seed, target_seed=args.target_seed,
                                                            show_progress=not args.quiet, aim=args.aim))
    for r in records:
        print(json.dumps(_json_safe(r), allow_nan=False))
    return 0


def _print_reach(rec: dict) -> None:
    dims = len(rec["target"])
    print(f"target {tuple(round(v, 4) for v in rec['target'])}  preset {rec['preset']}  method {rec['method']}  "
          f"seed {rec['seed']}")
    print(f"status       {rec['status']} ({'success' if rec['success'] else 'failure'}): {rec['reason']}")
    names = (["base"] if dims == 3 else []) + [f"segment {k}" for k in range(len(rec['indices']) - (dims == 3))]
    for name, i, a, j in zip(names, rec["indices"], rec["angles_rad"], rec["joint_rad"]):
        print(f"  {name:<10} state {i:3d}  angle {np.degrees(a):8.2f} deg  joint {np.degrees(j):8.2f} deg")
    print(f"end effector {tuple(round(v, 4) for v in rec['end_effector'])}  displacement {rec['displacement']:.4f}")
    print(f"steps        {rec['steps']} ({rec['schedule'] or 'parallel'})")
    print(f"factorizer   similarity {rec['similarity']:.4f} at threshold {rec['threshold']:.4f}, "
          f"{rec['inits']} initializations, {rec['iterations']} iterations")


def _arm_arg(args: argparse.Namespace):
    """The arm of --spec FILE.json (a spec record) or --preset NAME."""
    if not getattr(args, "spec", None):
        return args.preset
    try:
        with open(args.spec) as fh:
            record = json.load(fh)
    except json.JSONDecodeError as err:
        raise ValueError(f"spec: {args.spec} is not JSON: {err}") from None
    return record


def _reacher(args: argparse.Namespace, dims: int):
    """(reach one target -> record dict, reset to the start) for the arm of the arguments."""
    from .arm import Arm3D, Reach, make_controller

    if not (np.isfinite(args.tolerance) and args.tolerance > 0):
        raise ValueError(f"tolerance: is {args.tolerance}; must be finite and > 0")
    arm = _arm_arg(args)
    name = args.preset if isinstance(arm, str) else str(arm.get("name", "custom"))
    if dims == 3:
        arm3 = Arm3D(arm, base_states=args.base_states, method=args.method, seed=args.seed, d=args.d,
                     tolerance=args.tolerance)
        return (lambda target: arm3.reach(target).to_dict()), arm3.reset
    ctl = make_controller(arm, method=args.method, seed=args.seed, d=args.d, tolerance=args.tolerance)
    start = list(ctl.current)

    def one(target):
        return Reach.planar(ctl, ctl.reach(target), name, args.method, args.seed).to_dict()

    return one, lambda: ctl.set_current(start)


def _read_targets(path: str) -> np.ndarray:
    """Every row of a CSV of targets, validated before the first reach: a header x,y or x,y,z (a UTF-8
    byte-order mark is allowed), then rows of finite numbers; errors name the file and the line."""
    import csv

    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except UnicodeDecodeError as err:
        raise ValueError(f"targets: {path} is not UTF-8 text (byte {err.start}: {err.reason})") from None
    if not rows:
        raise ValueError(f"targets: {path} is empty")
    header = [h.strip().lower() for h in rows[0]]
    if header not in (["x", "y"], ["x", "y", "z"]):
        raise ValueError(f"targets: {path} must start with a header x,y or x,y,z (got {','.join(map(repr, rows[0]))})")
    data = []
    for line, row in enumerate(rows[1:], 2):
        if not row or all(not v.strip() for v in row):
            continue
        if len(row) != len(header):
            raise ValueError(f"targets: {path} line {line}: {len(row)} values, expected {len(header)}")
        try:
            values = [float(v) for v in row]
        except ValueError as err:
            raise ValueError(f"targets: {path} line {line}: {err}") from None
        if not all(np.isfinite(values)):
            raise ValueError(f"targets: {path} line {line}: coordinates must be finite, got {','.join(row)}")
        data.append(values)
    if not data:
        raise ValueError(f"targets: {path} has no rows of {len(header)} numbers")
    return np.array(data, dtype=float)


def _check_out(path: str, inputs: Sequence[str], force: bool) -> None:
    """--out is never an input file, and an existing one is replaced only with --force."""
    import os

    for other in inputs:
        if os.path.exists(path) and os.path.exists(other) and os.path.samefile(path, other):
            raise ValueError(f"out: {path} is the input file {other}; choose another --out")
    if os.path.exists(path) and not force:
        raise ValueError(f"out: {path} exists; use --force to overwrite it")


def _json_safe(value):
    """NaN and infinities (no JSON numbers) as null, everywhere in a record."""
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _cmd_reach(args: argparse.Namespace) -> int:
    if args.targets:
        if args.point:
            raise ValueError("targets: give either X Y [Z] or --targets FILE, not both")
        if not args.out:
            raise ValueError("out: --targets needs --out FILE.jsonl")
        data = _read_targets(args.targets)
        _check_out(args.out, [args.targets], args.force)
        one, reset = _reacher(args, data.shape[1])
        ok = 0
        # complete lines, flushed one by one: an interrupted batch keeps every finished row
        with open(args.out, "w" if args.force else "x") as fh:
            for row in progress(list(data), f"reach {len(data)} targets", enabled=not args.quiet):
                if not args.chain:
                    reset()
                rec = one(row)
                ok += rec["success"]
                fh.write(json.dumps(rec, allow_nan=False) + "\n")
                fh.flush()
        print(f"{ok}/{len(data)} targets reached within tolerance; wrote {args.out}", file=sys.stderr)
        return 0
    if len(args.point) not in (2, 3):
        raise ValueError(f"target: give X Y or X Y Z, got {len(args.point)} numbers")
    if not np.all(np.isfinite(args.point)):
        raise ValueError(f"target: coordinates must be finite, got {' '.join(map(str, args.point))}")
    one, _ = _reacher(args, len(args.point))
    rec = one(np.array(args.point, float))
    if args.json:
        print(json.dumps(rec, allow_nan=False))
    else:
        _print_reach(rec)
    if args.plot:
        from .plots import plot_reach

        plot_reach(rec, rec["lengths"], args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.animate:
        from .plots import animate_reach

        animate_reach(rec, rec["lengths"], args.animate)
        print(f"wrote {args.animate}", file=sys.stderr)
    return 0


def _cmd_presets(args: argparse.Namespace) -> int:
    from .arm import preset_record

    recs = [preset_record(n) for n in ("paper", "uniform29", "constrained")]
    if args.json:
        print(json.dumps(recs))
        return 0
    for r in recs:
        segs = ", ".join(f"{s['graph']} m={s['states']} r={s['length']:g}" for s in r["segments"])
        print(f"{r['name']:<12} {segs}{'  (floor and self-crossing limits)' if r['constrained'] else ''}")
    print("ring<N>      N unit ring segments with m = 19, 23, 29, 31, 37, ... (N = 1..12)")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce

    command = "cmlarm reproduce" + (" --quick" if args.quick else "") + f" --seed {args.seed}" + (
        f" --targets {args.targets}" if args.targets else "")
    report = reproduce(args.out, seed=args.seed, quick=args.quick, targets=args.targets, force=args.force,
                       show_progress=not args.quiet, command=command)
    print(f"wrote {args.out}/report.md, report.json, records.jsonl and {len(report['figures'])} figures",
          file=sys.stderr)
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import DEFAULT_SEGMENTS, compare

    try:
        segments = [int(v) for v in args.segments.split(",")] if args.segments else list(DEFAULT_SEGMENTS)
    except ValueError:
        raise ValueError(f"segments: {args.segments!r} is not a comma-separated list of integers") from None
    command = "cmlarm compare" + (" --quick" if args.quick else "") + f" --seed {args.seed}" + (
        f" --targets {args.targets}" if args.targets else "") + f" --segments {','.join(map(str, segments))}" + (
        f" --solvers {' '.join(args.solvers)}" if args.solvers else "")
    report = compare(args.out, solvers=args.solvers, segments=segments, targets=args.targets, quick=args.quick,
                     seed=args.seed, force=args.force, show_progress=not args.quiet, command=command)
    for msg in report["skipped"]:
        print(f"cmlarm: skipped {msg}", file=sys.stderr)
    print(f"wrote {args.out}/compare.md, compare.json, records.jsonl and {len(report['figures'])} plots "
          f"({len(report['solvers'])} solvers)", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cmlarm", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    enc = sub.add_parser("encode", help="encode a point and print its similarity to nearby points")
    enc.add_argument("x", type=float)
    enc.add_argument("y", type=float)
    enc.add_argument("--d", type=_positive_int, default=1024, help="hypervector dimension (default 1024)")
    enc.add_argument("--seed", type=_seed, default=0, help="seed of the encoder's bases (default 0)")
    enc.add_argument("--bandwidth", type=float, default=1.0, help="length scale L (default 1)")
    enc.add_argument("--offsets", type=float, nargs="+", default=[-0.5, -0.1, 0.0, 0.1, 0.5])
    enc.add_argument("--json", action="store_true", help="print one JSON object")
    enc.set_defaults(func=_cmd_encode)

    rch = sub.add_parser("reach", help="reach a target with an arm (the main job)")
    rch.add_argument("point", type=float, nargs="*", metavar="X Y [Z]", help="the target; Z for the 3D arm")
    rch.add_argument("--preset", default="paper", help="paper (default), uniform29, constrained, ring<N> (N = 1..12)")
    rch.add_argument("--spec", metavar="FILE.json", help="a custom arm: one object as `cmlarm presets --json` prints")
    rch.add_argument("--method", default="resonator", choices=["resonator", "hopfield"])
    rch.add_argument("--seed", type=_seed, default=0, help="seeds the FPE basis and the restarts (default 0)")
    rch.add_argument("--d", type=_positive_int, default=1024, help="hypervector dimension (default 1024)")
    rch.add_argument("--tolerance", type=float, default=0.1, help="acceptable displacement (default 0.1)")
    rch.add_argument("--base-states", type=_positive_int, default=64, help="3D: states of the rotating base (default 64)")
    rch.add_argument("--json", action="store_true", help="print one JSON object")
    rch.add_argument("--plot", metavar="FILE", help="write a picture of the arm's path (PNG)")
    rch.add_argument("--animate", metavar="FILE.gif", help="write an animation of the arm's path")
    rch.add_argument("--targets", metavar="FILE.csv", help="reach every row of a CSV with header x,y or x,y,z")
    rch.add_argument("--out", metavar="FILE.jsonl", help="with --targets: one JSON object per line")
    rch.add_argument("--chain", action="store_true", help="with --targets: start each reach where the last ended")
    rch.add_argument("--force", action="store_true", help="with --out: overwrite an existing file")
    rch.add_argument("--quiet", action="store_true", help="no progress bar")
    rch.set_defaults(func=_cmd_reach)

    pre = sub.add_parser("presets", help="list the arm presets")
    pre.add_argument("--json", action="store_true")
    pre.set_defaults(func=_cmd_presets)

    exp = sub.add_parser("experiment", help="run an experiment and print one JSON record per line")
    exp.add_argument("name", choices=["cml", "factorize", "arm", "segments", "engine"],
                     help="cml: ring optimality, linear ranges, learned CMLs; "
                          "factorize: random codebooks and the arm's codebooks, beside the paper; "
                          "arm: coverage (Fig. 6) and reaching with every preset; "
                          "segments: ring<N> arms reaching random targets (time, memory, displacement); "
                          "engine: factorizer variants against the exhaustive search (time, quality)")
    exp.add_argument("--d", type=_positive_int, default=1024)
    exp.add_argument("--seed", type=_seed, default=0)
    exp.add_argument("--m", type=_positive_int, nargs="+", default=[19, 23, 29], help="ring sizes")
    exp.add_argument("--pairs", type=_positive_int, default=1000, help="random pairs per learned CML")
    exp.add_argument("--graphs", type=_positive_int, default=5, help="random 32-node graphs")
    exp.add_argument("--trials", type=_positive_int, default=1000, help="random-codebook trials")
    exp.add_argument("--targets", type=_positive_int, default=100, help="arm targets")
    exp.add_argument("--target-seed", type=_seed, default=1, help="seed of the arm targets")
    exp.add_argument("--variants", choices=["main", "all"], default="all", help="factorizer variants")
    exp.add_argument("--segments", type=_positive_int, nargs="+", default=list(range(3, 13)),
                     help="segments: the N of ring<N> (default 3..12)")
    exp.add_argument("--methods", nargs="+", choices=["resonator", "hopfield"], default=["resonator", "hopfield"],
                     help="segments, arm: the factorizers")
    exp.add_argument("--tolerance", type=float, default=0.1, help="segments: the reach tolerance (default 0.1)")
    exp.add_argument("--presets", nargs="+", choices=["paper", "uniform29", "constrained"],
                     default=["paper", "uniform29", "constrained"], help="arm, engine: the presets")
    exp.add_argument("--aim", type=float, help="arm, engine: the controller's aim (ReachConfig.aim; default its own)")
    exp.add_argument("--variant", action="append", metavar="JSON",
                     help='engine: FactorizeConfig keywords of a variant, e.g. \'{"method": "hopfield", "parallel": 16}\' '
                          "(repeatable; default: both methods, previous engine and defaults)")
    exp.add_argument("--plots", metavar="DIR",
                     help="arm: write the coverage pictures (Fig. 6) into DIR; segments: DIR/segments.png")
    exp.add_argument("--quiet", action="store_true", help="no progress bar")
    exp.set_defaults(func=_cmd_experiment)

    rep = sub.add_parser("reproduce", help="regenerate the paper's Sec. IV (tables and Figs. 3-8) into a folder")
    rep.add_argument("--quick", action="store_true", help="20 targets per row, no 1,000-target rows (under 2 minutes)")
    rep.add_argument("--out", default="cmlarm-report", metavar="DIR", help="the report's folder (default ./cmlarm-report)")
    rep.add_argument("--seed", type=_seed, default=0,
                     help="S: FPE bases and restarts seeded with S, targets with S + 1 (default 0)")
    rep.add_argument("--targets", type=_positive_int, help="targets per row (default 100, as the paper; --quick 20)")
    rep.add_argument("--force", action="store_true", help="replace the report in a non-empty --out")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")
    rep.set_defaults(func=_cmd_reproduce)

    cmp_ = sub.add_parser("compare", help="cmlarm against IK solvers, exhaustive search and torchhd, 3 to 12 segments")
    cmp_.add_argument("--quick", action="store_true", help="20 targets per arm")
    cmp_.add_argument("--out", default="cmlarm-compare", metavar="DIR", help="the report's folder (default ./cmlarm-compare)")
    cmp_.add_argument("--solvers", nargs="+", metavar="NAME",
                      help="default: all (cmlarm-resonator, cmlarm-hopfield, their -batched forms, exhaustive, "
                           "analytic-3r, rtb-lm, ikpy, trac-ik, torchhd); kdl is named but not installable")
    cmp_.add_argument("--segments", metavar="N,N,...", help="ring<N> arms, N in 1..12 (default 3,4,6,8,12)")
    cmp_.add_argument("--targets", type=_positive_int, help="targets per arm (default 100; --quick 20)")
    cmp_.add_argument("--seed", type=_seed, default=0, help="FPE basis and restarts; targets with seed + 1 (default 0)")
    cmp_.add_argument("--force", action="store_true", help="replace the report in a non-empty --out")
    cmp_.add_argument("--quiet", action="store_true", help="no progress bar")
    cmp_.set_defaults(func=_cmd_compare)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, OSError) as err:
        print(f"cmlarm: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ncmlarm: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
