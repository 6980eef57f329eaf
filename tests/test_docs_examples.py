"""Every example in the README, the user guide and the docstrings runs, and the guide's
numbers are the ones its commands print, next to their labels.

Python code blocks (```python) in README.md and docs/*.md are executed in order, one namespace
per file, in a temporary working folder. Every command line of any code block that calls
``gncbench`` (or ``python -m gncbench...``) runs once per session, in this process, as from
the repository root (:mod:`docs_commands`: a scratch folder with a link to ``docs/`` and a
copy of the package data), and must exit 0 (or the status written after ``# exit`` on the
line) and print no warning; the few that take minutes run as a quick variant, and the ones
that need a Dask cluster are listed with their reason (``docs_commands.QUICK``, ``NOT_RUN``).

The numbers of the guide are declared in :data:`SOURCES`: for each page, the command (read
from the page, run as written) or Python block that prints them, and for each number a pattern
on the page that captures it with its label and one on the output that captures the value
printed beside the same label (:class:`docs_commands.Number`). Sources marked ``expensive``
(the 1000-sample robustness runs, minutes each) run only with
``GNCBENCH_DOCS_EXPENSIVE=1``; the others run in the slow suite. An expensive Source that names
its ``recorded`` per-sample records is also checked in the slow suite, against the library's
reduction of those records (``tests/test_docs_robustness_records.py``).

Docstring examples of every module are run as doctests.
"""

from __future__ import annotations

import doctest
import importlib
import json
import math
import os
import pkgutil
import re
import shlex
import statistics

import pytest

import gncbench
from docs_commands import (
    DOCS,
    Number,
    Source,
    commands,
    find_once,
    mismatches,
    normalise,
    parse_command,
    python_blocks,
    run,
    run_python_blocks,
    section,
    table_column,
)

PAGES = {p.name: p for p in DOCS}


@pytest.mark.slow
@pytest.mark.parametrize("path", DOCS, ids=lambda p: p.name)
def test_markdown_python_examples_run(path):
    printed = run_python_blocks(path)
    assert len(printed) == len(python_blocks(path))


_CLI = [c for p in DOCS for c in commands(p)]


def test_docs_commands_are_collected():
    """The extraction finds the commands of every kind (and would find a broken one)."""
    cmds = [" ".join(c.argv) for c in _CLI]
    for expected in ("gncbench fuzzy eval src/gncbench/data/fuzzy_example.fcl --csv "
                     "docs/examples/inputs.csv --json",
                     "gncbench flutter evaluate --controller fuzzy --fcl "
                     "docs/examples/kfuzz_placeholder.fcl",
                     "gncbench reproduce --quick --no-progress --out reproduce-out",
                     "gncbench flutter calibration",
                     "gncbench flutter evaluate --controller lqg --json --export-mat lqg.mat"):
        assert expected in cmds, expected
    assert any("calibration" in c for c in cmds)
    assert not any("[--" in c or "|" in c or "10.0.0.5" in c for c in cmds)
    statuses = {c.status for c in _CLI}
    assert statuses == {0, 2}


def _unique(commands_):
    seen, out = set(), []
    for c in commands_:
        if (c.argv, c.stdout_file) not in seen:
            seen.add((c.argv, c.stdout_file))
            out.append(c)
    return out


def _data_files() -> dict[str, str]:
    import hashlib

    from docs_commands import ROOT

    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((ROOT / "src" / "gncbench" / "data").iterdir())}


@pytest.mark.slow
@pytest.mark.parametrize("cmd", _unique(_CLI),
                         ids=[f"{c.page}:{' '.join(c.argv)[:56]}" for c in _unique(_CLI)])
def test_markdown_cli_examples_run(cmd):
    """Each docs command, as a user runs it from the repository root: it exits with the
    status the docs give and prints no warning of any library (what a new user meets)."""
    before = _data_files()
    res = run(cmd.argv, cmd.stdout_file)
    assert _data_files() == before  # the shipped files are never written by a docs command
    assert res.status == cmd.status, res.stderr[-2000:]
    assert not res.warnings, res.warnings
    assert "Warning" not in res.printed, res.printed[-4000:]
    assert "Traceback" not in res.stderr, res.stderr[-4000:]
    if cmd.status == 2:
        assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    if cmd.stdout_file is not None and "--json" in cmd.argv:
        json.loads(res.stdout)


# ------------------------------------------------------------------ the guide's numbers

def _full(v: float) -> str:
    """A JSON value with more digits than any page shows (``repr(1.0)`` would show one)."""
    return f"{v:.10f}"


def _json_points(out: str, controller: str) -> list[dict]:
    return json.loads(out)["controllers"][controller]["points"]


P_ROBUST = 0.95
"""The lower Wilson bound of P(stable) a point must reach to count as robust in
docs/flutter_robustness.md's tables (the threshold their headers state)."""


def _robustness_summary(controller: str):
    """The summary columns of docs/flutter_robustness.md's tables, from the JSON document:
    nominally stable points, of these with lower bound >= 0.95, mean P there, the lowest
    there with its interval and point, mean P over all 24."""
    def get(out: str) -> list[str]:
        pts = _json_points(out, controller)
        nom = [p for p in pts if p["nominal_stable"]]
        low = min(nom, key=lambda p: p["p_stable"])
        return [str(len(nom)), str(sum(p["ci_low"] >= P_ROBUST for p in nom)),
                _full(statistics.fmean(p["p_stable"] for p in nom)),
                _full(low["p_stable"]), _full(low["ci_low"]), _full(low["ci_high"]),
                _full(low["mach"]), _full(low["q_psf"]),
                _full(statistics.fmean(p["p_stable"] for p in pts)),
                *_top_errors(json.loads(out)["controllers"][controller]["sensitivity"])]
    return get


def _top_errors(rho: dict[str, float], n: int = 3) -> list[str]:
    """The ``n`` parameters with the largest Spearman correlation in size: name, value."""
    top = sorted(rho.items(), key=lambda kv: -abs(kv[1]))[:n]
    return [x for name, r in top for x in (name, _full(r))]


def _robustness_row(controller: str) -> Number:
    return Number(rf"\| `{re.escape(controller)}` \| (\d+) \| (\d+) \| (\S+) \| (\S+) "
                  r"\[(\S+), (\S+)\] \(M (\S+), (\d+) psf\) \| (\S+) \| "
                  r"(\w+) (\S+), (\w+) (\S+), (\w+) (\S+) \|",
                  _robustness_summary(controller))


def _lqg_grid_row(mach: str) -> Number:
    cells = r" \| ".join([r"(\S+?)\*? \[(\S+), (\S+)\]"] * 6)
    def get(out: str) -> list[str]:
        pts = [p for p in _json_points(out, "lqg") if f"{p['mach']:.2f}" == mach]
        return [_full(v) for p in pts for v in (p["p_stable"], p["ci_low"], p["ci_high"])]
    return Number(rf"\| {re.escape(mach)} \| {cells} \|", get)


def _robust(controller: str, *fields: str):
    """Values of the robustness JSON for a findings sentence: ``n_nominal`` (nominally stable
    points), ``n_robust`` (of these with lower bound >= 0.95), ``mean_nominal``, and
    ``lowest`` (its P, Mach and q at the nominally stable points)."""
    def get(out: str) -> list[str]:
        pts = _json_points(out, controller)
        nom = [p for p in pts if p["nominal_stable"]]
        low = min(nom, key=lambda p: p["p_stable"])
        values = {"n_nominal": [str(len(nom))],
                  "n_robust": [str(sum(p["ci_low"] >= P_ROBUST for p in nom))],
                  "mean_nominal": [_full(statistics.fmean(p["p_stable"] for p in nom))],
                  "lowest": [_full(low["p_stable"]), _full(low["mach"]), _full(low["q_psf"])]}
        return [v for f in fields for v in values[f]]
    return get


def _worst_case(controller: str, *errors: str, same_as: tuple[str, ...] = ()):
    """The first ``worst_nominally_stable`` case of ``controller``: its sample, Mach, q, max
    Re and nominal max Re (then the nominal max Re of each ``same_as`` controller, whose
    worst case must be the same sample at the same point with the same max Re), then the
    named errors as the page writes them: relative in %, the centre shift as ``c forward``
    (minus the aft-positive shift)."""
    def get(out: str) -> list[str]:
        doc = json.loads(out)["controllers"]
        w = doc[controller]["worst_nominally_stable"][0]
        values = [str(w["sample"]), _full(w["mach"]), _full(w["q_psf"]),
                  _full(w["max_real_eig"]), _full(w["nominal_max_real_eig"])]
        for other in same_as:
            o = doc[other]["worst_nominally_stable"][0]
            assert (o["sample"], o["mach"], o["q_psf"]) == (w["sample"], w["mach"], w["q_psf"])
            assert round(o["max_real_eig"], 3) == round(w["max_real_eig"], 3), (other, o)
            values.append(_full(o["nominal_max_real_eig"]))
        for e in errors:
            v = w["perturbation"][e]
            values.append(_full(-v if e == "aerodynamic_centre" else 100 * v))
        return values
    return get


def _p_range(controller: str, machs: tuple[float, ...], q_from: float):
    """The smallest and largest P(stable) of ``controller`` at ``machs`` from ``q_from`` psf."""
    def get(out: str) -> list[str]:
        ps = [p["p_stable"] for p in _json_points(out, controller)
              if p["mach"] in machs and p["q_psf"] >= q_from]
        return [_full(min(ps)), _full(max(ps))]
    return get


def _spearman(controller: str, error: str):
    return lambda out: [_full(json.loads(out)["controllers"][controller]["sensitivity"][error])]


_FUZZY_TABLE = r"^\s*Mach\s+q psf\s+stable"


def _unstable_points(out: str) -> list[str]:
    """For each Mach number with unstable points of an evaluate table: the Mach number, then
    its unstable q (the table's 'stable' column sits under the header word 'psf')."""
    rows = zip(table_column(out, _FUZZY_TABLE, 0), table_column(out, _FUZZY_TABLE, 1),
               table_column(out, _FUZZY_TABLE, 2), strict=True)
    values: list[str] = []
    for mach, q, stable in rows:
        if stable == "NO":
            if mach not in values:
                values.append(mach)
            values.append(q)
    return values


