"""Pictures of reaches: the arm's path as a still image, or as an animated GIF (matplotlib)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .kinematics import joint_positions, plane_angles


def pyplot():
    """matplotlib's pyplot on the Agg backend (files only), imported when a picture is drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _frames(record: dict, lengths: Sequence[float]) -> np.ndarray:
    """(T, n + 1, 2) joint positions along the trajectory (the plane of the arm for 3D records)."""
    return joint_positions(lengths, plane_angles(record["trajectory_rad"], len(record["target"])))


def plot_reach(record: dict, lengths: Sequence[float], path: str) -> None:
    """The start pose (grey), intermediate poses (faded), the final pose (blue), the end-effector path
    and the target (red cross). 3D records are drawn in the arm's vertical plane."""
    plt = pyplot()
    frames = _frames(record, lengths)
    target = np.asarray(record.get("plane_target", record["target"]), float)
    reach = float(np.sum(lengths))
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    ax.add_patch(plt.Circle((0, 0), reach, fill=False, ls=":", color="0.6"))
    for i, f in enumerate(frames[1:-1], 1):
        ax.plot(f[:, 0], f[:, 1], "-", color="tab:blue", alpha=0.12 + 0.3 * i / len(frames), lw=1)
    ax.plot(frames[0][:, 0], frames[0][:, 1], "o-", color="0.5", lw=2, label="start")
    ax.plot(frames[-1][:, 0], frames[-1][:, 1], "o-", color="tab:blue", lw=3, label="final")
    ax.plot(frames[:, -1, 0], frames[:, -1, 1], "-", color="tab:orange", lw=1.5, label="end effector path")
    ax.plot(*target, "x", color="tab:red", ms=12, mew=3, label="target")
    if record.get("preset") == "constrained":
        ax.axhline(0, color="k", lw=1)
    ax.set_aspect("equal")
    ax.set_xlim(-reach - 0.2, reach + 0.2)
    ax.set_ylim(-reach - 0.2, reach + 0.2)
    ax.set_title(f"{record['preset']} / {record['method']}: {record['status']}, "
                 f"displacement {record['displacement']:.3f}, {record['steps']} steps", fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def animate_reach(record: dict, lengths: Sequence[float], path: str, fps: int = 6) -> None:
    """An animated GIF of the arm moving along its trajectory."""
    plt = pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    frames = _frames(record, lengths)
    target = np.asarray(record.get("plane_target", record["target"]), float)
    reach = float(np.sum(lengths))
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.set_aspect("equal")
    ax.set_xlim(-reach - 0.2, reach + 0.2)
    ax.set_ylim(-reach - 0.2, reach + 0.2)
    ax.plot(*target, "x", color="tab:red", ms=12, mew=3)
    (arm_line,) = ax.plot([], [], "o-", color="tab:blue", lw=3)
    (trail,) = ax.plot([], [], "-", color="tab:orange", lw=1.5)
    title = ax.set_title("")

    def draw(i):
        arm_line.set_data(frames[i][:, 0], frames[i][:, 1])
        trail.set_data(frames[: i + 1, -1, 0], frames[: i + 1, -1, 1])
        title.set_text(f"step {i}/{len(frames) - 1}")
        return arm_line, trail, title

    anim = FuncAnimation(fig, draw, frames=len(frames), blit=False)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)


def plot_track(records: Sequence[dict], lengths: Sequence[float], path: str, title: str = "") -> None:
    """A followed path: the target's path against the end effector's (left; 3D records in the horizontal
    plane, seen from above), and per tick the state steps taken and the displacement (right)."""
    plt = pyplot()
    targets = np.array([r["target"] for r in records], float)
    ends = np.array([r["end_effector"] for r in records], float)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4.6), gridspec_kw={"width_ratios": [1, 1.3]})
    reach = float(np.sum(lengths))
    ax.add_patch(plt.Circle((0, 0), reach, fill=False, ls=":", color="0.6"))
    ax.plot(targets[:, 0], targets[:, 1], "-", color="tab:red", lw=2.5, alpha=0.5, label="target")
    ax.plot(ends[:, 0], ends[:, 1], ".-", color="tab:blue", lw=1, ms=3, label="end effector")
    last = np.asarray(records[-1]["trajectory_rad"][-1], float)
    if targets.shape[1] == 2:
        joints = joint_positions(lengths, last)
        ax.plot(joints[:, 0], joints[:, 1], "o-", color="0.4", lw=2, label="last pose")
    ax.set_aspect("equal")
    ax.set_xlim(-reach - 0.2, reach + 0.2)
    ax.set_ylim(-reach - 0.2, reach + 0.2)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title("paths" + (" (seen from above)" if targets.shape[1] == 3 else ""), fontsize=9)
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
    fig.savefig(path, dpi=110)
    plt.close(fig)


def animate_track(records: Sequence[dict], lengths: Sequence[float], path: str, fps: int = 15) -> None:
    """An animated GIF of the arm following its target, one frame per tick (the arm's plane for 3D records)."""
    plt = pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    dims = len(records[0]["target"])
    poses = joint_positions(lengths, plane_angles([r["trajectory_rad"][-1] for r in records], dims))
    targets = np.array([r.get("plane_target", r["target"]) for r in records], float)
    reach = float(np.sum(lengths))
    fig, ax = plt.subplots(figsize=(4.8, 4.8))
    ax.set_aspect("equal")
    ax.set_xlim(-reach - 0.2, reach + 0.2)
    ax.set_ylim(-reach - 0.2, reach + 0.2)
    ax.set_xlabel("horizontal distance" if dims == 3 else "x")
    ax.set_ylabel("height" if dims == 3 else "y")
    ax.plot(targets[:, 0], targets[:, 1], "-", color="tab:red", alpha=0.3)
    (arm_line,) = ax.plot([], [], "o-", color="tab:blue", lw=3)
    (mark,) = ax.plot([], [], "x", color="tab:red", ms=10, mew=2)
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
