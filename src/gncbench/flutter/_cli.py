"""The ``gncbench flutter`` command group.

The commands are added by the modules that own them: ``_cli_plant`` (``boundary``,
``plant``) and ``_cli_evaluate`` (``evaluate``) and ``_cli_robustness`` (``robustness``).
"""

from __future__ import annotations

import argparse

from . import _cli_evaluate, _cli_plant, _cli_robustness


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``flutter`` command group to the top-level parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-command collection of the top-level ``gncbench`` parser.
    """
    grp = sub.add_parser("flutter", help="BACT flutter suppression: plant, boundary, controllers")
    cmds = grp.add_subparsers(dest="flutter_command", metavar="COMMAND")
    cmds.required = True
    _cli_plant.add_commands(cmds)
    _cli_evaluate.add_commands(cmds)
    _cli_robustness.add_commands(cmds)
