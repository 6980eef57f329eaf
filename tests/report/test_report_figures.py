"""Layout of the report figures: what a reader must see is not hidden or garbled."""

from __future__ import annotations

import re
from types import SimpleNamespace as NS

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from gncbench.flutter.evaluation.closed_loop_boundary import BoundaryPoint
from gncbench.report import figures_flutter_linear as figs_lin
from gncbench.report import figures_flutter_robustness as figs_rob
from gncbench.report import figures_tether as figs_teth

COLOUR_BLIND_SAFE = {"viridis", "cividis"}
_UNIT = re.compile(r"\[[^\]]+\]|\((?:psf|deg|Hz|in|s|1/s)\)|/ l0|/ longest")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _renderer(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):  # a bare Figure has no renderer
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


@pytest.fixture(scope="module")
def geodesics():
    from gncbench.tether.geodesic import fixed_duration_optimum, solve_geodesic

    dep = solve_geodesic(1.0, 10.0, 1.0)
    return [dep, solve_geodesic(1.0, 0.1, 1.0), fixed_duration_optimum(dep)]


@pytest.mark.slow
def test_phase_plane_legend_leaves_the_origin_visible(geodesics):
    fig = figs_teth.phase_plane(geodesics)
    r = _renderer(fig)
    ax = fig.axes[0]
    leg = ax.get_legend().get_window_extent(r)
    ox, oy = ax.transData.transform((0.0, 0.0))
    pad = 10.0  # pixels around the origin marker
    assert not (leg.x0 - pad < ox < leg.x1 + pad and leg.y0 - pad < oy < leg.y1 + pad)
    assert not _overlap(leg, ax.get_window_extent(r))  # and covers no path either


def _design_map(n: int = 3):
    ratios, orbits = np.linspace(2, 20, n), np.linspace(0.5, 3, n)
    rr, oo = np.meshgrid(ratios, orbits, indexing="ij")
    return NS(ratios=ratios, orbits=orbits, J=rr**2 / oo, max_abs_theta_deg=40 * rr / 20 / oo,
              tension_min=3 + rr / oo, impulse_initial=-rr / oo,
              negative_tension=np.zeros_like(rr, bool), converged=np.ones_like(rr, bool))


@pytest.mark.slow
def test_design_map_titles_and_labels_do_not_collide():
    fig = figs_teth.design_map_figure(_design_map())
    r = _renderer(fig)
    panels = [ax for ax in fig.axes if ax.get_title()]
    assert len(panels) == 4
    titles = [ax.title.get_window_extent(r) for ax in panels]
    for i in range(len(titles)):
        for j in range(i + 1, len(titles)):
            assert not _overlap(titles[i], titles[j]), (panels[i].get_title(),
                                                        panels[j].get_title())
    colorbars = [ax for ax in fig.axes if ax not in panels]
    assert len(colorbars) == 4
    texts = []
    for ax in panels:
        for lab in (ax.yaxis.label, *ax.get_yticklabels()):
            if lab.get_visible() and lab.get_text():
                texts.append(lab.get_window_extent(r))
    for ax in panels:
        texts.append(ax.title.get_window_extent(r))
    for cb in colorbars:
        box = cb.get_tightbbox(r)
        for t in texts:
            assert not _overlap(t, box)


@pytest.mark.slow
def test_law_comparison_axes_have_units(geodesics):
    from gncbench.tether.laws import TensionLaw, simulate_law

    fig = figs_teth.law_comparison(geodesics[0], simulate_law(TensionLaw(1.0, 10.0, 1.0)))
    for ax in fig.axes:
        assert _UNIT.search(ax.get_ylabel()), ax.get_ylabel()


def _bp(mach, intervals, q_min=25.0, q_max=500.0):
    q_fl = None if not intervals or intervals[-1][1] >= q_max else intervals[-1][1]
    return BoundaryPoint(mach=mach, stable_intervals_psf=tuple(intervals), q_flutter_psf=q_fl,
                         freq_hz=None, onset_psf=q_min, q_min_psf=q_min, q_max_psf=q_max,
                         step_psf=25.0)


