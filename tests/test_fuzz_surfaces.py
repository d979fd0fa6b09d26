"""Property-based fuzzing (hypothesis) of the surfaces a user's files and options reach: scene and spec files,
CSV paths and targets, sweep specs, URDF files and the command line. Each either works or refuses with a
ValueError naming the option, the file or the key (the command line: exit 2 and no traceback); nothing else
(no other exception, no hang: every reach is bounded) is allowed."""

import io
import json
import os
import re
from contextlib import redirect_stderr, redirect_stdout

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from cmlarm import cli  # noqa: E402
from cmlarm.io.csvfile import read_points  # noqa: E402
from cmlarm.io.files import check_tree  # noqa: E402
from cmlarm.scenes.planar import scene_from_dict  # noqa: E402
from cmlarm.arm.spec import spec_from_record  # noqa: E402

HOSTILE_NUMBERS = st.sampled_from([0, -1, 1, 0.05, 1e-12, 1e-300, 1e300, 10 ** 400, -(10 ** 30), True, False,
                                   float("nan"), float("inf"), 2.5, 3, 400])
SCALARS = HOSTILE_NUMBERS | st.none() | st.text(max_size=6) | st.floats(allow_nan=True, allow_infinity=True)
KEYS = st.sampled_from(["type", "center", "radius", "size", "angle", "height", "rotation", "link_radius",
                        "obstacles", "segments", "states", "length", "graph", "start_rad", "span_rad", "d", "seed",
                        "name", "constrained", "bandwidth", "x"])
SHAPES = st.sampled_from(["circle", "box", "floor", "sphere", "cuboid", "", ["circle"], 3])
JSON = st.recursive(SCALARS | SHAPES, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(KEYS, inner, max_size=5),
                    max_leaves=20)


NAMED = re.compile(r"^([A-Za-z_][^:\n]{0,120}|/[^:\n]+): ")  # a name, or a file's path


def named(err: Exception) -> bool:
    """A ValueError whose message starts with what it names (an option, a file, a key) and a colon."""
    return isinstance(err, ValueError) and bool(NAMED.match(str(err)))


def obstacle():
    return st.fixed_dictionaries({"type": SHAPES}, optional={"center": st.lists(HOSTILE_NUMBERS, max_size=4),
                                                            "radius": HOSTILE_NUMBERS, "size": st.lists(HOSTILE_NUMBERS, max_size=4),
                                                            "angle": HOSTILE_NUMBERS, "height": HOSTILE_NUMBERS,
                                                            "rotation": st.lists(HOSTILE_NUMBERS, max_size=4)})


@settings(max_examples=300)
@given(st.one_of(JSON, st.fixed_dictionaries({"link_radius": HOSTILE_NUMBERS, "obstacles": st.lists(obstacle(), max_size=3)})))
def test_a_scene_of_anything_is_read_or_refused_by_name(data):
    try:
        check_tree(data, "scene", "s.json")  # what the file reader checks first
        scene_from_dict(data)
    except ValueError as err:
        assert named(err), err


SEGMENT = st.fixed_dictionaries({}, optional={"graph": st.sampled_from(["ring", "line", "x", 1]), "states": HOSTILE_NUMBERS,
                                             "length": HOSTILE_NUMBERS, "start_rad": HOSTILE_NUMBERS,
                                             "span_rad": HOSTILE_NUMBERS, "x": SCALARS})


@settings(max_examples=300)
@given(st.one_of(JSON, st.fixed_dictionaries({"segments": st.lists(SEGMENT, max_size=3)},
                                             optional={"d": HOSTILE_NUMBERS, "seed": HOSTILE_NUMBERS,
                                                       "constrained": SCALARS, "bandwidth": HOSTILE_NUMBERS})))
def test_a_spec_of_anything_is_read_or_refused_by_name(record):
    try:
        check_tree(record, "spec", "a.json")
        spec_from_record(record, source="a.json")
    except ValueError as err:
        assert named(err), err


CSV_TEXT = st.lists(st.sampled_from(list("txyz,.-e0123456789 \n\r\"\x00") + ["inf", "nan", "1e301", "t,x,y\n", "x" * 2000]),
                    max_size=60).map("".join)


