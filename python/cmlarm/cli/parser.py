"""."""

from __future__ import annotations

import argparse
import difflib
import json
import os
import re
import sys
import textwrap
from typing import Any, Dict, Iterable, Optional, Sequence

import numpy as np

from .. import _core
from ..arm.spec import PRESET_NAMES, preset_record
from .arm import arm_options, cmd_reach, cmd_track
from .pose import pose_options
from .options import (
    CLI_BASE_STATES,
    EXIT_BAD_INPUT,
    EXIT_BROKEN_PIPE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    D,
    positive_int,
    seed_arg,
)
from .walk import add_walk

BANDWIDTH = _core.Encoder().bandwidth
#: The commands of the library's own.
OWN_COMMANDS = ("reach", "track", "presets", "encode", "walk")


#: The most offsets of `cmlarm encode` (each pair of them a point: 10,000 points of d floats).
MAX_OFFSETS = 100


EPILOG = """exit status:
  0    success: the target reached within the tolerance (a batch, a track: every target, every tick)
  1    a reach (or a batch's target, a track's tick) that did not reach; its record says why
  2    bad input: the message names the argument (also a missing package an option needs)
  130  interrupted (Ctrl-C)
  141  the output's reader stopped reading (a closed pipe: `| head`); nothing is printed

`cmlarm COMMAND --help` describes a command; README.md and docs/guide/reaching.md, all of them."""


class Parser(argparse.ArgumentParser):
    """The command line's parsers: options written whole (no abbreviations: `--tol` is not `--tolerance`), and a
    misspelt option answered by the option it is closest to."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        # `-1e300` and `-inf` are numbers (argparse's own rule knows -1 and -.5 only); no option looks like one
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$", re.I)

    def unknown(self, extras: Sequence[str]) -> None:
        """Exits 2 naming the arguments this command does not take, with the nearest option of each."""
        options = [o for a in self._actions for o in a.option_strings]
        hints = []
        for word in extras:
            close = difflib.get_close_matches(word.split("=")[0], options, n=1, cutoff=0.6) if word.startswith("-") else []
            if close:
                hints.append(f"{word}: did you mean {close[0]}?")
        self.error(f"unrecognized arguments: {' '.join(extras)}" + ("; " + "; ".join(hints) if hints else ""))


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Descriptions and epilogs as written (the exit-status table), a command's help line beside its name."""

    def __init__(self, prog: str):
        super().__init__(prog, max_help_position=28, width=100)
        self._action_max_length = 20  # so that `experiment` and its help line share a line


def _cmd_encode(args: argparse.Namespace) -> int:
    if len(args.offsets) > MAX_OFFSETS:
        raise ValueError(f"offsets: {len(args.offsets)} given; at most {MAX_OFFSETS} (the points are their pairs: "
                         f"{MAX_OFFSETS ** 2} at most)")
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
        return EXIT_OK
    print(f"target ({args.x:g}, {args.y:g}) encoded with d={args.d}, seed={args.seed}")
    print(f"{'dx':>6} {'dy':>6} {'similarity':>11} {'expected':>9}")
    for r in rows:
        print(f"{r['dx']:6.2f} {r['dy']:6.2f} {r['similarity']:11.4f} {r['kernel']:9.4f}")
    return EXIT_OK


def _segment_text(k: int, s: dict) -> str:
    """One segment of a preset: graph, states, length, and the range of a linear graph (radians and degrees)."""
    if s["graph"] == "ring":
        rng = "the whole circle"
    else:
        a, b = s["start_rad"], s["start_rad"] + s["span_rad"]
        rng = f"[{a:.4g}, {b:.4g}] rad ({np.degrees(a):.1f} .. {np.degrees(b):.1f} deg)"
    return f"  segment {k}  {s['graph']:<6} {s['states']:3d} states  length {s['length']:g}  range {rng}"


