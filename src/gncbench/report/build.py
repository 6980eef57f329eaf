"""Assemble the one-command reproduction report.

Each part of the mission contributes a *section* through a builder function
``build(ctx: ReportContext) -> Section`` in a module of this package listed in
:data:`SECTION_BUILDERS`. :func:`reproduce` runs the builders in order, with a progress bar on
standard error, and writes ``report.html`` (self-contained: figures are PNG files beside it,
referenced relatively, no network), ``figures/*.png``, ``results.json`` and
``assumptions.md`` (the model assumptions as Markdown). Everything is built in a staging
folder and published only when every section has succeeded, by one atomic replacement of a
link (:mod:`gncbench.report._publish`): a failed or killed run leaves the previous report as it
was, and a reader sees the old report or the new one, whole.
"""

from __future__ import annotations

import html
import importlib
import json
import platform
import re
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from types import MappingProxyType
from typing import Any

from tqdm import tqdm

from .._io import (
    atomic_path,
    atomic_write,
    check_output_dir,
    dumps_json,
    ensure_writable_dir,
    to_jsonable,
)
from ..claims import Claim
from . import _publish

__all__ = [
    "ASSUMPTIONS_HEADER",
    "SECTION_BUILDERS",
    "VERDICT_MEANINGS",
    "Figure",
    "ReportContext",
    "ReproduceResult",
    "Section",
    "assumptions_markdown",
    "html_table",
    "reproduce",
]

# Modules exposing ``build(ctx) -> Section``, in report order.
SECTION_BUILDERS: tuple[str, ...] = (
    "gncbench.report.tether_section",
    "gncbench.report.flutter_plant_section",
    "gncbench.report.flutter_linear_section",
    "gncbench.report.flutter_fuzzy_section",
    "gncbench.report.flutter_fuzzy_design_section",
    "gncbench.report.flutter_robustness_section",
)


@dataclass(frozen=True)
class Figure:
    """A figure written by a section: ``figures/<name>.png`` with a caption."""

    name: str
    caption: str
    relpath: str


VERDICT_MEANINGS: Mapping[str, str] = MappingProxyType({
    "holds": "the package's result agrees with the claim everywhere the claim applies, by the "
             "criterion stated in the evidence.",
    "partly": "part of the claim agrees and part does not, or it agrees only with the "
              "qualification stated in the evidence (for example, it is true of a different "
              "quantity than the one the note names).",
    "fails": "the package's result contradicts the claim; the evidence says where and, when "
             "known, why.",
    "not checked": "this run did not compute what the claim needs.",
})
"""What each verdict of the claims table means (the report's "How to read this report")."""


@dataclass
class Section:
    """One part of the report.

    Attributes
    ----------
    key : str
        Key of this section in ``results.json``.
    title : str
        Heading in the report.
    html : str
        Body fragment (already escaped HTML); figures are listed after it.
    figures : list of Figure
    results : dict
        JSON-serialisable numbers; every number printed in ``html`` must come from here.
    claims : list of Claim
        The section's judged claims (:class:`gncbench.claims.Claim`).
    assumptions : list of str
        Model assumptions used by this section, one sentence each with its source or reason.
    model : str
        One sentence (plain text, no numbers) on the model this section's numbers come
        from, for the report's "How to read this report"; empty if the section has none of
        its own.
    """

    key: str
    title: str
    html: str
    figures: list[Figure] = field(default_factory=list)
    results: dict[str, Any] = field(default_factory=dict)
    claims: list[Claim] = field(default_factory=list)
    assumptions: list[str] = field(default_factory=list)
    model: str = ""