def _thin_mach_050(out: str) -> list[str]:
    """The three thinnest disk margins at Mach 0.50 with their q, then the range of the disk
    margins at the other points (the reduced controller's evaluate table)."""
    rows = list(zip(table_column(out, _FUZZY_TABLE, 0), table_column(out, _FUZZY_TABLE, 1),
                    table_column(out, _FUZZY_TABLE, -1), strict=True))
    thin = sorted((r for r in rows if r[0] == "0.50"), key=lambda r: float(r[2]))[:3]
    rest = [float(r[2]) for r in rows if r not in thin]
    return [*(r[2] for r in thin), *(r[1] for r in thin), f"{min(rest):.3f}",
            f"{max(rest):.3f}"]


def _lines(out: str, k: int) -> list[str]:
    """The whitespace-separated values of the ``k``-th printed line (from 0)."""
    return out.splitlines()[k].replace(",", " ").split()


def _tether_quick_start(out: str) -> list[str]:
    j, tau_f, theta, tmin = _lines(out, 0)
    return [j, tau_f, theta, f"{math.degrees(float(theta)):.10f}", tmin]


def _at_most(bound: str, pattern: str):
    """The page's bound ``bound`` when the value the output prints at ``pattern`` (group 1)
    is within it, else the printed value (which then differs from the page): for a
    round-off-level number that the page states as a bound ("to 2e-15")."""
    def get(out: str) -> list[str]:
        got = find_once(pattern, out, "output").group(1)
        return [bound] if abs(float(got)) <= float(bound) else [got]
    return get


def _at_most_of(bound: str, pattern: str):
    """As :func:`_at_most`, for the largest size of the values printed at every match of
    ``pattern``."""
    def get(out: str) -> list[str]:
        got = max(re.findall(pattern, out, re.M), key=lambda v: abs(float(v)))
        return [bound] if abs(float(got)) <= float(bound) else [got]
    return get


def _range_of(pattern: str, by_size: bool = False):
    """The smallest and largest of the comma-separated values of the line ``pattern``
    matches (group 1); ``by_size``: smallest and largest in size."""
    def get(out: str) -> list[str]:
        vals = [v.strip() for v in find_once(pattern, out, "output").group(1).split(",")]
        key = (lambda v: abs(float(v))) if by_size else float
        return [min(vals, key=key), max(vals, key=key)]
    return get


def _largest_q_error_mach(out: str) -> str:
    rows = list(zip(table_column(out, r"^\s*mach\s+a_ftps", 0),
                    table_column(out, r"^\s*mach\s+a_ftps", 4), strict=True))
    return max(rows, key=lambda r: abs(float(r[1])))[0]


def _hsv_block(out: str) -> dict[str, list[str]]:
    """The reduction example of docs/flutter_controllers.md: its HSVs, ``n_unstable``,
    ``error_bound`` and the design's residuals."""
    m = find_once(r"^\[([^\]]*)\] (\d+) (\S+)$", out, "output")
    res = find_once(r"'regulator': (\S+), 'estimator': (\S+)\}", out, "output")
    return {"hsv": m.group(1).split(), "n_unstable": [m.group(2)], "bound": [m.group(3)],
            "residuals": list(res.groups())}


def _unstable_pair(out: str) -> list[str]:
    """The controller's unstable pair (docs/flutter_controllers.md, the split example): the
    real part with its sign, and the positive imaginary part."""
    zs = [complex(z) for z in find_once(r"^unstable pair (\S+) (\S+) 1/s$", out,
                                        "output").groups()]
    assert zs[0] == zs[1].conjugate(), zs
    z = max(zs, key=lambda v: v.imag)
    return [f"{z.real:+.6f}", f"{z.imag:.6f}"]


def _orders_given(out: str) -> list[str]:
    """The split example of docs/flutter_controllers.md: the count of round-off HSVs and the
    largest of them, the stable part's minimal order, the range of orders that give fewer
    states than asked, the order they give, and the full order (given as asked)."""
    k, n, largest = find_once(r"^minimal order (\d+) of (\d+), largest round-off HSV (\S+)$",
                              out, "output").groups()
    given = {int(a): int(b) for a, b in re.findall(r"(\d+): 'reduced-(\d+)'", out)}
    short = sorted(a for a, b in given.items() if b < a)
    assert len({given[a] for a in short}) == 1, given
    full = max(given)
    assert given[full] == full == 2 + int(n), given  # the unstable pair and the stable part
    return [str(int(n) - int(k)), largest, k, str(short[0]), str(short[-1]),
            str(given[short[0]]), str(full)]


def _lag_line(lags: int, out: str) -> tuple[str, str, str, str]:
    """The lag-count example of docs/flutter_plant.md, for ``lags``: fit error (%) and its
    Mach number, flutter-pressure difference from p-k (%) and its Mach number."""
    return find_once(rf"^{lags} lags: fit error (\S+) % \(Mach (\S+)\), flutter pressure "
                     r"(\S+) % from p-k \(Mach (\S+)\)$", out, "output").groups()


def _lag_counts(out: str) -> list[str]:
    """The fewest lags whose fit error is below 1 % at every table Mach number, its fit
    error and Mach number, the fit error with one lag fewer; that count's flutter-pressure
    miss (size) and Mach number, and the size of the miss with one lag fewer still."""
    counts = sorted(int(n) for n in re.findall(r"^(\d+) lags:", out, re.M))
    fewest = min(n for n in counts if float(_lag_line(n, out)[0]) < 1.0)
    assert all(float(_lag_line(n, out)[0]) >= 1.0 for n in counts if n < fewest)
    fit, fit_mach, _, _ = _lag_line(fewest, out)
    fit_less = _lag_line(fewest - 1, out)[0]
    _, _, miss, miss_mach = _lag_line(fewest - 1, out)
    miss_less = _lag_line(fewest - 2, out)[2]
    return [str(fewest), fit, fit_mach, str(fewest - 1), fit_less, str(fewest - 1),
            miss.lstrip("+-"), miss_mach, str(fewest - 2), miss_less.lstrip("+-")]


def _orders(out: str, k: int) -> dict[int, int]:
    """The ``k``-th printed dict of failing points per order (0: balanced truncation,
    1: LQG balancing)."""
    found = re.findall(r"^(\{\d+: .*\})$", out, re.M)
    return {int(a): int(b) for a, b in re.findall(r"(\d+): (\d+)", found[k])}


def _spell(orders: list[int]) -> str:
    """Orders as the page writes them: runs as a-b, the last joined by "and"."""
    runs: list[list[int]] = []
    for o in orders:
        if runs and o == runs[-1][-1] + 1:
            runs[-1].append(o)
        else:
            runs.append([o])
    parts = [f"{r[0]}-{r[-1]}" if len(r) > 2 else ", ".join(map(str, r)) for r in runs]
    text = ", ".join(parts)
    head, sep, last = text.rpartition(", ")
    return f"{head} and {last}" if sep else text


def _lqg_balancing(out: str) -> list[str]:
    fails = _orders(out, 1)
    bad = [o for o, n in fails.items() if n == 24]
    good = [o for o, n in fails.items() if n == 0]
    assert len(bad) + len(good) == len(fails), fails
    chars = out.strip().splitlines()[-1].split()
    return [_spell(bad), _spell(good), chars[0], chars[1]]


def _balanced_truncation(out: str) -> list[str]:
    fails = _orders(out, 0)
    bad = sorted(o for o, n in fails.items() if n)
    assert all(fails[o] == 24 for o in bad), fails
    return [str(min(o for o in fails if o > bad[0] and fails[o] == 0)), str(bad[1]),
            str(bad[0]), str(bad[1]), str(fails[bad[1]])]


def _sensitivity_rows(out: str) -> dict[str, tuple[str, str]]:
    rows = re.findall(r"^\s*(\d+)\s+(\d+)\s+(.+?)\s*$", out, re.M)
    return {v: (a, b) for a, b, v in rows}


def _sensitivity_paragraph(out: str) -> list[str]:
    """The unit readings and the modelling variants of the claims section, in the page's
    order: counts from ``gncbench flutter sensitivity``, and the variants' labels."""
    rows = _sensitivity_rows(out)

    def both(label: str) -> str:
        (a, b), = [v for k, v in rows.items() if k.startswith(label)]
        return a if a == b else f"{a}/{b}"

    same = ["4 lags", "6 lags", "flap effectiveness", "structural damping 0.001",
            "structural damping 0.002", "control surface at 0.5-0.8",
            "control surface at 0.3-0.7", "sensor: three-quarter-chord"]
    def one_of(values: set[str]) -> str:
        return values.pop() if len(values) == 1 else "differ"

    counts = {both(k) for k in same}
    flap = re.search(r"flap effectiveness -(\d+) %", " ".join(rows)).group(1)
    surf = {k: re.search(r"at (\S+)-(\S+) of", k).groups() for k in rows
            if k.startswith("control surface")}
    lags = [re.match(r"(\d) lags", k).group(1) for k in rows if k.endswith(" lags")]
    damp = [k.split()[-1] for k in rows if k.startswith("structural damping")]
    in_deg = next(v for k, v in rows.items() if k.startswith("Eq. (8) weights on in, deg"))
    return [both("Eq. (8) weights on SI"), both("Eq. (8) weights on ft, deg"), *in_deg,
            one_of(counts), *lags, flap, *damp,
            *surf["control surface at 0.5-0.8 of the span"],
            *surf["control surface at 0.3-0.7 of the span"],
            one_of({both("control surface at 0.2-0.5"), both("sensor: leading-edge")}),
            *surf["control surface at 0.2-0.5 of the span"], both("sensor: pitch angle")]


_LINEAR_STUDY = r"python:check_claims\(study\)"
_REDUCTION = r"python:balanced_reduction\(design\.controller, 6\)"


def _design_file(name: str) -> dict:
    """The design JSON that ``tune-fuzzy --design ... --out src/gncbench/data/NAME`` wrote in
    the session's scratch folder (the command's output file; the shipped file is untouched)."""
    from docs_commands import scratch

    return json.loads((scratch() / "src" / "gncbench" / "data" / name).read_text())


def _v(x) -> str:
    """A JSON number with all its digits (``repr``; an integer as such)."""
    return str(x) if isinstance(x, int) else repr(float(x))


