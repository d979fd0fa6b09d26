"""``cmlarm walk``: the A1 walks by a CPG's foot targets, its legs moved by twelve CMLs and, in the same run, by
the closed-form leg IK (:mod:`cmlarm.walk`)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import textwrap

import numpy as np

from .cli_arm import EXIT_MISSED, EXIT_OK, check_out, command_line, seed_arg
from .cpg import GAITS, CpgConfig, config_for_duty

EPILOG = """exit status:
  0    the walk ran (simulated: no controller's robot fell)
  1    a simulated robot fell (roll or pitch beyond 30 degrees, or the trunk below 0.15 m)
  2    bad input: the message names the argument (also a missing package: the simulator)
  130  interrupted (Ctrl-C)

docs/guide/walking.md describes the controllers, the records and the figures."""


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
    w.add_argument("--seconds", type=_finite, default=10.0, help="the walk's duration (default 10)")
    w.add_argument("--sim", default="pybullet", choices=["pybullet", "kinematic"],
                   help="pybullet: the A1 in PyBullet (default); kinematic: the legs' configurations alone")
    w.add_argument("--controller", default="both", choices=["both", "cml", "closed-form"],
                   help="the leg controller(s), one walk each (default both: the CMLs, then the closed form)")
    w.add_argument("--control-hz", type=_finite, default=500.0, help="control ticks per second (default 500)")
    w.add_argument("--physics-hz", type=_finite, default=500.0,
                   help="physics and CPG steps per second, a whole multiple of --control-hz (default 500)")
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
    w.add_argument("--out", metavar="FILE.jsonl", help="one JSON object per control tick (both walks)")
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
    cfg = CpgConfig(gait=args.gait, **rates, **shape)
    cfg.check()
    return cfg


def cmd_walk(args: argparse.Namespace) -> int:
    from . import plots
    from ._progress import progress
    from .walk import Block, compare, summary, walk

    cfg = cpg_config(args)
    if args.block_at is not None and not args.block:
        raise ValueError("block-at: goes with --block")
    block = Block.parse(args.block, args.seconds / 2 if args.block_at is None else args.block_at) if args.block else None
    if args.video and args.sim != "pybullet":
        raise ValueError("video: needs --sim pybullet (a kinematic walk has no robot to film)")
    if args.out:
        check_out(args.out, [], args.force)
    if args.plot or args.video:
        plots.require_matplotlib("plot" if args.plot else "video")
    controllers = ["cml", "closed-form"] if args.controller == "both" else [args.controller]
    settings = {k: v for k, v in (("tolerance", args.tolerance), ("deadline", args.deadline)) if v is not None}
    if settings and "cml" not in controllers:
        raise ValueError(f"{next(iter(settings))}: is the CMLs' setting; --controller closed-form has none")
    extra = {} if args.smooth is None else {"smooth_s": args.smooth}
    videos = {name: [] if args.video else None for name in controllers}
    # every walk checked and built before anything is written (a bad block or rate refused here)
    streams = {name: walk(name, cfg, seconds=args.seconds, sim=args.sim, control_hz=args.control_hz,
                          physics_hz=args.physics_hz, seed=args.seed, block=block, frames=videos[name], gc_off=True,
                          **extra, **(settings if name == "cml" else {})) for name in controllers}
    walks, summaries = {}, []
    part = f"{args.out}.part" if args.out else os.devnull
    try:
        with open(part, "w") as fh:
            for name in controllers:
                records = []
                ticks = int(round(args.seconds * args.control_hz))
                for rec in progress(streams[name], f"walk {name}", enabled=not args.quiet, total=ticks):
                    records.append(rec)
                    fh.write(json.dumps(rec, allow_nan=False) + "\n")
                walks[name] = records
                summaries.append(summary(records))
        if args.out:
            os.replace(part, args.out)
    finally:
        if args.out and os.path.exists(part):
            os.remove(part)  # a walk that failed or was interrupted leaves no file
    figures = {"gait": cfg.gait, "sim": args.sim, "control_hz": args.control_hz, "physics_hz": args.physics_hz,
               "seed": args.seed, "cpg": {k: getattr(cfg, k) for k in ("f_swing", "f_stance", "d_step", "h", "g_c", "g_p")},
               "walks": summaries, "compare": compare(summaries)}
    if block is not None:
        figures["block"] = {"leg": block.leg, "link": block.link, "low": block.low, "high": block.high, "at": block.at}
    if args.json:
        print(json.dumps(figures, allow_nan=False))
    else:
        _print_walks(figures)
    meta = plots.metadata(command_line(args.argv))
    if args.plot:
        plots.plot_walk(walks, args.plot, metadata=meta)
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.video:
        from .simulation import write_gif

        from .walk import frame_every

        n = min(len(f) for f in videos.values())
        fps = args.control_hz / frame_every(args.control_hz, 25.0)
        write_gif([np.concatenate([videos[c][i] for c in controllers], axis=1) for i in range(n)], args.video, fps)
        print(f"wrote {args.video} ({' | '.join(controllers)}, left to right)", file=sys.stderr)
    if args.out:
        print(f"wrote {args.out}", file=sys.stderr)
    return EXIT_MISSED if any(s.get("fell") for s in summaries) else EXIT_OK


def _print_walks(figures: dict) -> None:
    print(f"{figures['gait']}, {figures['sim']}: control {figures['control_hz']:g} Hz, physics {figures['physics_hz']:g} Hz")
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
