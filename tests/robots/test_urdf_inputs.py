"""cmlarm.from_urdf, read_chain and robot() under odd input, as a fuzzing tester found them: reading linear in the
file's links, a default start within every joint's range for any state count, None as every keyword's default and
bad keywords named, indistinguishable states named with the option to change, and every bad file a ValueError
naming the file (and the joint or link), on the command line exit status 2."""

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import urdf_parser_py.urdf  # noqa: F401  (the robots extra)

import cmlarm
from cmlarm import cli
from cmlarm.robots import urdf as U
from cmlarm.robots import urdf_arm
from cmlarm.robots.urdf_arm import STATES
from cmlarm.robots.models import robot

DATA = Path(__file__).resolve().parents[1] / "data"
ARM3 = DATA / "arm3.urdf"
TEXT = ARM3.read_text()
#: Small settings: a build in some 20 ms.
SMALL = dict(states=8, base_states=8, d=64)


def variant(tmp_path, name, old, new, text=TEXT):
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


def with_extra_links(n, text=TEXT):
    """arm3.urdf and n more fixed links hanging below its tool, one under the other."""
    parts = [f'<link name="x{k}"/><joint name="xj{k}" type="fixed"><parent link="{"tool" if k == 0 else f"x{k - 1}"}"/>'
             f'<child link="x{k}"/><origin xyz="0 0 0.001"/></joint>\n' for k in range(n)]
    return text.replace("</robot>", "".join(parts) + "</robot>")


# ---- 1. reading is linear in the links ----------------------------------------------------------------------

class Counted(str):
    """A name that counts the comparisons and hashes made of it: a list search per link is n^2 of them."""

    ops = 0

    def __eq__(self, other):
        Counted.ops += 1
        return str.__eq__(self, other)

    def __hash__(self):
        Counted.ops += 1
        return str.__hash__(self)


def name_ops(n):
    tree = ET.fromstring(with_extra_links(n))
    for el in tree.iter():
        for key, value in el.attrib.items():
            el.set(key, Counted(value))
    Counted.ops = 0
    root, names, joints = U.chain_names("extra.urdf", tree, Counted("tool"))
    assert root == "base_link" and names == ["yaw", "shoulder", "elbow", "wrist", "tool_joint"] and len(joints) == n + 5
    return Counted.ops


def test_indexing_the_links_is_linear():
    """The name comparisons and hashes of indexing a file's links and joints and walking the chain: twice the links,
    twice the work (a list search per joint's parent and child, the quadratic step, made it four times)."""
    small, large = name_ops(1000), name_ops(2000)
    assert large <= 2.2 * small, (small, large)
    assert small < 20 * 1000  # a few per link


def test_only_the_chain_goes_to_urdf_parser_py(tmp_path, monkeypatch):
    """urdf-parser-py reads only the chain's joints: on a whole file it is quadratic (each element it consumes is
    removed from the front of a list), and 5,000 links beside the chain leave it the same 5 joints."""
    seen = []
    real = urdf_parser_py.urdf.URDF.from_xml_string.__func__

    def spy(cls, text):
        seen.append(ET.fromstring(text).findall("joint"))
        return real(cls, text)

    monkeypatch.setattr(urdf_parser_py.urdf.URDF, "from_xml_string", classmethod(spy))
    path = tmp_path / "extra.urdf"
    path.write_text(with_extra_links(5000))
    chain = U.read_chain(path, "tool")
    assert [j.name for j in chain.joints] == ["yaw", "shoulder", "elbow", "wrist", "tool_joint"]
    assert len(chain.all_joints) == 5005
    assert [[j.get("name") for j in joints] for joints in seen] == [[j.name for j in chain.joints]]
    deep = U.read_chain(path, "x4999")  # a chain of 5,005 joints: its tip 5 m along the tool's z, as the file puts it
    plain = U.read_chain(ARM3, "tool")
    zero = {j.name: np.zeros(1) for j in plain.movable}
    tool = plain.transforms(zero)[-1][0]
    assert deep.tip_positions(zero)[0] == pytest.approx((tool @ [0, 0, 5.0, 1])[:3], abs=1e-9)