@settings(max_examples=300)
@given(CSV_TEXT)
def test_a_csv_of_anything_is_read_or_refused_by_name(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("csv") / "p.csv"
    path.write_text(text)
    try:
        header, rows, lines = read_points(str(path), "path", (("t", "x", "y"), ("t", "x", "y", "z")), max_abs=1e300)
        assert rows.shape[0] == len(lines) >= 1 and rows.shape[1] == len(header)
    except ValueError as err:
        assert str(err).startswith("path: "), err


TOML_VALUES = st.sampled_from(["1", "-1", "0", "1e400", "nan", "inf", "true", '"x"', "[]", "[1, 1]", "[1, 2]",
                               "{start = 0, stop = 100000000}", "{start = 0, stop = 3, num = 2}", "{num = 100000000}",
                               "[[[[1]]]]", '"ring3"', '["resonator", "hopfield"]', "9" * 30])
TOML_KEYS = st.sampled_from(["experiment", "name", "seed", "preset", "method", "d", "targets", "count", "ticks",
                             "tolerance", "beta", "x"])


@settings(max_examples=200)
@given(st.lists(st.tuples(st.sampled_from(["", "[grid]\n", "[targets]\n", "[grid.factorize]\n", "[report]\n"]),
                          TOML_KEYS, TOML_VALUES), max_size=6),
       st.sampled_from(['experiment = "reach"\n', 'experiment = "track"\n', 'experiment = "factorize"\n', ""]))
def test_a_sweep_spec_of_anything_is_read_or_refused_by_name(tmp_path_factory, lines, head):
    from cmlarm.lab.sweep.spec import load_spec

    text = head + "".join(f"{table}{key} = {value}\n" for table, key, value in lines)
    path = tmp_path_factory.mktemp("sweep") / "s.toml"
    path.write_text(text)
    try:
        spec = load_spec(str(path))
        assert len(spec.cells()) >= 1
    except ValueError as err:
        assert named(err), err


URDF = open(os.path.join(os.path.dirname(__file__), "data", "arm3.urdf")).read()


@settings(max_examples=100)
@given(st.lists(st.tuples(st.integers(0, len(URDF) - 1), st.sampled_from(["", "<", ">", '"', "1e308", "nan", "-",
                                                                          "<joint", "0 0 0", "\xff", "&x;", "9" * 40])),
                max_size=3))
def test_a_damaged_urdf_is_read_or_refused_by_name(tmp_path_factory, edits):
    pytest.importorskip("urdf_parser_py")
    from cmlarm.robots.urdf_arm import from_urdf

    text = URDF
    for at, piece in sorted(edits, reverse=True):
        text = text[:at] + piece + text[at + 1:]
    path = tmp_path_factory.mktemp("urdf") / "a.urdf"
    path.write_text(text, errors="surrogateescape")
    try:
        from_urdf(str(path), "tool", lock={"wrist": 0.0}, states=8, d=256)
    except ValueError as err:
        assert named(err), err


OPTIONS = {
    "reach": ["--preset", "--seed", "--d", "--tolerance", "--method", "--base-states", "--scene", "--spec", "--json",
              "--quiet", "--tol", "--tolerence"],
    "track": ["--circle", "--ticks", "--speed", "--deadline", "--preset", "--json", "--quiet", "--out", "--plot"],
}
VALUES = st.sampled_from(["", "0", "-1", "1e308", "nan", "inf", "1e-300", "3", "ring3", "paper", "hopfield", "x",
                          "0,0,1.2", "0,0,1.2,0.5", "1,2", "/dev/null", "/no/such/file", "/dev/full", "2", "0.05"])


@settings(max_examples=60)
@given(st.sampled_from(sorted(OPTIONS)), st.lists(st.floats(-3, 3) | st.sampled_from([1e200, -1e301]), max_size=4),
       st.data())
def test_the_command_line_exits_0_1_or_2_and_never_a_traceback(command, point, data):
    argv = [command] + ([f"{v:g}" for v in point] if command == "reach" else [])
    for option in data.draw(st.lists(st.sampled_from(OPTIONS[command]), max_size=3)):
        argv.append(option)
        if option not in ("--json", "--quiet"):
            argv.append(data.draw(VALUES))
    if command == "track" and "--circle" not in argv:
        argv += ["--circle", "0,0,1.2", "--ticks", "3"]
    if command == "track" and "--ticks" in argv:
        argv[argv.index("--ticks") + 1] = "3" if argv[argv.index("--ticks") + 1] not in ("", "0", "-1", "x") else "x"
    err, out = io.StringIO(), io.StringIO()
    with redirect_stderr(err), redirect_stdout(out):
        try:
            code = cli.main(argv)
        except SystemExit as e:  # argparse's own refusals (exit 2)
            code = e.code
    assert code in (0, 1, 2), (argv, code, err.getvalue())
    assert "Traceback" not in err.getvalue(), (argv, err.getvalue())
    if code == 2 and "usage:" not in err.getvalue():
        assert err.getvalue().startswith("cmlarm: error: ") and ":" in err.getvalue()[15:], (argv, err.getvalue())
    if "--json" in argv and code in (0, 1) and command == "reach":
        assert json.loads(out.getvalue())["displacement"] >= 0
