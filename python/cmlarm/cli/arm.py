"""The arm commands of the ``cmlarm`` command line: ``reach`` and ``track`` (their options, the arm they
choose, the text they print, their exit status). :mod:`cmlarm.cli.parser` builds the parser and runs them."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
from typing import Any, Optional, Sequence

import numpy as np

from ..arm.controller import METHODS, REACH_DEFAULTS
from ..arm.spec import arm_name, spec_from_record
from ..io.csvfile import read_points
from ..io.files import check_output, open_output, read_json
from ..io.progress import progress
from .options import (
    CLI_BASE_STATES,
    EXIT_MISSED,
    EXIT_OK,
    MAX_TARGET_DISTANCE,
    ROBOT_NAMES,
    SEED,
    TOLERANCE,
    D,
    _int_in,
    command_line,
    positive_int,
    seed_arg,
)


def arm_options(parser: argparse.ArgumentParser) -> None:
    """The options that choose the arm and its controller (reach and track)."""
    parser.add_argument("--preset", help="the arm: paper (the default), uniform29, constrained, ring<N> (N = 1..12); "
                                         "not with --spec")
    parser.add_argument("--spec", metavar="FILE.json", help="a custom arm: one spec object, as `cmlarm presets NAME "
                                                            "--json` prints; not with --preset")
    parser.add_argument("--method", default=REACH_DEFAULTS.factorize.method, choices=list(METHODS),
                        help="the factorizer: resonator network (Eq. 16, the default) or modern Hopfield network (Eq. 19)")
    parser.add_argument("--seed", type=seed_arg, help=f"seeds the FPE basis and the restarts (default: the spec file's "
                                                      f"seed, else {SEED}); given, it wins over the file's")
    parser.add_argument("--d", type=positive_int, help=f"hypervector dimension (default: the spec file's d, a robot's "
                                                       f"model's, else {D}); given, it wins over the file's")
    parser.add_argument("--tolerance", type=float,
                        help=f"acceptable displacement of the end effector (default {TOLERANCE:g}; a robot's: its "
                             "model's, a URDF's: 0.1 x its reach / 3)")
    parser.add_argument("--base-states", type=positive_int,
                        help=f"3D only (a target X Y Z): states of the rotating base (default {CLI_BASE_STATES}; a "
                             "robot's: its model's; --urdf: 64)")
    parser.add_argument("--scene", metavar="FILE.json",
                        help="obstacles in a planar arm's plane: {\"link_radius\": r, \"obstacles\": [{\"type\": "
                             "\"circle\", \"center\": [x, y], \"radius\": r}, {\"type\": \"box\", \"center\": "
                             "[x, y], \"size\": [w, h], \"angle\": a}, {\"type\": \"floor\", \"height\": h}]}; about a 3D arm (a target X Y Z): spheres, "
                             "{\"type\": \"sphere\", \"center\": [x, y, z], \"radius\": r}, and boxes, "
                             "{\"type\": \"box\", \"center\": [x, y, z], \"size\": [a, b, c], \"rotation\": "
                             "[roll, pitch, yaw]} (docs/guide/obstacles.md)")
    robots = parser.add_argument_group("robots from URDF (pip install 'cmlarm[robots]'; targets X Y Z in metres, in "
                                       "the URDF's root link's frame)")
    robots.add_argument("--robot", metavar="NAME", help="a named model: " + ", ".join(ROBOT_NAMES) + " (`cmlarm "
                                                        "presets` lists them); not with --preset, --spec or --urdf")
    robots.add_argument("--urdf", metavar="FILE", help="a URDF file; with --tip")
    robots.add_argument("--tip", metavar="LINK", help="the link whose origin reaches the target (with --urdf)")
    robots.add_argument("--lock", metavar="JOINT=RAD", action="append", default=[],
                        help="hold a joint of the chain at a position (repeatable)")
    robots.add_argument("--states", type=_states_arg, metavar="N", help="states per joint of the arm's plane "
                                                                         "(default: the model's, a URDF's 64)")
    robots.add_argument("--spacing", type=float, metavar="RAD", help="instead of --states: the angle between "
                                                                     "neighbouring states of a plane joint (radians)")


@dataclasses.dataclass
class ArmChoice:
    """The arm the options name: a preset name or a checked spec record, its name, and the basis (d, seed)."""

    arm: Any
    name: str
    d: int
    seed: int


def read_spec(path: str) -> dict:
    """The spec record of --spec FILE.json, checked against the schema (errors name the file and the key)."""
    record = read_json(path, "spec")
    spec_from_record(record, source=path)
    return record


def arm_choice(args: argparse.Namespace) -> ArmChoice:
    """--preset NAME or --spec FILE.json (not both), with --d and --seed: an option given wins over the
    file's value, the file's over the default."""
    if args.spec and args.preset:
        raise ValueError("spec: give either --preset NAME or --spec FILE.json, not both")
    if args.spec is None:
        if args.preset == "":
            raise ValueError("preset: is ''; use paper, uniform29, constrained or ring<N> (`cmlarm presets`)")
        name = args.preset or "paper"
        return ArmChoice(name, name, D if args.d is None else args.d, SEED if args.seed is None else args.seed)
    record = read_spec(args.spec)
    return ArmChoice(record, arm_name(record), record.get("d", D) if args.d is None else args.d,
                     record.get("seed", SEED) if args.seed is None else args.seed)


def _states_arg(text: str) -> int:
    return _int_in(text, 2)


def _locks(items: Sequence[str]) -> dict:
    """--lock JOINT=RAD options as {joint: radians}."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            v = float(value)
        except ValueError:
            v = math.nan
        if not sep or not name or not math.isfinite(v):
            raise ValueError(f"lock: {item!r} must be JOINT=RADIANS, a joint's name and a finite number")
        if name in out:
            raise ValueError(f"lock: joint '{name}' is locked twice ({out[name]:g} and {v:g})")
        out[name] = v
    return out


