"""What the commands print: one JSON document with ``--json``, else readable text."""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["dumps_json", "emit"]


def dumps_json(obj: Any) -> str:
    """:func:`gncbench._io.dumps_json`, imported when a command prints (it needs NumPy, which
    a command's parser and ``--help`` do not load).

    Parameters
    ----------
    obj : object
        The JSON document.

    Returns
    -------
    str
        The JSON text, ending in a newline.
    """
    from .._io import dumps_json as dumps

    return dumps(obj)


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