def test_a_file_beyond_the_size_limit_is_refused_naming_it(tmp_path):
    path = tmp_path / "huge.urdf"
    path.write_text(TEXT.replace("</robot>", "<!--" + "x" * (16 * 2 ** 20) + "--></robot>"))
    with pytest.raises(ValueError, match=r"^urdf: .*huge\.urdf is larger than 16 MiB"):
        U.read_chain(path, "tool")


# ---- 2. the default start ------------------------------------------------------------------------------------

def test_the_default_start_is_within_every_joint_range_for_any_state_count(tmp_path):
    """The elbow limited to [0, 2.8]: the shoulder's line of states holds no state at 0 for most counts, and the
    elbow's nearest state to 0 in absolute angle left it at -0.016 rad (32 states), outside its range. Every count
    now starts with each joint within its range, as near 0 as a state of its link allows."""
    path = variant(tmp_path, "elbow.urdf", 'lower="-2.8" upper="2.8"', 'lower="0" upper="2.8"')
    for m in list(range(2, 41)) + [48, 64]:
        arm = cmlarm.from_urdf(path, "tool", lock={"wrist": 0.0}, states=m, base_states=8, d=64)
        start = dict(zip(arm.urdf.joint_names, arm.urdf.joint_positions([0.0] + list(arm.controller.arm.angles(arm._start)))))
        assert -2.5 - 1e-9 <= start["shoulder"] <= 1.0 + 1e-9 and -1e-9 <= start["elbow"] <= 2.8 + 1e-9, (m, start)
        steps = [s.span / (s.states - 1) if not s.ring else 2 * math.pi / s.states for s in arm.controller.arm.spec.segments]
        assert abs(start["shoulder"]) <= steps[0] / 2 + 1e-9 and start["elbow"] <= steps[0] / 2 + steps[1] + 1e-9, (m, start)


def test_a_narrow_range_gets_a_start_within_it_or_a_named_refusal(tmp_path):
    narrow = variant(tmp_path, "narrow.urdf", 'lower="-2.8" upper="2.8"', 'lower="0.3" upper="0.35"')
    for m in (4, 16, 37):
        arm = cmlarm.from_urdf(narrow, "tool", lock={"wrist": 0.0}, states=m, base_states=8, d=64)
        q = arm.urdf.joint_positions([0.0] + list(arm.controller.arm.angles(arm._start)))
        assert 0.3 - 1e-9 <= q[2] <= 0.35 + 1e-9
    # a full-turn shoulder and the elbow's 1e-5 rad: two rings of 16 states hold no pair 0.3 rad apart
    text = TEXT.replace('type="revolute">\n    <parent link="turret"/>', 'type="continuous">\n    <parent link="turret"/>')
    stuck = variant(tmp_path, "stuck.urdf", 'lower="-2.8" upper="2.8"', 'lower="0.3" upper="0.30001"', text)
    with pytest.raises(ValueError, match=r"stuck\.urdf: no configuration of the states has every joint within its "
                                         r"range: joint 'elbow''s range \[0\.3, 0\.30001\]"):
        cmlarm.from_urdf(stuck, "tool", lock={"wrist": 0.0}, states=16, base_states=8, d=64)


# ---- 3. keywords ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["lock", "states", "base_states", "ranges", "spacing", "tolerance", "d", "seed",
                                  "method", "start", "base_start", "bandwidth", "coarse", "polish"])
def test_none_is_the_default_for_every_keyword(name):
    arm = cmlarm.from_urdf(ARM3, "tool", **{**SMALL, name: None})
    if name == "base_states":  # the bug: "'>' not supported between instances of 'NoneType' and 'int'"
        assert arm.base_states == 64
    if name == "states":
        assert [s.states for s in arm.controller.arm.spec.segments] == [STATES] * 3


