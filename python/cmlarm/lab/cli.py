"""."""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys

import numpy as np

from ..arm.controller import METHODS
from ..cli.options import TOLERANCE, D, non_negative_int, positive_int, seed_arg
from ..io.packages import MissingPackage
from ..plots.common import require_matplotlib
from ..robots.models import MODELS as ROBOT_MODELS
from ._output import json_safe
from .experiments import sweeps
from .experiments.pose import SOLVERS as POSE_SOLVERS
from .experiments.sweeps import ARM_PRESETS, TRACK_ARMS, TRACK_SOLVERS, TRACK_TICKS
from .experiments.walk import CASES as WALK_CASES
from .experiments.walk import DEFAULT_CASES as WALK_DEFAULT_CASES
from .sweep.command import add_fan_out_options, add_sweep


def add_command(sub, name: str, text: str) -> None:
    """Adds the lab command `name` (with the help line `text`) to the subparsers `sub`."""
    {"experiment": _add_experiment, "reproduce": _add_reproduce, "compare": _add_compare, "sweep": add_sweep}[name](sub, text)


#: `experiment robots`'s models unless told (`experiment pose` takes the pose models then).
DEFAULT_MODELS = ["ur5-wrist", "panda-4", "a1-fr"]


def _add_experiment(sub, text: str) -> None:
    exp = sub.add_parser("experiment", help=text)
    exp.add_argument("name", choices=["cml", "factorize", "arm", "segments", "engine", "track", "robots", "pose", "walk", "obstacles"],
                     help="cml: ring optimality, linear ranges, learned CMLs; "
                          "factorize: random codebooks and the arm's codebooks, beside the paper; "
                          "arm: coverage (Fig. 6) and reaching with every preset; "
                          "segments: ring<N> arms reaching random targets (time, memory, displacement); "
                          "engine: factorizer variants against the exhaustive search (time, quality); "
                          "track: arms following paths, tick by tick, against a reach per tick, ik_LM and the optimum; "
                          "robots: the URDF models reaching random targets, FK by PyBullet and Pinocchio, against "
                          "their continuous IK (pip install .[robots]); "
                          "pose: the UR5's and the Panda's full poses (the TRAC-IK protocol) against TRAC-IK, ik_LM and "
                          "EAIK, and a pose path (pip install .[robots,pose]); "
                          "walk: the A1 in PyBullet, the CMLs against the closed-form leg IK, per gait (pip install .[sim]); "
                          "obstacles: reaches among random scenes against the enumerated free configurations (3 segments)")
    exp.add_argument("--d", type=positive_int, default=D, help=f"hypervector dimension (default {D})")
    exp.add_argument("--seed", type=seed_arg, default=0, help="seeds the FPE bases and the restarts (default 0)")
    exp.add_argument("--m", type=positive_int, nargs="+", default=[19, 23, 29], help="ring sizes")
    exp.add_argument("--pairs", type=positive_int, default=1000, help="random pairs per learned CML")
    exp.add_argument("--graphs", type=positive_int, default=5, help="random 32-node graphs")
    exp.add_argument("--trials", type=positive_int, default=1000, help="random-codebook trials")
    exp.add_argument("--targets", type=positive_int, default=100, help="arm targets")
    exp.add_argument("--target-seed", type=seed_arg, default=1, help="seed of the arm targets")
    exp.add_argument("--variants", choices=["main", "all"], default="all", help="factorizer variants")
    exp.add_argument("--segments", type=positive_int, nargs="+", default=list(range(3, 13)),
                     help="segments: the N of ring<N> (default 3..12)")
    exp.add_argument("--methods", nargs="+", choices=list(METHODS), default=list(METHODS),
                     help="segments, arm: the factorizers")
    exp.add_argument("--tolerance", type=float, default=TOLERANCE,
                     help=f"segments: the reach tolerance (default {TOLERANCE:g})")
    exp.add_argument("--presets", nargs="+", choices=list(ARM_PRESETS), default=list(ARM_PRESETS),
                     help="arm, engine: the presets")
    exp.add_argument("--aim", type=float, help="arm, engine: the controller's aim (ReachConfig.aim; default its own)")
    exp.add_argument("--variant", action="append", metavar="JSON",
                     help='engine: FactorizeConfig keywords of a variant, e.g. \'{"method": "hopfield", "parallel": 16}\' '
                          "(repeatable; default: both methods, previous engine and defaults)")
    exp.add_argument("--plots", metavar="DIR",
                     help="arm: write the coverage pictures (Fig. 6) into DIR; segments: DIR/segments.png")
    exp.add_argument("--arms", nargs="+", default=list(TRACK_ARMS), metavar="ARM",
                     help="track: paper, constrained, 3d, ring<N> (default: " + " ".join(TRACK_ARMS) + ")")
    exp.add_argument("--solvers", nargs="+", choices=list(TRACK_SOLVERS), default=list(TRACK_SOLVERS),
                     help="track: the followers (rtb-lm needs roboticstoolbox-python: pip install .[compare])")
    exp.add_argument("--ticks", type=positive_int, default=TRACK_TICKS, help=f"track: ticks per path (default {TRACK_TICKS})")
    exp.add_argument("--path-seed", type=seed_arg, default=1, help="track: seed of the paths' geometry (default 1)")
    exp.add_argument("--table", metavar="FILE.md", help="track, robots, walk: also write the summary table (markdown)")
    exp.add_argument("--models", nargs="+", choices=list(ROBOT_MODELS), default=DEFAULT_MODELS,
                     help="robots: the models (default ur5-wrist panda-4 a1-fr); pose: the pose models (default ur5 panda)")
    exp.add_argument("--cases", nargs="+", metavar="CASE", help="walk: the cases (default: "
                     + " ".join(WALK_DEFAULT_CASES) + "; also " + " ".join(sorted(set(WALK_CASES) - set(WALK_DEFAULT_CASES))) + ")")
    exp.add_argument("--seconds", type=float, default=10.0, help="walk: each walk's duration (default 10)")
    exp.add_argument("--scenes", type=positive_int, default=10, help="obstacles: random scenes per arm (default 10)")
    exp.add_argument("--min-change", action="store_true",
                     help="obstacles: the reaches take the accepted configuration that changes the arm least "
                          "(ReachConfig.min_change)")
    exp.add_argument("--pose-solvers", nargs="+", choices=list(POSE_SOLVERS), default=list(POSE_SOLVERS),
                     help="pose: the solvers (default all: " + " ".join(POSE_SOLVERS) + ")")
    exp.add_argument("--path-ticks", type=non_negative_int, default=1000,
                     help="pose: the pose path's ticks (default 1000; 0: no path)")
    exp.add_argument("--quiet", action="store_true", help="no progress bar")
    exp.set_defaults(func=_cmd_experiment)


