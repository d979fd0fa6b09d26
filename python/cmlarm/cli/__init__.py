"""The ``cmlarm`` command line: the parser and its commands (:mod:`.parser`), the options and exit statuses every
command shares (:mod:`.options`), ``reach`` and ``track`` (:mod:`.arm`), ``walk`` (:mod:`.walk`). Other packages
add commands by the entry points of the group ``cmlarm.commands`` (the lab's ``experiment``, ``reproduce``,
``compare`` and ``sweep``)."""

from .options import (CLI_BASE_STATES, D, EXIT_BAD_INPUT, EXIT_BROKEN_PIPE, EXIT_INTERRUPTED, EXIT_MISSED, EXIT_OK,
                      TOLERANCE, positive_int, seed_arg)
from .parser import build_parser, main

__all__ = ["CLI_BASE_STATES", "D", "EXIT_BAD_INPUT", "EXIT_BROKEN_PIPE", "EXIT_INTERRUPTED", "EXIT_MISSED", "EXIT_OK",
           "TOLERANCE", "build_parser", "main", "positive_int", "seed_arg"]
