"""The report's figures and tables read at a glance (issue 16, item 21).

Structure only, no browser: legends do not cover plotted data (display coordinates after a
draw), text is at least :data:`MIN_TEXT_PX` high at the report's displayed width, markers at
the axes' edges are not clipped, zero values on a log axis are shown, the unstable poles are
zoomed on, bands differ by hatching as well as colour, table values that diverged print as
"diverged", and text columns are left-aligned.
"""

from __future__ import annotations

import math
import re
from types import SimpleNamespace as NS

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from matplotlib.lines import Line2D

from gncbench.flutter.evaluation.closed_loop_boundary import BoundaryPoint
from gncbench.report import figures_flutter_fuzzy as figs_fuz
from gncbench.report import figures_flutter_linear as figs_lin
from gncbench.report import figures_flutter_plant as figs_pla
from gncbench.report import figures_flutter_robustness as figs_rob
from gncbench.report import figures_tether as figs_teth
from gncbench.report.build import _CSS, html_table

REPORT_COLUMN_PX: float = 1100.0
"""Width of the report's text column at a wide window (CSS ``max-width``), px; a wider PNG is
scaled down to it."""
SAVE_DPI: float = 110.0
"""Resolution of the report's PNGs (``ReportContext.save_figure``), dots per inch."""
MIN_TEXT_PX: float = 10.0
"""Smallest text height (font size in px) accepted in a figure as displayed in the report."""


def _draw(fig):
    """Draw on an Agg canvas (a bare ``Figure`` has none) and return its renderer."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _display_scale(fig) -> float:
    """Factor by which the report's column scales the saved PNG (1 if it fits)."""
    r = _draw(fig)
    width_px = fig.get_tightbbox(r).width * SAVE_DPI
    return min(1.0, REPORT_COLUMN_PX / width_px)


def _displayed_px(text, scale: float) -> float:
    """Font size of ``text`` in px as shown in the report's column (PNG scaled by ``scale``)."""
    return text.get_fontsize() * SAVE_DPI / 72.0 * scale


