"""Check a report page as a browser would load it, without a browser (html.parser).

Every ``<img src>`` must be a relative path to an existing file beside the report; no
``src``/``href`` may leave the file system (``http:``, ``https:``, ``//host``, ``file:`` to
elsewhere), no external style sheet or script, no ``@import``/``url()`` to the network in
inline CSS; every ``<table>`` sits inside a horizontally scrolling box.
"""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

_REMOTE = re.compile(r"^\s*(?:[a-z][a-z0-9+.-]*:|//)", re.I)


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.imgs: list[str] = []
        self.urls: list[tuple[str, str, str]] = []  # (tag, attribute, value)
        self.links: list[dict[str, str | None]] = []
        self.scripts: list[dict[str, str | None]] = []
        self.styles: list[str] = []
        self.tables_outside_scroll = 0
        self.tables = 0
        self._stack: list[tuple[str, bool]] = []  # (tag, is a scroll box)
        self._in_style = False
        self.anchors: set[str] = set()
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        for k in ("src", "href", "data", "poster", "srcset", "action"):
            if a.get(k) is not None:
                self.urls.append((tag, k, a[k]))
        if tag == "img":
            self.imgs.append(a.get("src") or "")
        if tag == "a" and (a.get("href") or "").startswith("#"):
            self.anchors.add(a["href"][1:])
        if tag == "link":
            self.links.append(a)
        if tag == "script":
            self.scripts.append(a)
        if tag == "style":
            self._in_style = True
        if tag == "table":
            self.tables += 1
            if not any(scroll for _, scroll in self._stack):
                self.tables_outside_scroll += 1
        if tag not in ("img", "br", "meta", "link", "hr", "input"):
            scroll = tag == "div" and "scroll" in (a.get("class") or "").split()
            self._stack.append((tag, scroll))

    def handle_endtag(self, tag):
        if tag == "style":
            self._in_style = False
        for i in range(len(self._stack) - 1, -1, -1):
            if self._stack[i][0] == tag:
                del self._stack[i:]
                break

    def handle_data(self, data):
        if self._in_style:
            self.styles.append(data)


def check_report_html(report: Path) -> _Page:
    """Raise AssertionError on anything that would break or reach the network; return the
    parsed page."""
    page = _Page()
    page.feed(report.read_text(encoding="utf-8"))
    page.close()
    base = report.parent.resolve()
    assert page.imgs, "no image in the report"
    for src in page.imgs:
        assert src and not _REMOTE.match(src), f"image not a relative path: {src!r}"
        path = (base / unquote(urlparse(src).path)).resolve()
        assert path.is_relative_to(base), f"image outside the report folder: {src!r}"
        assert path.is_file() and path.stat().st_size > 0, f"broken image: {src!r}"
    for tag, attr, value in page.urls:
        assert not _REMOTE.match(value), f"<{tag} {attr}={value!r}> leaves the file system"
        if attr == "href" and value.startswith("#"):
            assert value[1:] in page.ids, f"dangling link {value!r}"
    assert not page.links, f"external <link>: {page.links}"
    assert not page.scripts, f"<script>: {page.scripts}"
    css = "".join(page.styles)
    assert "@import" not in css and not re.search(r"url\(", css), "CSS loads a resource"
    assert page.tables and page.tables_outside_scroll == 0, "a table outside a scroll box"
    assert re.search(r"\.scroll\{[^}]*overflow-x:\s*auto", css), "no scrolling box style"
    return page