@dataclasses.dataclass
class ArmRequest:
    """What the options ask for, every option checked and every file read (the spec, the scene): a robot
    (`robot`, or `urdf` with `tip` and `lock`) or a preset or spec arm (`choice`), planar or on a rotating base
    (`dims`), its settings for the builder, and its scene (or None)."""

    dims: int
    settings: dict
    choice: Optional[ArmChoice] = None
    robot: Optional[str] = None
    urdf: Optional[str] = None
    tip: Optional[str] = None
    lock: dict = dataclasses.field(default_factory=dict)
    scene: Any = None
    scene_path: Optional[str] = None


def _is_robot(args: argparse.Namespace) -> bool:
    return bool(args.robot or args.urdf or args.tip or args.lock or args.states is not None or args.spacing is not None)


def _check_robot_args(args: argparse.Namespace, dims: int) -> None:
    """--robot NAME or --urdf FILE --tip LINK, with the options only such an arm takes."""
    if args.robot and args.urdf:
        raise ValueError("robot: give either --robot NAME or --urdf FILE --tip LINK, not both")
    if not (args.robot or args.urdf):
        raise ValueError("urdf: --tip, --lock, --states and --spacing are for an arm from URDF: give --urdf FILE (or "
                         "--robot NAME)" + (f"; --{'preset' if args.preset else 'spec'} names a planar arm, whose "
                                            "states its spec gives" if args.preset or args.spec else ""))
    if args.preset or args.spec:
        raise ValueError(f"robot: --{'preset' if args.preset else 'spec'} names a planar arm; --robot and --urdf "
                         "read one from URDF: give one of them")
    if args.urdf and not args.tip:
        raise ValueError("tip: --urdf needs --tip LINK, the link whose origin reaches the target")
    if args.robot and (args.tip or args.lock):
        raise ValueError(f"robot: '{args.robot}' has its own tip and locks; for others give --urdf FILE --tip LINK")
    if dims != 3:
        raise ValueError("target: an arm from URDF reaches a point X Y Z (three coordinates)")


