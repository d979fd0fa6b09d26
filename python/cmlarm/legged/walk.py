"""A walk: a CPG's foot targets (:mod:`cmlarm.legged.cpg`), a leg controller (:mod:`cmlarm.legged.quadruped`: the twelve CMLs or
the closed-form IK) and, with ``sim="pybullet"``, the A1 in PyBullet (:mod:`cmlarm.legged.simulation`); one JSON-able
record per control tick, and a summary of a walk's records.

A walk starts with the legs at a configuration of the CPG's first foot targets (the CMLs: a full reach per leg,
not a tick) and, in the simulator, the robot settling on them for `settle_s` seconds; its ticks then run at
`control_hz`, the CPG and the physics stepping at `physics_hz` between them. A simulated walk has fallen when
the trunk's roll or pitch passes 30 degrees or its height drops below 0.15 m (:data:`FALL`).
"""

from __future__ import annotations

import dataclasses
import gc
import math
import time
from typing import Dict, Iterator, Optional, Sequence

import numpy as np

from .cpg import LEGS, Cpg, CpgConfig, cpg_step_bound, name_in, number
from .quadruped import CONTROLLERS, check_block, legs

SIMS = ("pybullet", "kinematic")
# The limits of a walk, checked before any work (docs/guide/walking.md#limits). A walk's time grows with its control
# ticks (some 1-3 ms each with its record, the CMLs' or the closed form's, on a loaded 2-core machine) and its
# physics steps (PyBullet's and the CPG's Euler step, some 0.3 ms together); the command line holds every record
# (some 4 KB each in Python) to summarize and plot.
#: The longest walk, seconds: an hour (the evidence walks 10 s; an hour at 500 Hz would be 1.8 million ticks, over
#: MAX_TICKS: a long walk takes a lower control rate).
MAX_SECONDS = 3600.0
#: The fastest control rate, Hz: 20 times the default 500 Hz; a CML tick of 0.5 ms keeps up with 2 kHz at most.
MAX_CONTROL_HZ = 10_000.0
#: The fastest physics (and CPG) rate, Hz: a step of 0.1 ms, 20 times the default 500 Hz (PyBullet's own is 240 Hz).
MAX_PHYSICS_HZ = 10_000.0
#: The most control ticks of one controller's walk: 10 minutes at 500 Hz; the command line's 300,000 records of
#: some 4 KB are 1.2 GB per controller, and at 1-3 ms a tick 5-15 minutes.
MAX_TICKS = 300_000
#: The most physics (and CPG) steps of one controller's walk, settling included: 5 minutes at 10 kHz, at some 0.3 ms
#: a step some 15 minutes (at 500 Hz MAX_TICKS binds first: its 10 minutes are 300,000 steps).
MAX_STEPS = 3_000_000
#: The longest settling before a walk, seconds: 20 times the default 0.5 s.
MAX_SETTLE_S = 10.0
#: The slowest motors' low-pass, seconds: a time constant beyond a second holds the feet still through a stride.
MAX_SMOOTH_S = 1.0
#: The fastest video, frames a second: a GIF's frame lasts a whole number of hundredths of a second.
MAX_VIDEO_FPS = 100.0
#: The most video frames of one walk (320 x 240 RGB, 230 KB each, held in memory until the GIF is written): two
#: minutes at 25 frames a second, 690 MB per controller.
MAX_FRAMES = 3000
#: The motors' low-pass (seconds): a CML's joint targets move in state steps, which at 500 Hz jolt the feet (a 10 s
#: trot without it: 0.87 of the closed form's distance; with 2 ms, 0.99: tuning runs, seed 0). Both controllers get it.
SMOOTH_S = 0.002
#: A fall: |roll| or |pitch| beyond 30 degrees, or the trunk below 0.15 m.
FALL = {"tilt_rad": math.radians(30.0), "height_m": 0.15}


@dataclasses.dataclass(frozen=True)
class Block:
    """A leg's link whose states outside [low, high] radians are blocked from time `at` (seconds) on
    (:meth:`cmlarm.legged.quadruped.CmlLegs.block_link`)."""

    leg: str
    link: str
    low: float
    high: float
    at: float

    @staticmethod
    def parse(text: str, at: float) -> "Block":
        """``LEG:LINK:LOW:HIGH`` (``FR:lower:-1.0:-0.7``) at `at` seconds; ValueError naming what is wrong."""
        parts = text.split(":") if isinstance(text, str) else []
        if len(parts) != 4 or not all(p.strip() for p in parts):
            raise ValueError(f"block: is {text!r}; use LEG:LINK:LOW:HIGH, e.g. FR:lower:-1.0:-0.7 (radians)")
        try:
            low, high = float(parts[2]), float(parts[3])
        except ValueError:
            raise ValueError(f"block: is {text!r}; LOW and HIGH must be numbers (radians)") from None
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(f"block: is {text!r}; LOW and HIGH must be finite radians, LOW < HIGH")
        at = number(at, "block-at", closed=True, unit=" s")
        return Block(parts[0].strip().upper(), parts[1].strip(), low, high, at)


