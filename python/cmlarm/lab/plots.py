"""The lab's pictures: Fig. 6's coverage panels, the ring<N> sweep, and the comparison's plots (matplotlib)."""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ..arm.controller import REACH_DEFAULTS
from ..plots.common import pyplot, save


def coverage_panels(a, b, points, grid, covered, cell: float) -> None:
    """Fig. 6 on two axes: the attainable end-effector points (a) and the grid cells they cover (b;
    white = a grid cell inside the reach that no attainable point falls in)."""
    pts, grid, covered = (np.asarray(v, float) for v in (points, grid, covered))
    a.scatter(pts[:, 0], pts[:, 1], s=0.3, color="tab:blue")
    a.set_title(f"{len(pts):,} attainable points", fontsize=10)
    ij = np.round(grid / cell).astype(int)
    lo = ij.min(axis=0)
    img = np.full(tuple(ij.max(axis=0) - lo + 1), np.nan)
    counts = {}
    for c in np.floor(pts / cell + 0.5).astype(int):
        counts[tuple(c)] = counts.get(tuple(c), 0) + 1
    for c in ij:
        img[tuple(c - lo)] = counts.get(tuple(c), 0)
    img[img == 0] = np.nan
    im = b.imshow(img.T, origin="lower", cmap="viridis",
                  extent=[(lo[0] - 0.5) * cell, (lo[0] + img.shape[0] - 0.5) * cell,
                          (lo[1] - 0.5) * cell, (lo[1] + img.shape[1] - 0.5) * cell])
    b.figure.colorbar(im, ax=b, shrink=0.8, label="attainable points per cell")
    b.set_title(f"{len(covered)} of {len(grid)} cells covered ({len(covered) / len(grid):.1%})", fontsize=10)
    for ax in (a, b):
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")


def plot_coverage(points, grid, covered, cell: float, title: str, path: str, metadata: Optional[dict] = None) -> None:
    """Fig. 6 for one arm (see `coverage_panels`), as a PNG."""
    plt = pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 5))
    coverage_panels(a, b, points, grid, covered, cell)
    fig.suptitle(title)
    fig.tight_layout()
    save(fig, path, 100, metadata)


def plot_segments(records: Sequence[dict], path: str, metadata: Optional[dict] = None) -> None:
    """ring<N> arms (records of `cmlarm experiment segments`): median time per reach (p95 as a bar) against
    the number of segments on a log scale, and the share reached within the tolerance."""
    plt = pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for method, colour in (("resonator", "tab:blue"), ("hopfield", "tab:orange")):
        recs = sorted((r for r in records if r["method"] == method), key=lambda r: r["segments"])
        if not recs:
            continue
        n = np.array([r["segments"] for r in recs])
        med = np.array([r["time_median_s"] for r in recs]) * 1e3
        p95 = np.array([r["time_p95_s"] for r in recs]) * 1e3
        a.errorbar(n, med, yerr=[np.zeros_like(med), p95 - med], marker="o", capsize=3, color=colour, label=method)
        b.plot(n, [100 * r["within_tolerance"] for r in recs], marker="o", color=colour, label=method)
    a.set_yscale("log")
    a.set_xlabel("segments N (ring<N>)")
    a.set_ylabel("time per reach, ms (median; bar to p95)")
    a.set_title("time against the number of segments", fontsize=10)
    a.legend()
    b.set_xlabel("segments N (ring<N>)")
    b.set_ylabel("% reached within the tolerance")
    b.set_ylim(0, 105)
    tol = records[0]["tolerance"] if records else REACH_DEFAULTS.tolerance
    b.set_title(f"reached within {tol:g} ({records[0]['targets'] if records else 0} targets per arm)", fontsize=10)
    fig.tight_layout()
    save(fig, path, 110, metadata)


def _segments_of(arm: str) -> int:
    return 3 if arm == "paper" else int(arm[4:]) if arm.startswith("ring") else 0


def plot_compare_time_displacement(rows: Sequence[dict], path: str, metadata: Optional[dict] = None) -> None:
    """`cmlarm compare`: median time per solve against mean displacement, one point per solver (filled:
    as returned; hollow: snapped to the arm's states), a panel per arm of the paper."""
    plt = pyplot()
    arms = [a for a in ("paper", "constrained", "3d") if any(r["arm"] == a for r in rows)]
    fig, axes = plt.subplots(1, max(len(arms), 1), figsize=(5.2 * max(len(arms), 1), 4.6), squeeze=False)
    solvers = list(dict.fromkeys(r["solver"] for r in rows))
    colours = {s: f"C{k % 10}" for k, s in enumerate(solvers)}
    for ax, arm in zip(axes[0], arms):
        for r in (r for r in rows if r["arm"] == arm and r["displacement_mean"] is not None):
            snapped = r["variant"] == "snapped"
            ax.scatter(1e3 * r["time_median_s"], r["displacement_mean"], s=45, color=colours[r["solver"]],
                       facecolors="none" if snapped else colours[r["solver"]], lw=1.5,
                       label=None if snapped else r["solver"])
        ax.set_xscale("log")
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.set_ylim(bottom=0)
        ax.axhline(REACH_DEFAULTS.tolerance, color="0.6", ls=":", lw=1)
        ax.set_xlabel("median time per solve, ms (log)")
        ax.set_ylabel("mean displacement (hollow: snapped to the states)")
        ax.set_title(f"{arm} (dotted: the tolerance {REACH_DEFAULTS.tolerance:g}; 0: continuous solutions)", fontsize=9)
        ax.legend(fontsize=6, loc="center right")
    fig.tight_layout()
    save(fig, path, 100, metadata)


def plot_compare_segments(rows: Sequence[dict], path: str, metadata: Optional[dict] = None) -> None:
    """`cmlarm compare`: median time per solve against the number of segments (paper = ring3, ring<N>),
    log scale, one line per solver (as returned)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.6))
    for k, solver in enumerate(dict.fromkeys(r["solver"] for r in rows)):
        pts = sorted((_segments_of(r["arm"]), r["time_median_s"]) for r in rows
                     if r["solver"] == solver and r["variant"] == "as returned" and _segments_of(r["arm"]))
        if pts:
            ax.plot([p[0] for p in pts], [1e3 * p[1] for p in pts], "o-", color=f"C{k % 10}", label=solver)
    ax.set_yscale("log")
    ax.set_xlabel("segments N (ring<N>; 3 = the paper's arm)")
    ax.set_ylabel("median time per solve, ms (log)")
    ax.set_title("time against the number of segments", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, path, 100, metadata)
