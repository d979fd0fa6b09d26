"""The 3D arm among spheres and boxes (:attr:`Arm3D.scene`): the plane's scene at each base angle, the base's
turn with the arm as it stands checked by samples, the orders tried (turn first, move first, fold first) and the
hold that names the obstacle. :class:`cmlarm.Arm3D` takes these from :class:`AmongObstacles`."""

from __future__ import annotations

import math
import re
from typing import Callable, List, Optional, Sequence

import numpy as np

from .. import _core
from ..scenes.spatial import Sphere

#: Where a fold puts the hand (:meth:`Arm3D._fold`): over the base's axis at these shares of the arm's reach,
#: tried in turn (higher first: the straighter the arm, the nearer the axis its joints).
FOLD_HEIGHTS = (0.9, 0.6, 0.3)


class AmongObstacles:
    """The 3D arm's part among obstacles; it uses the arm's ``controller`` (the plane's), ``geometry`` (the
    base), ``base`` (its CML) and ``pose``."""

    @property
    def scene(self):
        """The spheres and boxes about the arm (:class:`cmlarm.Scene3D`), or None. A reach then keeps every pose
        clear: the plane arm's configurations and motions are checked in the plane the base turns to (each
        obstacle a shape of that plane's scene, :meth:`cmlarm.Scene3D.plane_scene`), and the base's turn with the
        arm as it stands, sampled so that no point moves more than sample_step (the link radius, at least 1/1000 of the
        reach) between checks; when that turn
        touches an obstacle, the arm moves first (in its plane as it stands) and turns after, if that is clear; else
        the reach is blocked and nothing moves. Ticks (:meth:`tick`) do not take a scene yet."""
        return self._scene

    @scene.setter
    def scene(self, scene) -> None:
        from ..scenes.spatial import Scene3D

        if scene is not None and not isinstance(scene, Scene3D):
            extra = "; a cmlarm.Scene is a planar arm's (circles and boxes)" if isinstance(scene, _core.Scene) else ""
            raise TypeError(f"scene: a 3D arm takes a cmlarm.Scene3D (spheres, boxes) or None, got {type(scene).__name__}{extra}")
        self._scene = scene if scene is not None and scene.obstacles else None

    def _turn_contact(self, indices, path: Sequence[float]) -> Optional[tuple]:
        """(obstacle, angle) of the first contact of the base's turn along `path` (angles, neighbouring states)
        with the arm standing at `indices`, sampled so that no point moves more than `_core.sample_step` between
        checks (a point at rho from the axis moves rho x the turn); None when clear."""
        axis = np.asarray(self.geometry.axis, float)
        axis = axis / np.linalg.norm(axis)
        origin = np.asarray(self.geometry.origin, float)
        r = _core.sample_step(self._scene.link_radius, float(np.sum(self.controller.arm.lengths)))
        for k, phi in enumerate(path):
            p = self.pose(indices, phi)
            hit = self._scene.first_contact(p)
            if hit >= 0:
                return hit, float(phi)
            if k + 1 == len(path):
                break
            w = p - origin
            rho = float(np.max(np.linalg.norm(w - np.outer(w @ axis, axis), axis=1)))
            turn = path[k + 1] - phi
            if self.geometry.full_circle:  # a ring of states turns the short way; a range the way it can
                turn = math.remainder(turn, 2 * math.pi)
            n = max(1, math.ceil(rho * abs(turn) / r))
            for j in range(1, n):
                a = phi + turn * j / n
                hit = self._scene.first_contact(self.pose(indices, a))
                if hit >= 0:
                    return hit, float(a)
        return None

    def _plane_scene(self, phi: float) -> List[int]:
        """Sets the plane controller's scene to the obstacles' traces at base angle `phi`; returns the obstacle of
        each shape, or raises ValueError naming the obstacle whose trace the planar controller refuses (within the
        link radius of the plane's base: a sphere grazing the plane near the shoulder, whose circle is more
        cautious than the sphere, or a box by the shoulder out of the plane)."""
        scene, which = self._scene.plane_scene(*self._plane_frame(phi))
        try:
            self.controller.scene = scene
        except ValueError as err:
            m = re.search(r"obstacles\[(\d+)\]", str(err))
            k = which[int(m.group(1))] if m else "?"
            sphere = isinstance(self._scene.obstacles[k], Sphere) if isinstance(k, int) else False
            raise ValueError(f"obstacles[{k}]'s trace in the plane at {phi:.4g} rad comes within the link radius "
                             "of the arm's base there" + (" (the plane's check of a sphere near the shoulder is "
                                                          "cautious)" if sphere else "")) from None
        return which

    @staticmethod
    def _named(reason: str, which: List[int]) -> str:
        """A plane controller's reason with its shapes' indices turned into the scene's (obstacles[k])."""
        return re.sub(r"obstacles\[(\d+)\]", lambda m: f"obstacles[{which[int(m.group(1))]}]", reason)

    def _among(self, base_plan, plane: Callable[[], object]):
        """A reach or tick with a scene, the plane's motion planned by `plane()` (its ReachResult or TrackResult)
        in the plane the base turns to: (the plane's result or None, order, the reason of a hold or None, the
        obstacle of each shape of the final plane, the fold's configurations or None)."""
        phis = self.base.node_angles
        path = [float(phis[n]) for n in base_plan.nodes]
        start = list(self.controller.current)
        before = self.controller.scene  # a scene of the user's on the plane controller, put back after
        hit = self._scene.first_contact(self.pose(start, path[0]))
        if hit >= 0:
            return None, "held", f"the arm touches obstacles[{hit}] where it stands", [], None
        try:
            which = self._plane_scene(path[-1])
            result = plane()
            turn = self._turn_contact(start, path)
            if turn is None:
                return result, "turn first", None, which, None
            # the turn with the arm as it stands touches an obstacle: the plane's motion first, in the old plane
            why = f"the base's turn touches obstacles[{turn[0]}] at {turn[1]:.4g} rad with the arm as it stands, and "
            if str(result.status) == "blocked":
                self.controller.set_current(start)
                why += "in the plane it turns to: " + self._named(result.reason, which)
            else:
                goal, trajectory = list(result.indices), [list(c) for c in result.trajectory]
                try:
                    self._plane_scene(path[0])
                    moved = all(self.controller.scene.free(self.controller.arm.joints(c)) for c in trajectory) and \
                        all(self.controller.free_motion(a, b) for a, b in zip(trajectory, trajectory[1:]))
                    after = self._turn_contact(goal, path) if moved else None
                except ValueError as err:  # the plane it stands in refused (see _plane_scene): on to a fold
                    moved, after, refused = False, None, str(err)
                else:
                    refused = None
                if moved and after is None:
                    return result, "move first", None, which, None
                self.controller.set_current(start)
                why += (refused if refused else f"obstacles[{after[0]}] at {after[1]:.4g} rad with the arm at its goal"
                        if moved else "the arm's motion to its goal is not clear in the plane it stands in")
            folded, failures = self._fold(start, path, plane)
            if folded is not None:
                return folded[0], "fold first", None, folded[1], folded[2]
            return result, "held", f"{why}; no fold toward the axis cleared ({'; '.join(failures)})", which, None
        except ValueError as err:  # a trace the planar controller refuses (see _plane_scene)
            self.controller.set_current(start)
            return None, "held", str(err), [], None
        finally:
            self.controller.scene = before

    def _fold(self, start: List[int], path: List[float], plane: Callable[[], object]) -> tuple:
        """The last resort of a turn that touches an obstacle in either order: the arm folds toward the base's axis
        in the plane it stands in (a reach to the chain's point over the axis at each of FOLD_HEIGHTS of its reach,
        in turn), the turn is checked with the arm folded, and the plane's motion planned from there in the plane
        the base turns to. ((the plane's result, the obstacle of each shape of the final plane, the fold's
        configurations) of the first that clears all three, or None with the arm back where it stood; why each
        height failed)."""
        arm = self.controller.arm
        x = -float(self.geometry.shoulder[0])  # the chain's x of the axis (its plane point u = 0)
        failures = []
        for h in FOLD_HEIGHTS:
            self.controller.set_current(start)
            at = f"at {h:g} of the reach"
            try:
                self._plane_scene(path[0])
                folding = self.controller.reach([x, h * arm.reach])
                tucked = list(folding.indices)
                if str(folding.status) == "blocked" or tucked == start:
                    failures.append(f"{at} the fold did not move: {folding.reason}" if tucked == start else
                                    f"{at} the fold was blocked")
                    continue
                turn = self._turn_contact(tucked, path)
                if turn is not None:
                    failures.append(f"{at} the turn touches obstacles[{turn[0]}] at {turn[1]:.4g} rad folded")
                    continue
                which = self._plane_scene(path[-1])
                result = plane()
            except ValueError as err:  # a plane's trace refused (see _plane_scene)
                failures.append(f"{at} {err}")
                continue
            if str(result.status) != "blocked":
                return (result, which, [list(c) for c in folding.trajectory]), failures
            failures.append(f"{at} the motion from the fold was blocked in the plane it turns to")
        self.controller.set_current(start)
        return None, failures or ["no fold heights (FOLD_HEIGHTS) to try"]

    def _stand_in(self, plane: Callable[[np.ndarray], object]):
        """The plane's result of a motion to where the arm stands (`plane(point)`, no obstacles): the record of a
        reach or tick held before anything could be tried. The arm does not move."""
        before = self.controller.scene
        self.controller.scene = _core.Scene(0.0, [])
        try:
            result = plane(self.controller.arm.end_effector(list(self.controller.current)))
            self.controller.set_current(list(result.start))
        finally:
            self.controller.scene = before
        return result
