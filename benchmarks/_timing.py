"""Shared timing helper for the benchmark scripts: best-of-k wall time, interleaved runs."""

from __future__ import annotations

import json
import time
from typing import Callable, Dict


def best_time(fn: Callable[[], object], repeat: int = 7, number: int = 1) -> float:
    """Best wall time in seconds of `number` calls, over `repeat` tries."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def compare(rows: Dict[str, Dict[str, Callable[[], object]]], repeat: int = 7, number: int = 1) -> list:
    """For each named operation, time the 'cmlarm' and 'numpy' callables in the same run.

    Returns records {op, cmlarm_s, numpy_s, speedup} where speedup = numpy time / cmlarm time.
    """
    out = []
    for op, impls in rows.items():
        times = {name: best_time(fn, repeat, number) for name, fn in impls.items()}
        rec = {"op": op, **{f"{k}_s": v for k, v in times.items()}}
        if "cmlarm" in times and "numpy" in times:
            rec["speedup"] = times["numpy"] / times["cmlarm"]
        out.append(rec)
    return out


def report(records: list, out_path: str | None = None) -> None:
    print(f"{'operation':<34} {'cmlarm':>10} {'numpy':>10} {'numpy/cmlarm':>13}")
    for r in records:
        print(f"{r['op']:<34} {r.get('cmlarm_s', float('nan')) * 1e3:9.3f}ms "
              f"{r.get('numpy_s', float('nan')) * 1e3:9.3f}ms {r.get('speedup', float('nan')):12.2f}x")
    if out_path:
        with open(out_path, "w") as fh:
            json.dump(records, fh, indent=2)
        print(f"wrote {out_path}")
