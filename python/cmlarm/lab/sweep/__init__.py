"""``cmlarm sweep``: parameter sweeps of the lab's experiments, cell by cell, on Dask ``distributed``
(a local cluster of worker processes by default, a running scheduler when given its address), resumable.

- :mod:`.spec`: the TOML spec (experiment, grid, target sets, report), checked and expanded to cells;
- :mod:`.cells`: each experiment's cell, a plain function of its settings that returns records;
- :mod:`.store`: the records, one JSON line per finished cell, keyed by its settings and the code version;
- :mod:`cmlarm.lab.pool` (beside this package: ``reproduce`` and ``compare`` fan out with it too): the
  engine, Dask's client and its as_completed, or this process;
- :mod:`.run`: a sweep, from spec to store to summary; :mod:`.progress` its progress line;
- :mod:`.summary`: the summary table (markdown) and the plot of a figure against a setting.

docs/guide/sweep.md explains every key of a spec.
"""

from .cells import EXPERIMENTS, Experiment, Setting, execute
from .run import SweepResult, run_sweep
from .spec import Spec, load_spec, parse_spec
from .store import STORE_FILE, Store, cell_key, code_version, read_lines, scan_lines
from .summary import write_summary

__all__ = ["EXPERIMENTS", "STORE_FILE", "Experiment", "Setting", "Spec", "Store", "SweepResult", "cell_key",
           "code_version", "execute", "load_spec", "parse_spec", "read_lines", "run_sweep", "scan_lines",
           "write_summary"]
