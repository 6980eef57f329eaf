"""Estimate, without a browser, the narrowest width (px) a report table can be laid out in.

A browser cannot make a table narrower than the sum of its columns' min-content widths: the
longest unbreakable run of each column (here: split at whitespace only, so hyphens, which a
browser may break at, count as unbreakable: the estimate errs on the wide side) plus the
cell padding and border. :data:`CHAR_PX` is an upper bound of the width of one character of
the report's table font (90 % of 16 px sans-serif; bold headings): calibrated against
Chromium's min-content widths of the report's own tables, every estimate is at least the
measured width.
"""

from __future__ import annotations

from html.parser import HTMLParser

CHAR_PX: float = 8.0
"""Width of one table character, px: the largest mean width per character, 7.97 px, that
Chromium's min-content widths of the report's 27 tables give (90 % of 16 px sans-serif,
digits and bold headings; the others are 7.6 px and less)."""
CELL_PAD_PX: float = 2 * 7 + 1
"""Horizontal padding (7 px each side) and one border of a cell, px (the report's CSS)."""
REPORT_COLUMN_800_PX: float = 800 - 2 * 16 - 15
"""Content width of the report at an 800 px window, px: the body's 1 em padding on each side
and a 15 px scroll bar."""


class _Tables(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tables: list[dict[str, object]] = []
        self._heading = ""
        self._in_heading = False
        self._cell: list[str] | None = None
        self._span = 1
        self._row: list[tuple[str, int]] | None = None

    def handle_starttag(self, tag, attrs):
        if tag in ("h2", "h3"):
            self._in_heading, self._heading = True, ""
        elif tag == "table":
            self.tables.append({"heading": self._heading, "rows": []})
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = []
            self._span = int(dict(attrs).get("colspan") or 1)

    def handle_endtag(self, tag):
        if tag in ("h2", "h3"):
            self._in_heading = False
        elif tag in ("td", "th") and self._cell is not None and self._row is not None:
            self._row.append(("".join(self._cell), self._span))
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[-1]["rows"].append(self._row)
            self._row = None

    def handle_data(self, data):
        if self._in_heading:
            self._heading += data
        if self._cell is not None:
            self._cell.append(data)


def min_widths(page: str) -> list[tuple[str, float]]:
    """``(heading above the table, estimated min-content width in px)`` of every table."""
    p = _Tables()
    p.feed(page)
    p.close()
    out = []
    for t in p.tables:
        rows = t["rows"]

        def word_px(text: str) -> float:
            return max((len(w) for w in text.split()), default=0) * CHAR_PX + CELL_PAD_PX

        ncol = max((sum(n for _, n in r) for r in rows), default=0)
        col = [0.0] * ncol
        spans = []
        for r in rows:
            j = 0
            for text, n in r:
                if n == 1:
                    col[j] = max(col[j], word_px(text))
                else:
                    spans.append((j, n, word_px(text)))
                j += n
        for j, n, need in spans:  # a heading over several columns widens the last of them
            have = sum(col[j:j + n])
            if need > have:
                col[j + n - 1] += need - have
        out.append((str(t["heading"]), 1.0 + sum(col)))
    return out
