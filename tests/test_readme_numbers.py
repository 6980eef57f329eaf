"""Every number of the README's "Results at a glance" table is printed by the command in its
row, next to the same label.

Each row's numbers are declared below (:data:`ROWS`, by the row's first cell) as
:class:`docs_commands.Number`: a pattern on the cell that captures the number with its label,
and a pattern (or a function) on the command's output that captures the printed value beside
the same label. The command is read from the row itself and runs once per session, in this
process (:func:`docs_commands.run`, shared with ``tests/test_docs_examples.py``). Every number
of a row's result cell must be one of its declared numbers (code and equation numbers
excepted), so a number added to the table without a check fails
:func:`test_every_number_of_a_row_is_checked`.
"""

from __future__ import annotations

import re
from collections import defaultdict
from collections.abc import Callable

import pytest

from docs_commands import (
    ROOT,
    Number,
    covered_spans,
    mismatches,
    numbers_in,
    parse_command,
    run,
    table_column,
)

README = ROOT / "README.md"


def _cells() -> list[tuple[str, str, str]]:
    """(label, result, command) of every row of the "Results at a glance" table."""
    text = README.read_text(encoding="utf-8")
    table = text.split("## Results at a glance", 1)[1].split("\n\n| |", 1)[1]
    table = table.split("\n\n", 1)[0]
    rows = []
    for line in table.splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        assert len(cells) == 3, line
        rows.append((cells[0], cells[1], cells[2].strip("`")))
    return rows


def _unstable_runs(out: str) -> list[str]:
    """For each Mach number with unstable points, in order: the Mach number, the first and
    the last unstable q, after checking that its unstable q are consecutive grid points (the
    README writes them "175 to 225" or "200 and 225")."""
    table = r"^\s*Mach\s+q psf\s+stable"
    mach, q, stable = (table_column(out, table, k) for k in (0, 1, 2))
    grid: dict[str, list[str]] = defaultdict(list)
    bad: dict[str, list[str]] = defaultdict(list)
    for m, qq, s in zip(mach, q, stable, strict=True):
        grid[m].append(qq)
        if s == "NO":
            bad[m].append(qq)
    values = []
    for m, qs in bad.items():
        k = grid[m].index(qs[0])
        assert grid[m][k:k + len(qs)] == qs, (m, qs)
        values += [m, qs[0], qs[-1]]
    return values


def _calibration_range(column: str, pick: str) -> Callable[[str], list[str]]:
    def get(out: str) -> list[str]:
        vals = table_column(out, r"^\s*mach\s+q_err%", column)
        if pick == "range":
            return [min(vals, key=float), max(vals, key=float)]
        return [max(vals, key=lambda v: abs(float(v)))]
    return get


def _sensitivity(variant: str, both: bool = True) -> Callable[[str], list[str]]:
    """The (lqg, reduced) stable counts of a sensitivity row; one value when both agree."""
    def get(out: str) -> list[str]:
        m = re.search(r"^\s*(\d+)\s+(\d+)\s+" + variant, out, re.M)
        assert m, variant
        if both:
            assert m.group(1) == m.group(2), m.group(0)
            return [m.group(1)]
        return list(m.groups())
    return get