def _design_rows(name: str, with_counts: bool) -> tuple[Number, ...]:
    """The rows of a design table of docs/flutter_fuzzy.md, against the design file its
    command writes. ``with_counts``: also the rows the stdout Numbers do not check (the
    envelope design's gains, influence, search record and 24-point verdict)."""
    def get(*path):
        def values(out: str) -> list[str]:
            d = _design_file(name)
            got = []
            for p in path:
                if callable(p):
                    got.append(p(d))
                    continue
                x = d
                for k in p.split("."):
                    x = x[int(k)] if k.isdigit() else x[k]
                got.append(_v(x))
            return got
        return values

    v, r = "verification", "record"
    rows = [
        Number(r"\| Kfuzz range \(output centres equally spaced\) \| \[(\S+), (\S+)\] \|",
               get(f"{v}.k_range.0", f"{v}.k_range.1")),
        Number(r"\| x2hat PS peak / P saturation / universe \| (\S+) / (\S+) / \+-(\S+) rad \|",
               get("membership.x2_small_rad", "membership.x2_large_rad",
                   "membership.x2_max_rad")),
        Number(r"\| x4hat PS peak / P saturation / universe \| (\S+) / (\S+) / \+-(\S+) rad/s \|",
               get("membership.x4_small_rad_s", "membership.x4_large_rad_s",
                   "membership.x4_max_rad_s")),
        Number(r"\| influence R at (\S+) rad/s \|", get(f"{v}.flutter_frequency_rad_s")),
        Number(r"\| max q: smallest disk margin over the range \((\d+) / 41 gains\) \| (\S+) / "
               r"(\S+) \|", get(lambda d: _v(_search_gains()), f"{v}.disk_margin_min_search_gains",
                                f"{v}.disk_margin_min_41_gains")),
        Number(r"\| max q: largest frozen-gain real part \((\d+) gains\) \| (\S+) 1/s \|",
               get(f"{v}.dense_gains", f"{v}.maxq_closed_loop_abscissa")),
        Number(r"\| compensator: largest real part \((\d+) gains\) \| (\S+) 1/s \|",
               get(f"{v}.dense_gains", f"{v}.compensator_abscissa")),
        Number(r"\| fastest frozen-gain eigenvalue at max q, abs\(lambda\) h at (\d+) ms \| "
               r"(\S+) 1/s, (\S+) \|",
               get(lambda d: _v(1000 * d["verification"]["rk4_step_s"]), f"{v}.fastest_rad_s",
                   f"{v}.rk4_h_lambda")),
        Number(r"\| peak command after 1 deg at the 1 ms / 0\.5 ms step \| (\S+) / (\S+) deg "
               r"\(limit (\d+)\) \|",
               get(f"{v}.peak_command_deg_dt", f"{v}.peak_command_deg_half_dt",
                   lambda d: _v(_flap_limit_deg()))),
        Number(r"\| saturated fraction x2hat, x4hat: disturbance / turbulence \| (\S+), (\S+) / "
               r"(\S+), (\S+) \|",
               get(f"{v}.disturbance_saturation_x2hat", f"{v}.disturbance_saturation_x4hat",
                   f"{v}.turbulence_saturation_x2hat", f"{v}.turbulence_saturation_x4hat")),
        Number(r"\| Kfuzz met: disturbance / turbulence \| (\S+)-(\S+) / (\S+)-(\S+) \|",
               get(f"{v}.disturbance_kfuzz_range.0", f"{v}.disturbance_kfuzz_range.1",
                   f"{v}.turbulence_kfuzz_range.0", f"{v}.turbulence_kfuzz_range.1")),
        Number(r"\| search: seed, popsize, generations, Nelder-Mead iterations, evaluations \| "
               r"\d+, (\d+), (\d+), (\d+), \d+ \|",
               get(f"{r}.popsize", f"{r}.de_maxiter", f"{r}.nm_maxiter")),
        Number(r"\| membership fixed point: last relative change \| (\S+) \|",
               get(f"{r}.membership_scaling.change")),
    ]
    if with_counts:
        rows += [
            Number(r"\| K1, K2, K3, K4 \| (\S+) 1/s, (\S+) 1/s\^2, (\S+) s\^2, (\S+) \|",
                   get("gains.k1_per_s", "gains.k2_per_s2", "gains.k3_s2", "gains.k4")),
            Number(r"\| influence R at \S+ rad/s \| (\S+) \|", get(f"{v}.influence")),
            Number(r"\| (\d+) points, (\d+) gains: frozen-gain stable, worst real part \| (\d+) "
                   r"of \d+, (\S+) 1/s \|",
                   get(lambda d: "24", f"{v}.dense_gains", f"{v}.stable_points",
                       f"{v}.envelope_worst_real")),
            Number(r"\| search: seed, popsize, generations, Nelder-Mead iterations, evaluations "
                   r"\| (\d+), \d+, \d+, \d+, (\d+) \|", get(f"{r}.seed", f"{r}.evaluations")),
        ]
    return tuple(rows)


def _frozen_grid() -> int:
    from gncbench.flutter.controllers.fuzzy.controller import FROZEN_GRID

    return FROZEN_GRID


def _search_gains() -> int:
    """The frozen gains of the verification's disk-margin row (``SEARCH_GAINS``, the max-q
    search's grid, for both designs)."""
    from gncbench.flutter.controllers.fuzzy.design import SEARCH_GAINS

    return SEARCH_GAINS


def _flap_limit_deg() -> float:
    from gncbench.flutter.evaluation.fuzzy_diagnostics import FLAP_LIMIT_DEG

    return FLAP_LIMIT_DEG


def _quantiles(out: str) -> list[str]:
    """The robustness page's quantile block: its settings, then per Mach number the
    quantiles, and the nominal pressures; then the largest half-spread 5-95 % over the
    median in per cent."""
    n, seed, levels = find_once(r"^(\d+) samples, seed (\d+), quantiles \[([\d, ]+)\] %$",
                                out, "output").groups()
    rows = re.findall(r"^(\S+) \[\s*(\S+)\s+(\S+)\s+(\S+)\s*\] (\S+)$", out, re.M)
    spread = max((float(r[3]) - float(r[1])) / 2 / float(r[2]) for r in rows)
    return [n, seed, *levels.split(", "), *rows[0][1:4], rows[0][0], *rows[1][1:4], rows[1][0],
            rows[0][4], rows[1][4], f"{100 * spread:.6f}"]


def _complex_arrays(out: str) -> list[list[complex]]:
    """The complex NumPy arrays a line prints (``[a+bj c-dj ...] [...]``)."""
    text = out.replace("\n", " ")
    arrays = re.findall(r"\[([^\[\]]*j[^\[\]]*)\]", text)
    joined = [re.sub(r"\s+([-+])\s*(?=[\d.]+(?:e[-+]?\d+)?j)", r"\1", a) for a in arrays]
    return [[complex(v) for v in re.findall(r"[-+]?[\d.]+(?:e[-+]?\d+)?[-+][\d.]+(?:e[-+]?\d+)?j",
                                             a)]
            for a in joined]


def _poles(values: list[complex]) -> list[str]:
    """Poles as the page writes them, by increasing real part: a real pole's value, a
    complex pair's real part and its positive imaginary part."""
    out: list[str] = []
    for z in sorted((z for z in values if z.imag >= 0), key=lambda z: z.real):
        out += [repr(z.real), repr(z.imag)] if z.imag > 1e-9 else [repr(z.real)]
    return out


def _kept_poles(out: str) -> list[str]:
    """The plant poles the fuzzy observer keeps (in both printed arrays)."""
    plant_poles, observer = _complex_arrays(out)[:2]
    return _poles([z for z in plant_poles if any(abs(z - w) < 1e-9 for w in observer)])


def _moved_poles(out: str) -> list[str]:
    """The observer poles that are not plant poles (flutter, then plunge: by real part,
    the flutter pole's is the most negative)."""
    plant_poles, observer = _complex_arrays(out)[:2]
    moved = [z for z in observer if not any(abs(z - w) < 1e-9 for w in plant_poles)]
    return _poles(moved)


def _bound(printed: str, bound: str, above: bool) -> str:
    """``bound`` when the printed value lies beyond it (above or below), else the value: a
    page's "above 1e30" is then checked against what was printed."""
    ok = float(printed) > float(bound) if above else float(printed) < float(bound)
    return bound if ok else printed


def _unstable_disk(out: str) -> list[str]:
    """The disk column of an evaluate table at the points with a frozen gain unstable (max Re
    > 0): one value if they all show the same."""
    rows = zip(table_column(out, _FUZZY_TABLE, 3), table_column(out, _FUZZY_TABLE, 10),
               strict=True)
    return sorted({disk for re_, disk in rows if float(re_) > 0})


def _stored_design_row(out: str) -> list[str]:
    """A stored envelope design (the JSON its tune-fuzzy command wrote), evaluated from its
    gains and Kfuzz range alone (its record is not read): the largest frozen-gain real part
    over the 401-gain grid x the 24 points, the points stable, and the compensator's
    largest real part over the grid (:func:`docs_stored_designs.evaluate_design`; the
    stable points by the exact test over the continuous Kfuzz interval). The exact test's
    worst real part at each point must also be the one the command recorded on its grid."""
    from docs_stored_designs import evaluate_document

    e = evaluate_document(out)
    per = json.loads(out)["verification"]["per_point_max_real"]
    assert all(math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9)
               for a, b in zip(e["exact_worst"], per, strict=True)), (e["exact_worst"], per)
    assert e["exact_stable"] == [r < 0 for r in per], (e["exact_stable"], per)
    return [_full(e["worst_real"]), str(e["stable_points"]), _full(e["compensator_abscissa"])]


def _open_loop_thresholds(out: str) -> list[str]:
    """Per run of Mach numbers with the same lowest unstable q (every q above it unstable
    too): that q, then the first and the last Mach number of the run (one if alone)."""
    rows = list(zip(table_column(out, _FUZZY_TABLE, 0), table_column(out, _FUZZY_TABLE, 1),
                    table_column(out, _FUZZY_TABLE, 2), strict=True))
    thresholds: dict[str, str] = {}
    for mach in dict.fromkeys(r[0] for r in rows):
        mine = [(q, st) for m, q, st in rows if m == mach]
        bad = [q for q, st in mine if st == "NO"]
        assert [st for _, st in mine[len(mine) - len(bad):]] == ["NO"] * len(bad), mach
        thresholds[mach] = bad[0]
    runs: list[list[str]] = []
    for mach, q in thresholds.items():
        if runs and runs[-1][0] == q:
            runs[-1][2:] = [mach]
        else:
            runs.append([q, mach])
    return [v for run in runs for v in run]


def _max_re_range(machs: tuple[str, ...], q_from: float):
    """The largest and the smallest "max Re" of an evaluate table at the Mach numbers
    ``machs`` from ``q_from`` psf on (largest first, as the page writes the range)."""
    def get(out: str) -> list[str]:
        rows = zip(table_column(out, _FUZZY_TABLE, 0), table_column(out, _FUZZY_TABLE, 1),
                   table_column(out, _FUZZY_TABLE, 3), strict=True)
        vals = [v for m, q, v in rows if m in machs and float(q) >= q_from]
        return [max(vals, key=float), min(vals, key=float)]
    return get