def _cmd_presets(args: argparse.Namespace) -> int:
    if args.name is not None and args.name not in PRESET_NAMES:
        raise ValueError(f"preset: is {args.name!r}; use one of paper, uniform29, constrained, ring1 .. ring12")
    names = [args.name] if args.name else PRESET_NAMES[:3]
    if args.json:  # one object for one preset (a spec file as it is), else a list of every preset
        recs = [preset_record(n) for n in (names if args.name else PRESET_NAMES)]
        # the spec file of one preset leaves out the readers' `lengths`, so that editing a segment's length is enough
        print(json.dumps({k: v for k, v in recs[0].items() if k != "lengths"} if args.name else recs))
        return EXIT_OK
    for name in names:
        r = preset_record(name)
        limits = "never below the floor, never crossing itself" if r["constrained"] else "no limits"
        print(f"{name}: {len(r['segments'])} segments, {limits}")
        for k, s in enumerate(r["segments"]):
            print(_segment_text(k, s))
    if not args.name:
        print("ring<N>: N = 1..12 unit ring segments with m = 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67 states, "
              "no limits (`cmlarm presets ring6`)")
        print("A spec file for --spec: `cmlarm presets NAME --json > my_arm.json`, then edit it.")
        from ..robots.models import MODELS

        print("Robots from URDF (`cmlarm reach X Y Z --robot NAME`, metres; pip install 'cmlarm[robots]'): " +
              "; ".join(f"{m.name}: {m.title}" for m in MODELS.values()))
    return EXIT_OK


def _add_encode(sub) -> None:
    enc = sub.add_parser("encode", help="encode a point and print its similarity to nearby points (the FPE kernel)",
                         description="Encode a point by FPE (Eq. 7-8) and print its similarity to nearby points, "
                                     "beside the kernel the encoder expects.")
    enc.add_argument("x", type=float, help="the point's x")
    enc.add_argument("y", type=float, help="the point's y")
    enc.add_argument("--d", type=positive_int, default=D, help=f"hypervector dimension (default {D})")
    enc.add_argument("--seed", type=seed_arg, default=0, help="seed of the encoder's bases (default 0)")
    enc.add_argument("--bandwidth", type=float, default=BANDWIDTH, help=f"length scale L (default {BANDWIDTH:g})")
    enc.add_argument("--offsets", type=float, nargs="+", default=[-0.5, -0.1, 0.0, 0.1, 0.5], metavar="DX",
                     help="offsets in x and in y of the nearby points (default -0.5 -0.1 0 0.1 0.5)")
    enc.add_argument("--json", action="store_true", help="print one JSON object")
    enc.set_defaults(func=_cmd_encode)


def _add_reach(sub) -> None:
    rch = sub.add_parser(
        "reach", help="reach a target with an arm (the main job)",
        description=textwrap.fill("Reach a target: X Y with a planar arm, X Y Z with the 3D arm (the arm in a "
                                  f"vertical plane on a rotating base of {CLI_BASE_STATES} states, --base-states).", 90),
        epilog=EPILOG, formatter_class=HelpFormatter)
    rch.add_argument("point", type=float, nargs="*", metavar="X Y [Z]", help="the target; Z asks for the 3D arm")
    arm_options(rch)
    rch.add_argument("--json", action="store_true", help="print the reach record as one JSON object")
    rch.add_argument("--plot", metavar="FILE.png", help="write a picture of the arm's path (3D: the arm's plane "
                                                        "and a top view)")
    rch.add_argument("--animate", metavar="FILE.gif", help="write an animation of the arm's path")
    rch.add_argument("--targets", metavar="FILE.csv", help="reach every row of a CSV with header x,y or x,y,z")
    rch.add_argument("--out", metavar="FILE.jsonl", help="with --targets: one JSON object per line")
    rch.add_argument("--chain", action="store_true", help="with --targets: start each reach where the last ended")
    rch.add_argument("--force", action="store_true", help="with --out: overwrite an existing file")
    rch.add_argument("--quiet", action="store_true", help="no progress bar")
    pose_options(rch)
    rch.set_defaults(func=cmd_reach)