_STABLE_OF = r"stable at (\d+) of (\d+) points"
ROWS: dict[str, tuple[Number, ...]] = {
    "tether, note's deployment": (
        Number(r"J = (\S+),", r"J = (\S+)"),
        Number(r"tau_f = (\S+),", r"tau_f = (\S+)"),
        Number(r"peak libration (\S+) deg", r"peak libration = (\S+) deg"),
        Number(r"tension (\S+) to (\S+);", r"tension .*? in \[(\S+), (\S+)\]"),
        Number(r"ends at theta = (\S+) deg", r"theta\(t_f\) = (\S+) deg"),
    ),
    "tether, true fixed-duration optimum": (
        Number(r"J = (\S+),", r"J = (\S+)"),
    ),
    "flutter boundary vs the measured points": (
        Number(r"max error (\S+) % in q", r"max \|q error\| (\S+) %"),
        Number(r"(\S+) % in frequency", r"max \|f error\| (\S+) %"),
        Number(r"at the (\d+) points", r"at (\d+) measured air points"),
    ),
    "the fitted factor": (
        Number(r"kappa = (\S+) \(", r"section factor kappa = (\S+) "),
        Number(r"q errors are (\S+) to (\S+) %", _calibration_range("kappa=1%", "range")),
        Number(r"leave-one-out error up to (\S+) %", _calibration_range("loo%", "largest")),
        Number(r"within (\S+) % of p-k",
               lambda out: [max(re.findall(r"against p-k \S+ psf \((\S+) %\)", out),
                                key=lambda v: abs(float(v)))]),
    ),
    "one 6th-order controller": (
        Number(r"stabilises (\d+) of (\d+), thinnest disk margin (\S+) at Mach (\S+), (\d+) "
               r"psf \(a (\d+) % loss",
               r"reduced stabilises (\d+) of (\d+), thinnest disk margin (\S+) at Mach (\S+), "
               r"(\d+) psf \(a (\d+) % loss"),
    ),
    "the full-order max-q LQG": (
        Number(r"stabilises (\d+) of (\d+), thinnest disk margin (\S+) at Mach (\S+), (\d+) "
               r"psf \(a (\d+) % loss",
               r"lqg stabilises (\d+) of (\d+), thinnest disk margin (\S+) at Mach (\S+), "
               r"(\d+) psf \(a (\d+) % loss"),
    ),
    "the verdicts against the modelling choices": (
        Number(r"both stabilise (\d+) of",
               _sensitivity(r"nominal \(Eq\. \(8\) weights on ft, rad")),
        Number(r"of (\d+) with Eq", r"stabilised \(of (\d+)\)"),
        Number(r"; (\d+) with it on SI", _sensitivity(r"Eq\. \(8\) weights on SI")),
        Number(r", (\d+) on ft and deg", _sensitivity(r"Eq\. \(8\) weights on ft, deg")),
        Number(r"; (\d+) with pitch feedback", _sensitivity(r"sensor: pitch angle")),
    ),
    "one fuzzy controller stabilises": (
        Number(r"stable at (\d+) of (\d+) \(", _STABLE_OF),
        Number(r"not at Mach (\S+), (\d+) to (\d+) psf, nor Mach (\S+), (\d+) and (\d+) psf",
               _unstable_runs),
        Number(r"peak command is (\S+) deg", r"peak_command\s+(\S+) deg"),
        Number(r"flap limit (\d+) deg", r"peak_command\s+\S+ deg\s+<= (\S+) deg"),
        Number(r"by R = (\S+),", r"influence R = (\S+)"),
        Number(r"disk margin is (\S+);", r"disk_margin_max_q\s+(\S+)"),
        Number(r"RMS error (\S+) of the RMS pitch", r"tracking_x2hat_disturbance\s+(\S+)"),
    ),
    "beyond the note: one fuzzy design": (
        Number(r"stable at (\d+) of (\d+) only", _STABLE_OF),
        Number(r"influence R = (\S+),", r"influence R = (\S+)$"),
        Number(r"R >= (\S+) was found", r"kfuzz_influence\s+\S+\s+>= (\S+)"),
    ),
}
"""Result-table row (by the start of its first cell) -> its numbers, as printed."""

_NOT_RUN = {"printed equations": "a pytest command: the sympy test itself is the check"}

CELLS = _cells()


def _row(label: str) -> tuple[str, str]:
    found = [(res, cmd) for lab, res, cmd in CELLS if lab.startswith(label)]
    assert len(found) == 1, (label, len(found))
    return found[0]


def test_every_row_is_declared():
    """Each row of the table has its numbers declared (or is a test command); no declared
    row is missing from the table."""
    for lab, _, _ in CELLS:
        keys = [k for k in (*ROWS, *_NOT_RUN) if lab.startswith(k)]
        assert len(keys) == 1, lab
    for key in ROWS:
        _row(key)


@pytest.mark.parametrize("label", list(ROWS))
def test_every_number_of_a_row_is_checked(label):
    """Every number of the row's result cell is captured by one of its declared patterns."""
    cell, _ = _row(label)
    spans = covered_spans(cell, ROWS[label])
    loose = [tok for tok, a, b in numbers_in(cell)
             if not any(s <= a and b <= e for s, e in spans)]
    assert not loose, f"{label}: numbers without a check: {loose}"


def test_label_matching_rejects_a_number_printed_elsewhere():
    """A number printed under another label does not count: 24 in the fuzzy row is the
    count of stable points, not any 24 of the output."""
    from docs_commands import mismatches as mm

    out = "stable at 19 of 24 points\nMach 0.50 q 24\n"
    assert mm(Number(r"stable at (\d+) of", r"stable at (\d+) of"), "stable at 24 of 24",
              out)
    assert not mm(Number(r"stable at (\d+) of", r"stable at (\d+) of"), "stable at 19 of 24",
                  out)


@pytest.mark.slow
@pytest.mark.parametrize("label", list(ROWS))
def test_readme_number_comes_from_its_command(label):
    cell, cmd = _row(label)
    assert cmd.startswith(("gncbench ", "python -m gncbench")), cmd
    c = parse_command(cmd, "README.md")
    res = run(c.argv)
    assert res.status == 0, res.stderr[-2000:]
    assert not res.warnings, res.warnings
    bad = [m for n in ROWS[label] for m in mismatches(n, cell, res.printed)]
    assert not bad, f"{cmd}: {bad}"
