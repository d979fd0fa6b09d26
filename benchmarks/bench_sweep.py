"""`cmlarm sweep` on 1 and 2 local workers and on a 2-worker LocalCluster through --scheduler, against the same
cells run one after the other in this process, in one run; times are written, never asserted.

    python benchmarks/bench_sweep.py [--out docs/results/sweep.json] [--seeds 8] [--targets 60] [--rounds 1]

The sweep: reach, ring4/ring5/ring6 x resonator/hopfield x `--seeds` seeds (48 cells by default), d = 512,
`--targets` targets per cell. Figures: wall time of each run (the local clusters' start and stop included, the
--scheduler run's cluster started before the clock), the cells' own time (the sum of their elapsed_s), the
speed-ups, the clusters' start-up, and the scheduling overhead per cell: (wall x workers - cells' time) / cells,
for a cluster run also less its start-up; and a sweep of `--tiny` cells of one reach each (d = 64), serial and on
the 2-worker cluster, whose wall time per cell is the sweep's own cost. The machine's load average (1 minute) is
written before and after each run, and the cores the machine's other jobs kept busy during it on average
("others": the machine's busy CPU time from /proc/stat less this process's and the cells', over the wall time).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import sys
import tempfile
import time

from cmlarm import __version__, cli
from cmlarm.lab.pool import local_cluster, open_client
from cmlarm.lab.sweep import STORE_FILE, code_version, read_lines

SPEC = """experiment = "reach"
[grid]
arm = ["ring4", "ring5", "ring6"]
method = ["resonator", "hopfield"]
d = 512
seed = {{ start = 0, stop = {seeds} }}
[targets]
count = {targets}
"""


#: The overhead sweep: cells of one reach on a small arm (a millisecond or two each), so that the wall time
#: per cell is the sweep's own cost: Dask's task, the record's transfer, its line appended and synced.
TINY = """experiment = "reach"
[grid]
d = 64
seed = {{ start = 0, stop = {cells} }}
[targets]
count = 1
"""


def load() -> float:
    return os.getloadavg()[0]


def machine_busy_s() -> float:
    """CPU seconds the machine has been busy (all cores, all processes), from /proc/stat (Linux)."""
    with open("/proc/stat") as fh:
        ticks = [int(v) for v in fh.readline().split()[1:]]
    user, nice, system, _idle, _iowait, irq, softirq, steal = (ticks + [0] * 8)[:8]
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def own_cpu_s() -> float:
    """CPU seconds of this process and of its children that have ended (a --workers run's worker processes)."""
    return sum(r.ru_utime + r.ru_stime for r in (resource.getrusage(resource.RUSAGE_SELF),
                                                  resource.getrusage(resource.RUSAGE_CHILDREN)))


def timed_sweep(spec: str, where: list, workers: int) -> dict:
    """One run of `cmlarm sweep` into a new folder: wall time, the cells' own time, overhead per cell."""
    out = tempfile.mkdtemp(prefix="bench-sweep-")
    before, machine, own = load(), machine_busy_s(), own_cpu_s()
    t0 = time.perf_counter()
    assert cli.main(["sweep", spec, "--out", out, "--quiet", *where]) == 0
    wall = time.perf_counter() - t0
    machine, own = machine_busy_s() - machine, own_cpu_s() - own
    lines = read_lines(os.path.join(out, STORE_FILE))
    cpu = sum(line["cpu_s"] for line in lines)
    mine = own + (cpu if where[0] == "--scheduler" else 0.0)  # the --scheduler cluster's workers are still running
    return {"load_before": round(before, 2), "load_after": round(load(), 2), "cells": len(lines), "wall_s": wall,
            "cells_s": sum(line["elapsed_s"] for line in lines), "cells_cpu_s": cpu, "workers": workers,
            "other_jobs_cores": max(0.0, machine - mine) / wall}


def cluster_start(workers: int) -> float:
    """Seconds to start and stop a LocalCluster of `workers` processes with nothing to run."""
    t0 = time.perf_counter()
    with open_client(workers):
        pass
    return time.perf_counter() - t0


def one_round(spec: str, tiny: str) -> dict:
    """The four runs of the sweep and the two of the overhead sweep, and their ratios."""
    runs = {"serial (--workers 0, this process)": timed_sweep(spec, ["--workers", "0"], 1)}
    starts = {n: cluster_start(n) for n in (1, 2)}
    for n in (1, 2):
        runs[f"--workers {n} (its own LocalCluster)"] = {**timed_sweep(spec, ["--workers", str(n)], n),
                                                         "cluster_start_stop_s": starts[n]}
    tiny_runs = {"serial (--workers 0, this process)": timed_sweep(tiny, ["--workers", "0"], 1)}
    with local_cluster(2) as cluster:  # as --workers 2 makes it, but started before the clock
        runs["--scheduler (a 2-worker LocalCluster)"] = timed_sweep(spec, ["--scheduler", cluster.scheduler_address], 2)
        tiny_runs["--scheduler (a 2-worker LocalCluster)"] = timed_sweep(tiny, ["--scheduler", cluster.scheduler_address], 2)
    for r in tiny_runs.values():
        r["wall_per_cell_ms"] = 1e3 * r["wall_s"] / r["cells"]
        r["cell_ms"] = 1e3 * r["cells_s"] / r["cells"]
        r["overhead_per_cell_ms"] = 1e3 * (r["wall_s"] * r["workers"] - r["cells_s"]) / r["cells"]
    for r in runs.values():
        start = r.get("cluster_start_stop_s", 0.0)
        r["overhead_per_cell_ms"] = 1e3 * ((r["wall_s"] - start) * r["workers"] - r["cells_s"]) / r["cells"]
    one, two = runs["--workers 1 (its own LocalCluster)"], runs["--workers 2 (its own LocalCluster)"]
    sched, serial = runs["--scheduler (a 2-worker LocalCluster)"], runs["serial (--workers 0, this process)"]
    figures = {"speedup_2_over_1_workers": one["wall_s"] / two["wall_s"],
               "speedup_scheduler_over_1_worker": one["wall_s"] / sched["wall_s"],
               "speedup_2_workers_over_serial": serial["wall_s"] / two["wall_s"],
               "speedup_scheduler_over_serial": serial["wall_s"] / sched["wall_s"]}
    return {"runs": runs, "cluster_start_stop_s": starts, "figures": figures, "tiny_runs": tiny_runs}


def show(k: int, rnd: dict, tiny_cells: int) -> None:
    print(f"round {k}: {'run':<40} {'load':>11} {'others':>6} {'cells':>5} {'wall s':>7} {'cells s':>7} {'cpu s':>7} "
          f"{'overhead/cell':>13}")
    for name, r in rnd["runs"].items():
        print(f"round {k}: {name:<40} {r['load_before']:5.2f}-{r['load_after']:5.2f} {r['other_jobs_cores']:6.2f} "
              f"{r['cells']:5d} {r['wall_s']:7.2f} {r['cells_s']:7.2f} {r['cells_cpu_s']:7.2f} "
              f"{r['overhead_per_cell_ms']:10.1f} ms")
    starts = rnd["cluster_start_stop_s"]
    print(f"round {k}: cluster start + stop: 1 worker {starts[1]:.2f} s, 2 workers {starts[2]:.2f} s; " +
          ", ".join(f"{name} {v:.2f}x" for name, v in rnd["figures"].items()))
    for name, r in rnd["tiny_runs"].items():
        print(f"round {k}: {tiny_cells} one-reach cells, {name}: others {r['other_jobs_cores']:.2f} cores, "
              f"{r['wall_per_cell_ms']:.1f} ms of wall time per cell, {r['cell_ms']:.1f} ms in the cell, overhead "
              f"{r['overhead_per_cell_ms']:.1f} ms per cell")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", help="write the figures as JSON here")
    p.add_argument("--seeds", type=int, default=8)
    p.add_argument("--targets", type=int, default=60)
    p.add_argument("--tiny", type=int, default=400, help="cells of the overhead sweep (default 400)")
    p.add_argument("--rounds", type=int, default=1, help="rounds of all the runs, one after the other (default 1)")
    args = p.parse_args(argv)
    folder = tempfile.mkdtemp(prefix="bench-sweep-spec-")
    spec, tiny = os.path.join(folder, "bench.toml"), os.path.join(folder, "tiny.toml")
    with open(spec, "w") as fh:
        fh.write(SPEC.format(seeds=args.seeds, targets=args.targets))
    with open(tiny, "w") as fh:
        fh.write(TINY.format(cells=args.tiny))
    rounds = []
    for k in range(args.rounds):
        rounds.append(one_round(spec, tiny))
        show(k + 1, rounds[-1], args.tiny)
    report = {"version": __version__, "code_version": code_version(), "python": platform.python_version(),
              "machine": f"{platform.machine()}, {os.cpu_count()} cores",
              "spec": SPEC.format(seeds=args.seeds, targets=args.targets), "tiny_spec": TINY.format(cells=args.tiny),
              "rounds": rounds}
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(report, fh, indent=1)
        print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
