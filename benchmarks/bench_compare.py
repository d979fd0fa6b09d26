"""cmlarm against IK solvers, the exhaustive search and torchhd, in one run: the script behind
`cmlarm compare` (same options); times are written, never asserted.

    python benchmarks/bench_compare.py [--quick] [--out DIR] [--solvers ...] [--segments 3,4,6,8,12] [--seed S]

The optional solvers install with `pip install .[compare]` (torch-hd brings torch: for a CPU-only torch,
install it from the PyTorch CPU index first). The committed run is docs/results/compare/.
"""

from __future__ import annotations

import sys

from cmlarm import cli

if __name__ == "__main__":
    raise SystemExit(cli.main(["compare", *sys.argv[1:]]))
