"""Pictures of reaches and tracks: the arm's path as a still image, or as an animated GIF (matplotlib).

Every PNG carries, as PNG text, the command that drew it and cmlarm's version (:func:`metadata`); a reach's
picture also the figures it shows (status, displacement, steps, state indices), so that a test can re-run
the command and compare (tests/test_docs_figures.py)."""

from __future__ import annotations

import importlib.util
import json
import os
from typing import Dict, List, Optional, Sequence

import numpy as np

from .kinematics import joint_positions, plane_angles

#: The PNG text keys cmlarm writes.
KEY_COMMAND, KEY_VERSION, KEY_FIGURES, KEY_DATA = "cmlarm:command", "cmlarm:version", "cmlarm:figures", "cmlarm:data"


class MissingPackage(ValueError):
    """An option needs a package that is not installed; the message says what to install."""


def require_matplotlib(option: str = "plot") -> None:
    """Raises MissingPackage (before any work) unless matplotlib can be imported."""
    if importlib.util.find_spec("matplotlib") is None:
        raise MissingPackage(f"{option}: needs matplotlib, which is not installed here; install it with "
                             "`python3 -m pip install matplotlib` (it is one of cmlarm's dependencies: "
                             "`pip install .` brings it)")


#: The formats of an animation (Pillow's writer: the file's extension picks it).
ANIMATION_FORMATS = ("gif", "webp", "png", "apng")


def check_picture(path: str, option: str, animation: bool = False) -> None:
    """Before any work: matplotlib there, and `path`'s extension a format it (or, for an animation, Pillow)
    writes; ValueError naming `option` otherwise. The path itself is checked by cmlarm.files.check_output."""
    require_matplotlib(option)
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if animation:
        known = ANIMATION_FORMATS
    else:
        from matplotlib.backend_bases import FigureCanvasBase

        known = tuple(sorted(FigureCanvasBase.get_supported_filetypes()))
    if ext not in known:
        raise ValueError(f"{option}: {path} is of an unknown format {('.' + ext) if ext else '(no extension)'}; "
                         f"use one of {', '.join('.' + k for k in known)}")


def pyplot():
    """matplotlib's pyplot on the Agg backend (files only), imported when a picture is drawn."""
    require_matplotlib()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def metadata(command: str, figures: Optional[dict] = None, data: Optional[str] = None) -> Dict[str, str]:
    """The PNG text of a picture: the command that drew it, cmlarm's version, the figures it shows, its data."""
    from . import _core

    meta = {KEY_COMMAND: command, KEY_VERSION: _core.__version__, "Software": f"cmlarm {_core.__version__}"}
    if figures is not None:
        meta[KEY_FIGURES] = json.dumps(figures, sort_keys=True)
    if data is not None:
        meta[KEY_DATA] = data
    return meta


def save(fig, path: str, dpi: int, meta: Optional[Dict[str, str]] = None) -> None:
    """Saves and closes a figure; a PNG gets `meta` as its text (cmlarm's version at least)."""
    meta = dict(meta or metadata(""))
    if not meta.get(KEY_COMMAND):
        meta.pop(KEY_COMMAND, None)
    is_png = str(path).lower().endswith(".png")
    fig.savefig(path, dpi=dpi, **({"metadata": meta} if is_png else {}))
    pyplot().close(fig)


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


def plane_scene(record: dict) -> Optional[dict]:
    """The record's scene as drawn in its plane: a planar arm's as it is; a 3D arm's spheres and boxes as their
    sections by the plane the arm moved in (the final one; the start's when it moved before turning), as circles
    and polygons (an obstacle the plane misses is not drawn)."""
    scene = record.get("settings", {}).get("scene")
    if not scene or len(record["target"]) != 3:
        return scene
    # the plane the arm moved in: the final one, or where it stood when it moved before turning
    phi = float(record["trajectory_rad"][0][0] if record.get("base_order") == "move first" else record["angles_rad"][0])
    if "base" in record["settings"]:  # a base about any axis
        from . import _core

        o, u, v = _core.RotatingBase(**record["settings"]["base"]).lift(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), phi)
        eu, ev = u - o, v - o
    else:  # the paper's base: the vertical plane at the azimuth
        o, eu, ev = np.zeros(3), np.array([np.cos(phi), np.sin(phi), 0.0]), np.array([0.0, 0.0, 1.0])
    out = []
    for s in scene["obstacles"]:
        if s["type"] == "box":
            section = _box_section(s, o, eu, ev)
            if section is not None:
                out.append({"type": "polygon", "points": section.tolist()})
            continue
        w = np.asarray(s["center"], float) - o
        a, b = float(w @ eu), float(w @ ev)
        dp = float(np.linalg.norm(w - a * eu - b * ev))
        if dp < s["radius"]:
            out.append({"type": "circle", "center": [a, b], "radius": float(np.sqrt(s["radius"] ** 2 - dp ** 2))})
    return {"link_radius": scene["link_radius"], "obstacles": out}


def _box_corners(o: dict) -> np.ndarray:
    """(8, 3): the corners of a 3D box of the file's shape."""
    from .scene3d import Box3D

    return Box3D(o["center"], o["size"], o.get("rotation", (0.0, 0.0, 0.0))).corners()