def _read_scene(path: str, dims: int):
    """The scene file for an arm of `dims`: an empty one either arm's, a planar one only a planar arm's."""
    from .. import _core
    from ..scenes.planar import load_scene
    from ..scenes.spatial import Scene3D

    scene = load_scene(path)
    if not scene.obstacles:
        return Scene3D(scene.link_radius) if dims == 3 else _core.Scene(scene.link_radius, [])
    if dims == 2 and isinstance(scene, Scene3D):
        raise ValueError(f"scene: {path} holds spheres or boxes of three coordinates, a 3D arm's "
                         "obstacles; a planar target (X Y) takes circles and boxes of two")
    if dims == 3 and not isinstance(scene, Scene3D):
        raise ValueError(f"scene: {path} holds circles or boxes of two coordinates, a planar arm's obstacles; a 3D "
                         "target (X Y Z) takes spheres and boxes of three")
    return scene


def describe_arm(args: argparse.Namespace, dims: int) -> ArmRequest:
    """The one place that turns the options into an arm's description (ArmRequest); ValueError naming the option."""
    if args.tolerance is not None and not (np.isfinite(args.tolerance) and args.tolerance > 0):
        raise ValueError(f"tolerance: is {args.tolerance}; must be finite and > 0")
    scene_path = getattr(args, "scene", None)
    if _is_robot(args):
        _check_robot_args(args, dims)
        settings = dict(method=args.method)
        for key, value in (("seed", args.seed), ("d", args.d), ("tolerance", args.tolerance),
                           ("base_states", args.base_states), ("states", args.states), ("spacing", args.spacing)):
            if value is not None:
                settings[key] = value
        lock = _locks(args.lock) if args.urdf else {}
        scene = _read_scene(scene_path, 3) if scene_path is not None else None
        return ArmRequest(3, settings, robot=args.robot, urdf=args.urdf, tip=args.tip, lock=lock, scene=scene,
                          scene_path=scene_path)
    if args.tolerance is None:
        args.tolerance = TOLERANCE
    if dims == 2 and args.base_states is not None:
        raise ValueError("base-states: is for the 3D arm, which a target of three coordinates (X Y Z) asks for; "
                         "this target is 2D")
    choice = arm_choice(args)
    settings = dict(method=args.method, seed=choice.seed, d=choice.d, tolerance=args.tolerance)
    if dims == 3:
        settings["base_states"] = CLI_BASE_STATES if args.base_states is None else args.base_states
    scene = _read_scene(scene_path, dims) if scene_path is not None else None
    return ArmRequest(dims, settings, choice=choice, scene=scene, scene_path=scene_path)


def build_arm(request: ArmRequest):
    """The one place that builds the arm a request describes: (the controller of a planar arm or the Arm3D,
    the arm's choice); ValueError when the scene touches the arm where it starts."""
    if request.robot or request.urdf:
        if request.robot:
            from ..robots.models import robot

            arm = robot(request.robot, **request.settings)
        else:
            from ..robots.urdf_arm import from_urdf

            arm = from_urdf(request.urdf, request.tip, lock=request.lock, **request.settings)
        choice = ArmChoice(arm.urdf.spec, arm.preset, arm.controller.arm.spec.d, arm.seed)
    elif request.dims == 3:
        from ..arm.arm3d import Arm3D

        arm, choice = Arm3D(request.choice.arm, **request.settings), request.choice
    else:
        from ..arm.controller import make_controller

        arm, choice = make_controller(request.choice.arm, **request.settings), request.choice
    if request.scene is not None:
        arm.scene = request.scene
        if request.dims == 3:
            why = request.scene.first_contact(arm.pose(arm.controller.current, arm.base.node_angles[arm.base_index]))
        else:
            why = arm.scene.first_contact(arm.arm.joints(arm.current))
        if why >= 0:
            raise ValueError(f"scene: obstacles[{why}] of {request.scene_path} touches the arm where it starts")
    return arm, choice


def make_arm(args: argparse.Namespace, dims: int):
    """(the controller of a 2D target or the Arm3D of a 3D one, the arm's choice); a robot's tolerance becomes
    the options' (the figures and the exit status judge by it)."""
    arm, choice = build_arm(describe_arm(args, dims))
    if args.tolerance is None:
        args.tolerance = arm.tolerance
    return arm, choice