def _legends(fig):
    out = [lg for lg in fig.legends]
    out += [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    return out


def _line_points(ax, n_sub: int = 8):
    """Display coordinates of every plotted line's vertices and points between them."""
    pts = []
    for ln in ax.lines:
        x, y = (np.asarray(v, float) for v in ln.get_data())
        if x.size == 0:
            continue
        if x.size > 1 and ln.get_linestyle() not in ("None", "none", ""):
            t = np.linspace(0.0, 1.0, n_sub, endpoint=False)
            x = np.concatenate([(x[:-1, None] + t * np.diff(x)[:, None]).ravel(), x[-1:]])
            y = np.concatenate([(y[:-1, None] + t * np.diff(y)[:, None]).ravel(), y[-1:]])
        ok = np.isfinite(x) & np.isfinite(y)
        pts.append(ax.transData.transform(np.column_stack([x[ok], y[ok]])))
    return np.concatenate(pts) if pts else np.empty((0, 2))


def _legend_hits(fig) -> list[str]:
    """Legends whose box holds a point of a plotted line (of any axes)."""
    r = _draw(fig)
    hits = []
    for lg in _legends(fig):
        box = lg.get_window_extent(r)
        for ax in fig.axes:
            p = _line_points(ax)
            inside = ((p[:, 0] > box.x0) & (p[:, 0] < box.x1)
                      & (p[:, 1] > box.y0) & (p[:, 1] < box.y1))
            if np.any(inside):
                hits.append(f"legend covers {int(inside.sum())} points of a line in "
                            f"'{ax.get_title()}'")
    return hits


def test_legend_hit_check_can_fail():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.subplots()
    x = np.linspace(0, 1, 50)
    ax.plot(x, np.ones_like(x), label="flat at the top")
    ax.set_ylim(0, 1.05)
    ax.legend(loc="upper right")
    assert _legend_hits(fig)


# --- numbers and tables --------------------------------------------------------------------

def test_diverged_values_print_as_diverged():
    from gncbench.report._format import DIVERGED_ABOVE, num

    assert num(15567664236917994553344.0, ".2f") == "diverged"
    assert num(3.46e96, ".3g") == "diverged"
    assert num(-math.inf) == "diverged" and num(math.inf) == "diverged"
    assert num(DIVERGED_ABOVE, ".0f") == f"{DIVERGED_ABOVE:.0f}"  # the threshold itself prints
    assert num(-2.5 * DIVERGED_ABOVE) == "diverged"
    assert num(None) == "-" and num(math.nan) == "-"
    assert num(0.12345, ".3f") == "0.123" and num(-1.5e-7, ".2e") == "-1.50e-07"
    # a gain margin with no phase crossover is infinite by definition, not diverged
    assert num(-math.inf, ".2f", unbounded=True) == "-\u221e"
    assert num(math.inf, ".2f", unbounded=True) == "\u221e"
    assert num(2.5 * DIVERGED_ABOVE, ".2f", unbounded=True) == "diverged"


def test_text_columns_are_left_aligned_and_numbers_right():
    t = html_table(["case", "J", "verdict", "stable"],
                   [["deployment 1 -> 10 (note)", "10.5", "growing without bound", "yes"],
                    ["retrieval 1 -> 0.1", "diverged", "decays", "NO"]])
    heads = re.findall(r"<th((?: [^>]*)?)>", t)
    cells = re.findall(r"<td([^>]*)>", t)
    assert heads == [" class='t'", "", " class='t'", ""]
    assert cells[:4] == [" class='t'", "", " class='t'", ""]
    assert re.search(r"td\.t,th\.t\{text-align:left\}", _CSS)
    assert re.search(r"td,th\{[^}]*text-align:right", _CSS)


def test_highest_stable_q_says_scan_limit_instead_of_a_dash():
    from gncbench.report.flutter_linear_section import _highest_stable

    b = {"q_flutter_psf": None, "stable_intervals_psf": [(25.0, 500.0)], "q_max_psf": 500.0}
    assert _highest_stable(b) == ">= 500 (scan limit)"
    assert _highest_stable({**b, "stable_intervals_psf": []}) == "none (unstable over the scan)"
    assert _highest_stable({**b, "q_flutter_psf": 247.66}) == "247.7"


def test_r12_is_compared_at_its_own_speed_of_sound():
    from gncbench.flutter.analysis.boundary import flutter_boundaries
    from gncbench.flutter.model.conditions import MEDIA
    from gncbench.report.flutter_plant_section import _media_change, _media_html

    machs = np.array([0.5, 0.77])
    a_air, a_r12 = MEDIA["air"].speed_of_sound_ftps, MEDIA["r12"].speed_of_sound_ftps
    c = _media_change(flutter_boundaries(machs, medium="air"),
                      flutter_boundaries(machs, medium="r12"), a_air, a_r12)
    assert c["speed_ratio"] == pytest.approx(a_r12 / a_air)
    # not the vacuous comparison at one speed of sound: the boundary moves
    assert min(abs(c["q_change"]["min"]), abs(c["q_change"]["max"])) > 0.005
    text = _media_html(c)
    assert f"R-12 {a_r12:g} ft/s" in text and f"air {a_air:g} ft/s" in text
    assert "+0.0 % to +0.0 %" not in text
    # density at flutter, rho = 2 q / (M a)^2, checked from its definition
    q_ratio = 1.0 + c["q_change"]["max"]
    assert c["density_ratio"]["max"] == pytest.approx(q_ratio * (a_air / a_r12) ** 2)
    assert 4.0 < c["density_ratio"]["min"] < c["density_ratio"]["max"] < (a_air / a_r12) ** 2


# --- tether figures ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def geodesics():
    from gncbench.tether.geodesic import fixed_duration_optimum, solve_geodesic

    dep = solve_geodesic(1.0, 10.0, 1.0)
    return [dep, solve_geodesic(1.0, 0.1, 1.0), fixed_duration_optimum(dep)]


def _design_map(n: int = 4):
    ratios, orbits = np.linspace(2, 20, n), np.linspace(0.2, 0.5, n)
    rr, oo = np.meshgrid(ratios, orbits, indexing="ij")
    neg = np.zeros_like(rr, bool)
    neg[-1, 0] = neg[0, 0] = True  # at the corners of the map: on the axes' edges
    conv = np.ones_like(rr, bool)
    conv[-1, -1] = False
    return NS(ratios=ratios, orbits=orbits, J=rr**2 / oo, max_abs_theta_deg=40 * rr / 20 / oo,
              tension_min=np.where(neg, -1.0, 3 + rr / oo), impulse_initial=-rr / oo,
              negative_tension=neg, converged=conv)


@pytest.mark.slow
def test_design_map_text_is_legible_at_the_report_width():
    fig = figs_teth.design_map_figure(_design_map())
    scale = _display_scale(fig)
    n = 0
    for ax in fig.axes:
        for t in (*ax.get_xticklabels(), *ax.get_yticklabels()):
            if t.get_visible() and t.get_text():
                assert _displayed_px(t, scale) >= MIN_TEXT_PX, (t.get_text(), scale)
                n += 1
    assert n > 20


@pytest.mark.slow
def test_design_map_markers_on_the_edges_are_not_clipped():
    fig = figs_teth.design_map_figure(_design_map())
    _draw(fig)
    marked = [ln for ax in fig.axes for ln in ax.lines if ln.get_marker() not in (None, "None", "")]
    assert len(marked) == 8  # negative tension and not converged, on each of 4 panels
    for ln in marked:
        assert not ln.get_clip_on()


def test_phase_plane_y_axis_has_a_unit(geodesics):
    fig = figs_teth.phase_plane(geodesics)
    assert re.search(r"\[rad\]", fig.axes[0].get_ylabel())


@pytest.mark.slow
def test_histories_legend_covers_no_curve(geodesics):
    fig = figs_teth.histories(geodesics)
    assert not _legend_hits(fig)
    assert _legends(fig)


# --- flutter figures -----------------------------------------------------------------------

@pytest.mark.slow
def test_membership_legends_cover_no_line():
    from gncbench.flutter.controllers.fuzzy.tuning import tuned_fcl
    from gncbench.fuzzy.fcl import parse_fcl

    fis = parse_fcl(tuned_fcl())
    fig = figs_fuz.fig_membership(fis)
    assert len(_legends(fig)) == 3
    assert not _legend_hits(fig)


def _fp(mach, q, f):
    return NS(mach=mach, q_psf=q, freq_hz=f)


@pytest.mark.slow
def test_plant_boundary_legend_hides_no_curve():
    # shaped like the report's curves: q rising with Mach, frequency falling
    m = np.linspace(0.3, 0.85, 12)
    air = [_fp(x, 131 + 21 * math.sin(2.6 * (x - 0.3)), 4.51 - 0.8 * (x - 0.3)) for x in m]
    raw = [_fp(p.mach, p.q_psf * 1.063, p.freq_hz) for p in air]
    r12 = [_fp(x, 122.5 + 27 * math.sin(2.6 * (x - 0.3)), 4.57 - 0.85 * (x - 0.3)) for x in m]
    curves = {"model, air (a = 1100 ft/s)": air,
              "model without the section factor (kappa = 1), air (a = 1100 ft/s)": raw,
              "model, R-12 (a = 500 ft/s)": r12}
    meas = [_fp(x, q, f) for x, q, f in ((0.3, 131.8, 4.56), (0.45, 137.8, 4.47),
                                         (0.61, 144.6, 4.34), (0.71, 147.0, 4.25),
                                         (0.82, 160.0, 4.07))]
    fig = figs_pla.boundary_figure(curves, meas, meas)
    assert not _legend_hits(fig)
    texts = [t.get_text() for lg in _legends(fig) for t in lg.get_texts()]
    assert any("R-12" in t for t in texts)


def test_root_locus_marks_the_flutter_point_on_the_locus():
    q = np.linspace(1.0, 250.0, 30)
    w = 2 * np.pi * 5.0
    ev = np.column_stack([(q - 150.0) / 100.0 + 1j * w, (q - 150.0) / 100.0 - 1j * w,
                          -3.0 + 0j * q])
    rl = NS(eigenvalues=ev, q_psf=q, condition_mach=0.77)
    fig = figs_pla.root_locus_figure(rl, 150.0, 5.0)
    ax = fig.axes[0]
    marks = [ln for ln in ax.lines if ln.get_gid() == "flutter-point"]
    assert marks
    xy = np.array([(ln.get_xdata()[0], ln.get_ydata()[0]) for ln in marks])
    assert np.allclose(xy[:, 0], 0.0) and np.any(np.isclose(xy[:, 1], w))


def _ev(name, pts, order=16):
    return NS(order=order, points=[
        NS(mach=m, q_psf=q, eigenvalues=np.asarray(e), stable=bool(np.max(np.real(e)) < 0),
           max_real_eig=float(np.max(np.real(e)))) for m, q, e in pts])


@pytest.mark.slow
def test_pole_plot_zooms_on_the_unstable_eigenvalues():
    base = [-10.0 + 20j, -5.0 + 30j, -0.4 + 31j]
    unstable = {"lqg": [0.03, 0.13, 0.18], "reduced": [0.034, 0.128, 0.178]}
    evals = {}
    for name in figs_lin.LINEAR_CONTROLLERS:
        pts = []
        for k, q in enumerate((150.0, 175.0, 200.0, 225.0)):
            extra = unstable.get(name, [-0.05] * 3)
            e = base + ([extra[k - 1] + 32j] if k else [-0.2 + 32j])
            pts.append((0.5, q, e))
        evals[name] = _ev(name, pts)
    fig = figs_lin.fig_poles(NS(evaluations=evals))
    _draw(fig)
    for name in ("lqg", "reduced"):
        sc = [c for ax in fig.axes for c in ax.collections if c.get_gid() == f"unstable:{name}"]
        assert len(sc) == 2 * 3  # each unstable point, in the full and the zoomed panel
        assert all(np.all(c.get_sizes() >= 80.0) for c in sc)  # larger than the others
        zoom = [ax for ax in fig.axes if ax.get_title() == f"{name}: zoom near the imaginary axis"]
        assert len(zoom) == 1
        lo, hi = zoom[0].get_xlim()
        assert hi - lo <= 2.0 and lo < 0.0 < max(unstable[name]) < hi
        # in the zoom, +0.03 1/s sits at least 5 px right of the imaginary axis
        x0 = zoom[0].transData.transform((0.0, 31.0))[0]
        x1 = zoom[0].transData.transform((0.03, 31.0))[0]
        assert x1 - x0 >= 5.0
    assert not [c for ax in fig.axes for c in ax.collections
                if c.get_gid() == "unstable:lqg-scheduled"]


@pytest.mark.slow
def test_zero_hankel_singular_values_are_shown():
    hsv = np.array([1.2, 0.15, 7e-3, 5e-6, 6e-10, 0.0, 0.0])
    study = NS(reduced=NS(hankel_singular_values=hsv, controller=NS(order=4), n_unstable=0))
    fig = figs_lin.fig_hsv(study)
    ax = fig.axes[0]
    _draw(fig)
    zero = [ln for ln in ax.lines if ln.get_gid() == "hsv-zero"]
    assert len(zero) == 1
    x, y = zero[0].get_data()
    assert list(x) == [6, 7]
    lo, hi = ax.get_ylim()
    assert np.all((y > lo) & (y < hi)) and np.all(y < 6e-10)
    bars = [p for p in ax.patches if p.get_height() > 0]
    assert len(bars) == 5  # the nonzero values, as bars
    assert any("zero" in t.get_text() for t in ax.get_legend().get_texts())


def _bp(mach, intervals, q_min=25.0, q_max=500.0):
    q_fl = None if not intervals or intervals[-1][1] >= q_max else intervals[-1][1]
    return BoundaryPoint(mach=mach, stable_intervals_psf=tuple(intervals), q_flutter_psf=q_fl,
                         freq_hz=None, onset_psf=q_min, q_min_psf=q_min, q_max_psf=q_max,
                         step_psf=25.0)


def test_boundary_bands_differ_by_hatching_not_only_colour():
    bnds = {"open-loop": (_bp(0.5, [(25.0, 141.6)]),), "lqg": (_bp(0.5, [(60.9, 119.5)]),),
            "lqg-scheduled": (_bp(0.5, [(25.0, 500.0)]),), "reduced": (_bp(0.5, [(60.0, 80.0)]),)}
    fig = figs_lin.fig_boundaries(NS(boundaries=bnds, evaluations={}))
    ax = fig.axes[0]
    hatch = {}
    for p in ax.patches:
        gid = p.get_gid() or ""
        if gid.startswith("stable:"):
            hatch.setdefault(gid.split(":")[1], set()).add(p.get_hatch())
    assert set(hatch) == set(bnds)
    assert all(len(h) == 1 and next(iter(h)) for h in hatch.values())  # each one, not empty
    assert len({next(iter(h)) for h in hatch.values()}) == len(bnds)  # all different
    legend = {t.get_text().split(":")[0]: h.get_hatch()
              for t, h in zip(ax.get_legend().get_texts(), ax.get_legend().legend_handles,
                              strict=True) if ":" in t.get_text()}
    assert legend == {n: next(iter(h)) for n, h in hatch.items()}


def _robust_doc():
    pts = [{"mach": m, "q_psf": q, "p_stable": p, "ci_low": max(p - 0.2, 0),
            "ci_high": min(p + 0.2, 1), "nominal_stable": p > 0.5}
           for m, row in zip((0.5, 0.6, 0.7, 0.77), ((0.0, 0.3, 0.5, 0.45, 0.6, 0.52),) * 4,
                             strict=True)
           for q, p in zip((100.0, 125.0, 150.0, 175.0, 200.0, 225.0), row, strict=True)]
    return {"controllers": {n: {"points": pts} for n in ("open-loop", "lqg", "reduced", "fuzzy")},
            "samples": 16, "seed": 1}


@pytest.mark.slow
def test_robustness_cell_labels_are_large_and_sit_on_a_plain_box():
    from matplotlib.colors import to_rgba

    fig = figs_rob.fig_p_stable(_robust_doc())
    scale = _display_scale(fig)
    n = 0
    for ax in fig.axes:
        for t in ax.texts:
            assert _displayed_px(t, scale) >= MIN_TEXT_PX
            box = t.get_bbox_patch()
            assert box is not None and box.get_facecolor()[3] == 1.0  # opaque, over the hatch
            fg, bg = to_rgba(t.get_color()), box.get_facecolor()

            def lum(c):
                lin = [x / 12.92 if x <= 0.03928 else ((x + 0.055) / 1.055) ** 2.4
                       for x in c[:3]]
                return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]

            a, b = sorted((lum(fg), lum(bg)))
            assert (b + 0.05) / (a + 0.05) >= 7.0  # WCAG AAA on every cell colour
            assert t.get_zorder() > max(p.get_zorder() for p in ax.patches)  # above the hatch
            n += 1
    assert n == 4 * 24