def _add_reproduce(sub, text: str) -> None:
    rep = sub.add_parser("reproduce", help=text)
    rep.add_argument("--quick", action="store_true", help="20 targets per row, no 1,000-target rows (under 2 minutes)")
    rep.add_argument("--out", default="cmlarm-report", metavar="DIR", help="the report's folder (default ./cmlarm-report)")
    rep.add_argument("--seed", type=seed_arg, default=0,
                     help="S: FPE bases and restarts seeded with S, targets with S + 1 (default 0)")
    rep.add_argument("--targets", type=positive_int, help="targets per row (default 100, as the paper; --quick 20)")
    rep.add_argument("--force", action="store_true", help="replace the report in a non-empty --out")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")
    add_fan_out_options(rep, "default: this process")
    rep.set_defaults(func=_cmd_reproduce)


def _add_compare(sub, text: str) -> None:
    cmp_ = sub.add_parser("compare", help=text)
    cmp_.add_argument("--quick", action="store_true", help="20 targets per arm")
    cmp_.add_argument("--out", default="cmlarm-compare", metavar="DIR", help="the report's folder (default ./cmlarm-compare)")
    cmp_.add_argument("--solvers", nargs="+", metavar="NAME",
                      help="default: all (cmlarm-resonator, cmlarm-hopfield, their -batched forms, exhaustive, "
                           "analytic-3r, rtb-lm, ikpy, trac-ik, torchhd); kdl is named but not installable")
    cmp_.add_argument("--segments", metavar="N,N,...", help="ring<N> arms, N in 1..12 (default 3,4,6,8,12)")
    cmp_.add_argument("--targets", type=positive_int, help="targets per arm (default 100; --quick 20)")
    cmp_.add_argument("--seed", type=seed_arg, default=0, help="FPE basis and restarts; targets with seed + 1 (default 0)")
    cmp_.add_argument("--force", action="store_true", help="replace the report in a non-empty --out")
    cmp_.add_argument("--quiet", action="store_true", help="no progress bar")
    add_fan_out_options(cmp_, "default: this process")
    cmp_.set_defaults(func=_cmd_compare)


