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
