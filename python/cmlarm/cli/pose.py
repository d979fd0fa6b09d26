"""The pose commands of the ``cmlarm`` command line: ``reach X Y Z --quat QX QY QZ QW`` (or ``--rpy R P Y``) and
``track --path FILE.csv`` (header t,x,y,z,qx,qy,qz,qw) for an arm that reaches poses (``--robot ur5``, or
``--urdf FILE --tip LINK`` of the UR family: docs/guide/pose.md)."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from ..io.csvfile import read_points
from ..io.files import check_output, open_output
from ..io.progress import progress
from .options import EXIT_MISSED, EXIT_OK, MAX_TARGET_DISTANCE


def pose_options(parser: argparse.ArgumentParser) -> None:
    """The orientation of a pose target and its tolerance (reach); the tolerance only (track)."""
    if parser.prog.endswith("reach"):
        group = parser.add_argument_group("a pose: the tool's orientation too (--robot ur5, or --urdf of the UR family)")
        group.add_argument("--quat", type=float, nargs=4, metavar=("QX", "QY", "QZ", "QW"),
                           help="the tool's orientation as a quaternion (x, y, z, w), in the root link's frame")
        group.add_argument("--rpy", type=float, nargs=3, metavar=("R", "P", "Y"),
                           help="or as roll, pitch, yaw (radians, about the fixed x, y, z axes: a URDF's rpy)")
    else:
        group = parser.add_argument_group("a pose path (--robot ur5, or --urdf of the UR family)")
    group.add_argument("--angle-tolerance", type=float, metavar="DEG",
                       help="the orientation's tolerance in degrees (default 0.5; --tolerance is the position's, "
                            "default 0.001 m for a pose)")


def is_pose_request(args: argparse.Namespace) -> bool:
    """Does the command ask for poses: an orientation given, or a pose model named?"""
    from ..robots.models import MODELS

    named = args.robot in MODELS and MODELS[args.robot].pose_tip is not None
    return bool(getattr(args, "quat", None) or getattr(args, "rpy", None) or named
                or getattr(args, "angle_tolerance", None) is not None)


def _pose_arm(args: argparse.Namespace):
    """The PoseArm of the options (a pose model, or --urdf --tip of the UR family), its tolerances set."""
    from ..robots.models import MODELS, model, robot
    from ..robots.pose_arm import ORIENTATION_TOLERANCE_DEG, POSITION_TOLERANCE, pose_arm

    for option in ("scene", "lock", "spacing"):
        if getattr(args, option, None):
            raise ValueError(f"{option.replace('_', '-')}: a pose arm takes no --{option} (yet): its wrist's two joints "
                             "are the pose's")
    angle = ORIENTATION_TOLERANCE_DEG if args.angle_tolerance is None else args.angle_tolerance
    tol = POSITION_TOLERANCE if args.tolerance is None else args.tolerance
    for name, v in (("tolerance", tol), ("angle-tolerance", angle)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: is {v}; must be finite and > 0")
    settings = {k: v for k, v in (("seed", args.seed), ("d", args.d), ("base_states", args.base_states),
                                  ("states", args.states)) if v is not None}
    settings.update(method=args.method, tolerance=tol, angle_tolerance=angle)
    if args.robot:
        m = model(args.robot)
        if m.pose_tip is None:
            poses = ", ".join(n for n, x in MODELS.items() if x.pose_tip is not None)
            raise ValueError(f"robot: '{args.robot}' reaches positions only: its wrist "
                             f"({', '.join(n for n, _ in m.lock) or 'none'}) is locked, so it cannot turn the tool about "
                             f"every axis; the pose models: {poses}")
        return robot(args.robot, **settings)
    if not (args.urdf and args.tip):
        raise ValueError("robot: a pose needs --robot NAME (a pose model) or --urdf FILE --tip LINK")
    return pose_arm(args.urdf, args.tip, **settings)


def _orientation(args: argparse.Namespace):
    from ..arm.kinematics import quaternion_matrix, rpy_matrix

    if args.quat and args.rpy:
        raise ValueError("orientation: give either --quat QX QY QZ QW or --rpy R P Y, not both")
    if not (args.quat or args.rpy):
        raise ValueError(f"orientation: '{args.robot or args.tip}' reaches poses: give the tool's orientation, --quat QX "
                         "QY QZ QW or --rpy R P Y")
    if args.rpy:
        if not all(math.isfinite(v) for v in args.rpy):
            raise ValueError(f"rpy: must be three finite numbers (radians), got {' '.join(map(str, args.rpy))}")
        return rpy_matrix(args.rpy)
    return quaternion_matrix(args.quat)


def print_pose(rec: dict) -> None:
    """A pose record as text: the target, the status, each joint, the errors, the factorization."""
    print(f"target       position {tuple(round(v, 5) for v in rec['target_position'])}  orientation (x, y, z, w) "
          f"{tuple(round(v, 5) for v in rec['target_orientation'])}")
    print(f"arm          {rec['robot']} (tool '{rec['tip']}')  method {rec['method']}  seed {rec['seed']}")
    print(f"status       {rec['status']} ({'success' if rec['success'] else 'failure'}): {rec['reason']}")
    for name, state, q, steps in zip(rec["joint_names"], rec["states"], rec["joint_positions"], rec["steps"]):
        print(f"  {name:<22} joint {np.degrees(q):9.4f} deg (URDF)  CML state {state:5d}, {steps} steps")
    print(f"error        {rec['position_error'] * 1e3:.4g} mm, {rec['orientation_error_deg']:.3g} deg (tolerance "
          f"{rec['position_tolerance'] * 1e3:g} mm, {rec['orientation_tolerance_deg']:g} deg); by the factorization "
          f"alone {rec['factorized_position_error'] * 1e3:.4g} mm")
    branch = ", ".join(f"{k} {v}" for k, v in rec["branch"].items())
    print(f"factorizer   branch {branch} ({rec['branches_tried']} tried), {len(rec['levels'])} levels, "
          f"{rec['iterations']} iterations, {rec['solve_s'] * 1e3:.2f} ms")


def cmd_reach_pose(args: argparse.Namespace) -> int:
    """`cmlarm reach X Y Z --quat ...`: exit 0 when the pose is reached within both tolerances, 1 when not."""
    if args.targets:
        raise ValueError("targets: a batch of poses is `cmlarm track --path FILE.csv` (header t,x,y,z,qx,qy,qz,qw) "
                         "or cmlarm.robots.pose_arm in Python")
    for option in ("plot", "animate", "out", "chain", "force"):
        if getattr(args, option) not in (None, False):
            raise ValueError(f"{option}: a pose reach prints its record (--json); --{option} draws or writes points' reaches")
    if len(args.point) != 3 or not np.all(np.isfinite(args.point)) or np.max(np.abs(args.point)) > MAX_TARGET_DISTANCE:
        raise ValueError(f"target: a pose's position is X Y Z (three finite numbers), got {' '.join(map(str, args.point))}")
    r = _orientation(args)
    arm = _pose_arm(args)
    rec = arm.reach_pose(args.point, r).to_dict()
    if args.json:
        print(json.dumps(rec, allow_nan=False))
    else:
        print_pose(rec)
    return EXIT_OK if rec["success"] else EXIT_MISSED


#: A pose path's header.
POSE_HEADER = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")


def read_pose_path(path: str) -> np.ndarray:
    """The rows (ticks, 7) of a pose path file (header t,x,y,z,qx,qy,qz,qw, t increasing), checked whole."""
    from ..arm.kinematics import quaternion_matrix

    _, rows, lines = read_points(path, "path", (POSE_HEADER,), max_abs=MAX_TARGET_DISTANCE)
    steps = np.diff(rows[:, 0])
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        raise ValueError(f"path: {path} line {lines[i]}: t must increase from row to row")
    for row, line in zip(rows, lines):
        try:
            quaternion_matrix(row[4:])
        except ValueError as err:
            raise ValueError(f"path: {path} line {line}: {err}") from None
    return rows[:, 1:]


def cmd_track_pose(args: argparse.Namespace) -> int:
    """`cmlarm track --path FILE.csv` of poses: exit 0 when every tick is within both tolerances, 1 otherwise."""
    if args.circle is not None or args.path is None:
        raise ValueError("path: a pose path is --path FILE.csv with header t,x,y,z,qx,qy,qz,qw")
    for option in ("plot", "animate"):
        if getattr(args, option):
            raise ValueError(f"{option}: draws points' paths; a pose path's record is --out FILE.jsonl")
    if args.deadline is not None and not (math.isfinite(args.deadline) and 0 < args.deadline <= 1e6):
        raise ValueError(f"deadline: is {args.deadline}; a tick's budget must be > 0 seconds (at most 1e6)")
    if args.out is not None:  # the output checked before any work, as every command's is
        check_output(args.out, "out", args.force, [args.path, args.urdf])
    rows = read_pose_path(args.path)
    arm = _pose_arm(args)
    reached, lat, flips, prev = 0, [], 0, None
    with open_output(args.out, "out", args.force) as fh:
        for row in progress(list(rows), f"track {len(rows)} poses", enabled=not args.quiet):
            rec = arm.track_pose(row[:3], row[3:], deadline=args.deadline)
            reached += rec.success
            lat.append(rec.latency_s)
            q = np.array(rec.joint_positions)  # a flip: a joint turning more than a quarter turn in one tick
            flips += prev is not None and float(np.max(np.abs(q - prev))) > math.pi / 2
            prev = q
            if args.out is not None:
                fh.write(rec.to_json() + "\n")
                fh.flush()
    lat = np.array(lat) * 1e3
    figures = {"ticks": len(rows), "reached": int(reached), "branch_flips": int(flips),
               "latency_ms_p50": float(np.median(lat)), "latency_ms_p99": float(np.percentile(lat, 99)),
               "latency_ms_max": float(lat.max())}
    if args.json:
        print(json.dumps(figures, allow_nan=False))
    else:
        print(f"{reached}/{len(rows)} ticks within {arm.tolerance * 1e3:g} mm and {arm.angle_tolerance:g} deg; branch flips "
              f"{flips}; latency per tick p50 {figures['latency_ms_p50']:.3f} ms, p99 {figures['latency_ms_p99']:.3f} ms, "
              f"max {figures['latency_ms_max']:.2f} ms")
    if args.out:
        print(f"wrote {args.out}", file=sys.stderr)
    return EXIT_OK if reached == len(rows) else EXIT_MISSED