def _duration(seconds: float, control_hz: float) -> tuple:
    """(seconds, control_hz) as floats within :data:`MAX_SECONDS` and :data:`MAX_CONTROL_HZ`, or ValueError."""
    return (number(seconds, "seconds", high=MAX_SECONDS, unit=" s"),
            number(control_hz, "control_hz", high=MAX_CONTROL_HZ, unit=" Hz"))


def _check(seconds: float, control_hz: float, physics_hz: float, sim: str, settle_s: float, smooth_s: float,
           cpg: CpgConfig, block: Optional[Block]) -> int:
    """The physics steps per control tick, or ValueError naming the bad argument."""
    seconds, control_hz = _duration(seconds, control_hz)
    physics_hz = number(physics_hz, "physics_hz", high=MAX_PHYSICS_HZ, unit=" Hz")
    name_in(sim, "sim", SIMS)
    settle_s = number(settle_s, "settle_s", closed=True, high=MAX_SETTLE_S, unit=" s")
    number(smooth_s, "smooth_s", closed=True, high=MAX_SMOOTH_S, unit=" s")
    substeps = _steps(seconds, control_hz, physics_hz, settle_s)
    if not isinstance(cpg, CpgConfig):
        raise ValueError(f"cpg: is {cpg!r}; must be a CpgConfig")
    cpg.check()
    cpg_step_bound(cpg, 1.0 / physics_hz, "physics_hz")
    if block is not None:
        if not isinstance(block, Block):
            raise ValueError(f"block: is {block!r}; must be a Block (or None)")
        check_block(LEGS, block.leg, block.link, block.low, block.high)  # the names and the numbers, before the legs
        if not number(block.at, "block-at", closed=True, unit=" s") < seconds:
            raise ValueError(f"block-at: is {block.at!r}; must be within the walk, 0 <= at < {seconds:g} seconds")
    return substeps


def _steps(seconds: float, control_hz: float, physics_hz: float, settle_s: float) -> int:
    """The physics steps per control tick, the walk's ticks and steps within MAX_TICKS and MAX_STEPS."""
    substeps = physics_hz / control_hz
    if physics_hz < control_hz or abs(substeps - round(substeps)) > 1e-9:
        raise ValueError(f"physics_hz: is {physics_hz:g} Hz; must be a whole multiple of control_hz, {control_hz:g} Hz")
    ticks = int(round(seconds * control_hz))
    if ticks < 1:
        raise ValueError(f"seconds: is {seconds:g}; shorter than one control tick at {control_hz:g} Hz")
    if ticks > MAX_TICKS:
        raise ValueError(f"seconds: {seconds:g} s at {control_hz:g} Hz is {ticks:,} control ticks; at most "
                         f"{MAX_TICKS:,} (a shorter walk or a lower control_hz)")
    if (ticks + settle_s * control_hz) * round(substeps) > MAX_STEPS:
        raise ValueError(f"physics_hz: {seconds + settle_s:g} s at {physics_hz:g} Hz (settling included) is more than "
                         f"{MAX_STEPS:,} physics steps (a shorter walk or a lower physics_hz)")
    return int(round(substeps))


def check_video(seconds: float, control_hz: float, video_fps: float, name: Optional[str] = "frames") -> None:
    """ValueError naming video_fps when it is not a rate (> 0, at most :data:`MAX_VIDEO_FPS`), or naming `name`
    (None: no video) when the walk's video would hold more than :data:`MAX_FRAMES` frames."""
    seconds, control_hz = _duration(seconds, control_hz)
    number(video_fps, "video_fps", high=MAX_VIDEO_FPS, unit=" fps")
    if name is None:
        return
    every = frame_every(control_hz, video_fps)
    frames = int(round(seconds * control_hz)) // every + 1
    if frames > MAX_FRAMES:
        raise ValueError(f"{name}: {seconds:g} s at {control_hz / every:g} frames a second is {frames:,} frames; at most {MAX_FRAMES:,} (230 KB each, in memory): a shorter walk")