@pytest.mark.parametrize("name, value, match", [
    ("base_states", True, r"^base_states: is True; need an integer >= 2"),
    ("base_states", 16.0, r"^base_states: is 16\.0; need an integer"),
    ("base_states", -3, r"^base_states: is -3"),
    ("base_states", 0, r"^base_states: is 0"),
    ("base_states", 10 ** 30, r"^base_states: is 1000.*; at most 4096"),
    ("base_states", math.nan, r"^base_states: is nan"),
    ("base_states", "64", r"^base_states: is '64'"),
    ("states", True, r"^states: is True for joint 'shoulder'"),
    ("states", 8.0, r"^states: is 8\.0 for joint 'shoulder'"),
    ("states", 10 ** 30, r"^states: is 1000.* for joint 'shoulder'; at most 4096"),
    ("states", [8, None, 8], r"^states: is None for joint 'elbow'"),
    ("spacing", True, r"^spacing: is True"),
    ("spacing", "0.1", r"^spacing: is '0\.1'"),
    ("tolerance", True, r"^tolerance: is True; need a finite number"),
    ("tolerance", "x", r"^tolerance: is 'x'"),
    ("tolerance", math.nan, r"^tolerance: is nan"),
    ("tolerance", -1.0, r"^tolerance: is -1"),
    ("coarse", "x", r"^coarse: is 'x'"),
    ("bandwidth", "x", r"^bandwidth: is 'x'"),
    ("bandwidth", 0.0, r"^bandwidth: is 0"),
    ("d", 64.0, r"^d: is 64\.0; need an integer >= 1"),
    ("seed", -1, r"^seed: is -1"),
    ("method", 3, r"^method: is 3"),
    ("start", "x", r"^start: is 'x'; need one state index per plane joint \(3\)"),
    ("start", [10 ** 30, 0, 0], r"^start: is 1000.* for joint 'shoulder'; at most 7"),
    ("start", [1.5, 0, 0], r"^start: is 1\.5 for joint 'shoulder'"),
    ("base_start", -1, r"^base_start: is -1"),
    ("polish", "x", r"^polish: must be a bool"),
    ("bogus", 1, r"unknown setting 'bogus'"),
    ("lock", {"wrist": 10 ** 400}, r"lock: joint 'wrist' at 1000.*: a position must be a finite number"),
    ("lock", {"wrist": math.nan}, r"lock: joint 'wrist' at nan"),
    ("ranges", {"elbow": (10 ** 400, 1.0)}, r"ranges: joint 'elbow' needs \(lower, upper\), finite numbers"),
    ("ranges", {"elbow": (0.0, math.inf)}, r"ranges: joint 'elbow' needs \(lower, upper\), finite numbers"),
])
def test_a_bad_keyword_is_a_value_error_naming_it(name, value, match):
    kw = {**SMALL, name: value}
    if name == "spacing":
        del kw["states"]
    with pytest.raises(ValueError, match=match):
        cmlarm.from_urdf(ARM3, "tool", **kw)


def test_bad_paths_and_tips_are_named():
    with pytest.raises(ValueError, match=r"^urdf: the path must be a file's path, got None"):
        cmlarm.from_urdf(None, "tool")
    with pytest.raises(ValueError, match=r"arm3\.urdf: the tip None is not a link of the robot 'arm3'"):
        cmlarm.from_urdf(ARM3, None)


def test_robot_keywords_none_and_bad():
    leg = robot("a1-fr", states=None, base_states=None, tolerance=None, d=None, seed=None, spacing=None, coarse=None,
                method=None)
    assert [s.states for s in leg.controller.arm.spec.segments] == [128, 256] and leg.base_states == 256
    for name, value, match in (("tolerance", "x", r"^tolerance: is 'x'"), ("tolerance", True, r"^tolerance: is True"),
                               ("coarse", "x", r"^coarse: is 'x'"), ("base_states", 2.5, r"^base_states: is 2\.5"),
                               ("d", 0, r"^d: is 0"), ("bogus", 1, "unknown setting 'bogus'")):
        with pytest.raises(ValueError, match=match):
            robot("a1-fr", **{name: value})


# ---- 4. indistinguishable states name the joint and the option -------------------------------------------------

