"""How the readers of a user's files scale: a URDF's chain read with n extra fixed links, and a sweep spec of n
cells counted (and refused past the limit), each timed best of k in one run. The figures are ratios within the
run: a reader linear in its input takes some 10x for 10x the input (a quadratic one 100x).

    python benchmarks/bench_inputs.py [--links 5000 50000] [--cells 1000 100000 100000000]
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from _timing import best_time  # noqa: E402

ARM3 = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "arm3.urdf")


def urdf_with_links(path: str, extra: int) -> None:
    """arm3.urdf with `extra` fixed links chained below its tip."""
    text = open(ARM3).read()
    links, joints, parent = [], [], "tool"
    for k in range(extra):
        links.append(f'<link name="x{k}"/>')
        joints.append(f'<joint name="jx{k}" type="fixed"><parent link="{parent}"/><child link="x{k}"/>'
                      '<origin xyz="0 0 0.001"/></joint>')
        parent = f"x{k}"
    with open(path, "w") as fh:
        fh.write(re.sub(r"</robot>\s*$", "\n".join(links + joints) + "\n</robot>\n", text))


def spec_with_cells(path: str, cells: int) -> None:
    with open(path, "w") as fh:
        fh.write(f'experiment = "reach"\n[grid]\narm = "ring3"\nseed = {{start = 0, stop = {cells}}}\n[targets]\ncount = 1\n')


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--links", type=int, nargs="+", default=[5_000, 50_000])
    ap.add_argument("--cells", type=int, nargs="+", default=[1_000, 100_000, 100_000_000])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from cmlarm.lab.sweep.spec import load_spec
    from cmlarm.robots.urdf import read_chain

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.links:
            path = os.path.join(tmp, f"a{n}.urdf")
            urdf_with_links(path, n)
            rows.append((f"URDF read, {n} extra links", best_time(lambda: read_chain(path, "tool"), args.repeat)))
        for n in args.cells:
            path = os.path.join(tmp, f"s{n}.toml")
            spec_with_cells(path, n)

            def count():
                try:
                    return load_spec(path).size
                except ValueError:  # past the limit: refused
                    return None

            what = "counted" if count() is not None else "refused"
            rows.append((f"sweep spec of {n:,} cells {what}", best_time(count, args.repeat)))
    print(f"{'what':<44} {'best s':>10} {'/ the first of its kind':>24}")
    first = {}
    for name, t in rows:
        base = first.setdefault(name.split(",")[0].split(" of ")[0], t)
        print(f"{name:<44} {t:10.4f} {t / base:23.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
