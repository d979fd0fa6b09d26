"""The 3D arm (Sec. III.E): a planar arm in the plane a rotating base turns to, its CMLs planning in parallel with
the base's circular CML, among spheres and boxes (the turn, the fold) and tick by tick."""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Iterable, Iterator, List, NamedTuple, Optional, Sequence

import numpy as np

from .. import _core
from ..records import Reach, Track
from .controller import BASE_STATES, make_controller
from .obstacles3d import AmongObstacles
from .kinematics import lift, split
from .rotating_base import Aim3D, RotatingBase, aims, base_cml, is_paper
from .spec import SPEC_DEFAULTS, ArmLike, arm_name

@dataclasses.dataclass
class BaseTurn:
    """What the 3D arm adds to a plane reach: its 3D target and outcome, judged on the 3D end effector
    (``Arm3D.reach``), and the rotating base's move: start and final state, final azimuth, the azimuth of
    every step of its plan, its steps and number of states."""

    target: List[float]
    success: bool
    status: str
    reason: str
    end_effector: List[float]
    displacement: float
    plane_target: List[float]
    azimuth_target: float
    start: int
    index: int
    azimuth: float
    path: List[float]
    steps: int
    states: int
    tolerance: Optional[float] = None  #: the 3D tolerance the outcome is judged by (the plane may be asked for less)
    #: How the base's turn and the plane's motion were played: "parallel" (step by step together; no scene),
    #: among obstacles (Arm3D.scene) "turn first" or "move first" (one after the other), "fold first" (the arm
    #: folded toward the axis in the plane it stood in, the turn, then the plane's motion), "held" (none: blocked)
    order: str = "parallel"
    #: "fold first": the configurations of the fold, from the start to the folded one, played before the turn
    fold: Optional[List[List[int]]] = None


class Tick3D(NamedTuple):
    """What one tick of :meth:`Arm3D.tick` did: the target, the base's aim, its start and plan, and the
    plane's TrackResult (the base then stands at ``plan.nodes[-1]``, unless the tick was held); among obstacles,
    how the turn and the plane's motion were played (``order``: BaseTurn.order), why a held tick was held (its
    result is then a tick to where the arm stands: nothing moved), the obstacle of each shape of the plane's scene
    (``which``), and a fold's configurations (``fold``: the tick began at ``fold[0]``; the result's ``start`` is
    the folded configuration it moved on from). A tick among obstacles may run the plane controller's tick more
    than once (a held tick's stand-in), so its tick counter may skip numbers."""

    target: np.ndarray
    aim: Aim3D
    base_start: int
    plan: object  # _core.Plan
    result: object  # _core.TrackResult
    order: str = "parallel"
    held: Optional[str] = None
    which: tuple = ()
    fold: Optional[List[List[int]]] = None  #: "fold first": the fold's configurations, played before the turn


