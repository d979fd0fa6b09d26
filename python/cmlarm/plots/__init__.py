"""Pictures (matplotlib): what every picture shares (:mod:`.common`: the format check, PNG text, saving), the
arm's reaches and tracks (:mod:`.arm`) and a walk (:mod:`.walk`)."""

from .arm import animate_reach, animate_track, draw_scene, plot_reach, plot_track, reach_figures
from .common import (ANIMATION_FORMATS, KEY_COMMAND, KEY_DATA, KEY_FIGURES, KEY_VERSION, check_picture, metadata, pyplot,
                     require_matplotlib, save)
from .walk import plot_walk

__all__ = ["ANIMATION_FORMATS", "KEY_COMMAND", "KEY_DATA", "KEY_FIGURES", "KEY_VERSION", "animate_reach", "animate_track",
           "check_picture", "draw_scene", "metadata", "plot_reach", "plot_track", "plot_walk", "pyplot", "reach_figures",
           "require_matplotlib", "save"]
