"""Pictures of reaches and tracks: the arm's path as a still image, or as an animated GIF (matplotlib)."""

from __future__ import annotations

import json
from typing import Dict, Optional, Sequence

import numpy as np

from ..arm.kinematics import joint_positions, plane_angles
from ..scenes.sections import box_corners, hull, plane_scene
from .common import KEY_FIGURES, _base_meta, pyplot, save


def reach_figures(record: dict) -> dict:
    """The figures a reach picture shows, as its PNG text records them."""
    return {"status": record["status"], "displacement": round(float(record["displacement"]), 6),
            "steps": int(record["steps"]), "indices": list(record["indices"])}


def _frames(record: dict, lengths: Sequence[float]) -> np.ndarray:
    """(T, n + 1, 2) joint positions along the trajectory (the plane of the arm for 3D records)."""
    return joint_positions(lengths, plane_angles(record["trajectory_rad"], len(record["target"])))


def _draw_plane(ax, record: dict, frames: np.ndarray, reach: float, target) -> None:
    """The poses and the end-effector path in the arm's plane (2D: the plane; 3D: the arm's vertical plane)."""
    plt = pyplot()
    ax.add_patch(plt.Circle((0, 0), reach, fill=False, ls=":", color="0.6"))
    for i, f in enumerate(frames[1:-1], 1):
        ax.plot(f[:, 0], f[:, 1], "-", color="tab:blue", alpha=0.12 + 0.3 * i / len(frames), lw=1)
    ax.plot(frames[0][:, 0], frames[0][:, 1], "o-", color="0.5", lw=2, label="start")
    ax.plot(frames[-1][:, 0], frames[-1][:, 1], "o-", color="tab:blue", lw=3, label="final")
    ax.plot(frames[:, -1, 0], frames[:, -1, 1], "-", color="tab:orange", lw=1.5, label="end effector path")
    # the target as a hollow ring under the end effector's dot, so that neither hides the other
    ax.plot(*target, "o", mfc="none", mec="tab:red", ms=14, mew=2, label="target", zorder=4)
    ax.plot(*frames[-1][-1], "o", color="k", ms=4, label="end effector", zorder=5)
    if record.get("preset") == "constrained":
        ax.axhline(0, color="k", lw=1)
    draw_scene(ax, plane_scene(record))
    ax.set_aspect("equal")
    pad = 0.2 if reach >= 1 else 0.1 * reach
    ax.set_xlim(-reach - pad, reach + pad)
    ax.set_ylim(-reach - pad, reach + pad)


def draw_scene(ax, scene: Optional[dict]) -> None:
    """A scene's obstacles (cmlarm.scenes.planar's file shape) as grey shapes; nothing for None."""
    if not scene:
        return
    import matplotlib.patches as patches
    from matplotlib.transforms import Affine2D

    for k, o in enumerate(scene["obstacles"]):
        label = "obstacle" if k == 0 else None
        if o["type"] == "sphere":  # seen from above
            ax.add_patch(patches.Circle(o["center"][:2], o["radius"], color="0.55", alpha=0.6, label=label, zorder=1))
        elif o["type"] == "box" and len(o["center"]) == 3:  # seen from above: the outline of its corners
            corners = box_corners(o)[:, :2]
            outline = corners[hull(corners)]
            ax.add_patch(patches.Polygon(outline, closed=True, color="0.55", alpha=0.6, label=label, zorder=1))
        elif o["type"] == "polygon":  # a 3D box's section by the arm's plane
            ax.add_patch(patches.Polygon(o["points"], closed=True, color="0.55", alpha=0.6, label=label, zorder=1))
        elif o["type"] == "circle":
            ax.add_patch(patches.Circle(o["center"], o["radius"], color="0.55", alpha=0.6, label=label, zorder=1))
        elif o["type"] == "floor":  # its top (everything below it is solid)
            ax.axhline(o.get("height", 0.0), color="0.45", linewidth=3, label=label, zorder=1)
        else:
            (x, y), (w, h) = o["center"], o["size"]
            box = patches.Rectangle((x - w / 2, y - h / 2), w, h, color="0.55", alpha=0.6, label=label, zorder=1)
            box.set_transform(Affine2D().rotate_around(x, y, o.get("angle", 0.0)) + ax.transData)
            ax.add_patch(box)