def _disk_meaning(out: str) -> list[str]:
    """At the thinnest point of an evaluate run: its Mach and q, the gain factors and the
    phase its balanced disk margin covers, and the loss of loop gain that destabilises it."""
    m = find_once(r"thinnest disk margin (\S+) at Mach (\S+), (\d+) psf \(a (\d+) % loss", out,
                  "output")
    a = float(m.group(1))
    lo, hi = (1 - a / 2) / (1 + a / 2), (1 + a / 2) / (1 - a / 2)
    return [m.group(2), m.group(3), repr(lo), repr(hi), repr(math.degrees(2 * math.atan(a / 2))),
            m.group(4)]


_CTRL_BLOCK = r"python:print\(ctrl\.observer\.plant_poles"

_BOUNDARY = r"^\s*mach\s+a_ftps\s+q_psf"

_TETHER_ROW = r" \| ".join([r"(\S+)"] * 7) + r" \|"
_TETHER_OUT = (r": tau_f (\S+), J (\S+), peak (\S+) deg, T (\S+) to (\S+), l_dot (\S+) to "
               r"(\S+),")


def _short_map(out: str) -> list[str]:
    """The tether short map (the report's second map): at its shortest duration, the
    duration and the range of the minimum tension (largest first, as the page writes it);
    then the smallest ratio with negative tension at 0.275 orbits; then the shortest
    duration from which the tension is positive at every ratio."""
    rows = re.findall(r"^short map, (\S+) orbits: minimum tension (\S+) to (\S+), negative "
                      r"at ratios (\S+)", out, re.M)
    first, at_0275 = rows[0], next(r for r in rows if r[0] == "0.275")
    positive = [o for k, (o, *_rest, neg) in enumerate(rows)
                if all(r[3] == "none" for r in rows[k:])]
    return [first[0], first[2], first[1], at_0275[3], positive[0]]


_TETHER_PY = r"python:short = design_map\("
_TETHER_AT = ("## Results (default tolerance", "## Performance")

_CLAIMS = r"python:check_claims\(study\)"
_CLAIMS_AT = ("## Results and the note's claims", "The per-point numbers")


def _cold_start(out: str) -> tuple[list[int], int]:
    """The degrees tried and the node count that tether.md's block prints for the cold start."""
    m = find_once(r"^cold start: degrees \(([\d, ]+)\), nodes (\d+)$", out, "output")
    return [int(v) for v in m.group(1).split(", ")], int(m.group(2))

