"""Memory of a long `cmlarm track --path`: the peak resident size of the command for paths of growing length
(a circle of radius 1.2 about the paper arm's base, 0.05 per tick), each in a fresh process, with and without
--out. The path is streamed, so the peak should not grow with the ticks beyond the path's own floats (24 bytes a
row). Writes one JSON record per run and a table; memory only, no time is compared.

    python benchmarks/bench_track_memory.py --ticks 10000 100000 1000000 [--out results.jsonl]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np


def write_path(path: str, ticks: int) -> None:
    """A CSV t,x,y of `ticks` rows along the circle, written in pieces (the writer holds no whole path either)."""
    with open(path, "w") as fh:
        fh.write("t,x,y\n")
        for start in range(0, ticks, 100_000):
            t = np.arange(start, min(ticks, start + 100_000))
            a = 0.05 / 1.2 * t
            np.savetxt(fh, np.column_stack([t, 1.2 * np.cos(a), 1.2 * np.sin(a)]), delimiter=",", fmt="%.9g")


#: Runs the command in this process and prints its exit status and peak resident size (kB) last.
CHILD = ("import resource, sys\nfrom cmlarm import cli\ncode = cli.main(sys.argv[1:])\n"
         "print(code, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)")


def peak_mb(argv: list) -> tuple:
    """(peak resident MB of `cmlarm ARGV` in a fresh process, its exit status)."""
    done = subprocess.run([sys.executable, "-c", CHILD, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True)
    code, kb = done.stderr.split()[-2:]
    if int(code) not in (0, 1):
        raise SystemExit(f"cmlarm {' '.join(argv)}: exit {code}: {done.stderr[-2000:]}")
    return int(kb) / 1024, int(code)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    ap.add_argument("--out", help="also write the records to this JSONL file")
    args = ap.parse_args()
    records = []
    with tempfile.TemporaryDirectory() as tmp:
        for ticks in args.ticks:
            path = os.path.join(tmp, "path.csv")
            write_path(path, ticks)
            for out in (None, os.path.join(tmp, "ticks.jsonl")):
                argv = ["track", "--path", path, "--quiet", "--json"] + (["--out", out, "--force"] if out else [])
                mb, code = peak_mb(argv)
                rec = {"ticks": ticks, "out": bool(out), "peak_rss_mb": round(mb, 1), "exit": code}
                records.append(rec)
                print(json.dumps(rec), flush=True)
    print(f"\n{'ticks':>9} {'--out':>6} {'peak MB':>8}")
    for r in records:
        print(f"{r['ticks']:>9} {'yes' if r['out'] else 'no':>6} {r['peak_rss_mb']:>8.1f}")
    if args.out:
        with open(args.out, "w") as fh:
            fh.writelines(json.dumps(r) + "\n" for r in records)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
