"""The ``cmlarm`` command line."""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Iterable, Sequence

import numpy as np

from . import _core
from ._progress import progress
from .csvfile import read_points
from .arm import BASE_STATES, METHODS, REACH_DEFAULTS
from .spec import SPEC_DEFAULTS, arm_name, preset_record

#: The lab's commands (:mod:`cmlarm.lab.cli`), with their help lines: imported only when one of them runs.
LAB_COMMANDS = {
    "experiment": "run an experiment and print one JSON record per line",
    "reproduce": "regenerate the paper's Sec. IV (tables and Figs. 3-8) into a folder",
    "compare": "cmlarm against IK solvers, exhaustive search and torchhd, 3 to 12 segments",
    "sweep": "run a parameter sweep of an experiment (a TOML spec) on local workers or a Dask cluster, resumably",
}
#: The defaults of the options, from the C++ structs.
D = SPEC_DEFAULTS.d
TOLERANCE = REACH_DEFAULTS.tolerance
BANDWIDTH = _core.Encoder().bandwidth


def seed_arg(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if not 0 <= value < 2 ** 32 - 1:
        raise argparse.ArgumentTypeError(f"must be in 0..{2 ** 32 - 2}, got {value}")
    return value


def positive_int(text: str) -> int:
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
    from .arm import Arm3D, make_controller
    from .records import Reach

    if not (np.isfinite(args.tolerance) and args.tolerance > 0):
        raise ValueError(f"tolerance: is {args.tolerance}; must be finite and > 0")
    arm = _arm_arg(args)
    name = arm_name(arm)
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
    """Every row of a CSV of targets (header x,y or x,y,z), validated before the first reach."""
    return read_points(path, "targets", (("x", "y"), ("x", "y", "z")))[1]


def _check_out(path: str, inputs: Sequence[str], force: bool) -> None:
    """--out is never an input file, and an existing one is replaced only with --force."""
    import os

    for other in inputs:
        if os.path.exists(path) and os.path.exists(other) and os.path.samefile(path, other):
            raise ValueError(f"out: {path} is the input file {other}; choose another --out")
    if os.path.exists(path) and not force:
        raise ValueError(f"out: {path} exists; use --force to overwrite it")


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


def _track_path(args: argparse.Namespace) -> np.ndarray:
    """The targets of `cmlarm track`: --path FILE.csv, or --circle with --speed and --ticks."""
    from . import paths

    if bool(args.path) == bool(args.circle):
        raise ValueError("path: give either --path FILE.csv or --circle CX,CY,R[,Z]")
    if args.path:
        if args.speed is not None or args.ticks is not None:
            raise ValueError("speed: --speed and --ticks shape a --circle; a --path file has its own points")
        return paths.read_path(args.path)
    center, radius = paths.parse_circle(args.circle)
    return paths.circle(center, radius, speed=0.05 if args.speed is None else args.speed,
                        ticks=300 if args.ticks is None else args.ticks)


def _tracker(args: argparse.Namespace, dims: int):
    """(follow targets -> iterator of Track records, the arm's lengths) for the arm of the arguments."""
    from .arm import Arm3D, make_controller
    from .records import Track

    if not (np.isfinite(args.tolerance) and args.tolerance > 0):
        raise ValueError(f"tolerance: is {args.tolerance}; must be finite and > 0")
    if args.deadline is not None and not args.deadline > 0:
        raise ValueError(f"deadline: is {args.deadline}; a tick's budget must be > 0 seconds")
    arm = _arm_arg(args)
    if dims == 3:
        arm3 = Arm3D(arm, base_states=args.base_states, method=args.method, seed=args.seed, d=args.d,
                     tolerance=args.tolerance)
        return (lambda targets: arm3.follow(targets, deadline=args.deadline)), arm3.controller.arm.lengths
    ctl = make_controller(arm, method=args.method, seed=args.seed, d=args.d, tolerance=args.tolerance)
    return (lambda targets: (Track.build(ctl, r) for r in ctl.follow(targets, deadline=args.deadline))), ctl.arm.lengths


def _cmd_track(args: argparse.Namespace) -> int:
    from .records.track import summary

    targets = _track_path(args)
    if args.out:
        _check_out(args.out, [args.path] if args.path else [], args.force)
    follow, lengths = _tracker(args, targets.shape[1])
    records = []
    with (open(args.out, "w" if args.force else "x") if args.out else open(os.devnull, "w")) as fh:
        for rec in progress(follow(targets), f"track {len(targets)} ticks", enabled=not args.quiet, total=len(targets)):
            records.append(rec)
            fh.write(rec.to_json() + "\n")
            fh.flush()
    figures = summary(records)
    if args.json:
        print(json.dumps(figures, allow_nan=False))
    else:
        print(f"{figures['reached']}/{figures['ticks']} ticks reached within the tolerance {args.tolerance:g}; "
              f"mean displacement {figures['displacement_mean']:.4f}")
        print(f"state steps per tick {figures['state_steps_per_tick']:.3f}; ticks with a jump of more than 2 states "
              f"{figures['jump_ticks']}; found {figures['search']}")
        print(f"latency per tick p50 {figures['latency_ms_p50']:.3f} ms, p99 {figures['latency_ms_p99']:.3f} ms, "
              f"max {figures['latency_ms_max']:.2f} ms")
    dicts = [r.to_dict() for r in records]
    for option, draw in (("plot", "plot_track"), ("animate", "animate_track")):
        if getattr(args, option):
            from . import plots

            getattr(plots, draw)(dicts, lengths, getattr(args, option))
            print(f"wrote {getattr(args, option)}", file=sys.stderr)
    if args.out:
        print(f"wrote {args.out}", file=sys.stderr)
    return 0 if figures["reached"] == figures["ticks"] else 1


def _cmd_presets(args: argparse.Namespace) -> int:
    recs = [preset_record(n) for n in ("paper", "uniform29", "constrained")]
    if args.json:
        print(json.dumps(recs))
        return 0
    for r in recs:
        segs = ", ".join(f"{s['graph']} m={s['states']} r={s['length']:g}" for s in r["segments"])
        print(f"{r['name']:<12} {segs}{'  (floor and self-crossing limits)' if r['constrained'] else ''}")
    print("ring<N>      N unit ring segments with m = 19, 23, 29, 31, 37, ... (N = 1..12)")
    return 0


def _arm_options(parser: argparse.ArgumentParser) -> None:
    """The options that choose the arm and its controller (reach and track)."""
    parser.add_argument("--preset", default="paper", help="paper (default), uniform29, constrained, ring<N> (N = 1..12)")
    parser.add_argument("--spec", metavar="FILE.json", help="a custom arm: one object as `cmlarm presets --json` prints")
    parser.add_argument("--method", default=REACH_DEFAULTS.factorize.method, choices=list(METHODS))
    parser.add_argument("--seed", type=seed_arg, default=0, help="seeds the FPE basis and the restarts (default 0)")
    parser.add_argument("--d", type=positive_int, default=D, help=f"hypervector dimension (default {D})")
    parser.add_argument("--tolerance", type=float, default=TOLERANCE, help=f"acceptable displacement (default {TOLERANCE:g})")
    parser.add_argument("--base-states", type=positive_int, default=BASE_STATES,
                        help=f"3D: states of the rotating base (default {BASE_STATES})")


def build_parser(lab: Iterable[str] = tuple(LAB_COMMANDS)) -> argparse.ArgumentParser:
    """The command line. The lab's commands named in `lab` (default: all) come with their options, which
    imports the lab; the others are a name and a help line, so that `cmlarm reach` imports no lab."""
    lab = set(lab)
    parser = argparse.ArgumentParser(prog="cmlarm", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    enc = sub.add_parser("encode", help="encode a point and print its similarity to nearby points")
    enc.add_argument("x", type=float)
    enc.add_argument("y", type=float)
    enc.add_argument("--d", type=positive_int, default=D, help=f"hypervector dimension (default {D})")
    enc.add_argument("--seed", type=seed_arg, default=0, help="seed of the encoder's bases (default 0)")
    enc.add_argument("--bandwidth", type=float, default=BANDWIDTH, help=f"length scale L (default {BANDWIDTH:g})")
    enc.add_argument("--offsets", type=float, nargs="+", default=[-0.5, -0.1, 0.0, 0.1, 0.5])
    enc.add_argument("--json", action="store_true", help="print one JSON object")
    enc.set_defaults(func=_cmd_encode)

    rch = sub.add_parser("reach", help="reach a target with an arm (the main job)")
    rch.add_argument("point", type=float, nargs="*", metavar="X Y [Z]", help="the target; Z for the 3D arm")
    _arm_options(rch)
    rch.add_argument("--json", action="store_true", help="print one JSON object")
    rch.add_argument("--plot", metavar="FILE", help="write a picture of the arm's path (PNG)")
    rch.add_argument("--animate", metavar="FILE.gif", help="write an animation of the arm's path")
    rch.add_argument("--targets", metavar="FILE.csv", help="reach every row of a CSV with header x,y or x,y,z")
    rch.add_argument("--out", metavar="FILE.jsonl", help="with --targets: one JSON object per line")
    rch.add_argument("--chain", action="store_true", help="with --targets: start each reach where the last ended")
    rch.add_argument("--force", action="store_true", help="with --out: overwrite an existing file")
    rch.add_argument("--quiet", action="store_true", help="no progress bar")
    rch.set_defaults(func=_cmd_reach)

    trk = sub.add_parser("track", help="follow a moving target, one control tick per point (the tracking tick)")
    trk.add_argument("--path", metavar="FILE.csv", help="the path: a CSV with header t,x,y or t,x,y,z, one row per tick")
    trk.add_argument("--circle", metavar="CX,CY,R[,Z]", help="or a circle (Z: a horizontal circle at that height, 3D)")
    trk.add_argument("--speed", type=float, help="with --circle: distance per tick (default 0.05)")
    trk.add_argument("--ticks", type=positive_int, help="with --circle: number of ticks (default 300)")
    _arm_options(trk)
    trk.add_argument("--deadline", type=float, help="budget of one tick in seconds (default: none)")
    trk.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    trk.add_argument("--out", metavar="FILE.jsonl", help="one JSON object per tick")
    trk.add_argument("--force", action="store_true", help="with --out: overwrite an existing file")
    trk.add_argument("--plot", metavar="FILE", help="write the target's and the end effector's paths and the state steps per tick (PNG)")
    trk.add_argument("--animate", metavar="FILE.gif", help="write an animation of the arm following the target")
    trk.add_argument("--quiet", action="store_true", help="no progress bar")
    trk.set_defaults(func=_cmd_track)

    pre = sub.add_parser("presets", help="list the arm presets")
    pre.add_argument("--json", action="store_true")
    pre.set_defaults(func=_cmd_presets)

    for name, text in LAB_COMMANDS.items():
        if name in lab:
            from .lab.cli import add_command  # the lab, only for its own commands

            add_command(sub, name, text)
        else:
            sub.add_parser(name, help=text)  # named in the help; its options come with the lab
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(lab=[command] if command in LAB_COMMANDS else [])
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