SOURCES: tuple[Source, ...] = (
    *(Source("flutter_controllers.md", rf"evaluate --controller {name}$", (
        Number(rf"\| `{name}` \([^|]*\) \| (\d+) of (\d+) \| (\S+) at Mach (\S+), (\d+) "
               r"psf \(a (\d+) % loss",
               rf"{name} stabilises (\d+) of (\d+), thinnest disk margin (\S+) at Mach "
               r"(\S+), (\d+) psf \(a (\d+) % loss"),
    ), where="## The note's claims on this model") for name in ("lqg", "reduced")),
    Source("flutter_controllers.md", r"evaluate --controller lqg-scheduled$", (
        Number(r"\| `lqg-scheduled` \([^|]*\) \| (\d+) of (\d+) \| (\S+) at Mach (\S+), "
               r"(\d+) psf \|",
               r"lqg-scheduled stabilises (\d+) of (\d+), thinnest disk margin (\S+) at Mach "
               r"(\S+), (\d+) psf"),
    ), where="## The note's claims on this model"),
    Source("flutter_controllers.md", r"evaluate --controller open-loop$", (
        Number(r"\| open loop \| (\d+) of (\d+) \(", r"stable at (\d+) of (\d+) points"),
        Number(r"\(unstable: q >= (\d+) psf at Mach (\S+)-(\S+), q >= (\d+) psf at Mach (\S+)\)",
               _open_loop_thresholds),
    ), where="## The note's claims on this model"),
    Source("flutter_controllers.md", r"evaluate --controller reduced$", (
        Number(r"At Mach (\S+), (\d+) psf the disk covers only gain factors (\S+)-(\S+) or\s*"
               r"(\S+) deg of phase \(and the combinations inside it\), and a (\d+) % loss of loop "
               r"gain alone destabilises the loop", _disk_meaning),
    ), where="## The note's claims on this model"),
    Source("flutter_controllers.md", r"evaluate --controller lqg$", (
        Number(r"\| `lqg` \(full order, (\d+) states, max-q design\) \|",
               r"^controller lqg \(order (\d+)\)"),
    ), where="## The note's claims on this model"),
    Source("flutter_controllers.md", r"evaluate --controller reduced$", (
        Number(r"\| `reduced` \(order (\d+)\) \|", r"^controller reduced \(order (\d+)\)"),
    ), where="## The note's claims on this model"),
    Source("flutter_controllers.md", r"evaluate --controller lqg$", (
        Number(r"The full-order max-q LQG is the same \((\S+), (\d+) %\)",
               r"thinnest disk margin (\S+) at Mach \S+, \d+ psf \(a (\d+) % loss"),
    ), where="## The note's claims on this model"),
    Source("flutter_controllers.md", r"evaluate --controller reduced$", (
        Number(r"disk margins (\S+), (\S+) and (\S+) at (\d+), (\d+) and (\d+) psf against "
               r"(\S+)-(\S+) elsewhere", _thin_mach_050),
    ), where="## The note's claims on this model"),
    Source("tether.md", r"python:solve_geodesic\(l0=1\.0, lf=10\.0, orbits=1\.0\)", (
        Number(r"# (\S+) (\S+) (\S+) rad \((\S+) deg\) (\S+) sim =", _tether_quick_start),
        Number(r"# ~\S+, ~\S+, (\S+) opt =", lambda out: _lines(out, 1)[2:]),
        Number(r"# (\S+), (\S+) dm =", lambda out: _lines(out, 2)),
    ), where=("## Quick start", "## Command line")),
    Source("tether.md", r"law --l0 1 --lf 1000 --orbits 0\.05", (
        Number(r"needs a minimum of about (\S+)\)",  # the printed integer in e-notation
               lambda out: ["{:e}".format(float(find_once(r"^tension_min = (\S+)$", out,
                                                          "output").group(1)))]),
    ), where="## Command line"),
    Source("tether.md", _TETHER_PY, (
        *(Number(rf"\| {label} \| {_TETHER_ROW}", rf"^{name}{_TETHER_OUT}")
          for label, name in (("deployment 1 -> 10, note", "deployment"),
                              ("retrieval 1 -> 0.1, note", "retrieval"),
                              ("deployment, fixed-duration optimum", "deployment optimum"),
                              ("retrieval, fixed-duration optimum", "retrieval optimum"))),
        Number(r"The note's H\* = (\S+) \(deployment\)", r"^deployment: .*? H\* (\S+),"),
        Number(r"optimum has H\* = (\S+), p_t = (\S+) and a J (\S+) % lower, with a smaller "
               r"peak libration \((\S+) vs (\S+) deg\)",
               lambda out: [*find_once(r"^deployment optimum: .*? H\* (\S+), p_t (\S+),", out,
                                       "output").groups(),
                            find_once(r"^optimum: J (\S+) % lower", out, "output").group(1),
                            find_once(r"^deployment optimum: .*? peak (\S+) deg", out,
                                      "output").group(1),
                            find_once(r"^deployment: .*? peak (\S+) deg", out,
                                      "output").group(1)]),
        Number(r"sqrt\(\-2 p_t\) = (\S+) l0 Omega", r"sqrt\(-2 p_t\) = (\S+)$"),
        Number(r"\*\*holds\*\* \(to (\S+) of the longest length\)",
               _at_most("2e-15", r"^symmetry: (\S+) of the longest length")),
        Number(r"the path is (\S+) l0 long \(the radial segment is (\S+) l0\) and "
               r"length\^2/\(2 t\*_f\) = (\S+) < J = (\S+) \(",
               lambda out: [find_once(r"^deployment: .*? path (\S+),", out, "output").group(1),
                            find_once(r"radial segment (\S+)$", out, "output").group(1),
                            find_once(r"^deployment: .*? length\^2/\(2 t\*_f\) (\S+),", out,
                                      "output").group(1),
                            find_once(r"^deployment: tau_f \S+, J (\S+),", out,
                                      "output").group(1)]),
        Number(r"swings out to \|Y\| = (\S+) lf\)", r"\|Y\| up to (\S+) lf"),
        Number(r"fixed-duration optimum is (\S+) % better", r"^optimum: J (\S+) % lower"),
        Number(r"deployment starts with l_dot = (\S+) l0 Omega, i\.e\. a push of (\S+) m Omega "
               r"l0 \(an ejection, not a tether\), and the retrieval ends with a push of (\S+) "
               r"m Omega l0",
               lambda out: [find_once(r"^deployment: .*? l_dot (\S+) to", out, "output").group(1),
                            find_once(r"^deployment: .*? pushes (\S+) ", out, "output").group(1),
                            find_once(r"^retrieval: .*? pushes \S+ (\S+)$", out,
                                      "output").group(1)]),
        Number(r"Design map \((\d+) x (\d+), ratio (\S+)-(\S+), (\S+)-(\S+) orbits\): J from "
               r"(\S+) \(ratio (\S+), (\S+) orbits\) to (\S+) \(ratio (\S+), half an orbit\) "
               r"l0\^2; peak libration (\S+) to (\S+) deg; minimum tension during the "
               r"manoeuvre never below (\S+) l0",
               r"^map (\d+) x (\d+), ratio (\S+)-(\S+), (\S+)-(\S+) orbits: J (\S+) \(ratio "
               r"(\S+), (\S+) orbits\) to (\S+) \(ratio (\S+), 0\.5 orbits\), peak libration "
               r"(\S+) to (\S+) deg, minimum tension (\S+),"),
        Number(r"on ratio (\S+)-(\S+) x (\S+)-(\S+) orbits \(the report's second map\)",
               r"^short map: ratio (\S+)-(\S+), (\S+)-(\S+) orbits$"),
        Number(r"negative at every ratio for (\S+) orbits \((\S+) to (\S+) l0\), still negative "
               r"for ratios >= (\S+) at 0\.275 orbits, and positive everywhere from (\S+) "
               r"orbits on", _short_map),
        Number(r"deployment 1 -> 10 ends (\S+) deg off the vertical with theta_dot = (\S+) and "
               r"(\S+) beyond lf, J = (\S+) \((\S+)x the geodesic's\); the retrieval 1 -> 0\.1 "
               r"tumbles \((\S+) deg\)",
               lambda out: [*find_once(r"^law deployment: theta end (\S+) deg, theta_dot end "
                                       r"(\S+), length error (\S+), peak \S+ deg, J (\S+) "
                                       r"\((\S+)x\)", out, "output").groups(),
                            find_once(r"^law retrieval: theta end (\S+) deg", out,
                                      "output").group(1)]),
        Number(r"Extreme cases are wild: ratio (\S+) in (\S+) orbit needs J = (\S+), the length "
               r"swings between (\S+) and (\S+) l0 and the tension reaches (\S+) —",
               r"^extreme: ratio (\S+) in (\S+) orbit: J (\S+), length (\S+) to (\S+) l0, "
               r"tension min (\S+)$"),
    ), where=_TETHER_AT),
    Source("tether.md", _TETHER_PY, (
        Number(r"\| theta\(t_f\) = (\S+) rad, theta_dot\(t_f\) = (\S+), J to (\S+) \(retrieval: "
               r"(\S+) rad, (\S+)\) \|",
               lambda out: [*find_once(r"^resimulation deployment: theta\(t_f\) (\S+) rad, "
                                       r"theta_dot\(t_f\) (\S+), J rel\. difference (\S+)$", out,
                                       "output").groups(),
                            *find_once(r"^resimulation retrieval: theta\(t_f\) (\S+) rad, "
                                       r"theta_dot\(t_f\) (\S+),", out, "output").groups()]),
    ), where="## Validation (what does not trust the solver)"),
    Source("tether.md", _TETHER_PY, (
        Number(r"a cold start \(`initial_guess=\"cold\"`, degrees (\d+), (\d+), (\d+)\) ends at "
               r"degree (\d+) \((\d+) nodes\)",
               lambda out: (lambda d, n: [*map(str, d), str(d[-1]), str(n)])(*_cold_start(out))),
        Number(r"is always the degree of the final polynomial \+ (1),",
               lambda out: (lambda d, n: [str(n - d[-1])])(*_cold_start(out))),
        Number(r"residual is far above tol: (\S+) in the cold start of the note's deployment, and "
               r"(\S+) at the next degree,",
               lambda out: find_once(r"^cold start residuals: (.*)$", out,
                                     "output").group(1).split(", ")[:2]),
        Number(r"`scipy\.integrate\.solve_bvp` is a 4th-order method: at tol = (\S+) it needs "
               r"(\d+) mesh nodes on the note's deployment",
               r"^solve_bvp: status 0, tol (\S+), (\d+) nodes$"),
    ), where="### Numerical method"),
    Source("tether.md", r"tether solve --l0 1 --lf 10$", (
        Number(r"the note's solution stored at degree (\d+) and already passes",
               r"\(degree (\d+), guess seed\)"),
    ), where="### Numerical method"),
    Source("fuzzy.md", r"python:samples=n\)", (
        Number(r"the largest centroid error is (\S+) to (\S+) h\^2 for (\d+) to (\d+) samples",
               r"largest centroid error (\S+) to (\S+) h\^2 for (\d+) to (\d+) samples$"),
        Number(r"exact up to rounding \(~(\S+) relative, below\)",
               _at_most("1e-15", r"relative error at the known centroids: (\S+)$")),
    )),
    Source("fuzzy.md", r"python:make_workspace\(FuzzySystem", (
        Number(r"two-input system \(triangles, 25 terms on one input, five output terms\) is (\d+) "
               r"MB at (\d+) rules and (\d+) MB at (\d+):",
               lambda out: [v for m in re.finditer(r"^(\d+) rules: workspace (\d+) MB$", out, re.M)
                            for v in (m.group(2), m.group(1))]),
        Number(r"where (\d+) times more rules would ask for about (\S+) GB \(the square law\)",
               r"^(\d+) times more rules \(square law\): (\S+) GB$"),
    )),
    Source("sweeps.md", r"python:def draw\(case, rng\)", (
        Number(r"\(the first (\d+) cases of a (\d+)-case sweep are the (\d+) cases of a (\d+)-case "
               r"sweep\)",
               r"^the first (\d+) cases of a (\d+)-case sweep are the (\d+) cases of a (\d+)-case "
               r"sweep: True$"),
    ), where="## Reproducibility guarantees"),
    Source("flutter_controllers.md", _REDUCTION, (
        Number(r"SciPy below (\S+) \(estimator below (\S+)\)",
               lambda out: [b if float(v) <= float(b) else v for v, b in
                            zip(_hsv_block(out)["residuals"], ("1e-12", "1e-13"), strict=True)]),
    ), where="**Riccati solver.**"),
    Source("flutter_controllers.md", _REDUCTION, (
        Number(r"`red\.n_unstable`\s+prints (\d+)\)", lambda out: _hsv_block(out)["n_unstable"]),
        Number(r"Hankel singular values of its (\d+)-state stable part \(`[^`]*` in the example "
               r"above\) are (\S+), (\S+), (\S+) and (\S+), then (\S+), (\S+) and less: the "
               r"sixth-order controller \((\d+) unstable \+ (\d+) stable states\) discards (\S+) "
               r"and less, with the bound `red\.error_bound` = (\S+) rad",
               lambda out: [str(len(_hsv_block(out)["hsv"])), *_hsv_block(out)["hsv"][:6],
                            *_hsv_block(out)["n_unstable"],
                            str(6 - int(_hsv_block(out)["n_unstable"][0])),
                            _hsv_block(out)["hsv"][4], *_hsv_block(out)["bound"]]),
        Number(r"and order \d+, which keeps (\S+) and drops the nearly as large (\S+), leave",
               lambda out: _hsv_block(out)["hsv"][2:4]),
        Number(r"kept exactly, so every order is at least (\d+)\.",
               lambda out: _hsv_block(out)["n_unstable"]),
    ), where="## Reduced-order controller"),
    Source("flutter_controllers.md", r'python:method="slycot"', (
        Number(r"leaves a relative regulator residual of (\S+), SciPy below",
               r"^regulator residual: SciPy \S+ SLICOT (\S+)$"),
    ), where="**Riccati solver.**"),
    Source("flutter_controllers.md", r"python:minimal_order\(hsv\)", (
        Number(r"has one unstable mode pair, (\S+) \+- (\S+)j 1/s", _unstable_pair),
        Number(r"The (\d+) smallest \((\S+) and less\) are round-off, below the tolerance of "
               r"`[^`]*`: the stable part's numerical minimal order is (\d+), so orders (\d+) "
               r"to (\d+) give the (\d+)-state controller \(named `reduced-12`: the name says "
               r"the order it has\) and (\d+) the full one", _orders_given),
    ), where="## Reduced-order controller"),
    Source("flutter_controllers.md", _REDUCTION, (
        Number(r"\(default \d+, (\d+) <= N <= (\d+): the max-q controller's unstable pair is\s+"
               r"kept exactly, and (\d+) is the full order\)",
               lambda out: [*_hsv_block(out)["n_unstable"],
                            *[str(len(_hsv_block(out)["hsv"])
                                  + int(_hsv_block(out)["n_unstable"][0]))] * 2]),
    ), where="## CLI"),
    Source("flutter_controllers.md", r"--json --export-mat reduced6\.mat > reduced\.json", (
        Number(r"`points` \((\d+) objects with",
               lambda out: [str(len(json.loads(out)["points"]))]),
    ), where="## CLI"),
    Source("flutter_controllers.md", _LINEAR_STUDY, (
        Number(r"on this plant it is worse: orders ([\d, and-]+?) leave all 24 points unstable, "
               r"orders ([\d, and-]+?) stabilise all 24 \(the characteristic values decay "
               r"slowly, (\S+) \.\.\. (\S+), and", _lqg_balancing),
        Number(r"every order from (\d+) up except (\d+): order (\d+) \(the unstable pair alone\) "
               r"and order (\d+), which keeps \S+ and drops the nearly as large \S+, leave "
               r"all (\d+) unstable", _balanced_truncation),
    ), where="## Reduced-order controller"),
    Source("flutter_controllers.md", _LINEAR_STUDY, (
        Number(r"\(discarded HSVs (\S+) and less against (\S+)\): over the (\d+) points where "
               r"both are stable the median ratios full/reduced are (\S+) for RMS pitch and "
               r"(\S+) for RMS plunge in turbulence and (\S+) for the RMS pitch of the "
               r"disturbance response \(formally \"better\", by less than 1 %\), and (\S+) and "
               r"(\S+) for the RMS and peak command \(not \"significantly more\", criterion "
               r"(\S+)\)\. The scheduled designs perform worse than the reduced controller "
               r"\(RMS pitch ratio (\S+), plunge (\S+), disturbance RMS pitch (\S+)\) and use "
               r"less effort \(RMS command (\S+), peak command (\S+)\)",
               lambda out: (lambda g: [*g[-2:], *g[:-2]])(find_once(
               r"lqg vs reduced-6 over (\d+) commonly stable points \(median ratios "
               r"full/reduced\): RMS pitch (\S+), RMS plunge (\S+), initial-response RMS pitch "
               r"(\S+) \(performance better\); RMS command (\S+), peak command (\S+) \(effort "
               r"not significantly higher, criterion >= (\S+)\); lqg-scheduled vs reduced-6 "
               r"over \d+ commonly stable points \(median ratios full/reduced\): RMS pitch "
               r"(\S+), RMS plunge (\S+), initial-response RMS pitch (\S+) \(performance not "
               r"better\); RMS command (\S+), peak command (\S+) \(effort.*discards Hankel "
               r"singular values (\S+), .*? against a largest of (\S+), so", out,
               "output").groups())),
    ), where="## The note's claims on this model"),
    Source("flutter_controllers.md", r"flutter sensitivity$", (
        Number(r"on SI units \(m, rad\) both controllers stabilise (\d+) of 24 \(Mach 0\.50 at "
               r"\d+-\d+ psf unstable\), on ft and deg both (\d+), on in and deg the full-order "
               r"(\d+) and the sixth-order (\d+)\. On ft and rad both stabilise (\d+) with (\d) "
               r"or (\d) lags, with the flap effectiveness (\d+) % lower, with damping (\S+) or "
               r"(\S+), with the control surface at (\S+)-(\S+) or (\S+)-(\S+) of the span and "
               r"with the three-quarter-chord accelerometer; (\d+) with the control surface at "
               r"(\S+)-(\S+) of the span and with the leading-edge accelerometer, (\d+) with "
               r"pitch feedback", _sensitivity_paragraph),
    ), where="## The note's claims on this model"),
    Source("index.md", r"boundary --mach 0\.5 0\.77", (
        Number(r"on the model, above (\d+) psf at Mach (\S+) rising to (\d+) psf at Mach (\S+)",
               lambda out: [v for m, q in zip(table_column(out, _BOUNDARY, 0),
                                              table_column(out, _BOUNDARY, 2), strict=True)
                            for v in (q, m)]),
    ), where="## The two problems"),
    Source("flutter_plant.md", r"calibration", (
        Number(r"prints `kappa = ([\d.]+)`", r"section factor kappa = (\S+) "),
        Number(r"direct p-k solution on the table \(`[^`]*`, no approximation\) within (\S+) % at "
               r"every measured Mach number",
               _at_most_of("1", r"against p-k \S+ psf \((\S+) %\)")),
    ), where="## The aerodynamic model"),
    Source("flutter_plant.md", r"calibration", (
        Number(r"raises the flutter pressure by (\S+)-(\S+) % at the measured points",
               _range_of(r"^\s*stiffness from measured frequencies: (.*)$")),
        Number(r"; (\S+) or (\S+) moves the flutter pressure by (\S+) to (\S+) % / (\S+) to "
               r"(\S+) % at the measured points",
               lambda out: [*re.findall(r"^\s*structural damping (\S+):", out, re.M),
                            *_range_of(r"^\s*structural damping 0\.001: (.*)$", True)(out),
                            *_range_of(r"^\s*structural damping 0\.002: (.*)$")(out)]),
    ), where="## Structure and its assumptions"),
    Source("flutter_plant.md", r"boundary --compare-data", (
        Number(r"within (\S+) % in q \(Mach (\S+) is the largest error\) and (\S+) % in "
               r"frequency",
               lambda out: [find_once(r"max \|q error\| (\S+) %", out, "output").group(1),
                            _largest_q_error_mach(out),
                            find_once(r"max \|f error\| (\S+) %", out, "output").group(1)]),
    ), where="## Model against the measured flutter points"),
    Source("flutter_plant.md", r"python:roger_fit\(table, lags\)", (
        Number(r"(\d+) lags are the fewest whose fit stays within 1 % of each entry's peak at "
               r"every Mach number of the table \(the largest error (\S+) %, at Mach (\S+); "
               r"with (\d+) lags (\S+) %\),[^:]*?The flutter pressure alone would not pick the "
               r"count: (\d+) lags miss it by (\S+) % at Mach (\S+), (\d+) agree within (\S+) %",
               _lag_counts),
    ), where="## The aerodynamic model"),
    Source("flutter_plant.md", r'python:medium="r12"', (
        Number(r"the R-12 boundary is a prediction, (\S+)-(\S+) % below air at the same Mach "
               r"number over the design Mach numbers (\S+)-(\S+) \(",
               lambda out: (lambda g: [g[2], g[3], g[0], g[1]])(find_once(
                   r"^R-12 flutter pressure below air's at Mach (\S+)-(\S+): (\S+) % to (\S+) "
                   r"%$", out, "output").groups())),
    ), where="## Model against the measured flutter points"),
    Source("flutter_fuzzy.md", r"tune-fuzzy --design max-q", (
        Number(r"\| K1, K2, K3, K4 \| (\S+) 1/s, (\S+) 1/s\^2, (\S+) s\^2, (\S+) \|",
               r"K1 = (\S+) 1/s, K2 = (\S+) 1/s\^2, K3 = (\S+) s\^2, K4 = (\S+);"),
        Number(r"\| influence R at \S+ rad/s \| (\S+) \|", r"influence R = (\S+)$"),
        Number(r"\| 24 points, 401 gains: frozen-gain stable, worst real part \| (\d+) of "
               r"(\d+), (\S+) 1/s \|",
               r"frozen-gain stable at (\d+) of (\d+), worst real part (\S+) 1/s"),
        Number(r"\| search: seed, popsize, generations, Nelder-Mead iterations, evaluations "
               r"\| (\d+), \d+, \d+, \d+, (\d+) \|",
               r"design \(seed (\d+), (\d+) evaluations"),
    ), where="### The max-q design"),
    Source("flutter_fuzzy.md", r"evaluate --controller fuzzy$", (
        Number(r"finds the same (\d+) points stable", r"stable at (\d+) of 24 points"),
    ), where="### The max-q design"),
    Source("flutter_fuzzy.md", _CTRL_BLOCK, (
        Number(r"The poles the plant keeps are (\S+) \+- (\S+)j, (\S+) \+- (\S+)j, (\S+), (\S+), "
               r"(\S+), (\S+), (\S+) \+- (\S+)j \(the actuator\), (\S+), (\S+) \(1/s\)",
               _kept_poles),
    ), where=("* **Observer (assumption).**", "* **Kfuzz.**")),
    Source("flutter_fuzzy.md", _CTRL_BLOCK, (
        Number(r"With 1\.5 the flutter pole becomes (\S+) \+- (\S+)j and the plunge pole\s*"
               r"(\S+) \+- (\S+)j \(1/s\)", _moved_poles),
    ), where=("and `test_observer_speed_2", "### The max-q design")),
    Source("flutter_fuzzy.md", r"python:fastest = max\(", (
        Number(r"spanning the output\s*range is (\S+) 1/s \(the aerodynamic lag states\), so "
               r"`\|h lambda\|` is at most (\S+) at 1 ms, inside RK4's stability interval "
               r"\(\S+ on the real axis\); at 2 ms it would be (\S+),",
               lambda out: (lambda m: ["-" + m.group(1), m.group(2),
                                       repr(2 * float(m.group(1)) * 1e-3)])(
                   find_once(r"^fastest (\S+) 1/s, \|h lambda\| = (\S+) at 1 ms", out,
                             "output"))),
    ), where=("The fastest closed-loop eigenvalue over the 24 points", "```python")),
    Source("flutter_fuzzy.md", _CLAIMS, (
        Number(r"smallest (\S+) 1/s at\s+`Kfuzz` = (\S+) \(",
               r"best largest real part over frozen Kfuzz in \[1e-9, 1\]: (\S+) 1/s \(at "
               r"Kfuzz = (\S+);"),
    ), where="## The note's constants do not fit this plant"),
    Source("flutter_fuzzy.md", r"python:fuzzy_frontier\.json", (
        Number(r"Only R_min = 1 \(no influence required\) gives 24/24, with a worst real part of "
               r"(\S+) 1/s", r"^R_min 1: worst (\S+) "),
        Number(r"changes the compensator gain\s*at the flutter frequency by (\S+) %",
               lambda out: [repr(100 * (float(find_once(r"^R_min 1: .*?, R (\S+),", out,
                                                        "output").group(1)) - 1))]),
        Number(r"the seeds do not agree to better than about (\S+) 1/s",
               lambda out: [repr(max(abs(float(a) - float(b)) for a, b in re.findall(
                   r"per seed 1: (\S+), 2: (\S+),", out)[1:]))]),
    ), where=("Only R_min = 1", "At six times")),
    *(Source("flutter_fuzzy.md", rf"--min-influence {r} --seed 1 --popsize 10", (
        Number(rf"\| {re.escape(r)} \| (\S+) 1/s \| (\d+)/24 \| (\S+) 1/s \|",
               lambda out: [*find_once(r"frozen-gain stable at (\d+) of 24, worst real part (\S+) "
                                       r"1/s", out, "output").groups()[::-1],
                            find_once(r"compensator (\S+) 1/s \(401 gains\)", out,
                                      "output").group(1)]),
    ), where=("At six times the budget", "Both improve"),
        expensive="an envelope search at six times the frontier's budget: 18 min each on two "
                  "cores at load average 6-12")
      for r in ("1.5", "2")),
    Source("flutter_fuzzy.md", r"tune-fuzzy --design max-q",
           _design_rows("fuzzy_maxq.json", False), where="### The max-q design"),
    Source("flutter_fuzzy.md", r"tune-fuzzy --design max-q", (
        Number(r"The search ends on the influence constraint \(R = (\S+)\): it is active\. The "
               r"other (\d+) points are an evaluation, never a tuning target: there the max-q "
               r"design is frozen-gain stable at (\d+) of 24 points over (\d+) gains, and unstable "
               r"at Mach \S+ at \d+, \d+ and \d+ psf and at Mach \S+ at \d+ and \d+ psf \(largest "
               r"real part up to (\S+) 1/s\)",
               lambda out: (lambda v: [_v(v["influence"]), "23", _v(v["stable_points"]),
                                       _v(v["dense_gains"]), _v(v["envelope_worst_real"])])(
                   _design_file("fuzzy_maxq.json")["verification"])),
    ), where="### The max-q design"),
    Source("flutter_fuzzy.md", r"evaluate --controller fuzzy$", (
        Number(r"and unstable at Mach (\S+) at (\d+), (\d+) and (\d+) psf and at Mach (\S+) at "
               r"(\d+) and (\d+) psf \(largest real part up to", _unstable_points),
        Number(r"`gncbench flutter evaluate --controller fuzzy` \((\d+) gains,",
               lambda out: [str(_frozen_grid())]),
    ), where="### The max-q design"),
    Source("flutter_fuzzy.md", r"python:fuzzy_frontier\.json", tuple(
        Number(rf"\| ({r}) \| (\S+) 1/s \(seed (\d+)\) \| (\d+)/24 \| (\S+) \| (\S+) 1/s \| "
               r"(\d+): (\S+), (\d+): (\S+) \| (\d+) \|",
               rf"^R_min ({r}): worst (\S+) \(seed (\d+)\), stable (\d+)/24, R (\S+), "
               r"compensator (\S+), per seed (\d+): (\S+), (\d+): (\S+), evaluations (\d+)$")
        for r in ("1", "1.5", "2", "3", "5")),
        where=("**Frontier**", "Only R_min = 1")),
    Source("flutter_fuzzy.md", r"tune-fuzzy --design envelope --seed 1 --min-influence 1\.0",
           _design_rows("fuzzy_envelope.json", True),
           where=("It is regenerated by", "The report section")),
    Source("flutter_fuzzy.md", _CLAIMS, (
        Number(r"design stabilises (\d+) of (\d+) \(every frozen gain over Kfuzz in "
               r"\[(\S+), (\S+)\] stable",
               r"the max-q design stabilises (\d+) of (\d+) \(every frozen gain over Kfuzz "
               r"in \[(\S+), (\S+)\]"),
        Number(r"real part over all points is (\S+) 1/s",
               r"largest frozen-gain real part over all points (\S+) 1/s"),
        Number(r"envelope design \(beyond the note\) stabilises (\d+) of (\d+), but with a "
               r"Kfuzz influence of only R = (\S+);",
               r"The envelope design \(beyond the note\) stabilises (\d+) of (\d+);[^|]*?"
               r"Kfuzz influence R = (\S+?)\. The reduced"),
        Number(r"the reduced controller is stable at (\d+) of (\d+)\.",
               r"The reduced controller: stable at (\d+) of (\d+)"),
        Number(r"factor 2 both ways at (\d+) of the",
               r"within a factor 2 both ways at (\d+) of \d+; envelope"),
        Number(r"of the (\d+) points where both are stable \(fuzzy/reduced RMS pitch in "
               r"turbulence (\S+)-(\S+), peak command (\S+)-(\S+)\)",
               r"max-q design, at the (\d+) points where both are stable: fuzzy/reduced RMS "
               r"pitch in turbulence (\S+)-(\S+) \(median \S+\), peak command after the "
               r"1 deg disturbance (\S+)-(\S+) "),
        Number(r"the envelope design at (\d+) of (\d+);",
               r"envelope design, at the \d+ points where both are stable:[^|]*?within a "
               r"factor 2 both ways at (\d+) of (\d+)"),
        Number(r"best largest real part (\S+) 1/s",
               r"best largest real part over frozen Kfuzz in \[1e-9, 1\]: (\S+) 1/s"),
        Number(r"An envelope design with R >= (\S+) stabilises",
               r"required: 24 of 24 and R >= (\S+)\)"),
        Number(r"reaches (\d+) of (\d+) with R = (\S+)\)",
               r"not found: the envelope design stabilises (\d+) of (\d+) with Kfuzz "
               r"influence R = (\S+) on"),
        Number(r"disturbance record (\S+) for the max-q design, (\S+) for the envelope "
               r"design; criterion at most (\S+)\)",
               r"the max-q design's estimates do not \(RMS error / RMS state: x2hat "
               r"disturbance (\S+),.*?the envelope design's estimates do not \(RMS error / RMS "
               r"state: x2hat disturbance (\S+),.*?\(criterion: every ratio <= (\S+)\)"),
    ), where=_CLAIMS_AT),
    Source("flutter_fuzzy.md", r"evaluate --controller fuzzy$", (
        Number(r"unstable at Mach (\S+) at (\d+), (\d+) and (\d+) psf and at Mach (\S+) at "
               r"(\d+) and (\d+) psf, the low-Mach", _unstable_points),
    ), where=_CLAIMS_AT),
    *(Source("flutter_fuzzy.md", rf"--min-influence {r} --seed 1 --popsize 10", (
        Number(rf"\| {re.escape(r)} \| (\S+) 1/s \| (\d+)/24 \| (\S+) 1/s \|", _stored_design_row),
    ), where=("At six times the budget", "Both improve"), stored=f)
      for r, f in (("1.5", "data/fuzzy_envelope_r1.5_budget6.json"),
                   ("2", "data/fuzzy_envelope_r2_budget6.json"))),
    Source("flutter_fuzzy.md", _CTRL_BLOCK, (
        Number(r"its condition number is above (\S+)\)",
               lambda out: [_bound(find_once(r"^observability matrix: condition number (\S+)$",
                                             out, "output").group(1), "1e30", above=True)]),
    ), where=("* **Observer (assumption).**", "* **Kfuzz.**")),
    Source("flutter_fuzzy.md", _CTRL_BLOCK, (
        Number(r"is below (\S+) at (\d+) seeded points",
               lambda out: (lambda m: [_bound(m.group(1), "1e-15", above=False), m.group(2)])(
                   find_once(r"^kernel - engine: largest (\S+) at (\d+) seeded points$", out,
                             "output"))),
    ), where=("* **Kfuzz.**", "### The Table 1 rule base")),
    Source("flutter_fuzzy.md", r"python:fastest = max\(", (
        Number(r"over the 24 points and (\d+) frozen gains spanning the output",
               r"at 1 ms \((\d+) gains\)$"),
    ), where=("The fastest closed-loop eigenvalue over the 24 points", "```python")),
    Source("flutter_fuzzy.md", r"tune-fuzzy --design max-q", (
        Number(r"at the flutter frequency (\S+) rad/s\) at least",
               lambda out: [_v(_design_file("fuzzy_maxq.json")["verification"]
                               ["flutter_frequency_rad_s"])]),
    ), where="### The max-q design"),
    Source("flutter_fuzzy.md", r"tune-fuzzy --design max-q", (
        Number(r"is nearly as good, (\S+) 1/s at (\d+)/24, with the same influence bound",
               lambda out: (lambda v: [_v(v["envelope_worst_real"]), _v(v["stable_points"])])(
                   _design_file("fuzzy_maxq.json")["verification"])),
    ), where=("Both improve", "An envelope design of")),
    Source("flutter_fuzzy.md", r"evaluate --controller fuzzy$", (
        *(Number(rf"\| `{key}` \| [^|]+ \| < (\d+) 1/s \|",
                 rf"^\s+(?:PASS|FAIL)\s+{key}\s+\S+ 1/s\s+< (\S+) 1/s")
          for key in ("max_q_stable", "compensator_stable")),
        Number(r"\(the definition of `margins\.py`; (\d+) if a frozen loop is unstable\)",
               _unstable_disk),
    ), where="## Design checks"),
    Source("flutter_robustness.md", r"evaluate --controller lqg$", (
        Number(r"although the nominal closed loop there is not close to the axis\s*\(largest real "
               r"part (\S+) to (\S+) 1/s;", _max_re_range(("0.50", "0.60"), 125)),
    ), where="Findings:"),
    Source("flutter_robustness.md", r"evaluate --controller fuzzy$", (
        Number(r"is stable on the nominal plant at\s*(\d+) points \(those of",
               r"stable at (\d+) of 24 points"),
    ), where="Findings:"),
    Source("flutter_robustness.md", r"^gncbench flutter diagnostics$", (
        Number(r"the doublet-lattice centre moves from (\S+) c to (\S+) c over Mach (\S+)-(\S+)",
               lambda out: [table_column(out, r"^\s*mach\s+CL_alpha", "x_ac/c")[i]
                            for i in (0, -1)]
               + [table_column(out, r"^\s*mach\s+CL_alpha", "mach")[i] for i in (0, -1)]),
    )),
    Source("flutter_robustness.md", r"python:np\.percentile\(q, levels\)", (
        Number(r"over (\d+) samples \(seed (\d+)\) its (\d+) / (\d+) / (\d+) % quantiles are "
               r"(\S+) / (\S+) / (\S+) psf at Mach (\S+) and (\S+) / (\S+) / (\S+) psf at Mach "
               r"(\S+) \(nominal (\S+) and (\S+) psf\), about \+-(\d+) %", _quantiles),
    ), where=("**What the ranges mean.**", "### Conditioning")),
    Source("flutter_robustness.md", r"flutter calibration$", (
        Number(r"the calibrated model matches the five measured flutter points within (\S+) %",
               r"\(rms q error \S+ %, max (\S+) %\)"),
    ), where=("**What the ranges mean.**", "### Conditioning")),
    Source("flutter_robustness.md", r"flutter calibration$", (
        Number(r"its residuals are within (\S+) %\s*and its leave-one-out prediction errors "
               r"within (\S+) %",
               lambda out: [max(table_column(out, r"^\s*mach\s+q_err%", c),
                                key=lambda v: abs(float(v))).lstrip("+-") for c in (1, 3)]),
    ), where="### Conditioning"),
    Source("flutter_robustness.md", r"--samples 1000 --seed 1 --no-progress --json", (
        *(_robustness_row(c) for c in ("open-loop", "lqg", "reduced", "fuzzy")),
    ), where=("Two runs of 1000 samples", "Conditioned on the measured"),
        expensive="1000 samples of 4 controllers: 46.8 s wall on the quiet 2-core machine",
        recorded="default"),
    Source("flutter_robustness.md", r"--samples 1000 --seed 1 --no-progress --json", (
        Number(r"stabilise all (\d+) points on the nominal plant and keep P\(stable\) >= 0\.95 "
               r"\(lower bound\) at (\d+) of them", _robust("lqg", "n_nominal", "n_robust")),
        Number(r"lowest (\S+) for `lqg` at Mach (\S+), (\d+) psf", _robust("lqg", "lowest")),
        Number(r"fuzzy controller under the frozen-gain criterion\*\* is stable on the nominal "
               r"plant at (\d+) points", _robust("fuzzy", "n_nominal")),
        Number(r"keeps P >= 0\.95 at (\d+) of them", _robust("fuzzy", "n_robust")),
        Number(r"mean (\S+) there, lowest (\S+) \(Mach (\S+), (\d+) psf\)",
               _robust("fuzzy", "mean_nominal", "lowest")),
    ), where=("Findings:", "* **Conditioning"),
        expensive="1000 samples of 4 controllers: 46.8 s wall on the quiet 2-core machine",
        recorded="default"),
    Source("flutter_robustness.md",
           r"--samples 1000 --seed 1 --controllers open-loop,lqg,lqg-scheduled,reduced "
           r"--no-progress", (
               _robustness_row("lqg-scheduled"),
               *(_lqg_grid_row(m) for m in ("0.50", "0.60", "0.70", "0.77")),
               Number(r"1000 samples, Wilson (\d+) % intervals",
                      lambda out: [_full(100 * json.loads(out)["confidence"])]),
           ), where=("Two runs of 1000 samples", "Conditioned on the measured"),
           expensive="1000 samples of 4 linear controllers", recorded="linear"),
    Source("flutter_robustness.md", r"--samples 1000 --seed 1 --no-progress --json", (
        Number(r"`lqg` and `reduced` both at sample (\d+), Mach (\S+) / (\d+) psf, max Re "
               r"(\S+) 1/s against (\S+) and (\S+) nominally \(flap effectiveness (\S+) %, "
               r"aerodynamic centre (\S+) c forward, lag amplitude (\S+) %, actuator frequency "
               r"(\S+) %\)",
               _worst_case("lqg", "flap_effectiveness", "aerodynamic_centre", "lag_amplitude",
                           "actuator_frequency", same_as=("reduced",))),
        Number(r"`fuzzy` sample (\d+) at Mach (\S+) / (\d+) psf, (\S+) against (\S+) \(flap "
               r"effectiveness (\S+) %, centre (\S+) c forward, lift slope (\S+) %\)",
               _worst_case("fuzzy", "flap_effectiveness", "aerodynamic_centre",
                           "lift_curve_slope")),
    ), where=("Worst cases at nominally stable points", "Conditioned on the measured"),
        expensive="1000 samples of 4 controllers: 46.8 s wall on the quiet 2-core machine",
        recorded="default"),
    Source("flutter_robustness.md",
           r"--samples 1000 --seed 1 --controllers open-loop,lqg,lqg-scheduled,reduced "
           r"--no-progress", (
               Number(r"`lqg-scheduled` sample (\d+) at Mach (\S+) / (\d+) psf, (\S+) against "
                      r"(\S+) \(centre (\S+) c forward, lift slope (\S+) %, lag amplitude (\S+) "
                      r"%, pitch frequency (\S+) %, plunge frequency (\S+) %\)",
                      _worst_case("lqg-scheduled", "aerodynamic_centre", "lift_curve_slope",
                                  "lag_amplitude", "pitch_frequency", "plunge_frequency")),
               Number(r"the same sample that is worst for the open loop \(Mach (\S+) / (\d+) "
                      r"psf, (\S+) against (\S+)\)",
                      lambda out: _worst_case("open-loop")(out)[1:]),
           ), where=("Worst cases at nominally stable points", "Conditioned on the measured"),
           expensive="1000 samples of 4 linear controllers", recorded="linear"),
    Source("flutter_robustness.md", r"--samples 1000 --seed 1 --no-progress --json", (
        Number(r"from 125 psf on they hold (\S+)-(\S+) \(lowest",
               _p_range("lqg", (0.5, 0.6), 125)),
        Number(r"\(Spearman (\S+) for `lqg` and `reduced`,",
               _spearman("lqg", "aerodynamic_centre")),
        Number(r"The aerodynamic centre dominates here\s+too \(Spearman (\S+)\)",
               _spearman("fuzzy", "aerodynamic_centre")),
    ), where=("Findings:", "* **Conditioning"),
        expensive="1000 samples of 4 controllers: 46.8 s wall on the quiet 2-core machine",
        recorded="default"),
    Source("flutter_robustness.md",
           r"--samples 1000 --seed 1 --controllers open-loop,lqg,lqg-scheduled,reduced "
           r"--no-progress", (
               Number(r"P >= 0\.95 at\s+(\d+), mean (\S+)\), but it too loses up to (\d+) % of "
                      r"the samples \(lowest (\S+) at Mach (\S+),\s+(\d+) psf\)",
                      lambda out: (lambda v: [v[0], v[1], _full(100 * (1 - float(v[2]))), *v[2:]])(
                          _robust("lqg-scheduled", "n_robust", "mean_nominal", "lowest")(out))),
               Number(r"for `lqg` and `reduced`, (\S+) for the scheduled designs\)",
                      _spearman("lqg-scheduled", "aerodynamic_centre")),
           ), where=("Findings:", "* **Conditioning"),
           expensive="1000 samples of 4 linear controllers", recorded="linear"),
    Source("flutter_robustness.md", r"--samples 1000 .*--match-flutter-data", (
        Number(r"With the default ranges (\d+) % of the draws are accepted \((\S+) draws per "
               r"accepted\s+sample;",
               lambda out: [_full(100 * json.loads(out)["diagnostics"]["acceptance"]),
                            _full(json.loads(out)["diagnostics"]["draws_per_sample"])]),
    ), where="### Conditioning on the measured flutter data",
        expensive="1000 accepted samples of 4 linear controllers",
        recorded="conditioned"),
    Source("flutter_robustness.md", r"--samples 1000 .*--match-flutter-data", (
        Number(r"acceptance (\S+),",
               lambda out: [_full(json.loads(out)["diagnostics"]["acceptance"])]),
        *(_robustness_row(c) for c in ("open-loop", "lqg", "reduced", "lqg-scheduled")),
    ), where=("Conditioned on the measured flutter data (tolerance", "Findings:"),
        expensive="1000 accepted samples of 4 linear controllers",
        recorded="conditioned"),
    Source("flutter_robustness.md", r"--samples 1000 .*--match-flutter-data", (
        Number(r"keep P >= 0\.95 at only (\d+) of their (\d+) nominally stable points",
               _robust("lqg", "n_robust", "n_nominal")),
        Number(r"; mean (\S+) against", _robust("lqg", "mean_nominal")),
    ), where=("* **Conditioning", "* None of these"),
        expensive="1000 accepted samples of 4 linear controllers",
        recorded="conditioned"),
    Source("flutter_robustness.md", r"--samples 1000 --seed 1 --no-progress --json", (
        Number(r"against (\S+) unconditioned\)", _robust("lqg", "mean_nominal")),
    ), where=("* **Conditioning", "* None of these"),
        expensive="1000 samples of 4 controllers: 46.8 s wall on the quiet 2-core machine",
        recorded="default"),
)
"""The guide's numbers and the command (or Python block) that prints each."""


