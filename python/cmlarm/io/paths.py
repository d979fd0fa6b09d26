"""Paths a tracked target follows, one point per control tick.

Every path moves its point `speed` per tick along a curve (arc length, not the curve's parameter), so
ticks are comparable across shapes: a circle, a figure eight, a segment walked back and forth, a seeded
random walk. Each returns an array (ticks, k) of k = 2 or 3 coordinates.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

#: The most ticks a path holds (docs/guide/limits.md): a day at 100 Hz; its array some 200 MB.
MAX_TICKS = 10 ** 7


def _number(value, name: str, positive: bool = True, infinite: bool = False) -> float:
    """A real number (not a bool), finite (or +inf where allowed) and > 0 where asked."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: is {value!r}; must be a number")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not (infinite and v > 0)) or (positive and not v > 0):
        raise ValueError(f"{name}: is {value!r}; must be {'> 0 and ' if positive else ''}finite" + (" (or inf)" if infinite else ""))
    return v


def _check(speed: float, ticks: int) -> None:
    _number(speed, "speed")
    if isinstance(ticks, bool) or not isinstance(ticks, (int, np.integer)) or not 1 <= ticks <= MAX_TICKS:
        raise ValueError(f"ticks: is {ticks!r}; must be an integer in 1..{MAX_TICKS}")


def _arc(speed: float, ticks: int, period: float, first: int = 0) -> np.ndarray:
    """The arc length of each tick, first .. first + ticks - 1, modulo `period`: exact for any finite speed (the
    speed is reduced modulo the period first, so that speed x tick never overflows)."""
    step = math.fmod(speed, period) if math.isfinite(period) else speed
    return np.mod(step * np.arange(first, first + ticks, dtype=float), period)


def _point(value: Sequence[float], name: str) -> np.ndarray:
    try:
        p = np.asarray(value, float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be 2 or 3 finite coordinates, got {value!r}") from None
    if p.ndim != 1 or p.size not in (2, 3) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name}: must be 2 or 3 finite coordinates, got {value!r}")
    return p


def along(polyline: np.ndarray, speed: float, ticks: int, closed: bool) -> np.ndarray:
    """Points `speed` apart in arc length along a polyline (m, k), from its first vertex; a closed one loops,
    an open one is walked back and forth."""
    _check(speed, ticks)
    pts = np.asarray(polyline, float)
    if closed:
        pts = np.vstack([pts, pts[:1]])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = cum[-1]
    if not total > 0:
        raise ValueError("path: has zero length")
    s = _arc(speed, ticks, total) if closed else total - np.abs(_arc(speed, ticks, 2 * total) - total)
    return np.stack([np.interp(s, cum, pts[:, j]) for j in range(pts.shape[1])], axis=1)


def circle(center: Sequence[float] = (0.0, 0.0), radius: float = 1.2, speed: float = 0.05, ticks: int = 300,
           first: int = 0) -> np.ndarray:
    """A circle in the plane (a 3D center: at its height), counter-clockwise from angle 0; ticks `first` ..
    `first` + `ticks` - 1 of it (a long circle made in pieces)."""
    c = _point(center, "center")
    _number(radius, "radius")
    _check(speed, ticks)
    if isinstance(first, bool) or not isinstance(first, (int, np.integer)) or not 0 <= first <= MAX_TICKS:
        raise ValueError(f"first: is {first!r}; must be an integer in 0..{MAX_TICKS}")
    a = _arc(speed, ticks, 2 * math.pi * radius, first) / radius
    out = np.tile(c, (ticks, 1))
    out[:, 0] += radius * np.cos(a)
    out[:, 1] += radius * np.sin(a)
    return out


def figure_eight(center: Sequence[float] = (0.0, 0.0), width: float = 2.0, height: float = 1.0, speed: float = 0.05,
                 ticks: int = 300) -> np.ndarray:
    """A lemniscate of Gerono-like shape, `width` by `height`, through its center."""
    c = _point(center, "center")
    _number(width, "width")
    _number(height, "height")
    u = np.linspace(0, 2 * np.pi, 2001)[:-1]
    curve = np.tile(c, (u.size, 1))
    curve[:, 0] += width / 2 * np.sin(u)
    curve[:, 1] += height / 2 * np.sin(u) * np.cos(u) * 2
    return along(curve, speed, ticks, closed=True)


def line(start: Sequence[float], stop: Sequence[float], speed: float = 0.05, ticks: int = 300) -> np.ndarray:
    """The segment from start to stop, walked back and forth."""
    a, b = _point(start, "start"), _point(stop, "stop")
    if a.size != b.size:
        raise ValueError(f"stop: has {b.size} coordinates, start has {a.size}")
    if np.array_equal(a, b):
        raise ValueError(f"stop: is start ({', '.join(f'{v:g}' for v in a)}); a line needs two points")
    return along(np.stack([a, b]), speed, ticks, closed=False)


def random_walk(start: Sequence[float], speed: float = 0.05, ticks: int = 300, seed: int = 0,
                within: float = math.inf) -> np.ndarray:
    """Steps of length `speed` in directions that turn by a normal angle (sd 0.5 rad) per tick, reflected back
    towards the start when farther than `within` from it."""
    p = _point(start, "start")
    _check(speed, ticks)
    _number(within, "within", infinite=True)
    if within < speed:
        raise ValueError(f"within: is {within!r}; must be at least the speed {speed!r}, or the walk cannot move")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: is {seed!r}; must be an integer >= 0")
    rng = np.random.default_rng(seed)
    out = np.empty((ticks, p.size))
    heading = rng.normal(size=p.size)
    for t in range(ticks):
        out[t] = p
        heading = heading / np.linalg.norm(heading) + rng.normal(scale=0.5, size=p.size)
        heading /= np.linalg.norm(heading)
        if np.linalg.norm(p + speed * heading - out[0]) > within:
            heading = (out[0] - p) / max(np.linalg.norm(out[0] - p), 1e-12)
        p = p + speed * heading
    if not np.all(np.isfinite(out)):
        raise ValueError(f"speed: is {speed!r}; {ticks} steps of it leave the largest number a float holds")
    return out


def read_path(path: str) -> np.ndarray:
    """The points of a path file, checked whole before the first tick: a CSV with header t,x,y or t,x,y,z,
    then one row per tick with strictly increasing t. Returns (ticks, 2 or 3)."""
    from .csvfile import read_points

    from .. import _core

    _, rows, lines = read_points(path, "path", (("t", "x", "y"), ("t", "x", "y", "z")), max_abs=_core.MAX_TARGET_DISTANCE)
    steps = np.diff(rows[:, 0])
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        raise ValueError(f"path: {path} line {lines[i]}: t must increase from row to row (t = {rows[i, 0]:g} "
                         f"after {rows[i - 1, 0]:g})")
    return rows[:, 1:]


def parse_circle(text: str) -> tuple:
    """(center, radius) of "CX,CY,R" (a circle in the plane) or "CX,CY,R,Z" (a horizontal circle at height Z)."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"circle: is {text!r}; give CX,CY,R or CX,CY,R,Z") from None
    if len(values) not in (3, 4) or not all(math.isfinite(v) for v in values):
        raise ValueError(f"circle: is {text!r}; give CX,CY,R or CX,CY,R,Z (finite numbers)")
    center = values[:2] + values[3:]
    return center, values[2]