def _box_section(o: dict, origin, eu, ev) -> Optional[np.ndarray]:
    """The polygon (k, 2) in which the plane origin + x eu + y ev cuts a 3D box, or None where it misses it: the
    points where the box's twelve edges cross the plane."""
    corners = _box_corners(o) - origin
    n = np.cross(eu, ev)
    h = corners @ n  # each corner's height above the plane
    cut = []
    for i in range(8):
        for j in range(i + 1, 8):
            if bin(i ^ j).count("1") != 1 or (h[i] > 0) == (h[j] > 0):  # an edge (one axis apart) crossing the plane
                continue
            p = corners[i] + (corners[j] - corners[i]) * (h[i] / (h[i] - h[j]))
            cut.append([p @ eu, p @ ev])
    if len(cut) < 3:
        return None
    cut = np.array(cut)
    return cut[_hull(cut)]


def draw_scene(ax, scene: Optional[dict]) -> None:
    """A scene's obstacles (cmlarm.scene's file shape) as grey shapes; nothing for None."""
    if not scene:
        return
    import matplotlib.patches as patches
    from matplotlib.transforms import Affine2D

    for k, o in enumerate(scene["obstacles"]):
        label = "obstacle" if k == 0 else None
        if o["type"] == "sphere":  # seen from above
            ax.add_patch(patches.Circle(o["center"][:2], o["radius"], color="0.55", alpha=0.6, label=label, zorder=1))
        elif o["type"] == "box" and len(o["center"]) == 3:  # seen from above: the outline of its corners
            corners = _box_corners(o)[:, :2]
            outline = corners[_hull(corners)]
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


def _hull(points: np.ndarray) -> List[int]:
    """The indices of the convex hull of points (k, 2), in order round it (Andrew's monotone chain)."""
    order = sorted(range(len(points)), key=lambda i: (points[i, 0], points[i, 1]))

    def half(idx):
        out: List[int] = []
        for i in idx:
            while len(out) >= 2:
                (ax, ay), (bx, by) = points[out[-1]] - points[out[-2]], points[i] - points[out[-2]]
                if ax * by - ay * bx > 0:
                    break
                out.pop()
            out.append(i)
        return out

    lower, upper = half(order), half(order[::-1])
    return lower[:-1] + upper[:-1]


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
    from . import _core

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


def _base_meta() -> Dict[str, str]:
    return metadata("")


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


def plot_walk(walks: Dict[str, Sequence[dict]], path: str, metadata: Optional[Dict[str, str]] = None) -> None:
    """Walks of the quadruped (:mod:`cmlarm.walk`), one per controller: the trunk's height, roll and pitch and
    forward speed against time, and the front-right foot's targets against where it went (in its hip's frame:
    the simulator's foot, or a kinematic walk's commanded configuration's)."""
    plt = pyplot()
    simulated = any(recs and recs[0]["body_position"] is not None for recs in walks.values())
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    (hx, tx), (sx, fx) = axes
    colours = {"cml": "tab:blue", "closed-form": "tab:orange"}
    for name, recs in walks.items():
        if not recs:
            continue
        t = np.array([r["t"] for r in recs])
        c = colours.get(name, None)
        if simulated:
            pos = np.array([r["body_position"] for r in recs])
            rpy = np.degrees(np.array([r["body_rpy"] for r in recs]))
            hx.plot(t, pos[:, 2], color=c, lw=1, label=name)
            tx.plot(t, rpy[:, 0], color=c, lw=1, label=f"{name} roll")
            tx.plot(t, rpy[:, 1], color=c, lw=1, ls="--", label=f"{name} pitch")
            window = max(1, int(round(0.2 / max(t[1] - t[0], 1e-9)))) if len(t) > 1 else 1
            if len(t) > window:  # the forward speed over 0.2 s windows
                sx.plot(t[window:], (pos[window:, 0] - pos[:-window, 0]) / (t[window:] - t[:-window]), color=c, lw=1,
                        label=name)
        feet = np.array([r["foot_positions"] if simulated else r["foot_commanded"] for r in recs])[:, 0]
        fx.plot(feet[:, 0], feet[:, 2], color=c, lw=0.8, alpha=0.8, label=f"{name}: foot")
        blocked = [r["t"] for r in recs if "blocked_states" in r]
        for ax in (hx, tx, sx):
            for b in blocked:
                ax.axvline(b, color="tab:red", ls=":", lw=1)
    first = next(iter(walks.values()))
    targets = np.array([r["foot_targets"][0] for r in first])
    fx.plot(targets[:, 0], targets[:, 2], color="k", lw=1.5, ls=":", label="target")
    if not simulated:
        for ax, text in ((hx, "body height"), (tx, "roll and pitch"), (sx, "forward speed")):
            ax.text(0.5, 0.5, f"{text}: a simulated walk's (--sim pybullet)", ha="center", va="center",
                    transform=ax.transAxes, fontsize=9, color="0.4")
    hx.axhline(0.15, color="tab:red", lw=0.8, ls=":")
    hx.set(xlabel="t (s)", ylabel="trunk height (m)", title="trunk height (red: fall line, 0.15 m)")
    tx.set(xlabel="t (s)", ylabel="degrees", title="roll (solid) and pitch (dashed)")
    sx.set(xlabel="t (s)", ylabel="m/s", title="forward speed (0.2 s windows)")
    fx.set(xlabel="x forward (m)", ylabel="z up (m)", title="front-right foot in its hip's frame")
    for ax in (hx, tx, sx, fx):
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    save(fig, path, 100, {**_base_meta(), **(metadata or {})})