def _add_track(sub) -> None:
    trk = sub.add_parser("track", help="follow a moving target, one control tick per point (the tracking tick)",
                         description="Follow a path, one control tick per point.",
                         epilog=EPILOG, formatter_class=HelpFormatter)
    trk.add_argument("--path", metavar="FILE.csv", help="the path: a CSV with header t,x,y or t,x,y,z, one row per tick")
    trk.add_argument("--circle", metavar="CX,CY,R[,Z]", help="or a circle (Z: a horizontal circle at that height, 3D)")
    trk.add_argument("--speed", type=float, help="with --circle: distance per tick (default 0.05)")
    trk.add_argument("--ticks", type=positive_int, help="with --circle: number of ticks (default 300)")
    arm_options(trk)
    trk.add_argument("--deadline", type=float, help="budget of one tick in seconds (default: none)")
    trk.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    trk.add_argument("--out", metavar="FILE.jsonl", help="one JSON object per tick")
    trk.add_argument("--force", action="store_true", help="with --out: overwrite an existing file")
    trk.add_argument("--plot", metavar="FILE.png", help="write the target's and the end effector's paths and the state "
                                                        "steps per tick")
    trk.add_argument("--animate", metavar="FILE.gif", help="write an animation of the arm following the target")
    trk.add_argument("--quiet", action="store_true", help="no progress bar")
    pose_options(trk)
    trk.set_defaults(func=cmd_track)


def _add_presets(sub) -> None:
    pre = sub.add_parser("presets", help="list the arm presets: segments, states, lengths, ranges",
                         description="The arm presets: each segment's graph, states, length and range.")
    pre.add_argument("name", nargs="?", metavar="NAME", help="one preset (paper, uniform29, constrained, ring1 .. ring12)")
    pre.add_argument("--json", action="store_true",
                     help="with NAME: its spec record, one object that --spec takes as it is; without: a list of every preset's")
    pre.set_defaults(func=_cmd_presets)


#: The entry points that add commands to ``cmlarm`` (pyproject.toml: the lab's experiment, reproduce, compare,
#: sweep): each a name and an object with ``help`` (a line) and ``add(subparsers, name, help)``.
COMMAND_GROUP = "cmlarm.commands"


def added_commands() -> Dict[str, Any]:
    """The commands other packages add (the entry points of COMMAND_GROUP), by name, in name order; a command of
    the library's own is not replaced. An installed cmlarm has the lab's four; a source tree on PYTHONPATH with no
    installed metadata has none."""
    from importlib.metadata import entry_points

    found = {}
    for ep in sorted(entry_points(group=COMMAND_GROUP), key=lambda e: e.name):
        if ep.name not in OWN_COMMANDS:
            found.setdefault(ep.name, ep)
    return found


def build_parser(full: Optional[Iterable[str]] = None, helps: bool = True) -> argparse.ArgumentParser:
    """The command line. The added commands (added_commands) named in `full` (default: all) come with their
    options, which imports their package; the others are a name, and their help line with `helps` (which loads
    their entry points: `cmlarm reach` parses with neither, and so imports no lab)."""
    parser = Parser(
        prog="cmlarm", formatter_class=HelpFormatter, epilog=EPILOG,
        description=textwrap.fill("Move a multi-jointed robot arm to a target point by the method of \"Robot Arm "
                                  "Control via Cognitive Map Learners\": the target is FPE-encoded, factorized into "
                                  "one state per segment, and each segment's CML plans its way there.", 90))
    parser.add_argument("--version", action="version", version=f"cmlarm {_core.__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, title="commands", metavar="COMMAND")
    for add in (_add_reach, _add_track, _add_presets, _add_encode):
        add(sub)
    add_walk(sub, HelpFormatter)
    added = added_commands()
    full = set(added if full is None else full)
    for name, ep in added.items():
        if name in full:
            command = ep.load()
            command.add(sub, name, command.help)
        elif helps:
            sub.add_parser(name, help=ep.load().help)  # named in the help; its options come with its package
        else:
            sub.add_parser(name)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    own = command in OWN_COMMANDS
    parser = build_parser(full=[] if own else [command], helps=not own)
    args, extras = parser.parse_known_args(argv)
    if extras:
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        sub.choices[args.command].unknown(extras)
    args.argv = argv
    try:
        empty = next((k for k, v in vars(args).items() if v == "" or (isinstance(v, list) and "" in v)), None)
        if empty is not None:
            raise ValueError(f"{empty.replace('_', '-')}: is empty; give a value (or leave the option out)")
        status = args.func(args)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
        return status
    except BrokenPipeError:  # the reader stopped reading (`| head`): quietly, as other tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except (ValueError, OSError) as err:  # SpecError and MissingPackage are ValueErrors
        print(f"cmlarm: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("\ncmlarm: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    raise SystemExit(main())
