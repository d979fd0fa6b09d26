"""What every picture shares: matplotlib found before any work, a picture's format checked, the PNG text (the
command that drew it, cmlarm's version, its figures) and the saving.

Every PNG carries, as PNG text, the command that drew it and cmlarm's version (:func:`metadata`); a reach's
picture also the figures it shows (status, displacement, steps, state indices), so that a test can re-run
the command and compare (tests/cli/test_docs_figures.py)."""

from __future__ import annotations

import importlib.util
import json
import os
from typing import Dict, Optional

from ..io.packages import MissingPackage

#: The PNG text keys cmlarm writes.
KEY_COMMAND, KEY_VERSION, KEY_FIGURES, KEY_DATA = "cmlarm:command", "cmlarm:version", "cmlarm:figures", "cmlarm:data"


def require_matplotlib(option: str = "plot") -> None:
    """Raises MissingPackage (before any work) unless matplotlib can be imported."""
    if importlib.util.find_spec("matplotlib") is None:
        raise MissingPackage(f"{option}: needs matplotlib, which is not installed here; install it with "
                             "`python3 -m pip install matplotlib` (it is one of cmlarm's dependencies: "
                             "`pip install .` brings it)")


#: The formats of an animation (Pillow's writer: the file's extension picks it).
ANIMATION_FORMATS = ("gif", "webp", "png", "apng")


def check_picture(path: str, option: str, animation: bool = False) -> None:
    """Before any work: matplotlib there, and `path`'s extension a format it (or, for an animation, Pillow)
    writes; ValueError naming `option` otherwise. The path itself is checked by cmlarm.io.files.check_output."""
    require_matplotlib(option)
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if animation:
        known = ANIMATION_FORMATS
    else:
        from matplotlib.backend_bases import FigureCanvasBase

        known = tuple(sorted(FigureCanvasBase.get_supported_filetypes()))
    if ext not in known:
        raise ValueError(f"{option}: {path} is of an unknown format {('.' + ext) if ext else '(no extension)'}; "
                         f"use one of {', '.join('.' + k for k in known)}")


def pyplot():
    """matplotlib's pyplot on the Agg backend (files only), imported when a picture is drawn."""
    require_matplotlib()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def metadata(command: str, figures: Optional[dict] = None, data: Optional[str] = None) -> Dict[str, str]:
    """The PNG text of a picture: the command that drew it, cmlarm's version, the figures it shows, its data."""
    from .. import _core

    meta = {KEY_COMMAND: command, KEY_VERSION: _core.__version__, "Software": f"cmlarm {_core.__version__}"}
    if figures is not None:
        meta[KEY_FIGURES] = json.dumps(figures, sort_keys=True)
    if data is not None:
        meta[KEY_DATA] = data
    return meta


def save(fig, path: str, dpi: int, meta: Optional[Dict[str, str]] = None) -> None:
    """Saves and closes a figure; a PNG gets `meta` as its text (cmlarm's version at least)."""
    meta = dict(meta or metadata(""))
    if not meta.get(KEY_COMMAND):
        meta.pop(KEY_COMMAND, None)
    is_png = str(path).lower().endswith(".png")
    fig.savefig(path, dpi=dpi, **({"metadata": meta} if is_png else {}))
    pyplot().close(fig)


def _base_meta() -> Dict[str, str]:
    return metadata("")
