"""A report folder written all at once: checked before any work, filled in a hidden staging folder, and
moved into place only when every file exists (the files in `last` at the very end), so that an
interrupted run leaves no report that looks complete."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from typing import Callable, Sequence

import numpy as np


def prepare_output(out: str, force: bool = False) -> str:
    """Checks `out` before any work: creatable, writable, and empty unless `force`. Returns its path."""
    out = os.path.abspath(out)
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"out: {out} exists and is not a folder")
    if os.path.isdir(out) and os.listdir(out) and not force:
        raise ValueError(f"out: {out} exists and is not empty; use --force to replace its report")
    try:
        os.makedirs(out, exist_ok=True)
        probe = tempfile.mkdtemp(prefix=".cmlarm-probe-", dir=out)
        os.rmdir(probe)
    except OSError as err:
        raise ValueError(f"out: cannot write into {out}: {err.strerror or err}") from None
    return out


def write_folder(out: str, fill: Callable[[str], object], last: Sequence[str]):
    """Calls fill(staging folder) (after prepare_output(out)), then moves its files into `out`: the old
    files named in `last` are removed first, and the new ones land after every other file, in order.
    Returns what fill returned. The staging folder is removed whatever happens."""
    stage = tempfile.mkdtemp(prefix=".cmlarm-partial-", dir=out)
    try:
        value = fill(stage)
        for name in last:
            if os.path.exists(os.path.join(out, name)):
                os.remove(os.path.join(out, name))
        order = {name: k + 1 for k, name in enumerate(last)}
        for name in sorted(os.listdir(stage), key=lambda f: order.get(f, 0)):
            os.replace(os.path.join(stage, name), os.path.join(out, name))
        return value
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def write_report(stage: str, name: str, report: dict, markdown: str) -> dict:
    """`name`.md (the rendered report) and `name`.json (strict JSON) into the staging folder; returns the report."""
    with open(os.path.join(stage, name + ".md"), "w") as fh:
        fh.write(markdown)
    with open(os.path.join(stage, name + ".json"), "w") as fh:
        json.dump(report, fh, indent=1, allow_nan=False)
    return report




def json_safe(value):
    """NaN and infinities (no JSON numbers) as null, everywhere in a record."""
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value
