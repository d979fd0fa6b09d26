"""The library's face: a curated public namespace, no lab behind `cmlarm reach`, one derivation of the
controller's thresholds, the 3D geometry written once, one record shape."""

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cmlarm
from cmlarm import _core, records
from cmlarm.arm import kinematics


def test_all_names_exist_and_dir_is_all():
    assert len(cmlarm.__all__) == len(set(cmlarm.__all__))
    for name in cmlarm.__all__:
        assert hasattr(cmlarm, name), name
    assert sorted(dir(cmlarm)) == sorted(cmlarm.__all__)


def test_every_public_core_name_is_public_here():
    """Every public name of the compiled core is named by the package (none reached only via _core)."""
    core = {n for n in dir(_core) if not n.startswith("_")}
    assert core <= set(cmlarm.__all__), core - set(cmlarm.__all__)
    for name in core:
        if name in ("METHODS", "reach_factorize_config"):  # the Python layer's until the core has them
            continue
        assert getattr(cmlarm, name) is getattr(_core, name), name


def test_names_user_code_uses():
    for name in ("Encoder", "Codebooks", "factorize", "Arm", "Controller", "ReachConfig", "Reach", "Arm3D",
                 "make_controller", "preset", "FactorizeConfig", "random_phasors", "ring_cml", "METHODS",
                 "reach_factorize_config", "__version__"):
        assert name in cmlarm.__all__, name


def test_init_names_its_exports():
    source = Path(cmlarm.__file__).read_text()
    assert "import *" not in source


