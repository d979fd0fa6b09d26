"""A sweep's summary, from its records alone: a markdown table of a chosen figure (mean, std, min, max
over the records) for each value of a chosen setting (and of a second one, the series), the failed cells
with their errors, and a plot of the figure against the setting, one line per series."""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from .spec import Spec, _show

#: The longest figure name (bytes): it names the plot's file, FIGURE-by-SETTING.png, which a file system
#: keeps to 255 bytes; the records' fields are short words.
MAX_FIGURE_NAME = 100
SUMMARY_FILE = "summary.md"


@dataclasses.dataclass
class Group:
    """The records of one value of the setting (and of the series): the figure's values, the cells."""

    by: Any
    series: Any
    values: List[float]
    cells: int
    failed: int


def rows(lines: Sequence[dict]) -> List[dict]:
    """One row per record of every finished cell: the record's fields, then the cell's settings (a setting
    wins over a record's field of the same name)."""
    return [{**rec, **line["settings"]} for line in lines if line["status"] == "done" for rec in line["records"]]


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def numeric_figures(table: Sequence[dict], spec: Spec) -> List[str]:
    """The names of the records' numeric fields that are no setting."""
    names = dict.fromkeys(k for r in table for k, v in r.items() if _number(v) and k not in spec.values)
    return list(names)


def choices(spec: Spec, figure: Optional[str], by: Optional[str], series: Optional[str]) -> tuple:
    """(figure, by, series): as given, else the spec's [report], else the experiment's figure, the first
    swept setting that is no seed (else the first swept, else the first) and no series."""
    figure = figure or spec.report.get("figure") or spec.experiment.figure
    if not isinstance(figure, str) or "\0" in figure or len(figure.encode()) > MAX_FIGURE_NAME:
        raise ValueError(f"figure: is {_show(figure)}; a figure is the name of a numeric field of the records "
                         f"(at most {MAX_FIGURE_NAME} bytes, no NUL)")
    swept = spec.swept
    default_by = next((k for k in swept if "seed" not in k), swept[0] if swept else next(iter(spec.values)))
    by = by or spec.report.get("by") or default_by
    series = series or spec.report.get("series")
    for key, name in (("by", by), ("series", series)):
        if name is not None and name not in spec.values:
            raise ValueError(f"{key}: {name!r} is no setting of the sweep; use one of {', '.join(spec.values)}")
    if series == by:
        series = None
    return figure, by, series