@pytest.mark.slow
def test_no_text_collides_in_the_pole_figure_legend():
    """The figure legend of the pole plot sits outside every panel."""
    evals = {n: _ev(n, [(0.5, 150.0, [-1.0 + 30j]), (0.77, 225.0, [0.1 + 31j])])
             for n in figs_lin.LINEAR_CONTROLLERS}
    fig = figs_lin.fig_poles(NS(evaluations=evals))
    r = _draw(fig)
    (lg,) = fig.legends
    box = lg.get_window_extent(r)
    for ax in fig.axes:
        a = ax.get_window_extent(r)
        assert not (box.x0 < a.x1 and a.x0 < box.x1 and box.y0 < a.y1 and a.y0 < box.y1)
    assert isinstance(lg.legend_handles[0], Line2D)


def test_table_width_estimate_counts_a_spanning_heading_once():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from _table_width import CELL_PAD_PX, CHAR_PX, min_widths

    flat = html_table(["Mach", "lqg-scheduled RMS u deg", "lqg-scheduled peak u deg"],
                      [["0.50", "0.123", "1.23"]])
    grouped = html_table(["Mach", "RMS u deg", "peak u deg"], [["0.50", "0.123", "1.23"]],
                         groups=[("", 1), ("lqg-scheduled", 2)])
    (_, w_flat), = min_widths(flat)
    (_, w_grouped), = min_widths(grouped)
    assert w_flat == pytest.approx(1 + 3 * CELL_PAD_PX + (4 + 2 * 13) * CHAR_PX)
    assert w_grouped == pytest.approx(1 + 2 * CELL_PAD_PX + (4 + 13) * CHAR_PX)
    assert "colspan='2'" in grouped
    with pytest.raises(ValueError, match="span"):
        html_table(["a", "b"], [[1, 2]], groups=[("x", 3)])
