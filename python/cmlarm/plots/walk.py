"""The picture of walks, one per controller: the trunk's height, roll, pitch and speed, and a foot's targets
against where it went."""

from __future__ import annotations

from typing import Dict, Optional, Sequence

import numpy as np

from .common import _base_meta, pyplot, save


def plot_walk(walks: Dict[str, Sequence[dict]], path: str, metadata: Optional[Dict[str, str]] = None) -> None:
    """Walks of the quadruped (:mod:`cmlarm.legged.walk`), one per controller: the trunk's height, roll and pitch and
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