def test_reach_imports_neither_the_lab_nor_matplotlib():
    code = ("import sys, json; from cmlarm import cli; cli.build_parser(full=[], helps=False).parse_args(['reach', '1.5', '1.2']); "
            "assert cli.main(['reach', '1.5', '1.2', '--json']) == 0; "
            "bad = [m for m in sys.modules if m.startswith(('cmlarm.lab', 'matplotlib'))]; "
            "print(json.dumps(bad))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.strip().splitlines()[-1]) == []


def test_lab_commands_are_named_in_the_help():
    done = subprocess.run([sys.executable, "-m", "cmlarm", "--help"], capture_output=True, text=True)
    assert done.returncode == 0
    for name in ("encode", "reach", "presets", "experiment", "reproduce", "compare"):
        assert name in done.stdout


def test_one_list_of_methods():
    assert cmlarm.METHODS == ("resonator", "hopfield")
    assert set(cmlarm.METHODS) < set(cmlarm.FACTORIZE_METHODS) and "exhaustive" in cmlarm.FACTORIZE_METHODS
    for method in cmlarm.FACTORIZE_METHODS:
        assert cmlarm.FactorizeConfig(method=method).method == method


@pytest.mark.parametrize("preset,tolerance,aim,acceptance", [
    ("paper", None, None, "magnitude"), ("ring6", 0.02, None, "magnitude"), ("constrained", 0.2, 0.5, "real"),
    ("paper", 0.1, 1.0, "real")])
def test_reach_factorize_config_is_the_controllers(preset, tolerance, aim, acceptance):
    arm = cmlarm.Arm(cmlarm.preset(preset, d=256))
    reach = {k: v for k, v in (("tolerance", tolerance), ("aim", aim)) if v is not None}
    config = cmlarm.ReachConfig(factorize=cmlarm.FactorizeConfig(acceptance=acceptance, seed=3, parallel=4), **reach)
    cfg = cmlarm.reach_factorize_config(arm, config)
    r = cmlarm.Controller(arm, config).reach([1.0, 1.0])
    assert cfg.threshold == r.threshold_start and cfg.threshold_floor == r.threshold_floor
    assert cfg.threshold_floor <= cfg.threshold
    rest = lambda c: {k: v for k, v in c.to_dict().items() if k not in ("threshold", "threshold_floor")}  # noqa: E731
    assert rest(cfg) == rest(config.factorize)


def test_split_and_lift_one_target_and_many():
    rng = np.random.default_rng(3)
    targets = rng.uniform(-2, 2, (50, 3))
    az, plane = kinematics.split(targets)
    assert az.shape == (50,) and plane.shape == (50, 2)
    np.testing.assert_allclose(kinematics.lift(plane, az), targets, atol=1e-12)
    for t, a, p in zip(targets, az, plane):
        a1, p1 = kinematics.split(t)
        assert isinstance(a1, float) and a1 == pytest.approx(a, abs=1e-15)
        np.testing.assert_allclose(p1, p, atol=1e-15)
        np.testing.assert_allclose(kinematics.lift(np.array(p1), a1), t, atol=1e-12)
    lengths, angles = [1.0, 1.0, 0.5], [0.4, 0.3, 1.2, -0.5]
    ee = kinematics.end_effector_3d(lengths, angles)
    np.testing.assert_allclose(ee, kinematics.joints_3d(lengths, angles)[-1], atol=1e-15)
    u = sum(l * math.cos(a) for l, a in zip(lengths, angles[1:]))
    assert ee[2] == pytest.approx(sum(l * math.sin(a) for l, a in zip(lengths, angles[1:])))
    assert ee[0] == pytest.approx(u * math.cos(0.4)) and ee[1] == pytest.approx(u * math.sin(0.4))


def test_the_paper_bases_split_and_lift_are_the_general_bases():
    """kinematics.split and lift, the paper's base for arrays (numpy), are the C++ rule of every base
    (RotatingBase's split and lift) at its default settings: the same azimuth and height, the same lifted point,
    the distance from the axis within a rounding (the C++ projects; numpy takes hypot)."""
    base = _core.RotatingBase()
    for t in np.random.default_rng(5).uniform(-2, 2, (500, 3)):
        azimuth, (rho, height) = kinematics.split(t)
        s = base.split(t)
        assert azimuth in [a.angle for a in s.aims] and s.height == height
        assert s.rho == pytest.approx(rho, rel=4e-16, abs=0)
        np.testing.assert_array_equal(base.lift(np.array([[rho, height]]), azimuth)[0],
                                      kinematics.lift(np.array([rho, height]), azimuth))


def test_records_write_in_field_order_without_absent_keys():
    @dataclasses.dataclass
    class Row(records.Record):
        TAG = ("kind", "row")
        a: int
        within: float = records.key("within_0.1", 0.5)
        extra: dict = records.flat()
        missing: int = records.ABSENT
        null: object = None

    row = Row(a=1, extra={"x": 2, "y": [3]})
    assert list(row.to_dict()) == ["kind", "a", "within_0.1", "x", "y", "null"]
    assert row["within_0.1"] == 0.5 and row["null"] is None
    d = row.to_dict()
    d["y"].append(4)
    assert row.extra["y"] == [3]  # a copy
    assert json.loads(row.to_json()) == row.to_dict()


def test_one_reach_record_builder_for_2d_and_3d():
    a, b = (cmlarm.make_controller("constrained") for _ in range(2))
    r2 = cmlarm.Reach.planar(a, a.reach([1.2, 0.9]), "constrained")
    assert r2.to_dict() == cmlarm.Reach.build(b, b.reach([1.2, 0.9]), "constrained").to_dict()
    r3 = cmlarm.Arm3D("constrained", base_states=32).reach([1.0, 0.5, 0.8])
    d3 = r3.to_dict()
    assert len(d3["indices"]) == len(d3["start"]) == len(d3["angles_rad"]) == len(d3["joint_rad"]) == 4
    assert all(len(p) == 4 for p in d3["trajectory_rad"]) and d3["steps"] == len(d3["trajectory_rad"]) - 1
    assert d3["angles_rad"][0] == d3["joint_rad"][0] == d3["trajectory_rad"][-1][0]
    assert d3["base_states"] == 32 and "plane_target" not in r2.to_dict()