def _draw_top(ax, record: dict, reach: float) -> None:
    """A 3D reach seen from above: the base's azimuth, the target's and the end effector's (x, y)."""
    plt = pyplot()
    t, e = np.asarray(record["target"], float), np.asarray(record["end_effector"], float)
    phi = record["angles_rad"][0]
    ax.add_patch(plt.Circle((0, 0), reach, fill=False, ls=":", color="0.6"))
    ax.plot([0, reach * np.cos(phi)], [0, reach * np.sin(phi)], "-", color="tab:blue", lw=2,
            label=f"the arm's plane (base state {record['indices'][0]} of {record['base_states']})")
    ax.plot(t[0], t[1], "o", mfc="none", mec="tab:red", ms=14, mew=2, label="target", zorder=4)
    ax.plot(e[0], e[1], "o", color="k", ms=4, label="end effector", zorder=5)
    draw_scene(ax, record.get("settings", {}).get("scene"))  # spheres and boxes, from above
    ax.set_aspect("equal")
    ax.set_xlim(-reach - 0.2, reach + 0.2)
    ax.set_ylim(-reach - 0.2, reach + 0.2)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title("seen from above", fontsize=9)
    ax.legend(loc="lower left", fontsize=7)


def _draw_along_axis(ax, record: dict, reach: float) -> None:
    """A reach on a general base (a URDF arm's) seen along the base's axis: the arm's plane at the base's angle
    (offset from the axis), the target and the end effector, in the base's reference and normal directions."""
    from .. import _core

    base = _core.RotatingBase(**record["settings"]["base"])
    plt = pyplot()
    o, b, r = (np.asarray(v, float) for v in (base.origin, base.axis, base.reference))
    w = np.cross(b, r)

    def flat(p):
        q = np.asarray(p, float) - o
        return np.array([q @ r, q @ w])

    phi = record["angles_rad"][0]
    line = base.lift(np.array([[0.0, 0.0], [reach, 0.0]]) - np.array(base.shoulder), phi)
    ends = np.array([flat(p) for p in line])
    ax.add_patch(plt.Circle((0, 0), reach, fill=False, ls=":", color="0.6"))
    ax.plot(ends[:, 0], ends[:, 1], "-", color="tab:blue", lw=2,
            label=f"the arm's plane (base state {record['indices'][0]} of {record['base_states']})")
    ax.plot(*flat(record["target"]), "o", mfc="none", mec="tab:red", ms=14, mew=2, label="target", zorder=4)
    ax.plot(*flat(record["end_effector"]), "o", color="k", ms=4, label="end effector", zorder=5)
    ax.plot(0, 0, "+", color="k", ms=10, label="the base's axis")
    ax.set_aspect("equal")
    ax.set_xlim(-reach - 0.1 * reach, reach + 0.1 * reach)
    ax.set_ylim(-reach - 0.1 * reach, reach + 0.1 * reach)
    ax.set_xlabel(f"along the base's reference {tuple(round(float(v), 3) + 0.0 for v in r)}")
    ax.set_ylabel(f"along axis x reference {tuple(round(float(v), 3) + 0.0 for v in w)}")
    ax.set_title("seen along the base's axis", fontsize=9)
    ax.legend(loc="lower left", fontsize=7)


