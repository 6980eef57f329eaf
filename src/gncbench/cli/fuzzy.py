"""The `gncbench fuzzy` command group: ``gncbench fuzzy eval FILE.fcl --csv INPUTS.csv``."""

from __future__ import annotations

import argparse
import csv
import io
import math
import re
import sys
from typing import TYPE_CHECKING

from ..errors import InputError
from .output import emit

if TYPE_CHECKING:  # NumPy and the engine are imported by the command, not by its parser
    import numpy as np

CSV_MAX_BYTES: int = 16 << 20
"""Largest ``--csv`` file read (16 MiB, about a million rows of two inputs)."""


def configure(grp: argparse.ArgumentParser) -> None:
    """Add the ``fuzzy`` commands (``eval``) to the group's parser.

    Parameters
    ----------
    grp : argparse.ArgumentParser
        The ``fuzzy`` parser of the top-level ``gncbench`` parser.
    """
    cmds = grp.add_subparsers(dest="fuzzy_command", metavar="COMMAND")
    cmds.required = True
    ev = cmds.add_parser(
        "eval",
        help="evaluate an FCL function block on each row of a CSV",
        description="Evaluate an IEC 61131-7 FCL function block on each row of a CSV file "
        "whose header names the input variables. Prints the inputs and outputs as CSV, or "
        "one JSON document with --json. Inputs outside a variable's RANGE are clipped to it; "
        "NaN or non-numeric cells (numbers in decimal or scientific notation only: '1_0' is "
        "refused), rows of empty cells (',,') and empty rows between data rows are errors "
        "(exit 2); blank lines at the end of the file and a UTF-8 byte-order mark are "
        "ignored.",
    )
    ev.add_argument("file", metavar="FILE.fcl", help="FCL function block")
    ev.add_argument("--csv", required=True, metavar="INPUTS.csv",
                    help="CSV with a header row naming the input variables ('-' for stdin)")
    ev.add_argument("--json", action="store_true", help="print one JSON document")
    ev.set_defaults(func=_eval)


# A number as a CSV cell: decimal or scientific notation, inf, nan (NaN is then refused by
# name). Stricter than float(), which also takes '1_0' (10), so a typo is never a value.
_NUMBER = re.compile(r"[+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan)",
                     re.IGNORECASE | re.ASCII)


def _blank(row: list[str]) -> bool:
    return all(not c.strip() for c in row)


def _blank_line(row: list[str]) -> bool:
    """A line with nothing on it (no separator): not a row. A line of separators only
    (``,,``) is a row of empty cells."""
    return len(row) <= 1 and _blank(row)


def _number(cell: str) -> float:
    text = cell.strip()
    if not _NUMBER.fullmatch(text):
        raise ValueError(cell)
    return float(text)


def _read_csv(path: str, names: list[str]) -> tuple[dict[str, np.ndarray], list[int]]:
    import numpy as np

    from .._io import read_input_file, read_input_stream

    # a byte-order mark (Excel writes one) is not part of the first header; FIFOs, devices,
    # binary content and files over CSV_MAX_BYTES are refused
    what = "a readable UTF-8 CSV file"
    if path == "-":
        text = read_input_stream(getattr(sys.stdin, "buffer", sys.stdin), "--csv",
                                 CSV_MAX_BYTES, "-", what)
    else:
        text = read_input_file(path, "--csv", CSV_MAX_BYTES, what)
    text = text.removeprefix("\ufeff")
    rows = list(csv.reader(io.StringIO(text)))
    while rows and _blank_line(rows[-1]):  # blank lines after the last row are not rows
        rows.pop()
    if not rows:
        raise InputError("--csv", path, "a CSV with a header row naming the inputs",
                         "the file is empty")
    header = [h.strip() for h in rows[0]]
    unknown = [h for h in header if h not in names]
    missing = [n for n in names if n not in header]
    if unknown or missing or len(set(header)) != len(header):
        raise InputError("--csv", path, "a header naming each input once: " + ", ".join(names),
                         f"unknown {unknown}, missing {missing}")
    cols: dict[str, list[float]] = {h: [] for h in header}
    lines: list[int] = []
    for lineno, row in enumerate(rows[1:], start=2):
        lines.append(lineno)
        if _blank(row):
            raise InputError(f"{path}:{lineno}", ",".join(row), "a row of numbers",
                             "an empty row (every row gives one result)")
        if len(row) != len(header):
            raise InputError(f"{path}:{lineno}", len(row), f"{len(header)} columns")
        for h, cell in zip(header, row, strict=True):
            try:
                v = _number(cell)
            except ValueError:
                raise InputError(f"{path}:{lineno}: {h}", cell.strip(), "a number") from None
            if math.isnan(v):
                raise InputError(f"{path}:{lineno}: {h}", cell.strip(), "a number, not NaN")
            cols[h].append(v)
    return {n: np.array(cols[n], dtype=float) for n in names}, lines


def _eval(args: argparse.Namespace) -> int:
    from ..fuzzy.fcl import read_fcl

    fis = read_fcl(args.file)
    names = [v.name for v in fis.inputs]
    inputs, lines = _read_csv(args.csv, names)
    try:
        outs = fis.evaluate(inputs)
    except InputError as exc:  # a row where no rule fires: name its line of the CSV
        if exc.parameter != "inputs" or not isinstance(exc.value, dict):
            raise
        row = next((i for i in range(len(lines))
                    if all(inputs[k][i] == v for k, v in exc.value.items())), None)
        if row is None:
            raise
        cells = ", ".join(f"{k} = {v!r}" for k, v in exc.value.items())
        raise InputError(f"{args.csv}:{lines[row]}", cells, exc.allowed,
                         f"no rule fires; {exc.reason}" if exc.reason else "no rule fires"
                         ) from None
    out_names = [v.name for v in fis.outputs]
    n = len(inputs[names[0]])
    rows = [{**{k: float(inputs[k][i]) for k in names},
             **{k: float(outs[k][i]) for k in out_names}} for i in range(n)]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names + out_names)
    for r in rows:
        w.writerow([repr(r[k]) for k in names + out_names])
    doc = {"file": args.file, "function_block": fis.name, "inputs": names,
           "outputs": out_names, "rows": rows}
    emit(args, doc, buf.getvalue())
    return 0
