"""``cmlarm walk``: the A1 walks by a CPG's foot targets, its legs moved by twelve CMLs and, in the same run, by
the closed-form leg IK (:mod:`cmlarm.legged.walk`)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import textwrap

import numpy as np

from .options import EXIT_MISSED, EXIT_OK, command_line, seed_arg
from ..legged.cpg import GAITS, CpgConfig, config_for_duty
from ..io.files import check_output, open_output
from ..legged.walk import MAX_CONTROL_HZ, MAX_PHYSICS_HZ, MAX_SECONDS, MAX_TICKS

EPILOG = """exit status:
  0    the walk ran (simulated: no controller's robot fell)
  1    a simulated robot fell (roll or pitch beyond 30 degrees, or the trunk below 0.15 m)
  2    bad input: the message names the argument (also a missing package: the simulator)
  130  interrupted (Ctrl-C)

docs/guide/walking.md describes the controllers, the records and the figures."""
#: The video's frames a second (or the nearest rate that divides the control rate: cmlarm.legged.walk.frame_every).
VIDEO_FPS = 25.0


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"is {text!r}; need a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"is {text!r}; need a finite number")
    return v


def add_walk(sub, formatter) -> None:
    w = sub.add_parser("walk", help="walk the A1 quadruped by a CPG, twelve CMLs against the closed-form leg IK",
                       description=textwrap.fill(
                           "Walk the Unitree A1: a Hopf central pattern generator prescribes each foot's target in "
                           "its hip's frame; each leg's three CMLs (abduction as a rotating base, hip, knee) follow "
                           "it by the tracking tick, and in the same run the closed-form leg IK follows the same "
                           "targets, so that the difference is the controller. --sim pybullet simulates the robot "
                           "(headless; pip install 'cmlarm[sim]'); --sim kinematic runs the legs alone.", 90),
                       epilog=EPILOG, formatter_class=formatter)
    w.add_argument("--gait", default="trot", choices=list(GAITS), help="the CPG's phase offsets (default trot)")
    w.add_argument("--seconds", type=_finite, default=10.0,
                   help=f"the walk's duration (default 10; at most {MAX_SECONDS:g} s, {MAX_TICKS:,} control ticks)")
    w.add_argument("--sim", default="pybullet", choices=["pybullet", "kinematic"],
                   help="pybullet: the A1 in PyBullet (default); kinematic: the legs' configurations alone")
    w.add_argument("--controller", default="both", choices=["both", "cml", "closed-form"],
                   help="the leg controller(s), one walk each (default both: the CMLs, then the closed form)")
    w.add_argument("--control-hz", type=_finite, default=500.0,
                   help=f"control ticks per second (default 500, at most {MAX_CONTROL_HZ:g})")
    w.add_argument("--physics-hz", type=_finite, default=500.0,
                   help="physics and CPG steps per second, a whole multiple of --control-hz (default 500, at most "
                        f"{MAX_PHYSICS_HZ:g})")
    w.add_argument("--seed", type=seed_arg, default=0, help="the CMLs' FPE basis and factorizer seed (default 0)")
    w.add_argument("--tolerance", type=_finite, help="the CMLs' foot tolerance in metres (default 0.002)")
    w.add_argument("--deadline", type=_finite, help="each leg's budget per tick in seconds (default: none)")
    w.add_argument("--smooth", type=_finite, default=None,
                   help="the motors' low-pass time constant in seconds, both controllers (default 0.002; 0: none)")
    cpg = w.add_argument_group("the CPG (defaults: a trot of the A1 at some 0.5 m/s)")
    cpg.add_argument("--f-swing", type=_finite, help="Hz, the phase's speed in swing (default 5)")
    cpg.add_argument("--f-stance", type=_finite, help="Hz, in stance (default 2.5)")
    cpg.add_argument("--duty", type=_finite, help="or the duty factor in (0, 1), with --stride-hz")
    cpg.add_argument("--stride-hz", type=_finite, help="strides per second, with --duty")
    cpg.add_argument("--step", type=_finite, help="m, half a step's length (d_step, default 0.05)")
    cpg.add_argument("--height", type=_finite, help="m, the hip above the stance foot (h, default 0.27)")
    cpg.add_argument("--clearance", type=_finite, help="m, the swing foot's lift (g_c, default 0.06)")
    cpg.add_argument("--penetration", type=_finite, help="m, the stance foot's press (g_p, default 0.01)")
    w.add_argument("--block", metavar="LEG:LINK:LOW:HIGH",
                   help="mid-walk, keep a leg's thigh (upper) or shank (lower) pitch within LOW..HIGH radians: "
                        "the CMLs block the states outside, the closed form is clamped (e.g. FR:lower:-1.0:0)")
    w.add_argument("--block-at", type=_finite, help="when --block takes effect, seconds (default: half the walk)")
    w.add_argument("--out", metavar="FILE.jsonl",
                   help="one JSON object per control tick per controller: the CMLs' walk, then the closed form's "
                        "(each record's \"controller\" names its walk); written whole at the end, a device or a "
                        "pipe in place")
    w.add_argument("--force", action="store_true", help="with --out: overwrite an existing file")
    w.add_argument("--video", metavar="FILE.gif", help="with --sim pybullet: the walk(s) rendered offscreen, side by side")
    w.add_argument("--plot", metavar="FILE.png", help="trunk height, roll and pitch, speed, and a foot's targets "
                                                      "against where it went")
    w.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    w.add_argument("--quiet", action="store_true", help="no progress bar")
    w.set_defaults(func=cmd_walk)


def cpg_config(args: argparse.Namespace) -> CpgConfig:
    """The CPG's settings from the options (ValueError naming a bad one)."""
    shape = {k: v for k, v in (("d_step", args.step), ("h", args.height), ("g_c", args.clearance),
                               ("g_p", args.penetration)) if v is not None}
    if (args.duty is None) != (args.stride_hz is None):
        raise ValueError("duty: --duty and --stride-hz go together (or give --f-swing and --f-stance)")
    if args.duty is not None:
        if args.f_swing is not None or args.f_stance is not None:
            raise ValueError("duty: give --duty and --stride-hz, or --f-swing and --f-stance, not both")
        return config_for_duty(args.duty, args.stride_hz, gait=args.gait, **shape)
    rates = {k: v for k, v in (("f_swing", args.f_swing), ("f_stance", args.f_stance)) if v is not None}
    return CpgConfig(gait=args.gait, **rates, **shape)  # checked as it is made


def _check_outputs(args: argparse.Namespace) -> None:
    """--out, --plot and --video, before any work: each a file's path in a folder that exists, none the same file
    as another; --out not replacing a file without --force (pictures are replaced as before)."""
    from .. import plots

    outputs = [(o, getattr(args, o)) for o in ("out", "plot", "video") if getattr(args, o) is not None]
    for k, (option, path) in enumerate(outputs):
        if not path:
            raise ValueError(f"{option}: is ''; give a file's path")
        check_output(path, option, args.force, exists_ok=option != "out")
        if any(os.path.abspath(path) == os.path.abspath(p) for _, p in outputs[:k]):
            raise ValueError(f"{option}: {path} is another option's output too; give each its own file")
    for option, animation in (("plot", False), ("video", True)):  # matplotlib there, a format it writes
        if getattr(args, option) is not None:
            plots.check_picture(getattr(args, option), option, animation=animation)


def _streams(args: argparse.Namespace, cfg: CpgConfig, block, videos: dict) -> dict:
    """Every walk, checked and built before anything is written (a bad block or rate refused here)."""
    from ..legged.walk import check_video, walk

    controllers = list(videos)
    settings = {k: v for k, v in (("tolerance", args.tolerance), ("deadline", args.deadline)) if v is not None}
    if settings and "cml" not in controllers:
        raise ValueError(f"{next(iter(settings))}: is the CMLs' setting; --controller closed-form has none")
    if args.video:
        check_video(args.seconds, args.control_hz, VIDEO_FPS, "video")
    extra = {} if args.smooth is None else {"smooth_s": args.smooth}
    return {name: walk(name, cfg, seconds=args.seconds, sim=args.sim, control_hz=args.control_hz,
                       physics_hz=args.physics_hz, seed=args.seed, block=block, frames=videos[name], gc_off=True,
                       video_fps=VIDEO_FPS, **extra, **(settings if name == "cml" else {})) for name in controllers}


def _run(args: argparse.Namespace, streams: dict) -> dict:
    """Each controller's records, written to --out as they come (the file is complete only at the end: an
    interrupted or failed walk leaves none); a device or a pipe is written in place."""
    from ..io.progress import progress

    walks = {}
    ticks = int(round(args.seconds * args.control_hz))
    try:
        with open_output(args.out, "out", args.force, whole=True) as fh:
            for name, stream in streams.items():
                walks[name] = []
                for rec in progress(stream, f"walk {name}", enabled=not args.quiet, total=ticks):
                    walks[name].append(rec)
                    fh.write(json.dumps(rec, allow_nan=False) + "\n")
    finally:
        for stream in streams.values():
            stream.close()  # a walk cut short: its simulator closed, the garbage collector back on
    return walks


def cmd_walk(args: argparse.Namespace) -> int:
    from ..legged.walk import Block, compare, summary

    cfg = cpg_config(args)
    if args.block_at is not None and args.block is None:
        raise ValueError("block-at: goes with --block")
    block = None if args.block is None else Block.parse(args.block, args.seconds / 2 if args.block_at is None
                                                        else args.block_at)
    if args.video and args.sim != "pybullet":
        raise ValueError("video: needs --sim pybullet (a kinematic walk has no robot to film)")
    _check_outputs(args)
    controllers = ["cml", "closed-form"] if args.controller == "both" else [args.controller]
    videos = {name: [] if args.video else None for name in controllers}
    walks = _run(args, _streams(args, cfg, block, videos))
    summaries = [summary(records) for records in walks.values()]
    figures = {"gait": cfg.gait, "sim": args.sim, "control_hz": args.control_hz, "physics_hz": args.physics_hz,
               "seed": args.seed, "cpg": {k: getattr(cfg, k) for k in ("f_swing", "f_stance", "d_step", "h", "g_c", "g_p")},
               "walks": summaries, "compare": compare(summaries)}
    if block is not None:
        figures["block"] = {"leg": block.leg, "link": block.link, "low": block.low, "high": block.high, "at": block.at}
    if args.json:
        print(json.dumps(figures, allow_nan=False))
    else:
        _print_walks(figures)
    _figures(args, walks, videos)
    if args.out:
        print(f"wrote {args.out}", file=sys.stderr)
    return EXIT_MISSED if any(s.get("fell") for s in summaries) else EXIT_OK


def _figures(args: argparse.Namespace, walks: dict, videos: dict) -> None:
    """--plot and --video, after the walks."""
    from .. import plots
    from ..legged.simulation import write_gif
    from ..legged.walk import frame_every

    meta = plots.metadata(command_line(args.argv))
    if args.plot:
        try:
            plots.plot_walk(walks, args.plot, metadata=meta)
        except OSError as err:
            raise ValueError(f"plot: cannot write {args.plot}: {err.strerror or err}") from None
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.video:
        n = min(len(f) for f in videos.values())
        fps = args.control_hz / frame_every(args.control_hz, VIDEO_FPS)
        write_gif([np.concatenate([videos[c][i] for c in videos], axis=1) for i in range(n)], args.video, fps)
        print(f"wrote {args.video} ({' | '.join(videos)}, left to right)", file=sys.stderr)


def _print_walks(figures: dict) -> None:
    physics = f", physics {figures['physics_hz']:g} Hz" if figures["sim"] == "pybullet" else " (no physics)"
    print(f"{figures['gait']}, {figures['sim']}: control {figures['control_hz']:g} Hz{physics}")
    for s in figures["walks"]:
        line = (f"  {s['controller']:<12} foot error p95 {s['foot_error_p95_m'] * 1e3:.2f} mm (max "
                f"{s['foot_error_max_m'] * 1e3:.2f}); tick p50 {s['latency_p50_s'] * 1e3:.3f} ms, p99 "
                f"{s['latency_p99_s'] * 1e3:.3f} ms")
        if "distance_m" in s:
            line += (f"\n  {'':<12} forward {s['distance_m']:.2f} m ({s['speed_m_s']:.2f} m/s), max roll "
                     f"{s['max_roll_deg']:.1f}, pitch {s['max_pitch_deg']:.1f} deg, lowest trunk "
                     f"{s['min_height_m']:.3f} m, {'FELL at %.2f s' % s['fell_at_s'] if s['fell'] else 'no fall'}")
        print(line)
    c = figures["compare"]
    if "distance_ratio" in c:
        print(f"  the CMLs went {c['distance_ratio']:.3f} of the closed form's distance")
