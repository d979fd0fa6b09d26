"""The paper's Figs. 3-8, drawn by cmlarm (matplotlib): one PNG per figure, titled like the paper's.

Figs. 3 and 4b are computed here from an encoder and two CMLs; Fig. 5 runs one traced factorization of
each method; Fig. 6 is the workspace of the three arms; Figs. 7 and 8 are drawn from the per-target
records of :mod:`cmlarm.lab.reproduce` (nothing is recomputed for them).
"""

from __future__ import annotations

import os
from typing import Dict, List, Optional

import numpy as np

from .. import _core
from ..arm.controller import METHODS
from ..plots.common import pyplot, save
from .plots import coverage_panels
from .targets import arm_grid, valid_attainable

_COLOURS = {"resonator": "tab:blue", "hopfield": "tab:orange", "exhaustive": "tab:green"}


def _save(fig, directory: str, name: str, title: str, colorbar=None, meta: Optional[dict] = None) -> None:
    """Title, an optional colour bar (image, axes, label) for several panels, and the PNG (with `meta` as its
    text: the command that drew it, cmlarm's version)."""
    if colorbar is not None:
        image, axes, label = colorbar
        fig.colorbar(image, ax=axes, shrink=0.8, label=label)
    fig.suptitle(title)
    if fig.get_layout_engine() is None:
        fig.tight_layout()
    save(fig, os.path.join(directory, name), 90, meta)


def fig3(seed: int, d: int, directory: str, meta: Optional[dict] = None) -> str:
    """Similarity of FPE points around a point; binding as addition, unbinding as subtraction of exponents."""
    plt = pyplot()
    enc = _core.Encoder(d=d, seed=seed)
    g = np.linspace(-3.5, 3.5, 141)
    X, Y = np.meshgrid(g, g)
    grid = enc.encode(np.stack([X.ravel(), Y.ravel()], axis=1))
    a, b = np.array([1.0, 1.0]), np.array([-1.0, 0.5])
    pa, pb = enc.encode(a), enc.encode(b)
    panels = [(pa, "sim(p(1, 1), p(x, y))", [(a, "(1, 1)")]),
              (pa * pb, "sim(p(1, 1) * p(-1, 0.5), p(x, y))", [(a + b, "(0, 1.5) = sum")]),
              (pa * np.conj(pb), "sim(p(1, 1) * conj(p(-1, 0.5)), p(x, y))", [(a - b, "(2, 0.5) = difference")])]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4), layout="constrained")
    for ax, (q, title, marks) in zip(axes, panels):
        sims = np.real(grid @ np.conj(q)) / d
        im = ax.imshow(sims.reshape(X.shape), origin="lower", extent=[-3.5, 3.5, -3.5, 3.5], cmap="viridis", vmin=-0.2, vmax=1)
        for (x, y), label in marks:
            ax.plot(x, y, "+", color="tab:red", ms=12, mew=2)
            right = x > 0.5  # a label right of a point near the right edge would be cut off: put it to the left
            ax.annotate(label, (x, y), (x - 0.2 if right else x + 0.2, y + 0.3), color="white", fontsize=8,
                        ha="right" if right else "left")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    _save(fig, directory, "fig3.png", f"Fig. 3. Similarity of FPE encoded points, multiplication as addition of "
          f"exponents (d = {d})", (im, axes, "similarity Re(a^H b) / d"), meta)
    return ("similarity of FPE points with p(1, 1) over a grid; the product p(a) * p(b) is most similar to "
            "p(a + b), and p(a) * conj(p(b)) to p(a - b)")


def fig4b(seed: int, d: int, directory: str, m: int = 11, meta: Optional[dict] = None) -> str:
    """Similarities among the node states of a ring CML (FPE) and of a circular-coded CML."""
    plt = pyplot()
    ring = _core.ring_cml(_core.Encoder(d=d, seed=seed), m).states
    circ = _core.circular_cml(d, m, seed=seed).states
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.2), layout="constrained")
    for ax, S, title in ((axes[0], ring, "FPE (a ring segment's CML)"), (axes[1], circ, "circular encoding")):
        sims = np.real(S @ np.conj(S).T) / d
        im = ax.imshow(sims, cmap="viridis", vmin=-0.3, vmax=1)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("node state")
        ax.set_ylabel("node state")
    _save(fig, directory, "fig4b.png", f"Fig. 4b. Similarities among node state hypervectors, m = {m}",
          (im, axes, "similarity"), meta)
    return (f"real similarity among the {m} node states of a ring CML (FPE, unit radius) and of a circular-coded "
            "CML (the 3D arm's base)")