@dataclass
class ReportContext:
    """What a section builder gets: where to write, how thorough to be, a progress hook.

    Attributes
    ----------
    out_dir : Path
        The report folder; figures go to its ``figures/``.
    quick : bool
        Reduced setting (fewer samples, for tests).
    progress : callable
        ``progress(message)``, called with a short description of each step (default: does
        nothing).
    """

    out_dir: Path
    quick: bool = False
    progress: Callable[[str], None] = lambda _msg: None

    @property
    def fig_dir(self) -> Path:
        """Folder of the PNG figures (created on first use)."""
        d = self.out_dir / "figures"
        d.mkdir(parents=True, exist_ok=True)
        return d

    def save_figure(self, fig: Any, name: str, caption: str) -> Figure:
        """Write a matplotlib figure to ``figures/<name>.png`` atomically.

        Parameters
        ----------
        fig : matplotlib.figure.Figure
            The figure (a :class:`matplotlib.figure.Figure`: nothing to close).
        name : str
            File stem of the PNG, also the figure's name in the report.
        caption : str
            Caption printed under the figure (plain text).

        Returns
        -------
        Figure
            The report's record of it: ``name``, ``caption`` and ``relpath``
            (``figures/<name>.png``).
        """
        target = self.fig_dir / f"{name}.png"
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
        return Figure(name=name, caption=caption, relpath=f"figures/{name}.png")


@dataclass(frozen=True)
class ReproduceResult:
    """Paths written by :func:`reproduce` and its run time in seconds."""

    report: Path
    results: Path
    figures: tuple[Path, ...]
    seconds: float


