"""`cmlarm compare`: the table's rows recomputed from the raw records, with kinematics of this test's own."""

import json
import math

import numpy as np
import pytest

from cmlarm import cli
from cmlarm.lab import compare


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare") / "c"
    assert cli.main(["compare", "--quick", "--out", str(out), "--segments", "3,4", "--quiet"]) == 0
    report = json.loads((out / "compare.json").read_text())
    records = [json.loads(line) for line in (out / "records.jsonl").read_text().splitlines()]
    return out, report, records


def test_rows_match_the_records(run, end_effector):
    _, report, records = run
    assert report["targets"] == 20 and {r["arm"] for r in report["rows"]} == {"paper", "constrained", "3d", "ring4"}
    for row in report["rows"]:
        recs = [r for r in records if r["kind"] == "solve" and r["arm"] == row["arm"] and r["solver"] == row["solver"]]
        assert len(recs) == row["targets"] == 20
        key = "snapped_angles" if row["variant"] == "snapped" else "angles"
        found = [r for r in recs if r[key] is not None]
        disp = [np.linalg.norm(end_effector(r["lengths"], r[key]) - r["target"]) for r in found]
        if found:
            assert row["displacement_mean"] == pytest.approx(np.mean(disp), abs=1e-9)
        ok = [r["snapped_success" if row["variant"] == "snapped" else "success"] for r in recs]
        assert row["success"] == pytest.approx(np.mean(ok))
        assert row["time_median_s"] == pytest.approx(np.median([r["time_s"] for r in recs]))
        for r, d in zip(found, disp):  # success means within the tolerance (and valid)
            if r["snapped_success" if row["variant"] == "snapped" else "success"]:
                assert d <= compare.TOLERANCE + 1e-12


def test_cmlarm_solvers_ran_and_respect_the_limits(run):
    _, report, _ = run
    rows = {(r["arm"], r["solver"], r["variant"]): r for r in report["rows"]}
    for arm in ("paper", "constrained", "3d", "ring4"):
        for method in ("resonator", "hopfield"):
            r = rows[(arm, f"cmlarm-{method}", "as returned")]
            assert r["success"] >= 0.9, (arm, method)
    for arm in ("constrained", "3d"):  # every pose of the planned trajectories is valid
        assert rows[(arm, "cmlarm-resonator", "as returned")]["path_violations"] == 0
    # the exhaustive search and the closed form run where they apply, and say where they do not
    assert ("paper", "exhaustive", "as returned") in rows and ("paper", "analytic-3r", "snapped") in rows
    assert {"arm": "ring4", "solver": "analytic-3r", "reason": "closed form for 3-segment chains only"} in report["skipped_cases"]
    # the closed form is exact on reachable targets; snapping it to the states costs displacement
    assert rows[("paper", "analytic-3r", "as returned")]["displacement_mean"] < 1e-6
    assert rows[("paper", "analytic-3r", "snapped")]["displacement_mean"] > 0.01


def test_hard_targets_and_outputs(run):
    out, report, _ = run
    names = {h["name"] for h in report["hard"] if h["arm"] == "paper"}
    assert {"stretched (r = reach, singular)", "the origin", "out of reach (r = 1.5 reach)",
            "wrap-around (+171 to -171 degrees)"} <= names
    far = [h for h in report["hard"] if h["name"].startswith("out of reach") and h["solver"] == "cmlarm-resonator"]
    assert far and all(not h["claimed"] for h in far)  # no false claim of success
    md = (out / "compare.md").read_text()
    for name in report["figures"]:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({name})" in md
    assert "## constrained" in md and "| cmlarm-hopfield | as returned |" in md


def test_a_named_solver_that_cannot_run_is_an_error_before_any_work(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(compare.SOLVERS["ikpy"], "module", "cmlarm_no_such_module")
    out = tmp_path / "c"
    with pytest.raises(ValueError, match="ikpy: not installed.*pip install ikpy"):
        compare.compare(str(out), solvers=["cmlarm-hopfield", "ikpy"], segments=[3], targets=3)
    with pytest.raises(ValueError, match="kdl: not installable"):
        compare.compare(str(out), solvers=["cmlarm-hopfield", "kdl"], segments=[3], targets=3)
    assert not out.exists()
    assert cli.main(["compare", "--out", str(out), "--solvers", "ikpy", "--quiet"]) == 2
    assert "pip install ikpy" in capsys.readouterr().err and not out.exists()


def test_missing_solvers_are_skipped_with_a_hint_when_none_is_named(tmp_path, monkeypatch):
    from cmlarm.lab.compare import run

    monkeypatch.setattr(compare.SOLVERS["ikpy"], "module", "cmlarm_no_such_module")
    monkeypatch.setattr(run, "SOLVERS", {k: compare.SOLVERS[k] for k in ("cmlarm-hopfield", "ikpy")})
    heard = []
    report = compare.compare(str(tmp_path / "c"), segments=[3], targets=3, on_skip=heard.append)
    assert any(m.startswith("ikpy: not installed") and "pip install ikpy" in m for m in report["skipped"])
    assert heard == report["skipped"] and {r["solver"] for r in report["rows"]} == {"cmlarm-hopfield"}
    md = (tmp_path / "c" / "compare.md").read_text()
    assert "nan" not in md and "no peer ran" in md


def test_bad_arguments(tmp_path, capsys):
    assert cli.main(["compare", "--out", str(tmp_path / "a"), "--solvers", "nope"]) == 2
    assert "solvers:" in capsys.readouterr().err
    for bad in ("0", "13", "3,x"):
        assert cli.main(["compare", "--out", str(tmp_path / "b"), "--segments", bad]) == 2
        assert "segments:" in capsys.readouterr().err
    full = tmp_path / "full"
    full.mkdir()
    (full / "x").write_text("")
    assert cli.main(["compare", "--out", str(full)]) == 2
    assert "out:" in capsys.readouterr().err


def test_configuration_count_does_not_overflow():
    case = compare.make_case("ring12")
    sizes = [len(a) for a in case.node_angles]
    assert case.configurations == pytest.approx(math.prod(float(m) for m in sizes)) and case.configurations > 1e19
    assert compare.geometric_optimum(case, np.zeros((1, 2))) is None  # too many to enumerate: no optimum


def test_scoring_is_independent_of_the_solver():
    case = compare.make_case("constrained")
    # a pose under the floor is invalid whatever a solver claims; a snapped pose lies on the arm's states
    below = [math.radians(-10), 0.0, 0.0]
    assert compare.violation(case, below)
    snapped = compare.snap(case, [1.0, 0.2, 0.3])
    for k, a in enumerate(snapped):
        assert np.min(np.abs(case.node_angles[k] - a)) < 1e-12
    rec = compare.score(case, np.array([1.0, 1.0]), compare.Solve(below, True, 0.0), case.start, None)
    assert rec["claimed"] and not rec["valid"] and not rec["success"]