def test_indistinguishable_states_name_the_joint_and_the_option():
    """The core's "states: nodes 181 and 182 are indistinguishable" named no CML; the check before the build names
    the joint, the option, and a value of it that works."""
    with pytest.raises(ValueError) as err:
        cmlarm.from_urdf(ARM3, "tool", spacing=0.01, d=256)
    text = str(err.value)
    assert text.startswith("urdf: ") and "arm3.urdf: joint 'shoulder' (and 'elbow', 'wrist'): its link of 0.9 m" in text
    spacing = float(re.search(r"a spacing of at least ([0-9.]+) rad \(--spacing, spacing=\)", text).group(1))
    bandwidth = float(re.search(r"a smaller bandwidth \(bandwidth=, at most ([0-9.]+) m\)", text).group(1))
    cmlarm.from_urdf(ARM3, "tool", spacing=spacing, base_states=8, d=256)
    cmlarm.from_urdf(ARM3, "tool", spacing=0.01, bandwidth=bandwidth, base_states=8, d=256)
    with pytest.raises(ValueError) as err:
        cmlarm.from_urdf(ARM3, "tool", states=[700, 64, 64], base_states=8, d=256)
    most = int(re.search(r"joint 'shoulder': .* 700 states \(--states\).* at most (\d+) states for it \(--states, states=\)",
                         str(err.value)).group(1))
    cmlarm.from_urdf(ARM3, "tool", states=[most, 64, 64], base_states=8, d=256)


def test_a_link_the_core_refuses_after_the_check_is_still_named(monkeypatch):
    """The core sums in floats: a link at the edge that the check lets through and the core's CML refuses is named
    too (the check's threshold raised here to let 700 states through)."""
    monkeypatch.setattr(urdf_arm, "MAX_NODE_SIMILARITY", 0.99995)
    with pytest.raises(ValueError, match=r"arm3\.urdf: joint 'shoulder': its link's states are at the edge of what the "
                                         r"encoder tells apart \((segments\[\d+\]\.)?states: nodes \d+ and \d+ are "
                                         r"indistinguishable"):
        cmlarm.from_urdf(ARM3, "tool", states=[700, 8, 8], base_states=8, d=64)


def test_a_link_too_short_for_any_count_is_named(tmp_path):
    short = variant(tmp_path, "short.urdf", 'xyz="0.8 0.05 0"', 'xyz="0.000001 0.05 0"')
    with pytest.raises(ValueError, match=r"short\.urdf: joint 'elbow': its link of 1e-06 m .*even 2 states of it are "
                                         r"indistinguishable .*lock the joint \(lock=\{'elbow': 0.0\}\)"):
        cmlarm.from_urdf(short, "tool", **SMALL)
    zero = variant(tmp_path, "zero.urdf", 'xyz="0.8 0.05 0"', 'xyz="1e-300 0.05 0"')
    with pytest.raises(ValueError, match=r"zero\.urdf: joint 'elbow' and joint 'wrist' are at the same point of the plane"):
        cmlarm.from_urdf(zero, "tool", **SMALL)
    tiny = tmp_path / "tiny.urdf"  # every origin 1e-300 of arm3's: the units, not a link, are wrong
    tiny.write_text(re.sub(r'(?<=<origin )xyz="([^"]*)"',
                           lambda m: 'xyz="' + " ".join(f"{1e-300 * float(v):.17g}" for v in m.group(1).split()) + '"', TEXT))
    with pytest.raises(ValueError, match=r"tiny\.urdf: the arm's links to 'tool' sum to 2\.11e-300 m; at least 1e-06 m"):
        cmlarm.from_urdf(tiny, "tool", **SMALL)


# ---- 5. bad files: a ValueError naming the file (and the joint or link), exit 2 on the command line -------------

def bad_files(tmp_path):
    utf8 = tmp_path / "latin.urdf"
    utf8.write_bytes(TEXT.encode().replace(b'name="arm3"', b'name="arm\xe93"'))
    return [
        (utf8, "tool", r"latin\.urdf is not UTF-8 text \(byte \d+"),
        (variant(tmp_path, "notxml.urdf", TEXT, '{"robot": 1}'), "tool", r"notxml\.urdf does not parse as XML: "),
        (variant(tmp_path, "empty.urdf", TEXT, ""), "tool", r"empty\.urdf is empty"),
        (variant(tmp_path, "png.urdf", TEXT, "\x89PNG\r\n"), "tool", r"png\.urdf does not parse as XML"),
        (variant(tmp_path, "html.urdf", TEXT, "<html/>"), "tool", r"html\.urdf: the root element is <html>, not <robot>"),
        (tmp_path, "tool", r"is not a file \(a folder\)"),
        (ARM3, "nose", r"arm3\.urdf: the tip 'nose' is not a link of the robot 'arm3'"),
        (variant(tmp_path, "long.urdf", 'xyz="0.9 0 0"', 'xyz="1e200 0 0"'), "tool",
         r"long\.urdf: joint 'elbow': <origin xyz> \[1e\+200, 0\.0, 0\.0\] is more than 1e\+06 m"),
        (variant(tmp_path, "far.urdf", 'xyz="0.1 0.2 0.3"', 'xyz="1e308 1e308 0.3"'), "tool",
         r"far\.urdf: joint 'yaw': <origin xyz>"),
        (variant(tmp_path, "nan.urdf", 'xyz="0.1 0.2 0.3"', 'xyz="nan 0.2 0.3"'), "tool",
         r"nan\.urdf: joint 'yaw': <origin> must have three finite"),
        (variant(tmp_path, "entity.urdf", '<?xml version="1.0"?>', '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "b">]>'),
         "tool", r"entity\.urdf declares XML entities"),
    ]