def _page_text(src: Source) -> str:
    text = PAGES[src.page].read_text(encoding="utf-8")
    if src.where is None:
        return text
    return section(text, src.where)


def _inline_commands(page: str) -> list:
    """The commands written as inline code on a page (in a table's command column)."""
    text = PAGES[page].read_text(encoding="utf-8")
    return [parse_command(m, page)
            for m in re.findall(r"`((?:gncbench |python -m gncbench)[^`|\[]*)`", text)]


def _command_of(src: Source):
    """The one command of the page (a code block's line, else inline code) that matches."""
    found = {c.line.split("#", 1)[0].strip(): c for c in commands(PAGES[src.page])
             if re.search(src.command, c.line.split("#", 1)[0].strip())}
    if not found:
        found = {c.line.strip(): c for c in _inline_commands(src.page)
                 if re.search(src.command, c.line.strip())}
    assert len(found) == 1, (src.page, src.command, sorted(found))
    return next(iter(found.values()))


def _block_of(src: Source) -> int:
    """The index of the one Python block of the page that matches ``python:REGEX``."""
    pattern = src.command.removeprefix("python:")
    found = [i for i, b in enumerate(python_blocks(PAGES[src.page])) if re.search(pattern, b)]
    assert len(found) == 1, (src.page, pattern, found)
    return found[0]