class Arm3D(AmongObstacles):
    """A 2D arm in a plane on a rotating base (Sec. III.E), the base stated generally (:class:`RotatingBase`).

    The base is a circular-coded CML (Eq. 21-24) of ``base_states`` states with its index-to-angle
    dictionary phi_k = 2 pi k / m (a base with a range: the same states on a line over it). Eq. 20 as printed,
    p = x^(rho cos(theta) cos(phi)) y^(rho cos(theta) sin(phi)), puts the same cos(theta) on both axes, which
    cannot be the planar point of a spherical target. We read it as: with rho the distance from the base, phi
    the azimuth and e the elevation, the arm's plane point is (rho cos e, rho sin e) = (sqrt(a^2 + b^2), c):
    the horizontal distance and the height. The FPE target is that point, encoded with the arm's own x, y
    basis; the base turns to the azimuth nearest atan2(b, a). A reach succeeds when the 3D end effector is
    within the tolerance.

    A general base (`base`, a :class:`cmlarm.RotatingBase`: any axis, an origin, a plane at a signed offset from
    the axis, a range) turns to the state nearest the angle at which its plane passes through the target,
    atan2(y, x) - asin(d / rho) in the base's frame (of the two planes, the one with the target on the reference
    side of the axis, u >= 0, unless only the other's point lies within the arm's bounds), and the plane arm
    reaches the target's point in that plane, sqrt(rho^2 - d^2) across the axis. A target nearer the axis than
    |d|, or whose planes the base's range does not hold, is out of reach: the arm aims at the nearest plane
    and the record says why (status out_of_reach). Targets and end effectors are in the frame the base's axis
    and origin are given in. `plane_tolerance` (default: the tolerance) is what the plane arm is asked for.
    """

    def __init__(self, arm: ArmLike = "constrained", base_states: Optional[int] = None, method: str = "resonator",
                 seed: int = 0, d: int = SPEC_DEFAULTS.d, tolerance: Optional[float] = None,
                 base: Optional[RotatingBase] = None, plane_tolerance: Optional[float] = None,
                 start: Optional[Sequence[int]] = None, base_start: int = 0, **settings):
        if base is not None and base_states is not None:
            raise ValueError("base_states: a base (its states among its settings) is given: give the states there")
        if base is None:
            base_states = BASE_STATES if base_states is None else base_states
            if not isinstance(base_states, (int, np.integer)) or isinstance(base_states, bool) or base_states < 2:
                raise ValueError(f"base_states: is {base_states!r}; need an integer >= 2")
            if base_states > 4096:
                raise ValueError(f"base_states: is {base_states}; at most 4096 (a CML's node limit: it keeps n x n tables)")
            base = RotatingBase(states=int(base_states))
        elif isinstance(base, dict):
            base = RotatingBase(**base)
        elif not isinstance(base, _core.RotatingBase):
            raise TypeError(f"base: must be a cmlarm.RotatingBase or a dict of its settings, got {base!r}")
        self.geometry = base
        self.preset = arm_name(arm)
        self.method, self.seed, self.base_states = method, seed, base.states
        if plane_tolerance is not None and not (isinstance(plane_tolerance, (int, float, np.integer, np.floating))
                                                and not isinstance(plane_tolerance, (bool, np.bool_))
                                                and math.isfinite(plane_tolerance) and plane_tolerance > 0):
            raise ValueError(f"plane_tolerance: is {plane_tolerance!r}; must be finite and > 0")
        self.controller = make_controller(arm, method=method, seed=seed, d=d, start=start,
                                          tolerance=plane_tolerance if plane_tolerance is not None else tolerance, **settings)
        self._tolerance = tolerance if tolerance is not None else self.controller.config.tolerance
        self.base = base_cml(base, d, seed + 1)
        #: A turn is at most half the ring's (a range's: all its) states of single steps; twice the states leave
        #: room for the detours a CML of many circular codes takes (at 1,024 states, up to some 60 steps).
        self._base_plan = _core.PlanConfig(max_steps=max(_core.PlanConfig().max_steps, 2 * base.states))
        if not (isinstance(base_start, (int, np.integer)) and 0 <= base_start < base.states):
            raise ValueError(f"base_start: is {base_start!r}; base states are 0..{base.states - 1}")
        self.base_index = self._base_start = int(base_start)
        #: The frame targets and end effectors are in (a reach record's `frame` on a general base).
        self.frame = "the frame the base's axis and origin are given in"
        #: An arm read from URDF: its cmlarm.robots.urdf_arm.UrdfArm (from_urdf sets it).
        self.urdf = None
        self._start = list(self.controller.current)
        self._scene = None

    def _plane_frame(self, phi: float):
        """(origin, u axis, v axis) in 3D of the chain's plane at base angle `phi`."""
        o, u, v = self.geometry.lift(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), float(phi))
        return o, u - o, v - o

    def pose(self, indices, phi: float) -> np.ndarray:
        """(segments + 1, 3): the joints in 3D of the plane arm at `indices` with the base at angle `phi`."""
        return self.geometry.lift(np.asarray(self.controller.arm.joints(list(indices)), float), float(phi))

    @property
    def tolerance(self) -> float:
        """The 3D tolerance (the plane arm's controller may be asked for less: ``plane_tolerance``)."""
        return self._tolerance

    def reset(self) -> None:
        """Back to the start configuration (the base's start state, the arm's start)."""
        self.base_index = self._base_start
        self.controller.set_current(self._start)

    @staticmethod
    def split(target) -> tuple:
        """(azimuth, (horizontal distance, height)) of a 3D target for the paper's base (:func:`cmlarm.arm.kinematics.split`)."""
        return split(target)

    @staticmethod
    def lift(plane_points, azimuth: float) -> np.ndarray:
        """Points (..., 2) of the paper base's vertical plane at `azimuth` to 3D (..., 3) (:func:`cmlarm.arm.kinematics.lift`)."""
        return lift(plane_points, azimuth)

    @staticmethod
    def _target(target) -> np.ndarray:
        try:
            t = np.asarray(target, float)
        except (TypeError, ValueError):
            raise ValueError(f"target: must be three finite coordinates, got {target!r}") from None
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"target: must be three finite coordinates, got {target!r}")
        return t

    def _aim(self, t: np.ndarray) -> Aim3D:
        """The base state and plane point of a target: the first plane through it whose point lies within the
        arm's bounds, else the first (u >= 0); for a target in no plane of the base, the nearest plane."""
        candidates = aims(self.geometry, t, self.base.nearest_node, self.base.node_angles)
        inside = [a for a in candidates if a.in_plane and self.controller.arm.bounds.contains(a.point)]
        return (inside or candidates)[0]

    def _turn(self, aim: Aim3D):
        """The base's plan from where it stands to the aim's state (one that did not arrive is played as far as
        it got, and the reach is then blocked: :meth:`_base_turn`)."""
        return self.base.plan(self.base_index, aim.index, self._base_plan)

    def _base_turn(self, t: np.ndarray, aim: Aim3D, base_start: int, base_plan, result) -> BaseTurn:
        """Moves the base along its plan and judges the plane result in 3D."""
        self.base_index = base_plan.nodes[-1]
        phi = self.base.node_angles
        final_phi = float(phi[self.base_index])
        ee = self.geometry.lift(result.end_effector, final_phi)
        displacement = math.hypot(*(ee - t))
        status, reason, success = str(result.status), result.reason, bool(result.success)
        if not base_plan.arrived:
            status, success = "blocked", False
            reason = (f"the base's CML did not get to state {aim.index} ({aim.azimuth:.4g} rad): {base_plan.reason}; it "
                      f"stopped at {final_phi:.4g} rad, leaving the end effector {displacement:.4g} from the target")
        elif not aim.in_plane:
            status, success = "out_of_reach", False
            reason = (f"{aim.reason}; the base turned to the nearest plane ({final_phi:.4g} rad) and the arm "
                      f"aimed at the target's projection on it, leaving the end effector {displacement:.4g} from "
                      f"the target (in the arm's plane: {result.reason})")
        elif (status == "reached" or (status == "beyond_tolerance" and not is_paper(self.geometry))) \
                and displacement <= self.tolerance:  # a general base's plane was asked for less than the 3D tolerance
            status, success = "reached", True
            reason = (f"the end effector is {displacement:.4g} from the target, within the tolerance {self.tolerance:g}; "
                      f"in the arm's plane: {result.reason}")
        elif status == "reached":
            status, success = "beyond_tolerance", False
            reason = (f"the arm reached its plane point within {result.displacement:.4g}, but the base's nearest "
                      f"state ({final_phi:.4g} rad for {aim.azimuth:.4g}) leaves the end effector {displacement:.4g} "
                      f"from the target, beyond the tolerance {self.tolerance:g}; more base states would close it")
        return BaseTurn(target=[float(v) for v in t], success=success, status=status, reason=reason,
                        end_effector=[float(v) for v in ee], displacement=displacement,
                        plane_target=[float(v) for v in aim.point], azimuth_target=aim.azimuth, start=int(base_start),
                        index=int(self.base_index), azimuth=final_phi, path=[float(phi[n]) for n in base_plan.nodes],
                        steps=base_plan.steps, states=self.base_states, tolerance=self.tolerance)

    def reach(self, target) -> Reach:
        t = self._target(target)
        aim = self._aim(t)
        base_start, base_plan = self.base_index, self._turn(aim)
        # a general base (a URDF arm's) asks its plane for the tolerance less the base's chord, as a tick does;
        # the paper's base keeps the plane's own tolerance (its 3D figures are measured so)
        plane_tol = None if is_paper(self.geometry) else min(self._plane_tolerance(aim), self.controller.config.tolerance)
        which: List[int] = []
        if self._scene is None:
            result, order, held, fold = self.controller.reach(aim.point, tolerance=plane_tol), "parallel", None, None
        else:
            result, order, held, which, fold = self._among(
                base_plan, lambda: self.controller.reach(aim.point, tolerance=plane_tol))
            if result is None:  # nothing could be tried: a reach to where the arm stands carries the hold's record
                result = self._stand_in(lambda p: self.controller.reach(p, tolerance=plane_tol))
        base = self._judged(t, aim, base_start, base_plan, result, order, held, which, fold)
        rec = Reach.build(self.controller, result, self.preset, self.method, self.seed, base=base)
        if self._scene is not None:
            rec.settings["scene"] = self._scene.to_dict()
        if not is_paper(self.geometry):  # a general base: its geometry, to recompute the 3D end effector
            rec.settings["base"] = self.geometry.to_dict()
            rec.frame = self.frame
        if self.urdf is not None:
            rec.joint_names = list(self.urdf.joint_names)
            rec.joint_positions = self.urdf.joint_positions(rec.angles_rad)
        return rec

    def _judged(self, t: np.ndarray, aim: Aim3D, base_start: int, base_plan, result, order: str,
                held: Optional[str], which, fold=None) -> BaseTurn:
        """The BaseTurn of a reach or tick (:meth:`_base_turn`), its order (and fold), its reasons naming the
        scene's obstacles; a held one stands where it started (the base too), blocked, saying why."""
        base = self._base_turn(t, aim, base_start, base_plan, result)
        base.order, base.fold = order, fold
        if which:  # the plane's reason names the plane's shapes: name the scene's
            base.reason = self._named(base.reason, list(which))
        if held is not None:
            self.base_index = base_start
            phi = float(self.base.node_angles[base_start])
            ee = self.geometry.lift(self.controller.arm.end_effector(list(result.start)), phi)
            base.status, base.success, base.index, base.azimuth, base.path, base.steps = \
                "blocked", False, base_start, phi, [phi], 0
            base.end_effector = [float(v) for v in ee]
            base.displacement = math.hypot(*(ee - t))
            base.reason = f"{held}; nothing moved"
        return base

    def _plane_tolerance(self, aim: Aim3D) -> float:
        """What a tick asks of the plane so that the 3D end effector is within the tolerance whenever the plane
        is: the tolerance less the chord 2 rho sin(|dphi| / 2) that the base's discrete angle leaves at the
        target's distance rho from the axis (rho = hypot(u, d): for the paper's base the horizontal distance u)."""
        tol = self.tolerance
        rho = math.hypot(aim.point[0] + self.geometry.shoulder[0], self.geometry.offset)
        chord = 2 * rho * abs(math.sin((aim.angle - aim.azimuth) / 2))
        return tol - chord if chord < tol else tol

    def tick(self, target, deadline: Optional[float] = None) -> Tick3D:
        """The tracking tick without its record (a controller of many arms, such as :class:`cmlarm.legged.quadruped.CmlLegs`,
        ticks so): the base turns to the state nearest the target's azimuth, and the plane is tracked within
        what leaves the 3D end effector within the tolerance (:meth:`_plane_tolerance`). Among obstacles
        (:attr:`scene`) the tick keeps every pose clear as a reach does: the plane tracked in the plane the base
        turns to, the turn checked with the arm as it stands, played after the plane's motion when only that
        order is clear, else held (nothing moves)."""
        t = self._target(target)
        aim = self._aim(t)
        base_start, base_plan = self.base_index, self._turn(aim)
        tol = self._plane_tolerance(aim)
        if self._scene is None:
            result = self.controller.track(aim.point, deadline=deadline, tolerance=tol)
            self.base_index = base_plan.nodes[-1]
            return Tick3D(t, aim, base_start, base_plan, result)
        result, order, held, which, fold = self._among(
            base_plan, lambda: self.controller.track(aim.point, deadline=deadline, tolerance=tol))
        if held is not None:  # nothing moved: a tick to where the arm stands is its result (not the plan refused)
            result = self._stand_in(lambda p: self.controller.track(p, tolerance=tol))
        self.base_index = base_start if held is not None else base_plan.nodes[-1]
        return Tick3D(t, aim, base_start, base_plan, result, order, held, tuple(which), fold)

    def track(self, target, deadline: Optional[float] = None) -> Track:
        """One control tick (:meth:`tick`) and its record; the record's latency is the whole tick's."""
        started = time.perf_counter()
        tick = self.tick(target, deadline)
        base = self._judged(tick.target, tick.aim, tick.base_start, tick.plan, tick.result, tick.order, tick.held,
                            tick.which, tick.fold)
        rec = Track.build(self.controller, tick.result, base=base, latency_s=time.perf_counter() - started)
        if self._scene is not None:
            rec.settings = {"scene": self._scene.to_dict()}
        if not is_paper(self.geometry):
            rec.frame = self.frame
        if self.urdf is not None:
            rec.joint_names = list(self.urdf.joint_names)
            rec.joint_positions = self.urdf.joint_positions(rec.angles_rad)
        return rec

    def follow(self, targets: Iterable, deadline: Optional[float] = None) -> Iterator[Track]:
        """One tick per target of an iterable (a generator included), each asked for when its tick runs. A bad
        target raises ValueError naming its tick and ends the path; the arm stays where it was. A bad
        deadline is refused here, before the first tick."""
        if deadline is not None and not (isinstance(deadline, (int, float)) and not isinstance(deadline, bool) and deadline > 0):
            raise ValueError(f"deadline: is {deadline!r}; a tick's budget must be > 0 seconds")

        def ticks():
            for tick, target in enumerate(targets):
                try:
                    t = self._target(target)
                except ValueError as err:
                    raise ValueError(f"tick {tick}: {err}") from None
                yield self.track(t, deadline=deadline)

        return ticks()