def groups(spec: Spec, lines: Sequence[dict], figure: str, by: str, series: Optional[str]) -> List[Group]:
    """The groups in the order of the spec's values (NaN and null values of the figure are left out); one pass
    over the lines and records, each put in its group by its settings."""
    table = rows(lines)
    if table and figure not in numeric_figures(table, spec):
        raise ValueError(f"figure: {figure!r} is no numeric figure of the records; "
                         f"use one of {', '.join(numeric_figures(table, spec))}")
    out: Dict[tuple, Group] = {(b, s): Group(b, s, [], 0, 0) for b in spec.values[by]
                               for s in (spec.values[series] if series else [None])}

    def group(settings: dict) -> Optional[Group]:
        try:
            return out.get((settings.get(by), settings.get(series) if series else None))
        except TypeError:  # a setting that is no value (a damaged line's): in no group
            return None

    for line in lines:
        g = group(line["settings"])
        if g is not None:
            g.cells += 1
            g.failed += line["status"] == "failed"
    for r in table:
        g = group(r)
        v = r.get(figure)
        if g is not None and _number(v) and math.isfinite(float(v)):
            g.values.append(float(v))
    return list(out.values())


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def markdown(spec: Spec, lines: Sequence[dict], cells: int, figure: str, by: str, series: Optional[str],
             version: str, plot: Optional[str]) -> str:
    """The summary as markdown."""
    done = sum(line["status"] == "done" for line in lines)
    failed = len(lines) - done
    out = [f"# Sweep: {spec.experiment.name} ({os.path.basename(spec.path)})", ""]
    if spec.description:
        out += [spec.description, ""]
    fixed = ", ".join(f"{k} = {v[0]}" for k, v in spec.values.items() if len(v) == 1)
    out += [f"{cells} cells: {done} done, {failed} failed, {cells - len(lines)} not run. Code version {version}. "
            f"Records: cells.jsonl (one line per cell).", "", f"Fixed: {fixed or 'nothing'}.", "",
            f"## {figure} by {by}" + (f" and {series}" if series else ""), "",
            f"| {by} |" + (f" {series} |" if series else "") + " cells | failed | records | mean | std | min | max |",
            "|---|" + ("---|" if series else "") + "---|---|---|---|---|---|---|"]
    for g in groups(spec, lines, figure, by, series):
        stats = ([_fmt(f(g.values)) for f in (np.mean, np.std, np.min, np.max)] if g.values else ["-"] * 4)
        out.append(f"| {g.by} |" + (f" {g.series} |" if series else "") +
                   f" {g.cells} | {g.failed} | {len(g.values)} | " + " | ".join(stats) + " |")
    if plot:
        out += ["", f"![{figure} by {by}]({plot})"]
    bad = [line for line in lines if line["status"] == "failed"]
    if bad:
        out += ["", "## Failed cells", "", "| settings | error |", "|---|---|"]
        for line in bad[:50]:
            differ = ", ".join(f"{k} = {line['settings'][k]}" for k in spec.swept)
            out.append(f"| {differ} | {line['error'].splitlines()[0] if line['error'] else ''} |")
        if len(bad) > 50:
            out.append(f"| ... | {len(bad) - 50} more in cells.jsonl |")
    return "\n".join(out) + "\n"


def plot(spec: Spec, lines: Sequence[dict], figure: str, by: str, series: Optional[str], path: str) -> None:
    """The figure's mean (bars: its std) against the setting, one line per series value (PNG)."""
    from ...plots.common import pyplot

    plt = pyplot()
    gs = groups(spec, lines, figure, by, series)
    xs = list(spec.values[by])
    numeric = all(_number(x) for x in xs)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for s in spec.values[series] if series else [None]:
        mine = [g for g in gs if g.series == s and g.values]
        x = [g.by if numeric else xs.index(g.by) for g in mine]
        ax.errorbar(x, [np.mean(g.values) for g in mine], yerr=[np.std(g.values) for g in mine], marker="o",
                    capsize=3, label=None if s is None else f"{series} = {s}")
    if not numeric:
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels([str(x) for x in xs])
    ax.set_xlabel(by)
    ax.set_ylabel(f"{figure} (mean; bar: std)")
    ax.set_title(f"{spec.experiment.name}: {figure} against {by}", fontsize=10)
    if series:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def picture_name(figure: str, by: str) -> str:
    """The plot's file name in the sweep's folder."""
    return f"{figure}-by-{by}.png".replace("/", "_")


def write_summary(out: str, spec: Spec, lines: Sequence[dict], cells: int, version: str, figure: Optional[str] = None,
                  by: Optional[str] = None, series: Optional[str] = None, draw: bool = True) -> Dict[str, str]:
    """summary.md (and, with `draw` and a finished cell, FIGURE-by-SETTING.png) into `out`; returns their paths."""
    figure, by, series = choices(spec, figure, by, series)
    paths = {}
    picture = picture_name(figure, by)
    has_records = bool(rows(lines))
    if draw and has_records:
        paths["plot"] = os.path.join(out, picture)
        plot(spec, lines, figure, by, series, paths["plot"])
    paths["summary"] = os.path.join(out, SUMMARY_FILE)
    text = markdown(spec, lines, cells, figure, by, series, version, picture if "plot" in paths else None)
    with open(paths["summary"], "w") as fh:
        fh.write(text)
    return paths
