"""The lab's commands of the ``cmlarm`` command line, found by the library through the entry points of the
group ``cmlarm.commands`` (pyproject.toml): each a help line (read when ``cmlarm --help`` lists the commands)
and the function that adds its options, which imports the lab only when one of them runs."""

from __future__ import annotations

from typing import NamedTuple


class Command(NamedTuple):
    """A command another package adds to ``cmlarm`` (the value of an entry point of the group
    ``cmlarm.commands``): its help line, and ``add(subparsers, name, help)``, which adds its parser."""

    help: str
    add: object


def _add(sub, command: str, text: str) -> None:
    from .cli import add_command  # the lab's options: imported only when the command runs

    add_command(sub, command, text)


experiment = Command("run an experiment and print one JSON record per line", _add)
reproduce = Command("regenerate the paper's Sec. IV (tables and Figs. 3-8) into a folder", _add)
compare = Command("cmlarm against IK solvers, exhaustive search and torchhd, 3 to 12 segments", _add)
sweep = Command("run a parameter sweep of an experiment (a TOML spec) on local workers or a Dask cluster, resumably",
                _add)

#: The lab's commands by name, as pyproject.toml's entry points name them.
LAB_COMMANDS = {"experiment": experiment, "reproduce": reproduce, "compare": compare, "sweep": sweep}
