"""The ``cmlarm`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Iterable, Sequence

import numpy as np

from . import _core
from ._progress import progress
from .arm import BASE_STATES, METHODS, REACH_DEFAULTS
from .spec import SPEC_DEFAULTS, arm_name, preset_record

#: The lab's commands (:mod:`cmlarm.lab.cli`), with their help lines: imported only when one of them runs.
LAB_COMMANDS = {
    "experiment": "run an experiment and print one JSON record per line",
    "reproduce": "regenerate the paper's Sec. IV (tables and Figs. 3-8) into a folder",
    "compare": "cmlarm against IK solvers, exhaustive search and torchhd, 3 to 12 segments",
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
    recs = [preset_record(n) for n in ("paper", "uniform29", "constrained")]
    if args.json:
        print(json.dumps(recs))
        return 0
    for r in recs:
        segs = ", ".join(f"{s['graph']} m={s['states']} r={s['length']:g}" for s in r["segments"])
        print(f"{r['name']:<12} {segs}{'  (floor and self-crossing limits)' if r['constrained'] else ''}")
    print("ring<N>      N unit ring segments with m = 19, 23, 29, 31, 37, ... (N = 1..12)")
    return 0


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
    rch.add_argument("--preset", default="paper", help="paper (default), uniform29, constrained, ring<N> (N = 1..12)")
    rch.add_argument("--spec", metavar="FILE.json", help="a custom arm: one object as `cmlarm presets --json` prints")
    rch.add_argument("--method", default=REACH_DEFAULTS.factorize.method, choices=list(METHODS))
    rch.add_argument("--seed", type=seed_arg, default=0, help="seeds the FPE basis and the restarts (default 0)")
    rch.add_argument("--d", type=positive_int, default=D, help=f"hypervector dimension (default {D})")
    rch.add_argument("--tolerance", type=float, default=TOLERANCE, help=f"acceptable displacement (default {TOLERANCE:g})")
    rch.add_argument("--base-states", type=positive_int, default=BASE_STATES,
                     help=f"3D: states of the rotating base (default {BASE_STATES})")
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