def html_table(headers: Sequence[str], rows: Sequence[Sequence[Any]],
               groups: Sequence[tuple[str, int]] = ()) -> str:
    """Render an HTML table; cells are escaped with ``str`` (format numbers beforehand).

    The table sits in its own horizontally scrolling box (``<div class='scroll'>``), so a
    wide table scrolls inside the page instead of widening it. Numbers are right-aligned; a
    column of text (most of its cells with a word that is not a number, see
    :func:`_is_text`) is left-aligned (class ``t``), heading included.

    Parameters
    ----------
    headers : sequence of str
        Column headings.
    rows : sequence of sequence
        The rows, one value per column; each cell is shown as ``str(cell)``, escaped.
    groups : sequence of (str, int)
        Optional heading row above ``headers``: ``(title, number of columns it spans)``,
        spans summing to ``len(headers)`` (a blank title leaves its columns ungrouped). A
        long name said once over its columns keeps them narrow.

    Returns
    -------
    str
        The ``<div class='scroll'><table>...</table></div>`` fragment.
    """
    ncol = len(headers)
    if groups and sum(n for _, n in groups) != ncol:
        raise ValueError(f"groups span {sum(n for _, n in groups)} columns, not {ncol}")
    text = [_text_column([str(r[j]) for r in rows if j < len(r)]) for j in range(ncol)]

    def cls(j: int) -> str:
        return " class='t'" if j < ncol and text[j] else ""

    head = "".join(f"<th{cls(j)}>{html.escape(str(h))}</th>" for j, h in enumerate(headers))
    if groups:
        top = "".join(f"<th colspan='{n}'>{html.escape(g)}</th>" if n > 1
                      else f"<th>{html.escape(g)}</th>" for g, n in groups)
        head = f"{top}</tr><tr>{head}"
    body = "".join(
        "<tr>" + "".join(f"<td{cls(j)}>{html.escape(str(c))}</td>" for j, c in enumerate(row))
        + "</tr>" for row in rows
    )
    return _scroll(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")


# Words that stand in a numeric column without making it a column of text.
_NUMERIC_WORDS = frozenset({"yes", "no", "none", "diverged", "nan", "inf"})
_WORD = re.compile(r"[A-Za-z_]{2,}")


def _is_text(cell: str) -> bool:
    """True if ``cell`` holds a word other than a number, an exponent or a yes/no."""
    return any(w.lower() not in _NUMERIC_WORDS for w in _WORD.findall(cell))


def _text_column(cells: Sequence[str]) -> bool:
    """A column is text if more than half of its non-empty cells are (:func:`_is_text`)."""
    filled = [c for c in cells if c.strip() and c.strip() != "-"]
    return bool(filled) and 2 * sum(_is_text(c) for c in filled) > len(filled)


def _scroll(table: str) -> str:
    return f"<div class='scroll'>{table}</div>"


_CSS = """
body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
.scroll{overflow-x:auto;max-width:100%;margin:1em 0}
table{border-collapse:collapse;font-size:90%}
td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}
td.t,th.t{text-align:left} th[colspan]{text-align:center}
th{background:#eee} figure{margin:1.5em 0} img{max-width:100%;height:auto}
.holds{color:#060;font-weight:bold} .fails{color:#a00;font-weight:bold}
.partly{color:#a60;font-weight:bold} code{background:#f4f4f4}
dl.verdicts dt{float:left;clear:left;width:7em} dl.verdicts dd{margin-left:8em}
"""

_HOW_TO_READ = (
    "<p>The report checks the claims of two AIAA engineering notes, the flutter note "
    "(flutter suppression on the NASA Langley benchmark active controls wing) and the tether "
    "note (geodesic deployment and retrieval of a tethered subsatellite), by recomputing "
    "them. Each section below gives the numbers, tables and figures of one part; the table "
    "<a href='#claims'>Claims of the notes</a> collects the verdicts. Every number is read "
    "from <code>results.json</code> beside this file.</p>"
    "<p>The <b>source</b> column gives the note and its section (and equation or figure) "
    "where the claim is made. A row whose source starts with <i>Model check</i> is not a "
    "claim of the notes: it checks the package's model against the data named there.</p>"
)


def _how_to_read(sections: Sequence[Section]) -> str:
    verdicts = "".join(
        f"<dt class='{v.split()[0]}'>{html.escape(v)}</dt><dd>{html.escape(m)}</dd>"
        for v, m in VERDICT_MEANINGS.items())
    models = [s for s in sections if s.model]
    if models:
        where = "<ul>" + "".join(f"<li>{html.escape(s.title)}: {html.escape(s.model)}</li>"
                                 for s in models) + "</ul>"
    else:
        where = "<p>No section states its model.</p>"
    return ("<h2 id='how-to-read'>How to read this report</h2>" + _HOW_TO_READ
            + "<p>Verdicts:</p><dl class='verdicts'>" + verdicts + "</dl>"
            + "<p>Where the numbers come from:</p>" + where
            + "<p>Every modelling assumption is listed under <a href='#assumptions'>Model "
              "assumptions</a> (also written to <code>assumptions.md</code> beside this "
              "file).</p>")


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for mod in ("gncbench", "numpy", "scipy", "control", "slycot", "matplotlib"):
        try:
            out[mod] = version(mod)
        except PackageNotFoundError:
            out[mod] = "not installed"
    return out


def _render(sections: list[Section], versions: dict[str, str], seconds: float) -> str:
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>gncbench reproduction report</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>gncbench reproduction report</h1>",
        _how_to_read(sections),
        "<h2>Contents</h2><ul>",
    ]
    parts += [f"<li><a href='#{s.key}'>{html.escape(s.title)}</a></li>" for s in sections]
    parts.append("<li><a href='#claims'>Claims of the notes</a></li>")
    parts.append("<li><a href='#assumptions'>Model assumptions</a></li></ul>")
    for s in sections:
        parts.append(f"<h2 id='{s.key}'>{html.escape(s.title)}</h2>{s.html}")
        for f in s.figures:
            parts.append(
                f"<figure><img src='{html.escape(f.relpath)}' alt='{html.escape(f.caption)}'>"
                f"<figcaption>{html.escape(f.caption)}</figcaption></figure>"
            )
    claims = [c for s in sections for c in s.claims]
    parts.append("<h2 id='claims'>Claims of the notes, checked</h2>")
    rows = [
        f"<tr><td class='t'>{html.escape(c.note)}</td><td class='t'>{html.escape(c.claim)}"
        f"</td><td class='{c.verdict.split()[0]}'>{c.verdict}</td>"
        f"<td class='t'>{html.escape(c.evidence)}</td></tr>"
        for c in claims
    ]
    parts.append(_scroll(
        "<table><thead><tr><th class='t'>source</th><th class='t'>claim</th><th>verdict</th>"
        "<th class='t'>evidence</th></tr>"
        "</thead><tbody>" + "".join(rows) + "</tbody></table>"
    ))
    parts.append("<h2 id='assumptions'>Model assumptions</h2><ul>")
    parts += [f"<li>{html.escape(a)}</li>" for s in sections for a in s.assumptions]
    parts.append("</ul><h2>Versions and run time</h2>")
    vrows = [(k, v) for k, v in versions.items()] + [("run time (s)", f"{seconds:.1f}")]
    parts.append(html_table(("component", "version"), vrows))
    parts.append("</body></html>")
    return "\n".join(parts)