def _source_id(src: Source) -> str:
    return f"{src.page}:{src.command[:40]}" + (" (stored)" if src.stored else "")


def _stored_output(src: Source, text: str | None = None) -> str:
    """What a ``stored`` Source's command wrote (the file of tests/, or ``text`` in its
    place), after checking that it names the page's command: the same options and values, and
    an ``--out`` to the file itself."""
    from docs_commands import ROOT
    from gncbench.cli.main import build_parser

    if text is None:
        text = (ROOT / "tests" / src.stored).read_text(encoding="utf-8")
    recorded = shlex.split(json.loads(text)["command"])
    page = parse_command(_command_of(src).line, src.page, as_written=True).argv
    parser = build_parser()
    got, want = vars(parser.parse_args(recorded[1:])), vars(parser.parse_args(list(page[1:])))
    assert got.pop("out") == "tests/" + src.stored and want.pop("out") is None, recorded
    assert {k: v for k, v in got.items() if k != "func"} == {
        k: v for k, v in want.items() if k != "func"}, (recorded, page)
    return text


@pytest.mark.parametrize("src", SOURCES, ids=_source_id)
def test_declared_numbers_are_on_their_page(src):
    """Each declared pattern matches once in its page (section), and its command is on the
    page exactly once, and runs as written (not a quick variant) unless expensive."""
    text = normalise(_page_text(src))
    for n in src.numbers:
        find_once(n.doc, text, src.page)
    if src.command.startswith("python:"):
        _block_of(src)
    else:
        cmd = _command_of(src)
        assert cmd.as_written or src.expensive, cmd.line
    if src.stored:
        _stored_output(src)


