"""`cmlarm reproduce`: the report's rows recomputed here from its raw records, with kinematics of our own."""

import json
import math
import os

import numpy as np
import pytest

from cmlarm import cli
from cmlarm.lab import reproduce

#: The paper's Sec. IV values the report must carry beside each row.
PAPER = {
    "coverage.uniform29": 0.745, "coverage.paper": 0.988, "coverage.constrained": 0.994,
    "configurations.uniform29": 24389, "configurations.paper": 12673,
    "2d.resonator.first_init": 0.14, "2d.resonator.inits_mean": 15.0, "2d.resonator.inits_std": 12.1,
    "2d.resonator.displacement_mean": 0.071, "2d.resonator.displacement_std": 0.036,
    "2d.resonator.solutions_mean": 5.1, "2d.resonator.solutions_std": 2.3,
    "2d.hopfield.first_init": 0.10, "2d.hopfield.inits_mean": 31.6, "2d.hopfield.inits_std": 25.9,
    "2d.hopfield.displacement_mean": 0.061, "2d.hopfield.displacement_std": 0.030,
    "2d.hopfield.solutions_mean": 5.8, "2d.hopfield.solutions_std": 2.2,
    "3d.resonator.first_init": 0.15, "3d.resonator.inits_mean": 13.5, "3d.resonator.inits_std": 12.4,
    "3d.resonator.displacement_mean": 0.082, "3d.resonator.displacement_std": 0.041,
    "3d.resonator.solutions_mean": 6.74, "3d.resonator.solutions_std": 3.22,
    "3d.hopfield.first_init": 0.13, "3d.hopfield.inits_mean": 35.1, "3d.hopfield.inits_std": 29.9,
    "3d.hopfield.displacement_mean": 0.065, "3d.hopfield.displacement_std": 0.026,
    "3d.hopfield.solutions_mean": 7.28, "3d.hopfield.solutions_std": 3.01,
}
NO_PAPER = [f"{a}.{m}.displacement_similarity_correlation" for a in ("2d", "3d") for m in ("resonator", "hopfield")] + \
           ["2d.exhaustive.displacement_mean", "3d.exhaustive.displacement_mean"]


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "r"
    assert cli.main(["reproduce", "--quick", "--out", str(out), "--seed", "5", "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def report(report_dir):
    with open(report_dir / "report.json") as fh:
        return json.load(fh)


@pytest.fixture(scope="module")
def records(report_dir):
    with open(report_dir / "records.jsonl") as fh:
        return [json.loads(line) for line in fh]


def row(report, id_):
    rows = [r for r in report["rows"] if r["id"] == id_]
    assert len(rows) == 1, id_
    return rows[0]["cmlarm"]


def factorizations(records, section, method, main=True):
    return [r for r in records if r["kind"] == "factorization" and r["section"] == section and r["method"] == method
            and (r["main"] or not main)]


def test_report_has_every_row_with_the_papers_value(report):
    assert report["seed"] == 5 and report["quick"] is True
    ids = {r["id"]: r for r in report["rows"]}
    for id_, value in PAPER.items():
        assert ids[id_]["paper"] == pytest.approx(value), id_
        assert ids[id_]["cmlarm"] is not None and ids[id_]["unit"], id_
    for id_ in NO_PAPER:
        assert ids[id_]["paper"] is None and ids[id_]["cmlarm"] is not None, id_


def test_rows_recomputed_from_records(report, records, end_effector):
    for section in ("2d", "3d"):
        for method in ("resonator", "hopfield", "exhaustive"):
            recs = factorizations(records, section, method)
            assert len(recs) == 20  # --quick: 20 targets per row
            disp = np.array([np.linalg.norm(end_effector(r["lengths"], r["angles_rad"]) - r["target"]) for r in recs])
            name = f"{section}.{method}"
            assert row(report, f"{name}.displacement_mean") == pytest.approx(disp.mean(), abs=1e-9)
            if method == "exhaustive":
                continue
            assert row(report, f"{name}.displacement_std") == pytest.approx(disp.std(), abs=1e-9)
            assert row(report, f"{name}.within_0.1") == pytest.approx(np.mean(disp <= 0.1))
            inits = np.array([r["inits"] for r in recs])
            assert row(report, f"{name}.inits_mean") == pytest.approx(inits.mean())
            assert row(report, f"{name}.inits_std") == pytest.approx(inits.std())
            assert row(report, f"{name}.first_init") == pytest.approx(np.mean([r["first_init"] for r in recs]))
            sols = np.array([r["solutions"] for r in recs])
            assert row(report, f"{name}.solutions_mean") == pytest.approx(sols.mean())
            sims = np.array([r["similarity"] for r in recs])
            assert row(report, f"{name}.displacement_similarity_correlation") == pytest.approx(
                np.corrcoef(disp, sims)[0, 1], abs=1e-9)
            # the exhaustive search's similarity bounds the factorizer's, target by target
            ex = factorizations(records, section, "exhaustive")
            if section == "2d":
                assert row(report, "2d.exhaustive.above_0.99_mean") == pytest.approx(np.mean([e["above_0.99"] for e in ex]))
                # every distinct accepted configuration of a 0.99 threshold is one the exhaustive search counted
                assert all(r["solutions"] <= e["above_0.99"] for r, e in zip(recs, ex))
            assert all(r["similarity"] <= e["similarity"] + 1e-5 for r, e in zip(recs, ex))


def test_3d_targets_are_3d_and_reached_through_the_base(records):
    recs = factorizations(records, "3d", "resonator")
    for r in recs:
        assert len(r["target"]) == 3 and len(r["indices"]) == len(r["lengths"]) + 1
        azimuth = math.atan2(r["target"][1], r["target"][0])
        assert abs((r["angles_rad"][0] - azimuth + math.pi) % (2 * math.pi) - math.pi) <= math.pi / 360 + 1e-9
    reach = [r for r in records if r["kind"] == "reach" and r["section"] == "3d"]
    assert reach and sum(r["floor_violations"] + r["crossing_violations"] for r in reach) == 0


def test_coverage_rows(report, records):
    cov = {r["preset"]: r for r in records if r["kind"] == "coverage"}
    for preset in ("uniform29", "paper", "constrained"):
        assert row(report, f"coverage.{preset}") == pytest.approx(cov[preset]["covered"] / cov[preset]["grid_points"])
    assert row(report, "configurations.paper") == 19 * 23 * 29


def test_every_figure_exists(report, report_dir):
    names = {"fig3.png", "fig4b.png", "fig5.png", "fig6.png", "fig7.png", "fig8.png"}
    assert set(report["figures"]) == names
    md = (report_dir / "report.md").read_text()
    for name in names:
        with open(report_dir / name, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n", name
        assert f"]({name})" in md
    assert not [f for f in os.listdir(report_dir) if f.startswith(".")]  # no staging folder left


def test_missing_configuration_is_a_row_not_a_crash(records):
    recs = [dict(r) for r in records]
    victim = next(r for r in recs if r["kind"] == "factorization" and r["section"] == "3d"
                  and r["method"] == "resonator" and r["main"])
    victim["displacement"] = victim["plane_displacement"] = None
    rows = {r["id"]: r["cmlarm"] for r in reproduce.rows_from_records(recs)}
    assert rows["3d.resonator.found"] == pytest.approx(19 / 20)
    assert math.isfinite(rows["3d.resonator.displacement_mean"])


def test_same_seed_same_report_and_force(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    b.mkdir()
    (b / "keep.txt").write_text("mine")
    assert cli.main(["reproduce", "--quick", "--targets", "3", "--out", str(a), "--seed", "2", "--quiet"]) == 0
    assert cli.main(["reproduce", "--quick", "--targets", "3", "--out", str(b), "--seed", "2", "--quiet", "--force"]) == 0
    ra, rb = (json.loads((p / "report.json").read_text()) for p in (a, b))
    assert ra["rows"] == rb["rows"]
    assert (a / "records.jsonl").read_text() == (b / "records.jsonl").read_text()
    assert (b / "keep.txt").read_text() == "mine"


def test_bad_arguments(tmp_path, capsys):
    full = tmp_path / "full"
    full.mkdir()
    (full / "x").write_text("")
    assert cli.main(["reproduce", "--quick", "--out", str(full)]) == 2
    assert "out:" in capsys.readouterr().err
    afile = tmp_path / "afile"
    afile.write_text("")
    assert cli.main(["reproduce", "--quick", "--out", str(afile / "sub")]) == 2
    assert "out:" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        cli.main(["reproduce", "--quick", "--out", str(tmp_path / "s"), "--seed", "-1"])
    assert exc.value.code == 2 and "--seed" in capsys.readouterr().err
    with pytest.raises(ValueError, match="seed:"):
        reproduce.reproduce(str(tmp_path / "s"), seed=-1)
    with pytest.raises(SystemExit) as exc:
        cli.main(["reproduce", "--targets", "0", "--out", str(tmp_path / "t")])
    assert exc.value.code == 2 and "--targets" in capsys.readouterr().err
    with pytest.raises(ValueError, match="targets:"):
        reproduce.reproduce(str(tmp_path / "u"), targets=0)


def test_interrupted_run_leaves_no_report(tmp_path, monkeypatch, capsys):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(reproduce, "compute_records", interrupted)
    out = tmp_path / "r"
    assert cli.main(["reproduce", "--quick", "--out", str(out), "--quiet"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert os.listdir(out) == []
