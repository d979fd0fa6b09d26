"""The command line of a sweep, ``cmlarm sweep SPEC.toml --out DIR [--workers N | --scheduler ADDRESS]``,
and the fan-out options that ``reproduce`` and ``compare`` share with it."""

from __future__ import annotations

import argparse
import math
import os
import sys

from ...cli.options import _int_in
from ..pool import CONNECT_TIMEOUT

#: The most worker processes of a local cluster (``--workers N``): each is a Python process with cmlarm and numpy
#: loaded (some 150 MB before its cell's work) that a cell keeps one core busy in; 256 are more cores and memory
#: than one machine gives a sweep, and a bigger count is a slip that would spawn processes until the memory is
#: gone. A larger cluster is a Dask cluster of one's own (``--scheduler``). A sweep's local cluster never starts
#: more workers than there are cells to run.
MAX_WORKERS = 256

#: The longest --timeout, in seconds: a scheduler answers within seconds, and an hour is patience enough
#: (a socket's timeout overflows beyond some 9e9 s: an OverflowError, not an answer).
MAX_TIMEOUT = 3600.0


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and 0 < value <= MAX_TIMEOUT):
        raise argparse.ArgumentTypeError(f"must be > 0 and at most {MAX_TIMEOUT:g} s, got {text}")
    return value


def _workers(text: str) -> int:
    return _int_in(text, 0, MAX_WORKERS)


def add_fan_out_options(parser: argparse.ArgumentParser, default: str) -> None:
    """--workers N | --scheduler ADDRESS, and --timeout (the scheduler's)."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_workers, metavar="N",
                       help=f"run on a local Dask cluster of N worker processes (at most {MAX_WORKERS}); 0: in this "
                            f"process, no Dask ({default})")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on the workers of the running Dask scheduler at ADDRESS (tcp://HOST:PORT); "
                            "they need the same cmlarm installed")
    parser.add_argument("--timeout", type=_seconds, default=CONNECT_TIMEOUT, metavar="S",
                        help=f"seconds to wait for --scheduler to answer (default {CONNECT_TIMEOUT:g})")


def add_sweep(sub, text: str) -> None:
    """`cmlarm sweep`'s parser."""
    swp = sub.add_parser("sweep", help=text, description="Runs every cell of a sweep's spec that --out does not "
                         "hold complete, and writes DIR/cells.jsonl (one line per cell, as cells finish), "
                         "DIR/summary.md and a plot. docs/guide/sweep.md explains every key of a spec.")
    swp.add_argument("spec", metavar="SPEC.toml", help="the sweep: experiment, [grid], [targets], [report]")
    swp.add_argument("--out", required=True, metavar="DIR", help="the sweep's folder (run again to resume)")
    add_fan_out_options(swp, "default: one worker per core")
    swp.add_argument("--figure", help="the summary's figure (default: the spec's [report], else the experiment's)")
    swp.add_argument("--by", metavar="SETTING", help="the summary's setting, e.g. arm or factorize.max_inits")
    swp.add_argument("--series", metavar="SETTING", help="one line of the plot per value of this setting")
    swp.add_argument("--dry-run", action="store_true", help="count the cells and those complete; run nothing")
    swp.add_argument("--quiet", action="store_true", help="no progress line")
    swp.set_defaults(func=cmd_sweep)


def cmd_sweep(args: argparse.Namespace) -> int:
    from .run import run_sweep
    from .store import STORE_FILE

    result = run_sweep(args.spec, args.out, workers=args.workers, scheduler=args.scheduler, timeout=args.timeout,
                       show_progress=not args.quiet, figure=args.figure, by=args.by, series=args.series,
                       dry_run=args.dry_run)
    if result.damaged:
        print(f"cmlarm: warning: {os.path.join(result.out, STORE_FILE)}: skipped {result.damaged} damaged "
              f"line{'s' if result.damaged != 1 else ''} (no cell's line: their cells are not complete)",
              file=sys.stderr)
    if args.dry_run:
        print(f"{result.cells} cells, {result.skipped} complete in {result.out}, {result.cells - result.skipped} to run",
              file=sys.stderr)
        return 0
    print(f"{result.cells} cells: {result.skipped} complete before, {result.done} done now, {result.failed} failed; "
          f"wrote {result.files['store']} and {result.files['summary']}", file=sys.stderr)
    return 0 if result.complete else 1