@pytest.mark.slow
def test_boundary_figure_shows_stable_bands_and_true_crossings_only():
    bnds = {
        "open-loop": (_bp(0.5, [(25.0, 141.6)]), _bp(0.77, [(25.0, 153.0)])),
        "lqg": (_bp(0.5, [(60.9, 119.5)]), _bp(0.77, [(116.8, 247.7)])),  # unstable at start
        "lqg-scheduled": (_bp(0.5, [(25.0, 500.0)]), _bp(0.77, [(25.0, 500.0)])),
        "reduced": (_bp(0.5, [(60.0, 80.0), (100.0, 120.0)]), _bp(0.77, [])),
    }
    pts = [NS(mach=m, q_psf=q) for m in (0.5, 0.77) for q in (100.0, 225.0)]
    fig = figs_lin.fig_boundaries(NS(boundaries=bnds,
                                     evaluations={"open-loop": NS(points=pts)}))
    r = _renderer(fig)
    ax = fig.axes[0]
    # one shaded bar per stable interval, spanning it exactly
    bars = {}
    for patch in ax.patches:
        gid = patch.get_gid() or ""
        if gid.startswith("stable:"):
            bars.setdefault(gid, []).append((patch.get_y(), patch.get_y() + patch.get_height()))
    for name, pts_ in bnds.items():
        for b in pts_:
            got = sorted(bars.get(f"stable:{name}:{b.mach:g}", []))
            assert np.allclose(got, b.stable_intervals_psf) if got else not b.stable_intervals_psf
    # crossings: only the tops of bands below the scan end, never the scan start
    marks = sorted(float(ln.get_ydata()[0]) for ln in ax.lines
                   if (ln.get_gid() or "").startswith("onset:"))
    want = sorted(hi for pts_ in bnds.values() for b in pts_ for _, hi in b.stable_intervals_psf
                  if hi < b.q_max_psf)
    assert marks == pytest.approx(want)
    assert 25.0 not in marks
    # the legend is outside the axes: it covers neither a band nor the 500 psf line
    leg = ax.get_legend().get_window_extent(r)
    assert not _overlap(leg, ax.get_window_extent(r))
    assert _UNIT.search(ax.get_ylabel())


def _robust_doc():
    pts = [{"mach": m, "q_psf": q, "p_stable": p, "ci_low": max(p - 0.2, 0),
            "ci_high": min(p + 0.2, 1), "nominal_stable": p > 0.5}
           for m, row in zip((0.5, 0.77), ((0.0, 0.3, 0.5), (0.7, 0.9, 1.0)), strict=True)
           for q, p in zip((100.0, 150.0, 200.0), row, strict=True)]
    return {"controllers": {"lqg": {"points": pts}, "reduced": {"points": pts}},
            "samples": 16, "seed": 1}


def _contrast(c1, c2) -> float:
    def lum(rgb):
        lin = [x / 12.92 if x <= 0.03928 else ((x + 0.055) / 1.055) ** 2.4 for x in rgb[:3]]
        return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]

    a, b = sorted((lum(c1), lum(c2)))
    return (b + 0.05) / (a + 0.05)


@pytest.mark.slow
def test_robustness_map_is_colour_blind_safe_and_readable():
    from matplotlib.colors import to_rgba

    fig = figs_rob.fig_p_stable(_robust_doc())
    _renderer(fig)
    n_text = 0
    for ax in fig.axes:
        for im in ax.get_images():
            assert im.get_cmap().name in COLOUR_BLIND_SAFE
            for t in ax.texts:
                j, i = t.get_position()
                cell = im.cmap(im.norm(im.get_array()[round(i), round(j)]))
                fg = to_rgba(t.get_color())
                other = (1, 1, 1, 1) if fg[:3] == (0, 0, 0) else (0, 0, 0, 1)
                assert _contrast(fg, cell) >= _contrast(other, cell)  # the better of the two
                assert _contrast(fg, cell) >= 4.5  # WCAG AA for text
                n_text += 1
    assert n_text == 12


def test_pole_plot_draws_one_collection_per_marker_run_in_point_order():
    """The eigenvalues of consecutive points with the same marker share one collection, whose
    markers are those of the points in order (the drawing order of one collection per point),
    coloured by each point's q; the unstable ones stay one collection per point."""
    e = [np.array([-1.0 + 6j, -2.0 - 6j, -3.0 + 12j]), np.array([-4.0 + 18j]),
         np.array([0.2 + 24j, -5.0 + 30j]), np.array([-6.0 + 36j])]
    pts = [NS(mach=m, q_psf=q, eigenvalues=v, stable=bool(v.real.max() < 0),
              max_real_eig=float(v.real.max()))
           for (m, q), v in zip([(0.5, 100.0), (0.6, 150.0), (0.7, 200.0), (0.5, 250.0)], e,
                                strict=True)]
    ev = NS(order=4, points=pts)
    fig = figs_lin.fig_poles(NS(evaluations={n: ev for n in figs_lin.LINEAR_CONTROLLERS}))
    for ax in fig.axes[:-1]:  # the last axes is the colour bar
        main = [c for c in ax.collections if c.get_gid() is None]
        assert len(main) == 3  # runs: Mach 0.5-0.6 (circles), 0.7 (triangles), 0.5 (circles)
        upper = [v[v.imag >= 0] for v in e]
        runs = ([0, 1], [2], [3])
        for c, run in zip(main, runs, strict=True):
            z = np.concatenate([upper[i] for i in run])
            np.testing.assert_array_equal(c.get_offsets(), np.column_stack(
                [z.real, z.imag / (2 * np.pi)]))
            np.testing.assert_array_equal(c.get_array(), np.concatenate(
                [np.full(upper[i].size, pts[i].q_psf) for i in run]))
        marked = [c.get_gid() for c in ax.collections if c.get_gid() is not None]
        assert len(marked) == 1 and marked[0].startswith("unstable:")  # the unstable point