def plot_reach(record: dict, lengths: Sequence[float], path: str, metadata: Optional[Dict[str, str]] = None) -> None:
    """The start pose (grey), intermediate poses (faded), the final pose (blue), the end-effector path
    (orange), the target (red ring) and the end effector (black dot). A 3D record: the arm's vertical
    plane (horizontal distance, height) beside a top view (x, y)."""
    plt = pyplot()
    frames = _frames(record, lengths)
    dims = len(record["target"])
    target = np.asarray(record.get("plane_target", record["target"]), float)
    reach = float(np.sum(lengths))
    fig, axes = plt.subplots(1, dims - 1, figsize=(5.5 * (dims - 1), 5.5), squeeze=False)
    ax = axes[0, 0]
    _draw_plane(ax, record, frames, reach, target)
    general = dims == 3 and "base" in record.get("settings", {})  # a base about any axis (a URDF arm's)
    ax.set_xlabel("across the base's axis" if general else "horizontal distance from the base's axis" if dims == 3 else "x")
    ax.set_ylabel("along the base's axis" if general else "height" if dims == 3 else "y")
    ax.legend(loc="lower left", fontsize=8)
    distance = (f"displacement {record['displacement']:.3f} (3D; in the plane {record['plane_displacement']:.3f})"
                if dims == 3 else f"displacement {record['displacement']:.3f}")
    title = f"{record['preset']} / {record['method']}: {record['status']}, {distance}, {record['steps']} steps"
    if dims == 3:
        ax.set_title("the arm's plane" if general else "the arm's vertical plane", fontsize=9)
        (_draw_along_axis if general else _draw_top)(axes[0, 1], record, reach)
        fig.suptitle(title, fontsize=10)
    else:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    meta = dict(metadata or {})
    meta.setdefault(KEY_FIGURES, json.dumps(reach_figures(record), sort_keys=True))
    save(fig, path, 110, {**_base_meta(), **meta})


def animate_reach(record: dict, lengths: Sequence[float], path: str, fps: int = 6,
                  metadata: Optional[Dict[str, str]] = None) -> None:
    """An animated GIF of the arm moving along its trajectory (3D records: in the arm's vertical plane);
    each frame names the arm, the step and the end effector's distance from the target."""
    plt = pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    frames = _frames(record, lengths)
    dims = len(record["target"])
    target = np.asarray(record.get("plane_target", record["target"]), float)
    reach = float(np.sum(lengths))
    fig, ax = plt.subplots(figsize=(4.8, 4.8))
    ax.set_aspect("equal")
    draw_scene(ax, plane_scene(record))
    pad = 0.2 if reach >= 1 else 0.1 * reach  # an arm in metres (a URDF's) is smaller than the paper's
    ax.set_xlim(-reach - pad, reach + pad)
    ax.set_ylim(-reach - pad, reach + pad)
    general = dims == 3 and "base" in record.get("settings", {})
    ax.set_xlabel("across the base's axis" if general else "horizontal distance" if dims == 3 else "x")
    ax.set_ylabel("along the base's axis" if general else "height" if dims == 3 else "y")
    ax.plot(*target, "o", mfc="none", mec="tab:red", ms=14, mew=2)
    (arm_line,) = ax.plot([], [], "o-", color="tab:blue", lw=3)
    (trail,) = ax.plot([], [], "-", color="tab:orange", lw=1.5)
    title = ax.set_title("", fontsize=8)
    plane = " (the arm's plane)" if general else " (the arm's vertical plane)" if dims == 3 else ""

    def draw(i):
        arm_line.set_data(frames[i][:, 0], frames[i][:, 1])
        trail.set_data(frames[: i + 1, -1, 0], frames[: i + 1, -1, 1])
        gap = float(np.linalg.norm(frames[i][-1] - target))
        title.set_text(f"{record['preset']} / {record['method']}{plane}\nstep {i} of {len(frames) - 1}: "
                       f"{gap:.3f} from the target{' in the plane' if dims == 3 else ''}"
                       + (f"; final: {record['status']}" if i == len(frames) - 1 else ""))
        return arm_line, trail, title

    fig.tight_layout()
    anim = FuncAnimation(fig, draw, frames=len(frames), blit=False)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)