def fig5(target, seed: int, d: int, directory: str, meta: Optional[dict] = None) -> str:
    """One traced factorization per method: the similarity of each estimate with its codebook entries."""
    plt = pyplot()
    from matplotlib.ticker import MaxNLocator

    arm = _core.Arm(_core.preset("paper", d=d, seed=seed))
    p = arm.encoder.encode(np.asarray(target, float))
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), layout="constrained")
    for row, method in enumerate(METHODS):
        r = _core.factorize(arm.codebooks, p, _core.FactorizeConfig(method=method, seed=seed, trace=True, parallel=1,
                                                                   polish=False))
        for k, (ax, tr) in enumerate(zip(axes[row], r.trace)):
            im = ax.imshow(np.asarray(tr), aspect="auto", cmap="coolwarm", vmin=-1, vmax=1, interpolation="nearest")
            ax.set_title(f"{'ab'[row]}) {method}, codebook {k}\n(m = {arm.sizes[k]}, decoded {r.indices[k]})", fontsize=9)
            ax.set_xlabel("codebook entry")
            ax.set_ylabel("iteration")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # codebook entries and iterations are integers
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    _save(fig, directory, "fig5.png", f"Fig. 5. Factorization of the target ({target[0]:g}, {target[1]:g}) via "
          "a) resonator network, b) modern Hopfield network", (im, axes, "similarity of estimate with entry"), meta)
    return ("each row of a panel is one iteration of the last initialization of a traced factorization (K = 1, "
            "no pair ascent), colours the real similarity of the factor's estimate with every entry of its codebook")