def test_bad_files_are_value_errors_naming_the_file(tmp_path):
    for path, tip, match in bad_files(tmp_path):
        with pytest.raises(ValueError, match=r"^urdf: .*" + match):
            cmlarm.from_urdf(path, tip, **SMALL)


def test_bad_files_exit_2_on_the_command_line(tmp_path, capsys):
    for path, tip, match in bad_files(tmp_path):
        assert cli.main(["reach", "0.5", "0.6", "1.2", "--urdf", str(path), "--tip", tip, "--states", "8",
                         "--base-states", "8"]) == 2
        err = capsys.readouterr().err
        assert re.search(match, err) and "Traceback" not in err, err
    args = ["reach", "0.5", "0.6", "1.2", "--urdf", str(ARM3), "--tip", "tool", "--base-states", "8"]
    assert cli.main(args + ["--spacing", "0.01"]) == 2
    assert "joint 'shoulder'" in capsys.readouterr().err
    elbow = variant(tmp_path, "elbow.urdf", 'lower="-2.8" upper="2.8"', 'lower="0" upper="2.8"')
    assert cli.main(["reach", "0.5", "0.6", "1.2", "--urdf", str(elbow), "--tip", "tool", "--lock", "wrist=0",
                     "--states", "32", "--d", "256", "--base-states", "8"]) in (0, 1)  # item 2: it starts, and reaches


# ---- odd URDFs: trees that are not, names, limits, axes, depth -----------------------------------------------

@pytest.mark.parametrize("old, new, match", [
    ('<parent link="base_link"/><child link="turret"/>', '<parent link="tool"/><child link="turret"/>',
     r"the links 'turret', 'upper', 'fore', 'hand', 'tool' are not below the root 'base_link': their joints form a loop"),
    ('<link name="base_link"/>', "", r"joint 'yaw' names the link 'base_link', which the file does not define"),
    ('<link name="tool"/>', '<link name="tool"/><link name="a"/><link name="b"/><joint name="ab" type="fixed"><parent '
     'link="a"/><child link="b"/></joint><joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>',
     r"the links 'a', 'b' are not below the root 'base_link': their joints form a loop"),
    ('<link name="tool"/>', '<link name="tool"/><link name="extra"/>', r"has 2 root links \(base_link, extra\)"),
    ('<parent link="upper"/>', '<parent link="nowhere"/>', r"joint 'elbow' names the link 'nowhere', which the file"),
    ('<parent link="upper"/>', "", r"joint 'elbow' has no <parent link="),
    ('<link name="tool"/>', '<link name="tool"/><link name="tool"/>', r"two <link> elements are named 'tool'"),
    ('<joint name="wrist"', '<joint name="elbow"', r"two <joint> elements are named 'elbow'"),
    ('<link name="fore"/>', "<link/>", r"<link> number 4 has no name"),
    ('<limit lower="-2.8" upper="2.8" effort="1" velocity="1"/>', "", r"joint 'elbow' is revolute without <limit"),
    ('<axis xyz="0 -1 0"/>', '<axis xyz="0 0 0"/>', r"joint 'elbow': <axis xyz> must be a non-zero finite vector"),
    ('lower="-2.8" upper="2.8"', 'lower="1e15" upper="1e16"', r"joint 'elbow': <limit> \[1000000000000000\.0, 1e\+16\] "
                                                              r"rad is more than 1e\+06 rad from 0"),
    ('lower="-2.8" upper="2.8"', 'lower="2.8" upper="-2.8"', r"joint 'elbow': <limit> needs finite lower <= upper"),
    ('type="revolute">\n    <parent link="upper"/>', 'type="floating">\n    <parent link="upper"/>',
     r"joint 'elbow' on the chain to the tip is floating"),
])
def test_odd_urdfs_are_refused_naming_the_element(tmp_path, old, new, match):
    path = variant(tmp_path, "odd.urdf", old, new)
    with pytest.raises(ValueError, match=r"^urdf: .*odd\.urdf.*" + match):
        cmlarm.from_urdf(path, "tool", **SMALL)


