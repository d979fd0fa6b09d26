"""The sweeps of ``cmlarm experiment NAME``: each a plain function of its settings that returns the
records the command prints, one per line."""

from __future__ import annotations

import os
from typing import List, Optional, Sequence

import numpy as np

from ...io.progress import progress
from ...io.files import check_output
from ...records import Record
from . import arm, cml, factorizer, segments as segments_, track

#: The arms of the tracking sweep, and its followers.
TRACK_ARMS = ("paper", "constrained", "3d", "ring6", "ring12")
TRACK_SOLVERS = track.SOLVERS
TRACK_TICKS = track.TICKS

#: The presets of the arm sweep, in the order of its records.
ARM_PRESETS = ("paper", "uniform29", "constrained")
#: The presets whose coverage the arm sweep draws, in that order.
COVERAGE_PRESETS = ("uniform29", "paper", "constrained")


def check_plots(plots: Optional[str], names: Sequence[str]) -> None:
    """Before the work: --plots is an existing folder, and each picture `names` will be written to in it is no
    folder (an existing picture is replaced); ValueError naming --plots otherwise."""
    if not plots:
        return
    if not os.path.isdir(plots):
        raise ValueError(f"plots: {plots} " + ("is not a folder" if os.path.lexists(plots) else "does not exist")
                         + "; --plots is the folder of the pictures")
    for name in names:
        check_output(os.path.join(plots, name), "plots", exists_ok=True)


def cml_sweep(ms: Sequence[int], d: int, seed: int, pairs: int, graphs: int, show_progress: bool) -> List[Record]:
    """Ring optimality for each m, linear ranges (with and without blocked nodes), learned CMLs on rings of
    19, 23, 29 nodes and on `graphs` random 32-node graphs (with and without revisit memory)."""
    records: List[Record] = list(cml.ring_plan_optimality(ms, d=d, seed=seed, show_progress=show_progress))
    for start, stop in ((0.0, np.pi), (1.5 * np.pi, 2.5 * np.pi), (15 * np.pi / 8, 19 * np.pi / 8)):
        records.append(cml.linear_range_check(19, start, stop, d=d, seed=seed))
        records.append(cml.linear_range_check(19, start, stop, d=d, seed=seed, blocked=[6, 13]))
    for n in (19, 23, 29):
        records.append(cml.learned_cml_quality("ring", n, pairs=pairs, d=d, seed=seed))
    for g in range(graphs):
        for memory in (True, False):
            records.append(cml.learned_cml_quality("graph", 32, pairs=pairs, d=d, seed=seed + g, avoid_revisits=memory))
    return records


def factorize_sweep(trials: int, targets: int, d: int, seed: int, target_seed: int, variants: str,
                    show_progress: bool) -> List[Record]:
    """Random codebooks, then each factorizer variant ("main": resonator and Hopfield; "all") on the arm's
    codebooks beside the paper's figures, then the exhaustive search."""
    records: List[Record] = list(factorizer.random_codebook_recovery(trials=trials, d=d, seed=seed))
    table = factorizer.FACTORIZER_VARIANTS
    chosen = table if variants == "all" else {k: table[k] for k in ("resonator", "hopfield")}
    for name, kw in progress(list(chosen.items()), "factorizer variants", enabled=show_progress):
        recs = factorizer.factorizer_on_arm(targets=targets, d=d, seed=seed, target_seed=target_seed,
                                            configs={name: kw}, exhaustive=False,
                                            solutions=20 if name in factorizer.PAPER_FACTORIZER else 0)
        for r in recs:
            r.paper = factorizer.PAPER_FACTORIZER.get(name)
        records += recs
    records += factorizer.factorizer_on_arm(targets=targets, d=d, seed=seed, target_seed=target_seed, configs={},
                                            exhaustive=True)[-1:]
    return records


def engine_sweep(presets: Sequence[str], targets: int, d: int, seed: int, target_seed: int,
                 variants: Optional[dict], tolerance: Optional[float], aim: Optional[float],
                 show_progress: bool) -> List[Record]:
    """The factorizer engine's variants against the exhaustive search, on each preset."""
    records: List[Record] = []
    for preset in presets:
        records += factorizer.factorizer_engine(preset, targets=targets, d=d, seed=seed, target_seed=target_seed,
                                                variants=variants, tolerance=tolerance, aim=aim,
                                                show_progress=show_progress)
    return records


def segments_sweep(segments: Sequence[int], methods: Sequence[str], targets: int, d: int, seed: int,
                   target_seed: int, tolerance: float, plots: Optional[str], show_progress: bool) -> List[Record]:
    """ring<N> arms reaching random targets; with `plots`, the picture DIR/segments.png."""
    check_plots(plots, ["segments.png"])
    records = segments_.segments_scaling(segments=segments, methods=methods, targets=targets, d=d, seed=seed,
                                         target_seed=target_seed, tolerance=tolerance, show_progress=show_progress)
    if plots:
        from ..plots import plot_segments

        plot_segments([r.to_dict() for r in records], f"{plots}/segments.png")
    return list(records)


def arm_sweep(presets: Sequence[str], methods: Sequence[str], targets: int, d: int, seed: int, target_seed: int,
              aim: Optional[float], plots: Optional[str], show_progress: bool) -> List[Record]:
    """Coverage (Fig. 6; only when the controller's aim is its own: coverage does not depend on it), then
    reaching with every preset and method."""
    check_plots(plots, [f"coverage_{p}.png" for p in COVERAGE_PRESETS if p in presets] if aim is None else [])
    records: List[Record] = []
    if aim is None:
        for preset in [p for p in COVERAGE_PRESETS if p in presets]:
            records.append(arm.coverage(preset, plot=f"{plots}/coverage_{preset}.png" if plots else None))
    for preset in [p for p in ARM_PRESETS if p in presets]:
        for method in methods:
            records.append(arm.reach_evaluation(preset, targets=targets, method=method, d=d, seed=seed,
                                                target_seed=target_seed, show_progress=show_progress, aim=aim))
    return records


def track_sweep(arms: Sequence[str], methods: Sequence[str], solvers: Sequence[str], seed: int, path_seed: int,
                ticks: int, table: Optional[str], show_progress: bool) -> List[Record]:
    """Arms following the five paths (issue 19's evidence); with `table`, its summary as markdown."""
    for name in arms:
        if name not in ("paper", "constrained", "3d") and not (name.startswith("ring") and name[4:].isdigit()):
            raise ValueError(f"arms: {name!r} is not an arm of the experiment; use paper, constrained, 3d or ring<N>")
    check_output(table, "table", exists_ok=True)  # before the work, not after it (an existing table is replaced)
    records = track.tracking(arms, methods, solvers, seed=seed, path_seed=path_seed, ticks=ticks,
                             show_progress=show_progress)
    if table:
        with open(table, "w") as fh:
            fh.write(track.table([r.to_dict() for r in records]))
    return list(records)