def _cmd_experiment(args: argparse.Namespace) -> int:
    from ..io.files import check_output

    show = not args.quiet
    check_output(getattr(args, "table", None), "table", exists_ok=True)  # a table is replaced, as a picture is
    if args.plots and args.name in ("arm", "segments"):
        require_matplotlib("plots")
    if args.name == "track" and "rtb-lm" in args.solvers and importlib.util.find_spec("roboticstoolbox") is None:
        raise MissingPackage("solvers: rtb-lm needs roboticstoolbox-python, which is not installed: pip install "
                             "'cmlarm[compare]', or leave it out (--solvers track reach optimum)")
    if args.name == "cml":
        records = sweeps.cml_sweep(args.m, args.d, args.seed, args.pairs, args.graphs, show)
    elif args.name == "factorize":
        records = sweeps.factorize_sweep(args.trials, args.targets, args.d, args.seed, args.target_seed,
                                         args.variants, show)
    elif args.name == "engine":
        variants = None
        if args.variant:
            try:
                variants = {v: json.loads(v) for v in args.variant}
            except json.JSONDecodeError as err:
                raise ValueError(f"variant: not a JSON object: {err}") from None
        records = sweeps.engine_sweep(args.presets, args.targets, args.d, args.seed, args.target_seed, variants,
                                      args.tolerance, args.aim, show)
    elif args.name == "segments":
        records = sweeps.segments_sweep(args.segments, args.methods, args.targets, args.d, args.seed,
                                        args.target_seed, args.tolerance, args.plots, show)
        if args.plots:
            print(f"wrote {args.plots}/segments.png", file=sys.stderr)
    elif args.name == "track":
        if args.d != D or args.tolerance != TOLERANCE:
            raise ValueError(f"d: the tracking experiment runs its arms at d = {D} and the tolerance {TOLERANCE:g}; "
                             "--d and --tolerance are not among its options")
        records = sweeps.track_sweep(args.arms, args.methods, args.solvers, args.seed, args.path_seed, args.ticks,
                                     args.table, show)
        if args.table:
            print(f"wrote {args.table}", file=sys.stderr)
    elif args.name == "robots":
        from .experiments import robots

        if args.d != D or args.tolerance != TOLERANCE or args.methods != list(METHODS):
            raise ValueError("d: the robots experiment runs each model with its own settings (d, tolerance, the "
                             "resonator); --d, --tolerance and --methods are not among its options")
        robots.require_pybullet()
        records = robots.robots_evaluation(args.models, args.targets, args.seed, args.target_seed, show)
        if args.table:
            with open(args.table, "w") as fh:
                fh.write(robots.table([r.to_dict() for r in records]))
            print(f"wrote {args.table}", file=sys.stderr)
    elif args.name == "pose":
        from .experiments import pose

        if args.d != D or args.tolerance != TOLERANCE or args.methods != list(METHODS):
            raise ValueError("d: the pose experiment runs the pose models with their own settings; --d, --tolerance and "
                             "--methods are not among its options")
        models = [m for m in args.models if m in pose.MODELS] if args.models != DEFAULT_MODELS else list(pose.MODELS)
        if args.models != DEFAULT_MODELS and len(models) != len(args.models):
            raise ValueError(f"models: the pose experiment's are {', '.join(pose.MODELS)}")
        records = pose.pose_evaluation(args.targets, args.seed, args.target_seed, args.pose_solvers, args.path_ticks,
                                       show, models=models)
        if args.table:
            with open(args.table, "w") as fh:
                fh.write(pose.table([r.to_dict() for r in records]))
            print(f"wrote {args.table}", file=sys.stderr)
    elif args.name == "obstacles":
        from .experiments import obstacles

        if args.d != D or args.tolerance != TOLERANCE:
            raise ValueError("d: the obstacles experiment runs the presets as they are; --d and --tolerance are not "
                             "among its options")
        arms = list(obstacles.ARMS) if args.arms == list(TRACK_ARMS) else args.arms
        records = obstacles.obstacle_reaches(arms, args.scenes, args.targets, args.seed, args.target_seed, show,
                                             min_change=args.min_change)
        if args.table:
            rows = obstacles.summary([r.to_dict() for r in records])
            with open(args.table, "w") as fh:
                fh.write(obstacles.table(rows))
            print(f"wrote {args.table}", file=sys.stderr)
    elif args.name == "walk":
        from ..legged.simulation import require_pybullet
        from .experiments import walk

        for option, off in (("d", args.d != D), ("tolerance", args.tolerance != TOLERANCE),
                             ("methods", args.methods != list(METHODS))):
            if off:
                raise ValueError(f"{option}: the walk experiment runs the legs with their own settings (cmlarm.robot's "
                                 "a1 legs); --d, --tolerance and --methods are not among its options")
        if not (np.isfinite(args.seconds) and args.seconds > 0):
            raise ValueError(f"seconds: is {args.seconds!r}; must be finite and > 0")
        require_pybullet()
        records = walk.walk_cases(args.cases or list(walk.DEFAULT_CASES), args.seed, args.seconds, show)
        if args.table:
            with open(args.table, "w") as fh:
                fh.write(walk.table([r.to_dict() for r in records]))
            print(f"wrote {args.table}", file=sys.stderr)
    else:  # arm
        records = sweeps.arm_sweep(args.presets, args.methods, args.targets, args.d, args.seed, args.target_seed,
                                   args.aim, args.plots, show)
    for r in records:
        print(json.dumps(json_safe(r.to_dict()), allow_nan=False))
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce

    require_matplotlib("reproduce")  # its figures: checked before any work
    command = "cmlarm reproduce" + (" --quick" if args.quick else "") + f" --seed {args.seed}" + (
        f" --targets {args.targets}" if args.targets else "")
    report = reproduce(args.out, seed=args.seed, quick=args.quick, targets=args.targets, force=args.force,
                       show_progress=not args.quiet, command=command, workers=args.workers, scheduler=args.scheduler,
                       timeout=args.timeout)
    print(f"wrote {args.out}/report.md, report.json, records.jsonl and {len(report['figures'])} figures",
          file=sys.stderr)
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import DEFAULT_SEGMENTS, compare

    require_matplotlib("compare")  # its plots: checked before any work
    try:
        segments = [int(v) for v in args.segments.split(",")] if args.segments else list(DEFAULT_SEGMENTS)
    except ValueError:
        raise ValueError(f"segments: {args.segments!r} is not a comma-separated list of integers") from None
    command = "cmlarm compare" + (" --quick" if args.quick else "") + f" --seed {args.seed}" + (
        f" --targets {args.targets}" if args.targets else "") + f" --segments {','.join(map(str, segments))}" + (
        f" --solvers {' '.join(args.solvers)}" if args.solvers else "")
    report = compare(args.out, solvers=args.solvers, segments=segments, targets=args.targets, quick=args.quick,
                     seed=args.seed, force=args.force, show_progress=not args.quiet, command=command,
                     on_skip=lambda msg: print(f"cmlarm: skipping {msg}", file=sys.stderr),
                     workers=args.workers, scheduler=args.scheduler, timeout=args.timeout)
    print(f"wrote {args.out}/compare.md, compare.json, records.jsonl and {len(report['figures'])} plots "
          f"({len(report['solvers'])} solvers)", file=sys.stderr)
    return 0
