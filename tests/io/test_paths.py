"""The paths a tracked target follows (cmlarm.io.paths): each moves `speed` per tick in arc length along its
curve, as its docstring says; bad arguments are refused with a ValueError naming the argument; path files
are checked whole, naming the file and the line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cmlarm.io import paths


def gaps(points) -> np.ndarray:
    return np.linalg.norm(np.diff(np.asarray(points, float), axis=0), axis=1)


# ---- the generators ------------------------------------------------------------------------------------

@pytest.mark.parametrize("center,radius,speed", [((0.0, 0.0), 1.2, 0.05), ((0.5, -0.3), 0.4, 0.1), ((1.0, 2.0, 0.8), 1.3, 0.07)])
def test_circle_points_are_speed_apart_along_the_arc(center, radius, speed):
    pts = paths.circle(center, radius, speed=speed, ticks=400)
    c = np.asarray(center, float)
    assert pts.shape == (400, len(center))
    np.testing.assert_allclose(pts[0, :2], c[:2] + [radius, 0.0], atol=1e-12)  # from angle 0
    np.testing.assert_allclose(np.linalg.norm(pts[:, :2] - c[:2], axis=1), radius, atol=1e-12)
    if len(center) == 3:
        np.testing.assert_allclose(pts[:, 2], c[2])  # a horizontal circle at the centre's height
    angle = np.unwrap(np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0]))
    np.testing.assert_allclose(np.diff(angle) * radius, speed, rtol=1e-9)  # arc length, counter-clockwise
    # the chord is the arc's: 2 R sin(speed / 2R)
    np.testing.assert_allclose(gaps(pts), 2 * radius * math.sin(speed / (2 * radius)), rtol=1e-9)


def test_figure_eight_points_are_speed_apart_on_the_curve():
    w, h, speed = 2.0, 1.0, 0.05
    pts = paths.figure_eight((0.2, 0.1), w, h, speed=speed, ticks=600)
    assert pts.shape == (600, 2)
    g = gaps(pts)
    # chords of arcs of length `speed` (the tightest bend, radius ~0.2, makes a chord 0.24 % short)
    assert np.all(g <= speed * (1 + 1e-9)) and np.all(g >= 0.995 * speed), (g.min(), g.max())
    x, y = (pts[:, 0] - 0.2) / (w / 2), (pts[:, 1] - 0.1) / (h / 2)
    # on the curve x = sin u, y = sin 2u (scaled by w/2, h/2): y^2 = 4 x^2 (1 - x^2)
    np.testing.assert_allclose(y ** 2, 4 * x ** 2 * (1 - x ** 2), atol=1e-4)
    # it closes: one lap is the curve's length, and the path comes back to its start
    u = np.linspace(0, 2 * np.pi, 200001)
    lap = np.sum(gaps(np.stack([w / 2 * np.sin(u), h / 2 * np.sin(2 * u)], 1)))
    k = int(round(lap / speed))
    assert np.linalg.norm(pts[k] - pts[0]) < 2 * speed


def test_line_walks_back_and_forth_speed_per_tick():
    a, b, speed = np.array([-1.0, 0.5]), np.array([1.5, 1.0]), 0.07
    L = float(np.linalg.norm(b - a))
    pts = paths.line(a, b, speed=speed, ticks=300)
    np.testing.assert_allclose(pts[0], a)
    u = (b - a) / L
    s = (pts - a) @ u  # arc length from the start
    np.testing.assert_allclose(pts, a + np.outer(s, u), atol=1e-12)  # on the segment
    assert s.min() >= -1e-12 and s.max() <= L + 1e-12
    # the distance walked between ticks, going to an end and back when it turns there
    ds = np.abs(np.diff(s))
    turn_far = (2 * L - s[:-1] - s[1:])
    turn_near = s[:-1] + s[1:]
    walked = np.where(np.isclose(ds, speed), ds, np.where(np.isclose(turn_far, speed), turn_far, turn_near))
    np.testing.assert_allclose(walked, speed, rtol=1e-9)
    assert np.sum(~np.isclose(ds, speed)) >= 4  # it turned
    three = paths.line((0, 0, 0), (1, 1, 1), speed=0.1, ticks=20)
    assert three.shape == (20, 3)


@pytest.mark.parametrize("start,within", [((0.5, 0.5), math.inf), ((0.5, 0.5), 0.4), ((0.0, 1.0, 0.5), 0.3)])
def test_random_walk_steps_are_speed_long_and_seeded(start, within):
    speed = 0.05
    pts = paths.random_walk(start, speed=speed, ticks=500, seed=7, within=within)
    assert pts.shape == (500, len(start))
    np.testing.assert_allclose(pts[0], start)
    np.testing.assert_allclose(gaps(pts), speed, rtol=1e-9)
    if math.isfinite(within):
        assert np.max(np.linalg.norm(pts - np.asarray(start), axis=1)) <= within + 1e-9
    np.testing.assert_array_equal(pts, paths.random_walk(start, speed=speed, ticks=500, seed=7, within=within))
    assert not np.allclose(pts, paths.random_walk(start, speed=speed, ticks=500, seed=8, within=within))


@pytest.mark.parametrize("within", [0.0, -1.0, float("nan"), 0.03])
def test_random_walk_a_bound_it_cannot_walk_in_is_refused_or_walked(within):
    """within <= 0 or NaN is no bound at all, and within < speed leaves no step of length `speed` from the
    start: today within = 0 gives NaN points (a heading of 0 / 1e-12 normalized), within = 0.03 with
    speed 0.05 gives a walk that never moves, and NaN is taken as no bound."""
    try:
        pts = paths.random_walk((0.5, 0.5), speed=0.05, ticks=20, seed=1, within=within)
    except ValueError as err:
        assert "within" in str(err)
        return
    assert np.all(np.isfinite(pts))
    np.testing.assert_allclose(gaps(pts), 0.05, rtol=1e-9)


def test_one_tick_is_the_start():
    np.testing.assert_allclose(paths.circle((0, 0), 1.0, ticks=1), [[1.0, 0.0]])
    np.testing.assert_allclose(paths.line((0, 0), (1, 0), ticks=1), [[0.0, 0.0]])
    np.testing.assert_allclose(paths.random_walk((2, 3), ticks=1), [[2.0, 3.0]])


BAD = [
    ("speed", lambda: paths.circle(speed=0.0)),
    ("speed", lambda: paths.circle(speed=-0.1)),
    ("speed", lambda: paths.circle(speed=float("nan"))),
    ("speed", lambda: paths.circle(speed=math.inf)),
    ("speed", lambda: paths.circle(speed="0.1")),
    ("speed", lambda: paths.circle(speed=True)),
    ("ticks", lambda: paths.circle(ticks=0)),
    ("ticks", lambda: paths.circle(ticks=2.5)),
    ("ticks", lambda: paths.circle(ticks=True)),
    ("ticks", lambda: paths.line((0, 0), (1, 1), ticks=-1)),
    ("radius", lambda: paths.circle(radius=0.0)),
    ("radius", lambda: paths.circle(radius=-1.0)),
    ("radius", lambda: paths.circle(radius=float("nan"))),
    ("radius", lambda: paths.circle(radius="1")),
    ("center", lambda: paths.circle(center=(0.0,))),
    ("center", lambda: paths.circle(center=(0.0, float("nan")))),
    ("center", lambda: paths.circle(center="ab")),
    ("center", lambda: paths.figure_eight(center=(1, 2, 3, 4))),
    ("width", lambda: paths.figure_eight(width=0.0)),
    ("height", lambda: paths.figure_eight(height=-1.0)),
    ("width", lambda: paths.figure_eight(width="a")),
    ("start", lambda: paths.line((0, 0, 0, 0), (1, 1))),
    ("stop", lambda: paths.line((0, 0), (1, 1, 1))),
    ("^stop: is start", lambda: paths.line((1, 1), (1, 1))),
    ("start", lambda: paths.random_walk((float("inf"), 0))),
    ("speed", lambda: paths.random_walk((0, 0), speed=0)),
    ("seed", lambda: paths.random_walk((0, 0), seed=-1)),
]


@pytest.mark.parametrize("name,call", BAD, ids=[f"{n}-{i}" for i, (n, _) in enumerate(BAD)])
def test_bad_arguments_are_refused_naming_them(name, call):
    with pytest.raises(ValueError, match=name):
        call()


# ---- path files ----------------------------------------------------------------------------------------

def write(tmp_path, text, name="p.csv", encoding="utf-8"):
    p = tmp_path / name
    p.write_text(text, encoding=encoding)
    return str(p)


def test_read_path_2d_and_3d(tmp_path):
    pts = paths.read_path(write(tmp_path, "t,x,y\n0,1.2,0\n0.5,1.2,0.05\n1,1.1,0.1\n"))
    np.testing.assert_allclose(pts, [[1.2, 0], [1.2, 0.05], [1.1, 0.1]])
    pts = paths.read_path(write(tmp_path, " T , X , Y , Z \n0,1,2,3\n\n2,4,5,6\n", "q.csv", "utf-8-sig"))
    np.testing.assert_allclose(pts, [[1, 2, 3], [4, 5, 6]])  # case, spaces, a BOM and a blank line
    np.testing.assert_allclose(paths.read_path(write(tmp_path, "t,x,y\n-5,1,1\n", "one.csv")), [[1, 1]])


@pytest.mark.parametrize("text,line,words", [
    ("", None, "empty"),
    ("t,x,y\n", None, "no rows"),
    ("x,y\n1,2\n", None, "header"),
    ("t,y,x\n0,1,2\n", None, "header"),
    ("t,x,y\n0,1,2\n0,1,2\n", 3, "t must increase"),
    ("t,x,y\n0,1,2\n2,1,2\n1,1,2\n", 4, "t must increase"),
    ("t,x,y\n0,1,2\n1,nan,2\n", 3, "finite"),
    ("t,x,y\n0,1,2\n1,1,-inf\n", 3, "finite"),
    ("t,x,y\nnan,1,2\n1,1,2\n", 2, "finite"),
    ("t,x,y\n0,1,2\n1,a,2\n", 3, ""),
    ("t,x,y\n0,1,2\n1,1\n", 3, "values"),
    ("t,x,y,z\n0,1,2,3\n1,1,2,3,4\n", 3, "values"),
    ("t,x,y\n\n0,1,2\n\n0,1,2\n", 5, "t must increase"),  # blank lines count as lines of the file
    ("t,x,y\n0,1,2\n\n\n1,1,2\n1,1,2\n", 6, "t must increase"),
])
def test_read_path_refuses_a_bad_file_naming_it_and_the_line(tmp_path, text, line, words):
    path = write(tmp_path, text)
    with pytest.raises(ValueError) as err:
        paths.read_path(path)
    msg = str(err.value)
    assert msg.startswith("path:") and path in msg and words in msg, msg
    if line is not None:
        assert f"line {line}:" in msg, msg


def test_read_path_refuses_missing_and_binary_files(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        paths.read_path(str(tmp_path / "missing.csv"))
    p = tmp_path / "b.csv"
    p.write_bytes(b"t,x,y\n\xff\xfe\x00\n")
    with pytest.raises(ValueError, match="UTF-8"):
        paths.read_path(str(p))


def test_parse_circle():
    assert paths.parse_circle("0,0,1.2") == ([0.0, 0.0], 1.2)
    assert paths.parse_circle("1, -2, 0.5, 0.8") == ([1.0, -2.0, 0.8], 0.5)
    for bad in ("0,0", "0,0,1,2,3", "a,b,c", "0,0,nan", "0,inf,1", ""):
        with pytest.raises(ValueError, match="circle"):
            paths.parse_circle(bad)
