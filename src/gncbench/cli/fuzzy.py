"""The `gncbench fuzzy` command group: ``gncbench fuzzy eval FILE.fcl --csv INPUTS.csv``."""

from __future__ import annotations

import argparse
import csv
import io
import math
import sys

import numpy as np

from .._io import read_input_file, read_input_stream
from ..errors import InputError
from ..fuzzy.fcl import read_fcl
from .output import emit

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
        "NaN or non-numeric cells and empty rows between data rows are errors (exit 2); "
        "blank lines at the end of the file and a UTF-8 byte-order mark are ignored.",
    )
    ev.add_argument("file", metavar="FILE.fcl", help="FCL function block")
    ev.add_argument("--csv", required=True, metavar="INPUTS.csv",
                    help="CSV with a header row naming the input variables ('-' for stdin)")
    ev.add_argument("--json", action="store_true", help="print one JSON document")
    ev.set_defaults(func=_eval)


def _blank(row: list[str]) -> bool:
    return all(not c.strip() for c in row)


def _read_csv(path: str, names: list[str]) -> dict[str, np.ndarray]:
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
    while rows and _blank(rows[-1]):  # blank lines after the last row are not rows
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
    for lineno, row in enumerate(rows[1:], start=2):
        if _blank(row):
            raise InputError(f"{path}:{lineno}", ",".join(row), "a row of numbers",
                             "an empty row inside the data (every row gives one result)")
        if len(row) != len(header):
            raise InputError(f"{path}:{lineno}", len(row), f"{len(header)} columns")
        for h, cell in zip(header, row, strict=True):
            try:
                v = float(cell)
            except ValueError:
                raise InputError(f"{path}:{lineno}: {h}", cell.strip(), "a number") from None
            if math.isnan(v):
                raise InputError(f"{path}:{lineno}: {h}", cell.strip(), "a number, not NaN")
            cols[h].append(v)
    return {n: np.array(cols[n], dtype=float) for n in names}


def _eval(args: argparse.Namespace) -> int:
    fis = read_fcl(args.file)
    names = [v.name for v in fis.inputs]
    inputs = _read_csv(args.csv, names)
    outs = fis.evaluate(inputs)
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