def fig6(directory: str, meta: Optional[dict] = None) -> str:
    """The attainable points and their cells for the three arms."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 2, figsize=(10, 14))
    for row, (preset, label) in enumerate((("uniform29", "m = [29, 29, 29]"), ("paper", "m = [19, 23, 29]"),
                                           ("constrained", "the constrained (gripper) arm"))):
        arm = _core.Arm(_core.preset(preset, d=64, seed=0))
        grid, acc = arm_grid(arm)
        coverage_panels(axes[row, 0], axes[row, 1], valid_attainable(arm), grid, acc, 0.1)
        axes[row, 0].set_ylabel(f"{label}\ny")
    _save(fig, directory, "fig6.png", "Fig. 6. Attainable points (a, c, e) and 0.1 x 0.1 grid cells covered (b, d, f)",
          meta=meta)
    return "attainable end-effector points of the three arms and the grid cells they cover (white: not covered)"


def _recs(records: List[dict], section: str, method: str) -> List[dict]:
    return [r for r in records if r["kind"] == "factorization" and r["section"] == section and r["method"] == method
            and r["displacement"] is not None]


def fig7(records: List[dict], directory: str, meta: Optional[dict] = None) -> str:
    """Targets against final positions, and displacement against similarity, 2D and 3D."""
    plt = pyplot()
    fig = plt.figure(figsize=(11, 10))
    for row, section in enumerate(("2d", "3d")):
        recs = _recs(records, section, "resonator")
        t = np.array([r["target"] for r in recs])
        e = np.array([r["end_effector"] for r in recs])
        if section == "2d":
            ax = fig.add_subplot(2, 2, 1)
            ax.scatter(t[:, 0], t[:, 1], s=14, facecolors="none", edgecolors="k", lw=0.6, label="target")
            ax.scatter(e[:, 0], e[:, 1], s=4, color="tab:blue", label="final position (resonator)")
            ax.set_aspect("equal")
        else:
            ax = fig.add_subplot(2, 2, 3, projection="3d")
            ax.scatter(t[:, 0], t[:, 1], t[:, 2], s=10, facecolors="none", edgecolors="k", lw=0.5, label="target")
            ax.scatter(e[:, 0], e[:, 1], e[:, 2], s=3, color="tab:blue", label="final position (resonator)")
            ax.set_zlabel("z")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_title(f"{'a' if section == '2d' else 'c'}) {section.upper()}: {len(recs)} targets", fontsize=10)
        ax.legend(fontsize=8, loc="upper left")
        ax = fig.add_subplot(2, 2, 2 + 2 * row)
        for method in METHODS:
            rs = _recs(records, section, method)
            x = np.array([r["similarity"] for r in rs])
            y = np.array([r["displacement"] for r in rs])
            r_ = np.corrcoef(x, y)[0, 1] if len(x) > 2 and x.std() > 0 else float("nan")
            ax.scatter(x, y, s=5, alpha=0.6, color=_COLOURS[method], label=f"{method} (r = {r_:.2f})")
        ax.set_xlabel("similarity of the decoded product with the target")
        ax.set_ylabel("Euclidean displacement")
        ax.set_title(f"{'b' if section == '2d' else 'd'}) {section.upper()}: displacement against similarity",
                     fontsize=10)
        ax.legend(fontsize=8)
    _save(fig, directory, "fig7.png", "Fig. 7. Targets and final arm positions; displacement against hypervector similarity",
          meta=meta)
    return ("targets (circles) and the resonator's final end-effector positions (dots), 2D and 3D; displacement "
            "against the similarity of the decoded product with the target, both methods, with Pearson's r")


def fig8(records: List[dict], directory: str, meta: Optional[dict] = None) -> str:
    """Factor similarities at termination, initializations per target, distinct configurations per point."""
    K = _core.FactorizeConfig().parallel  # the rows use the default factorizer: initializations come in rounds of K
    plt = pyplot()
    fig, axes = plt.subplots(2, 3, figsize=(14, 8))
    for row, section in enumerate(("2d", "3d")):
        a, b, c = axes[row]
        for method in METHODS:
            rs = [r for r in _recs(records, section, method) if r["main"]]
            col = _COLOURS[method]
            a.hist(np.concatenate([r["factor_similarities"] for r in rs]), bins=np.linspace(0, 1, 41), alpha=0.6,
                   color=col, label=method)
            inits = np.array([r["inits"] for r in rs])
            b.hist(inits, bins=np.arange(0, inits.max() + K + 1, K) - 0.5 if inits.max() > 0 else 10, alpha=0.6,
                   color=col, label=method)
            sols = np.array([r["solutions"] for r in rs])
            c.hist(sols, bins=np.arange(0, max(sols.max(), 1) + 2) - 0.5, alpha=0.6, color=col, label=method)
        letters = "abc" if section == "2d" else "def"
        a.set_title(f"{letters[0]}) {section.upper()}: factor similarity at termination", fontsize=10)
        a.set_xlabel("|similarity| of estimate with its decoded entry")
        b.set_title(f"{letters[1]}) {section.upper()}: initializations per target", fontsize=10)
        b.set_xlabel(f"initializations (rounds of {K})")
        c.set_title(f"{letters[2]}) {section.upper()}: distinct configurations in 20 initializations", fontsize=10)
        c.set_xlabel("distinct accepted configurations")
        for ax in (a, b, c):
            ax.set_ylabel("count")
            ax.legend(fontsize=8)
    _save(fig, directory, "fig8.png", "Fig. 8. Factor similarities, initializations and configurations per point",
          meta=meta)
    return ("histograms over the rows' targets: each factor's similarity with its decoded entry at termination, "
            "initializations per target, and distinct accepted configurations per point in 20 initializations")


def draw_all(records: List[dict], seed: int, d: int, directory: str, meta: Optional[dict] = None) -> Dict[str, str]:
    """Every figure into `directory`, each with `meta` as its PNG text; returns {file name: caption}."""
    first = next(r for r in records if r["kind"] == "factorization" and r["section"] == "2d")
    return {"fig3.png": fig3(seed, d, directory, meta), "fig4b.png": fig4b(seed, d, directory, meta=meta),
            "fig5.png": fig5(first["target"], seed, d, directory, meta), "fig6.png": fig6(directory, meta),
            "fig7.png": fig7(records, directory, meta), "fig8.png": fig8(records, directory, meta)}