def reacher(args: argparse.Namespace, dims: int):
    """(reach one target -> record dict, reset to the start) for the arm of the arguments."""
    from ..records import Reach

    arm, choice = make_arm(args, dims)
    if dims == 3:
        return (lambda target: arm.reach(target).to_dict()), arm.reset
    start = list(arm.current)

    def one(target):
        return Reach.planar(arm, arm.reach(target), choice.name, args.method, choice.seed).to_dict()

    return one, lambda: arm.set_current(start)


def degrees(rad: float) -> float:
    """An angle in degrees within [-180, 180] (a direction: a linear range's 370 degrees is 10)."""
    return math.remainder(math.degrees(rad), 360.0)


def print_reach(rec: dict) -> None:
    """A reach record as text: the arm (3D: its base), the status, each segment, both distances in 3D."""
    dims = len(rec["target"])
    arm = f"{rec['preset']}" + (f" in 3D, on a rotating base of {rec['base_states']} states" if dims == 3 else "")
    print(f"target       {tuple(round(v, 4) for v in rec['target'])}  arm {arm}  method {rec['method']}  seed {rec['seed']}")
    print(f"status       {rec['status']} ({'success' if rec['success'] else 'failure'}): {rec['reason']}")
    names = (["base"] if dims == 3 else []) + [f"segment {k}" for k in range(len(rec['indices']) - (dims == 3))]
    if "joint_positions" in rec:  # an arm from URDF: its joints by name, in the URDF's own convention
        names = rec["joint_names"]
        for name, i, a, j in zip(names, rec["indices"], rec["angles_rad"], rec["joint_positions"]):
            print(f"  {name:<20} state {i:4d}  link angle {degrees(a):8.2f} deg  joint {np.degrees(j):8.2f} deg (URDF)")
    else:
        for name, i, a, j in zip(names, rec["indices"], rec["angles_rad"], rec["joint_rad"]):
            print(f"  {name:<10} state {i:3d}  angle {degrees(a):8.2f} deg  joint {degrees(j):8.2f} deg")
    print(f"end effector {tuple(round(v, 4) for v in rec['end_effector'])}")
    print(f"displacement {rec['displacement']:.4f} from the target{' in 3D' if dims == 3 else ''} "
          f"(the tolerance {rec['tolerance']:.4g} is judged on it)")
    if dims == 3:
        print(f"  in the arm's plane {rec['plane_displacement']:.4f} from the plane point "
              f"{tuple(round(v, 4) for v in rec['plane_target'])} "
              f"{'(across, along the base axis)' if 'frame' in rec else '(horizontal distance, height)'}")
    order = f"; the base's turn and the plane's motion: {rec['base_order']}" if rec.get("base_order") else ""
    print(f"steps        {rec['steps']} ({rec['schedule'] or 'parallel'}{order})")
    print(f"factorizer   similarity {rec['similarity']:.4f} at threshold {rec['threshold']:.4f}, "
          f"{rec['inits']} initializations, {rec['iterations']} iterations")


def read_targets(path: str) -> np.ndarray:
    """Every row of a CSV of targets (header x,y or x,y,z), validated before the first reach (each within
    MAX_TARGET_DISTANCE of the base)."""
    return read_points(path, "targets", (("x", "y"), ("x", "y", "z")), max_abs=MAX_TARGET_DISTANCE)[1]


def check_figures(args: argparse.Namespace, inputs: Sequence[Optional[str]] = ()) -> None:
    """--plot and --animate, before any work: matplotlib installed, a format it writes, the file's folder there,
    not a folder nor an input (a picture that exists is replaced)."""
    from .. import plots

    for option in ("plot", "animate"):
        path = getattr(args, option)
        if path is not None:
            plots.check_picture(path, option, animation=option == "animate")
            check_output(path, option, exists_ok=True, inputs=inputs)
    if args.plot is not None and args.animate is not None and os.path.abspath(args.plot) == os.path.abspath(args.animate):
        raise ValueError(f"animate: {args.animate} is --plot's file too; give each picture its own")


