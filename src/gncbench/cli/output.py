"""What the commands print: one JSON document with ``--json``, else readable text."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .._io import dumps_json

__all__ = ["dumps_json", "emit"]


def emit(args: argparse.Namespace, obj: Any, text: str) -> None:
    """Print ``obj`` as JSON when ``args.json`` is set, else the human-readable ``text``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (``args.json`` selects the JSON form).
    obj : object
        The JSON document.
    text : str
        The human-readable form.
    """
    if getattr(args, "json", False):
        sys.stdout.write(dumps_json(obj))
    else:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