def walk(controller: str = "cml", cpg: CpgConfig = CpgConfig(), seconds: float = 10.0, sim: str = "pybullet",
         control_hz: float = 500.0, physics_hz: float = 500.0, seed: int = 0, block: Optional[Block] = None,
         settle_s: float = 0.5, smooth_s: float = SMOOTH_S, frames: Optional[list] = None, video_fps: float = 25.0,
         gc_off: bool = False, **settings) -> Iterator[dict]:
    """The records of one walk, a control tick each (keys: :func:`record`'s). Every argument is checked, the
    leg controller built and a block's range tried before this returns (the walk runs as it is iterated).
    The motors are given the joint targets through a first-order low-pass of time constant `smooth_s` (0:
    none), whichever the controller. `frames`, a list, receives the simulator's frames at `video_fps` (or the
    nearest rate that divides the control rate: :func:`frame_every`); `gc_off` turns Python's garbage
    collector off until the walk ends (a collection inside a tick stalls it for 50-110 ms; the collector is off
    for the whole process meanwhile); `settings` go to the leg controller (tolerance, deadline, d, states, ...)."""
    substeps = _check(seconds, control_hz, physics_hz, sim, settle_s, smooth_s, cpg, block)
    name_in(controller, "controller", CONTROLLERS)
    if frames is not None and not isinstance(frames, list):
        raise ValueError(f"frames: is {type(frames).__name__}; must be a list (or None)")
    check_video(seconds, control_hz, video_fps, "frames" if frames is not None else None)
    if not isinstance(gc_off, bool):
        raise ValueError(f"gc_off: is {gc_off!r}; must be True or False")
    if sim == "pybullet":
        from .simulation import require_pybullet

        require_pybullet()
    ctl = legs(controller, seed=seed, **settings)
    if block is not None:  # its leg, link and range checked before the walk, not at its time
        ctl.check_link(block.leg, block.link, block.low, block.high)
    return _walk(ctl, cpg, seconds, sim, control_hz, physics_hz, substeps, block, settle_s, smooth_s, frames,
                 video_fps, gc_off)


def frame_every(control_hz: float, video_fps: float) -> int:
    """The control ticks between two video frames: the video's rate is control_hz / this."""
    return max(1, int(round(control_hz / video_fps)))


def _walk(ctl, cpg: CpgConfig, seconds: float, sim: str, control_hz: float, physics_hz: float, substeps: int,
          block: Optional[Block], settle_s: float, smooth_s: float, frames: Optional[list], video_fps: float,
          gc_off: bool) -> Iterator[dict]:
    gain = 1.0 / (1.0 + smooth_s * control_hz)  # the low-pass's share of a new target per control tick
    network = Cpg(cpg)
    start = ctl.stand(network.foot_targets())
    world = None
    if sim == "pybullet":
        from .simulation import A1World

        world = A1World(ctl.joint_names, physics_hz)
    collecting = gc_off and gc.isenabled()
    if collecting:
        gc.collect()
        gc.disable()
    try:
        command = np.array(start.joint_targets)
        if world is not None:
            world.reset(command)
            world.step(int(round(settle_s * physics_hz)))
            origin = world.trunk()[0]
        every = frame_every(control_hz, video_fps) if frames is not None else 0
        blocked = None
        for n in range(int(round(seconds * control_hz))):
            just = None
            if block is not None and blocked is None and network.t >= block.at - 1e-12:
                began = time.perf_counter()
                blocked = ctl.block_link(block.leg, block.link, block.low, block.high)
                just = (blocked, time.perf_counter() - began)
            for _ in range(substeps):
                network.step(1.0 / physics_hz)
            feet = network.foot_targets()
            tick = ctl.tick(feet)
            body = rpy = achieved = None
            command = command + gain * (np.array(tick.joint_targets) - command)
            if world is not None:
                world.command(command)
                world.step(substeps)
                pos, angles, _ = world.trunk()
                body, rpy = (pos - np.array([origin[0], origin[1], 0.0])).tolist(), angles.tolist()
                achieved = [ctl.hips.to_hip(leg, f).tolist() for leg, f in zip(LEGS, world.feet())]
                if every and n % every == 0:
                    frames.append(world.frame())
            yield record(ctl.name, network, feet, tick, command, body, rpy, achieved, sim, just)
    finally:
        if collecting:
            gc.enable()
        if world is not None:
            world.close()