def check_out(path: str, inputs: Sequence[str], force: bool) -> None:
    """--out, before any work (cmlarm.io.files.check_output)."""
    check_output(path, "out", force, inputs)


def _reach_batch(args: argparse.Namespace) -> int:
    if args.point:
        raise ValueError("targets: give either X Y [Z] or --targets FILE, not both")
    if not args.out:
        raise ValueError("out: --targets needs --out FILE.jsonl")
    for option in ("plot", "animate"):
        if getattr(args, option):
            raise ValueError(f"{option}: draws one reach; with --targets, reach one of its rows to draw it")
    check_out(args.out, [args.targets, args.spec, args.scene], args.force)
    data = read_targets(args.targets)
    one, reset = reacher(args, data.shape[1])
    ok = 0
    # complete lines, flushed one by one: an interrupted batch keeps every finished row
    with open_output(args.out, "out", args.force) as fh:
        for row in progress(list(data), f"reach {len(data)} targets", enabled=not args.quiet):
            if not args.chain:
                reset()
            rec = one(row)
            ok += rec["success"]
            fh.write(json.dumps(rec, allow_nan=False) + "\n")
            fh.flush()
    print(f"{ok}/{len(data)} targets reached within tolerance; wrote {args.out}", file=sys.stderr)
    return EXIT_OK if ok == len(data) else EXIT_MISSED


def cmd_reach(args: argparse.Namespace) -> int:
    """Exit status 0 when the target is reached within the tolerance, 1 when not (the record says why)."""
    from .. import plots
    from .pose import cmd_reach_pose, is_pose_request

    if is_pose_request(args):
        return cmd_reach_pose(args)
    if args.targets:
        return _reach_batch(args)
    for option in ("out", "chain", "force"):
        if getattr(args, option) not in (None, False):
            raise ValueError(f"{option}: goes with --targets FILE.csv (a batch); one target's record is printed "
                             "(--json)")
    if len(args.point) not in (2, 3):
        raise ValueError(f"target: give X Y or X Y Z, got {len(args.point)} number{'' if len(args.point) == 1 else 's'}")
    if not np.all(np.isfinite(args.point)):
        raise ValueError(f"target: coordinates must be finite, got {' '.join(map(str, args.point))}")
    if np.max(np.abs(args.point)) > MAX_TARGET_DISTANCE:
        raise ValueError(f"target: is {' '.join(map(str, args.point))}; farther than 1e300 from the base")
    check_figures(args, [args.spec, args.scene])
    one, _ = reacher(args, len(args.point))
    rec = one(np.array(args.point, float))
    if args.json:
        print(json.dumps(rec, allow_nan=False))
    else:
        print_reach(rec)
    meta = plots.metadata(command_line(args.argv))
    for option, draw in (("plot", plots.plot_reach), ("animate", plots.animate_reach)):
        if getattr(args, option):
            draw(rec, rec["lengths"], getattr(args, option), metadata=meta)
            print(f"wrote {getattr(args, option)}", file=sys.stderr)
    return EXIT_OK if rec["success"] else EXIT_MISSED


#: The most ticks `track --plot` / `--animate` draws: their records are kept for the picture (some 5 KB a tick).
MAX_DRAWN_TICKS = 100_000


#: A --circle is made this many ticks at a time, so that a long one is never held whole.
CIRCLE_PIECE = 10_000


def _track_path(args: argparse.Namespace):
    """(the targets of `cmlarm track`, an iterable of points; their count; their coordinates): --path FILE.csv,
    or --circle with --speed and --ticks (made piece by piece)."""
    from ..io import paths

    if (args.path is None) == (args.circle is None):
        raise ValueError("path: give either --path FILE.csv or --circle CX,CY,R[,Z]")
    if args.path is not None:
        if args.speed is not None or args.ticks is not None:
            raise ValueError("speed: --speed and --ticks shape a --circle; a --path file has its own points")
        points = paths.read_path(args.path)
        return points, len(points), points.shape[1]
    center, radius = paths.parse_circle(args.circle)
    speed, ticks = 0.05 if args.speed is None else args.speed, 300 if args.ticks is None else args.ticks
    if ticks > paths.MAX_TICKS:
        raise ValueError(f"ticks: is {ticks}; a path holds at most {paths.MAX_TICKS} ticks")
    first = paths.circle(center, radius, speed=speed, ticks=1)  # every argument checked before the work

    def pieces():
        for start in range(0, ticks, CIRCLE_PIECE):
            yield from paths.circle(center, radius, speed=speed, ticks=min(CIRCLE_PIECE, ticks - start), first=start)

    return pieces(), ticks, first.shape[1]


