"""A second tiny section builder, distinguishable from ``_fake_section`` in every file."""

from __future__ import annotations

from matplotlib.figure import Figure

from gncbench.claims import Claim
from gncbench.report.build import ReportContext, Section, html_table


def build(ctx: ReportContext) -> Section:
    fig = Figure()
    ax = fig.subplots()
    ax.plot([0, 1], [1, 0])
    f = ctx.save_figure(fig, "fake_b_line", "A falling line.")
    results = {"slope": -1.0}
    return Section(
        key="fake_b", title="Fake section B", html=html_table(("slope",), [("-1.000",)]),
        figures=[f], results=results,
        claims=[Claim("test note", "lines fall", "holds", "slope -1.000")],
        assumptions=["Section B assumption (test)."],
    )