def plot_track(records: Sequence[dict], lengths: Sequence[float], path: str, title: str = "",
               metadata: Optional[Dict[str, str]] = None, scene: Optional[dict] = None) -> None:
    """A followed path: the target's path against the end effector's (left; 3D records in the horizontal
    plane, seen from above), and per tick the state steps taken and the displacement (right)."""
    plt = pyplot()
    targets = np.array([r["target"] for r in records], float)
    ends = np.array([r["end_effector"] for r in records], float)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4.6), gridspec_kw={"width_ratios": [1, 1.3]})
    reach = float(np.sum(lengths))
    general = "frame" in records[0]  # a base about any axis (a URDF arm's): the path's own plane, not from above
    axes = (0, 1)
    if general:  # the two coordinates of the root link's frame the path spreads over most
        axes = tuple(sorted(np.argsort(np.ptp(np.vstack([targets, ends]), axis=0))[-2:]))
    else:
        ax.add_patch(plt.Circle((0, 0), reach, fill=False, ls=":", color="0.6"))
        draw_scene(ax, scene)
    a, b = axes
    ax.plot(targets[:, a], targets[:, b], "-", color="tab:red", lw=2.5, alpha=0.5, label="target")
    ax.plot(ends[:, a], ends[:, b], ".-", color="tab:blue", lw=1, ms=3, label="end effector")
    last = np.asarray(records[-1]["trajectory_rad"][-1], float)
    if targets.shape[1] == 2:
        joints = joint_positions(lengths, last)
        ax.plot(joints[:, 0], joints[:, 1], "o-", color="0.4", lw=2, label="last pose")
    ax.set_aspect("equal")
    if not general:
        ax.set_xlim(-reach - 0.2, reach + 0.2)
        ax.set_ylim(-reach - 0.2, reach + 0.2)
    ax.set_xlabel("xyz"[a])
    ax.set_ylabel("xyz"[b])
    ax.legend(loc="lower left", fontsize=8)
    where = f" ({'xyz'[a]}, {'xyz'[b]} in the root link's frame)" if general else " (seen from above)"
    ax.set_title("paths" + (where if targets.shape[1] == 3 else ""), fontsize=9)
    ticks = np.arange(len(records))
    bx.bar(ticks, [r["state_steps"] for r in records], color="tab:blue", width=1.0, label="state steps")
    bx.set_xlabel("tick")
    bx.set_ylabel("state steps (summed over segments)")
    cx = bx.twinx()
    cx.plot(ticks, [r["displacement"] for r in records], color="tab:orange", lw=1, label="displacement")
    cx.axhline(records[0]["tolerance"], color="tab:orange", ls=":", lw=1)
    cx.set_ylabel("displacement from the target")
    bx.set_title("state changes and displacement per tick", fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save(fig, path, 110, {**_base_meta(), **(metadata or {})})


def animate_track(records: Sequence[dict], lengths: Sequence[float], path: str, fps: int = 15,
                  metadata: Optional[Dict[str, str]] = None, scene: Optional[dict] = None) -> None:
    """An animated GIF of the arm following its target, one frame per tick (the arm's plane for 3D records)."""
    plt = pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    dims = len(records[0]["target"])
    poses = joint_positions(lengths, plane_angles([r["trajectory_rad"][-1] for r in records], dims))
    targets = np.array([r.get("plane_target", r["target"]) for r in records], float)
    reach = float(np.sum(lengths))
    fig, ax = plt.subplots(figsize=(4.8, 4.8))
    ax.set_aspect("equal")
    draw_scene(ax, scene if dims == 2 else None)
    pad = 0.2 if reach >= 1 else 0.1 * reach  # an arm in metres (a URDF's) is smaller than the paper's
    ax.set_xlim(-reach - pad, reach + pad)
    ax.set_ylim(-reach - pad, reach + pad)
    general = dims == 3 and "base" in records[0].get("settings", {})
    ax.set_xlabel("across the base's axis" if general else "horizontal distance" if dims == 3 else "x")
    ax.set_ylabel("along the base's axis" if general else "height" if dims == 3 else "y")
    ax.plot(targets[:, 0], targets[:, 1], "-", color="tab:red", alpha=0.3)
    (arm_line,) = ax.plot([], [], "o-", color="tab:blue", lw=3)
    (mark,) = ax.plot([], [], "o", mfc="none", mec="tab:red", ms=10, mew=2)
    title = ax.set_title("", fontsize=9)

    def draw(i):
        arm_line.set_data(poses[i][:, 0], poses[i][:, 1])
        mark.set_data([targets[i, 0]], [targets[i, 1]])
        r = records[i]
        title.set_text(f"tick {i}: {r['state_steps']} state steps, displacement {r['displacement']:.3f}")
        return arm_line, mark, title

    anim = FuncAnimation(fig, draw, frames=len(records), blit=False)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