ASSUMPTIONS_HEADER: str = """# Model assumptions

Every assumption the reproduction makes, one sentence each with its source or the reason for
the choice, grouped by the report section that uses it. This page is the list that
`gncbench reproduce` writes to `assumptions.md` beside its report (and to `results.json`,
key `assumptions`); a test checks that the two agree, so it cannot fall out of date.
"""
"""Heading of ``assumptions.md`` (and of ``docs/assumptions.md``)."""


def assumptions_markdown(sections: Sequence[Section]) -> str:
    """Markdown list of every section's assumptions, under the section titles.

    Parameters
    ----------
    sections : sequence of Section

    Returns
    -------
    str
        :data:`ASSUMPTIONS_HEADER` followed by one ``## title`` heading and bullet list per
        section that has assumptions.
    """
    parts = [ASSUMPTIONS_HEADER]
    for s in sections:
        if s.assumptions:
            parts.append(f"## {s.title}\n")
            parts.append("\n".join(f"- {a}" for a in s.assumptions) + "\n")
    return "\n".join(parts)


def reproduce(
    out_dir: str | Path,
    *,
    quick: bool = False,
    builders: Sequence[str] = SECTION_BUILDERS,
    show_progress: bool = True,
) -> ReproduceResult:
    """Reproduce every figure and table of both notes into ``out_dir``.

    Parameters
    ----------
    out_dir : str or Path
        Output folder (created if needed). Receives ``report.html``, ``results.json``,
        ``assumptions.md`` and ``figures/``.
    quick : bool
        Reduced setting (coarser grids, fewer samples) for tests; the full setting reproduces
        the notes.
    builders : sequence of str
        Section modules to run, in order.
    show_progress : bool
        Show a progress bar with the stage names on standard error.

    Returns
    -------
    ReproduceResult
    """
    # Checked before any work: "" (it would be the current folder), a file or a link in place
    # of the folder, the wrong kind of file under a report's name, a linked .versions, a file
    # gncbench did not write in the report (it is refused, never discarded).
    out = check_output_dir(out_dir)
    _publish.check_layout(out, "--out")
    out = ensure_writable_dir(out)
    _publish.remove_stale(out)  # what killed runs left behind (not a live run's folders)
    # Everything is built in a staging folder inside ``out`` and published only when every
    # section has succeeded: a failed run leaves the previous report untouched.
    with _publish.staged(out) as staging:
        t0 = time.perf_counter()
        bar = tqdm(total=len(builders), desc="reproduce", unit="section", file=sys.stderr,
                   disable=not show_progress)
        ctx = ReportContext(out_dir=staging, quick=quick,
                            progress=lambda m: bar.set_postfix_str(m))
        sections: list[Section] = []
        for name in builders:
            bar.set_description(name.rsplit(".", 1)[-1].removesuffix("_section"))
            sections.append(importlib.import_module(name).build(ctx))
            bar.update(1)
        bar.close()
        seconds = time.perf_counter() - t0
        versions = _versions()
        results = {
            "sections": {s.key: s.results for s in sections},
            "claims": [to_jsonable({"note": c.note, "claim": c.claim, "verdict": c.verdict,
                                    "evidence": c.evidence})
                       for s in sections for c in s.claims],
            "assumptions": [a for s in sections for a in s.assumptions],
            "figures": [f.relpath for s in sections for f in s.figures],
            "versions": versions,
            "quick": quick,
            "run_seconds": seconds,
        }
        text = {"results.json": dumps_json(results),
                "assumptions.md": assumptions_markdown(sections),
                "report.html": _render(sections, versions, seconds)}
        json.loads(text["results.json"])  # validate the JSON before anything is published
        for fname, body in text.items():
            atomic_write(staging / fname, body)  # a full disk names the file
        (staging / "figures").mkdir(exist_ok=True)  # the stable link needs it, even empty
        _publish.publish(staging, out)
    res_path, rep_path = out / "results.json", out / "report.html"
    figs = tuple(out / f.relpath for s in sections for f in s.figures)
    return ReproduceResult(report=rep_path, results=res_path, figures=figs, seconds=seconds)
