"""What every command of the command line shares: the exit statuses, the options' defaults and their readers,
the command line as a user types it."""

from __future__ import annotations

import argparse
from typing import Optional, Sequence

from .. import _core
from ..arm.controller import REACH_DEFAULTS
from ..arm.spec import SPEC_DEFAULTS
from ..robots.models import MODELS as _ROBOTS

#: Exit statuses of every command (README: exit status).
EXIT_OK, EXIT_MISSED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


#: The defaults of the options, from the C++ structs; the 3D arm's base as in the README's 3D results.
D = SPEC_DEFAULTS.d


SEED = SPEC_DEFAULTS.seed


TOLERANCE = REACH_DEFAULTS.tolerance


CLI_BASE_STATES = 360


ROBOT_NAMES = list(_ROBOTS)


MAX_TARGET_DISTANCE = _core.MAX_TARGET_DISTANCE


def _int_in(text: str, low: int, high: Optional[int] = None) -> int:
    """An argparse integer in low..high (high None: no upper bound)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if value < low or (high is not None and value > high):
        raise argparse.ArgumentTypeError(f"must be in {low}..{high}, got {value}" if high is not None
                                         else f"must be >= {low}, got {value}")
    return value


def seed_arg(text: str) -> int:
    return _int_in(text, 0, 2 ** 32 - 2)


def positive_int(text: str) -> int:
    return _int_in(text, 1)


def non_negative_int(text: str) -> int:
    return _int_in(text, 0)


def command_line(argv: Sequence[str]) -> str:
    """The command as a user types it: cmlarm and its arguments (quoted where the shell needs it)."""
    import shlex

    return " ".join(["cmlarm"] + [shlex.quote(a) for a in argv])




#: 128 + SIGPIPE, as a tool that the signal ends.
EXIT_BROKEN_PIPE = 141