def _tracker(args: argparse.Namespace, dims: int):
    """(follow targets -> iterator of Track records, the arm's lengths) for the arm of the arguments."""
    from ..records import Track

    if args.deadline is not None and not args.deadline > 0:
        raise ValueError(f"deadline: is {args.deadline}; a tick's budget must be > 0 seconds")
    arm, _ = make_arm(args, dims)
    if dims == 3:
        return (lambda targets: arm.follow(targets, deadline=args.deadline)), arm.controller.arm.lengths
    return (lambda targets: (Track.build(arm, r) for r in arm.follow(targets, deadline=args.deadline))), arm.arm.lengths


def _print_track(figures: dict, tolerance: float) -> None:
    found = ", ".join(f"{name} {count}" for name, count in sorted(figures["search"].items(), key=lambda kv: -kv[1]))
    mean = figures["displacement_mean"]
    print(f"{figures['reached']}/{figures['ticks']} ticks reached within the tolerance {tolerance:.4g}; "
          f"mean displacement {mean:.4f}" + (f" ({mean:.4g})" if mean >= 1e6 else ""))
    print(f"state steps per tick {figures['state_steps_per_tick']:.3f}; ticks with a jump of more than 2 states "
          f"{figures['jump_ticks']}; found by {found}")
    print(f"latency per tick p50 {figures['latency_ms_p50']:.3f} ms, p99 {figures['latency_ms_p99']:.3f} ms, "
          f"max {figures['latency_ms_max']:.2f} ms")


def cmd_track(args: argparse.Namespace) -> int:
    """Exit status 0 when every tick reached within the tolerance, 1 otherwise."""
    from .. import plots
    from ..records.track import TrackFigures
    from .pose import cmd_track_pose, is_pose_request

    if is_pose_request(args):
        return cmd_track_pose(args)
    inputs = [args.path, args.spec, args.scene, args.urdf]
    if args.out is not None:
        check_out(args.out, inputs, args.force)
    check_figures(args, inputs)
    targets, ticks, dims = _track_path(args)
    follow, lengths = _tracker(args, dims)
    drawn = args.plot is not None or args.animate is not None
    if drawn and ticks > MAX_DRAWN_TICKS:
        raise ValueError(f"plot: draws at most {MAX_DRAWN_TICKS} ticks (each tick's record is kept for the picture); "
                         f"this path has {ticks}: draw a part of it, or track it without --plot / --animate")
    figures, dicts = TrackFigures(), []
    with open_output(args.out, "out", args.force) as fh:
        for rec in progress(follow(targets), f"track {ticks} ticks", enabled=not args.quiet, total=ticks):
            figures.add(rec)
            if drawn:
                dicts.append(rec.to_dict())
            if args.out is not None:
                fh.write(rec.to_json() + "\n")
                fh.flush()
    figures = figures.figures()
    if args.json:
        print(json.dumps(figures, allow_nan=False))
    else:
        _print_track(figures, args.tolerance)
    meta = plots.metadata(command_line(args.argv))
    scene = None
    if args.scene is not None:
        from ..scenes.planar import load_scene, scene_to_dict

        scene = scene_to_dict(load_scene(args.scene))
    for option, draw in (("plot", plots.plot_track), ("animate", plots.animate_track)):
        if getattr(args, option):
            draw(dicts, lengths, getattr(args, option), metadata=meta, scene=scene)
            print(f"wrote {getattr(args, option)}", file=sys.stderr)
    if args.out:
        print(f"wrote {args.out}", file=sys.stderr)
    return EXIT_OK if figures["reached"] == figures["ticks"] else EXIT_MISSED
