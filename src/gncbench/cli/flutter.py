"""The ``gncbench flutter`` command group.

The commands are added by the modules that own them: :mod:`.flutter_plant` (``boundary``,
``plant``, ``diagnostics``, ``build-aero``), :mod:`.flutter_analysis` (``calibration``,
``sensitivity``), :mod:`.flutter_evaluate` (``evaluate``), :mod:`.flutter_robustness`
(``robustness``) and :mod:`.flutter_tune` (``tune-fuzzy``).
"""

from __future__ import annotations

import argparse

from . import (
    flutter_analysis,
    flutter_evaluate,
    flutter_plant,
    flutter_robustness,
    flutter_tune,
)

__all__ = ["configure"]


def configure(grp: argparse.ArgumentParser) -> None:
    """Add the ``flutter`` commands to the group's parser.

    Parameters
    ----------
    grp : argparse.ArgumentParser
        The ``flutter`` parser of the top-level ``gncbench`` parser.
    """
    cmds = grp.add_subparsers(dest="flutter_command", metavar="COMMAND")
    cmds.required = True
    flutter_plant.add_commands(cmds)
    flutter_analysis.add_commands(cmds)
    flutter_evaluate.add_commands(cmds)
    flutter_robustness.add_commands(cmds)
    flutter_tune.add_commands(cmds)