@pytest.mark.slow
@pytest.mark.parametrize("src", SOURCES, ids=_source_id)
def test_docs_number_comes_from_its_command(src):
    if src.expensive and not os.environ.get("GNCBENCH_DOCS_EXPENSIVE"):
        pytest.skip(f"expensive ({src.expensive}): set GNCBENCH_DOCS_EXPENSIVE=1")
    if src.command.startswith("python:"):
        out = run_python_blocks(PAGES[src.page])[_block_of(src)]
    elif src.stored:
        out = _stored_output(src)
    else:
        cmd = _command_of(src)
        argv = (parse_command(cmd.line, src.page, as_written=True).argv if src.expensive
                else cmd.argv)
        res = run(argv, cmd.stdout_file)
        assert res.status == 0, res.stderr[-2000:]
        out = res.stdout if "--json" in argv else res.printed
    text = _page_text(src)
    bad = [m for n in src.numbers for m in mismatches(n, text, out)]
    assert not bad, bad


def test_table_column_reads_a_printed_table():
    out = " Mach  q psf stable\n   1/s\n 0.50  100  yes\n 0.60  200  NO\nstable at 1 of 2\n"
    assert table_column(out, _FUZZY_TABLE, 2) == ["yes", "NO"]


def _modules() -> list[str]:
    return [m.name for m in pkgutil.walk_packages(gncbench.__path__, "gncbench.")
            if not m.name.endswith("__main__")]


@pytest.mark.parametrize("name", _modules())
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    failures, _ = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert failures == 0


# ------------------------------------------------------------ the guide's start page

def _index() -> str:
    return PAGES["index.md"].read_text(encoding="utf-8")


def _parser_commands() -> set[str]:
    import argparse

    from gncbench.cli.main import build_parser

    def subs(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
        for a in parser._actions:
            if isinstance(a, argparse._SubParsersAction):
                return dict(a.choices)
        return {}

    out = set()
    for name, group in subs(build_parser()).items():
        cmds = subs(group)
        out |= {f"gncbench {name} {c}" for c in cmds} if cmds else {f"gncbench {name}"}
    return out


def test_index_lists_every_command():
    """The "Every command" table of docs/index.md has one row per command of the parser."""
    table = _index().split("## Every command", 1)[1]
    listed = set(re.findall(r"^\| `(gncbench [^`]+)` \|", table, re.M))
    assert listed == _parser_commands()


def test_index_names_every_dependency():
    """The installation paragraph of docs/index.md names every dependency of pyproject.toml
    and every optional extra but ``test``."""
    import tomllib

    from docs_commands import ROOT

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    text = normalise(_index().split("## Installation", 1)[1].split("\n## ", 1)[0]).lower()
    for dep in project["dependencies"]:
        name = re.match(r"[A-Za-z0-9_.-]+", dep).group(0).lower()
        assert name in text, name
    for extra in project["optional-dependencies"]:
        if extra != "test":
            assert f"`{extra}`" in text, extra
