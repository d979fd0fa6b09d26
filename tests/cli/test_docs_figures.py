"""The pictures of the README and docs/ are current: each is drawn by `python -m cmlarm.lab.docs_figures`,
carries the command that drew it and cmlarm's version as PNG text, and a reach picture's command, run again,
gives the figures its PNG records (status, displacement, steps, state indices)."""

import json
import re
import shlex
from pathlib import Path

import pytest

from cmlarm import cli, plots
from cmlarm.lab import docs_figures

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.skipif(not (ROOT / "docs").is_dir(), reason="needs the repository's docs/")


def _png_text(path: Path) -> dict:
    from PIL import Image

    with Image.open(path) as im:
        return dict(im.text)


def _pictures_in_the_docs():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    for page in pages:
        for target in re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", page.read_text(encoding="utf-8")):
            yield page, (page.parent / target).resolve()


def test_every_picture_of_the_docs_is_drawn_by_the_one_command_and_says_so():
    drawn = {path: p for p in docs_figures.pictures() for path in p.paths}
    seen = set()
    for page, image in _pictures_in_the_docs():
        rel = image.relative_to(ROOT).as_posix()
        assert rel in drawn, f"{page.name} shows {rel}, which python -m cmlarm.lab.docs_figures does not draw"
        text = _png_text(image)
        assert text.get(plots.KEY_COMMAND) == drawn[rel].command, rel
        assert text.get(plots.KEY_VERSION), rel
        seen.add(rel)
    assert {"docs/reach.png", "docs/reach_3d.png", "docs/results/reproduce/fig3.png"} <= seen


def test_every_committed_png_under_docs_is_one_of_them():
    drawn = {path for p in docs_figures.pictures() for path in p.paths}
    committed = {p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").rglob("*.png")}
    assert committed <= drawn, committed - drawn


@pytest.mark.parametrize("picture", [p for p in docs_figures.pictures() if p.command.startswith("cmlarm reach")],
                         ids=lambda p: p.paths[0])
def test_a_reach_picture_shows_what_its_command_gives_now(picture, capsys):
    text = _png_text(ROOT / picture.paths[0])
    argv = shlex.split(text[plots.KEY_COMMAND])[1:]
    at = argv.index("--plot")
    del argv[at:at + 2]
    code = cli.main(argv + ["--json"])
    rec = json.loads(capsys.readouterr().out)
    shown, now = json.loads(text[plots.KEY_FIGURES]), plots.reach_figures(rec)
    assert code == (0 if rec["success"] else 1)
    assert {k: shown[k] for k in ("status", "steps", "indices")} == {k: now[k] for k in ("status", "steps", "indices")}
    assert shown["displacement"] == pytest.approx(now["displacement"], abs=1e-6)


def test_the_command_refuses_what_it_does_not_draw(tmp_path, capsys):
    assert docs_figures.main(["--only", "docs/nothing.png", "--root", str(ROOT)]) == 2
    assert "not a picture of the docs" in capsys.readouterr().err
    assert docs_figures.main(["--root", str(tmp_path)]) == 2
    assert "no docs/ folder" in capsys.readouterr().err
    assert docs_figures.main(["--list"]) == 0
    assert "cmlarm reach 1.5 1.2 --plot docs/reach.png" in capsys.readouterr().out