def record(controller: str, network: Cpg, feet: np.ndarray, tick, command, body, rpy, achieved, sim: str,
           blocked: Optional[tuple]) -> dict:
    """One control tick as a JSON-able dict: the issue's keys and the walk's own."""
    rec = {
        "controller": controller,
        "sim": sim,
        "t": float(network.t),
        "phases": [float(v) for v in network.theta],
        "amplitudes": [float(v) for v in network.r],
        "swing": [bool(v) for v in network.swing],
        "foot_targets": [[float(v) for v in f] for f in feet],
        "indices": tick.indices,
        "joint_targets": [float(v) for v in tick.joint_targets],
        "joint_commands": [float(v) for v in command],
        "foot_error": tick.foot_error,
        "foot_commanded": [[float(v) for v in f] for f in tick.feet],
        "foot_positions": achieved,
        "body_position": body,
        "body_rpy": rpy,
        "statuses": tick.statuses,
        "latency_s": float(tick.latency_s),
    }
    if blocked is not None:  # the tick a block took effect: the states it blocked, the seconds it took (between ticks)
        rec["blocked_states"], rec["block_s"] = int(blocked[0]), float(blocked[1])
    return rec


def fell(rec: dict) -> bool:
    """Whether a simulated tick's trunk is past :data:`FALL` (a kinematic tick never is)."""
    if rec["body_rpy"] is None:
        return False
    roll, pitch, _ = rec["body_rpy"]
    return abs(roll) > FALL["tilt_rad"] or abs(pitch) > FALL["tilt_rad"] or rec["body_position"][2] < FALL["height_m"]


def summary(records: Sequence[dict]) -> dict:
    """A walk's figures (one controller's records): distance, tilt, height, fall, foot error, tick time."""
    if not records:
        raise ValueError("summary: no records")
    err = np.array([r["foot_error"] for r in records])
    lat = np.array([r["latency_s"] for r in records])
    statuses: Dict[str, int] = {}
    for r in records:
        for s in r["statuses"]:
            statuses[s] = statuses.get(s, 0) + 1
    out = {
        "controller": records[0]["controller"], "sim": records[0]["sim"], "ticks": len(records),
        "seconds": float(records[-1]["t"] - records[0]["t"] + (records[1]["t"] - records[0]["t"] if len(records) > 1 else 0)),
        "foot_error_p50_m": float(np.percentile(err, 50)), "foot_error_p95_m": float(np.percentile(err, 95)),
        "foot_error_max_m": float(err.max()),
        "latency_p50_s": float(np.percentile(lat, 50)), "latency_p99_s": float(np.percentile(lat, 99)),
        "latency_max_s": float(lat.max()), "statuses": statuses,
    }
    if records[0]["body_position"] is not None:
        pos = np.array([r["body_position"] for r in records])
        rpy = np.array([r["body_rpy"] for r in records])
        falls = [r["t"] for r in records if fell(r)]
        achieved = np.array([r["foot_positions"] for r in records])
        targets = np.array([r["foot_targets"] for r in records])
        out.update({
            "distance_m": float(pos[-1, 0] - pos[0, 0]), "speed_m_s": float((pos[-1, 0] - pos[0, 0]) / out["seconds"]),
            "lateral_drift_m": float(pos[-1, 1] - pos[0, 1]),
            "max_roll_deg": float(np.degrees(np.abs(rpy[:, 0]).max())),
            "max_pitch_deg": float(np.degrees(np.abs(rpy[:, 1]).max())),
            "min_height_m": float(pos[:, 2].min()), "fell": bool(falls), "fell_at_s": falls[0] if falls else None,
            # the simulated feet against their targets, in the hip frames (stance feet stop on the ground)
            "foot_tracking_p95_m": float(np.percentile(np.linalg.norm(achieved - targets, axis=2), 95)),
        })
    return out


def compare(summaries: Sequence[dict]) -> dict:
    """The CMLs' figures against the closed form's of the same run: the distance ratio, the tick times."""
    by = {s["controller"]: s for s in summaries}
    if "cml" not in by or "closed-form" not in by:
        return {}
    c, b = by["cml"], by["closed-form"]
    out = {"latency_p99_ratio": c["latency_p99_s"] / b["latency_p99_s"]}
    if "distance_m" in c and b["distance_m"] != 0 and not c["fell"] and not b["fell"]:  # a fall's distance means nothing
        out["distance_ratio"] = c["distance_m"] / b["distance_m"]
    return out