def test_odd_but_valid_urdfs_are_read(tmp_path):
    """Limits of +-1e16 (some files' "no limit") and +-1e308 (its range overflowed the random poses' draw), an axis
    of 1e308 (its norm overflowed, leaving a zero axis) and one of 1e-300, a range far from 0 (its joint positions
    were wrapped by a loop of whole turns): the same arm as the plain file where they mean the same."""
    plain = cmlarm.from_urdf(ARM3, "tool", **SMALL)
    for name, old, new in (("e16", 'lower="-2.8" upper="2.8"', 'lower="-1e16" upper="1e16"'),
                           ("e308", 'lower="-2.8" upper="2.8"', 'lower="-1e308" upper="1e308"'),
                           ("axis_big", '<axis xyz="0 -1 0"/>', '<axis xyz="0 -1e308 0"/>'),
                           ("axis_small", '<axis xyz="0 -1 0"/>', '<axis xyz="0 -1e-300 0"/>')):
        arm = cmlarm.from_urdf(variant(tmp_path, name + ".urdf", old, new), "tool", **SMALL)
        assert arm.urdf.signs == plain.urdf.signs, name
        assert arm.controller.arm.lengths == pytest.approx(plain.controller.arm.lengths, abs=1e-12), name
        rec = arm.reach([0.5, 0.6, 1.2])
        assert np.all(np.isfinite(rec.joint_positions)) and abs(rec.joint_positions[2]) <= math.pi + 1e-9, name
    far = variant(tmp_path, "far.urdf", 'lower="-2.8" upper="2.8"', 'lower="100000" upper="100001"')
    arm = cmlarm.from_urdf(far, "tool", lock={"wrist": 0.0}, **SMALL)
    for _ in range(3):
        rec = arm.reach([0.5, 0.6, 1.2])
        assert 100000 - 1e-6 <= rec.joint_positions[2] <= 100001 + 1e-6


def test_deep_chains_and_many_joints(tmp_path):
    """A tip 10,000 fixed links below the arm is read (linear: one walk up); a plane of 13 joints is refused by name
    before the work (at most 12 segments), where the core's message named no file."""
    deep = tmp_path / "deep.urdf"
    deep.write_text(with_extra_links(10000))
    arm = cmlarm.from_urdf(deep, "x9999", lock={"wrist": 0.0}, **SMALL)
    assert len(arm.urdf.chain.joints) == 10005 and arm.urdf.joint_names == ["yaw", "shoulder", "elbow"]
    parts = ['<robot name="snake"><link name="l0"/>']
    for k in range(15):
        axis = "0 0 1" if k == 0 else "0 1 0"
        parts.append(f'<link name="l{k + 1}"/><joint name="j{k}" type="continuous"><parent link="l{k}"/><child '
                     f'link="l{k + 1}"/><origin xyz="0.1 0 0"/><axis xyz="{axis}"/></joint>')
    parts.append('<link name="tip"/><joint name="tj" type="fixed"><parent link="l15"/><child link="tip"/>'
                 '<origin xyz="0.1 0 0"/></joint></robot>')
    snake = tmp_path / "snake.urdf"
    snake.write_text("".join(parts))
    with pytest.raises(ValueError, match=r"snake\.urdf: the chain to 'tip' has 14 moving joints after the base 'j0'; an "
                                         r"arm's plane holds at most 12 \(lock some"):
        cmlarm.from_urdf(snake, "tip", **SMALL)
    arm = cmlarm.from_urdf(snake, "tip", lock={"j13": 0.0, "j14": 0.0}, states=4, base_states=8, d=64)
    assert len(arm.controller.arm.spec.segments) == 12
