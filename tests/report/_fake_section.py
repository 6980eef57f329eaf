"""A tiny section builder used to test the report machinery in isolation."""

from __future__ import annotations

from matplotlib.figure import Figure

from gncbench.claims import Claim
from gncbench.report.build import ReportContext, Section, html_table


def build(ctx: ReportContext) -> Section:
    fig = Figure()
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1])
    f = ctx.save_figure(fig, "fake_line", "A straight line.")
    results = {"slope": 1.0, "intercept": 0.25}
    body = html_table(("slope", "intercept"), [(f"{results['slope']:.3f}",
                                               f"{results['intercept']:.2f}")])
    return Section(
        key="fake", title="Fake section", html=body, figures=[f], results=results,
        claims=[Claim("test note", "lines are straight", "holds", "slope 1.000")],
        assumptions=["Lines are drawn in Euclidean space (test)."],
        model="the numbers of a straight line.",
    )
