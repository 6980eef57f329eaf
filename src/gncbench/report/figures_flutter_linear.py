"""Figures of the linear flutter-suppression study (matplotlib; report layer only)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..flutter.studies.linear import LINEAR_CONTROLLERS, LinearStudy
from ..units import DEG, INCH

__all__ = [
    "HATCH",
    "HSV_FLOOR_DECADES",
    "POLE_ZOOM_REAL",
    "REPRESENTATIVE_POINTS",
    "fig_boundaries",
    "fig_hsv",
    "fig_poles",
    "fig_responses",
]

REPRESENTATIVE_POINTS: tuple[tuple[float, float], ...] = ((0.77, 225.0), (0.60, 150.0))
"""Points of the response figure: the design point and a mid-envelope point (note's Fig. 2
shows representative responses without naming the point)."""

_STYLE = MappingProxyType({"open-loop": ("0.5", ":"), "lqg": ("C0", "-"),
                           "lqg-scheduled": ("C2", "-."), "reduced": ("C3", "--")})
HATCH: Mapping[str, str] = MappingProxyType({"open-loop": "..", "lqg": "//",
                                             "lqg-scheduled": "\\\\", "reduced": "xx"})
"""Hatch of each controller's bars in the boundary figure: the bands differ by more than
colour (readable in grey and with colour-vision deficiency)."""


def fig_responses(study: LinearStudy, responses: dict[str, Any]) -> Any:
    """Pitch, plunge and deflection after a 1 deg pitch disturbance at the representative
    points. ``responses[(mach, q)][name] = InitialResponse``.

    Parameters
    ----------
    study : LinearStudy
        The linear study (:func:`gncbench.flutter.studies.linear.run_linear_study`).
    responses : dict
        ``(mach, q_psf)`` (-, psf) of each representative point -> controller name ->
        :class:`~gncbench.flutter.analysis.simulate.InitialResponse` (time in s; rows ``h`` in m,
        ``theta`` and ``delta`` in rad).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    rows = (("theta", 1, 1.0 / DEG, "pitch (deg)"), ("h", 0, 1.0 / INCH, "plunge (in)"),
            ("delta", 2, 1.0 / DEG, "deflection (deg)"))
    fig = Figure(figsize=(10, 7.5))
    axes = fig.subplots(len(rows), len(REPRESENTATIVE_POINTS), sharex=True, squeeze=False)
    for j, key in enumerate(REPRESENTATIVE_POINTS):
        for name, ir in responses[key].items():
            color, ls = _STYLE[name]
            for i, (_sig, idx, scale, _lab) in enumerate(rows):
                axes[i, j].plot(ir.t, ir.y[idx] * scale, color=color, ls=ls, lw=1.2, label=name)
        axes[0, j].set_title(f"Mach {key[0]:g}, q = {key[1]:g} psf")
        axes[-1, j].set_xlabel("time (s)")
        for i, row in enumerate(rows):
            axes[i, j].set_ylabel(row[3])
            axes[i, j].grid(alpha=0.3)
        axes[0, j].set_ylim(-2.5, 2.5)
        axes[1, j].set_ylim(-2.5, 2.5)
    axes[0, 0].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


POLE_ZOOM_REAL: tuple[float, float] = (-1.0, 0.5)
"""Real-part range (1/s) of the pole figure's zoom panels (widened to the right to hold every
unstable eigenvalue): close enough to the imaginary axis that unstable eigenvalues of +0.03
to +0.2 1/s stand apart from it."""
HSV_FLOOR_DECADES: float = 3.0
"""How far (decades) below the smallest nonzero Hankel singular value a zero one is drawn."""


def _pole_marker(point: Any) -> str:
    """Marker of a design point's eigenvalues in :func:`fig_poles` (by Mach number)."""
    return "o" if point.mach < 0.65 else "^"


def _marker_runs(points: Sequence[Any]) -> list[list[int]]:
    """Indices of ``points`` in runs of consecutive points with the same marker."""
    runs: list[list[int]] = []
    for i, p in enumerate(points):
        if runs and _pole_marker(points[runs[-1][0]]) == _pole_marker(p):
            runs[-1].append(i)
        else:
            runs.append([i])
    return runs


def fig_poles(study: LinearStudy) -> Any:
    """Closed-loop eigenvalues over the 24 points: per controller, the whole flutter region
    and a zoom near the imaginary axis (:data:`POLE_ZOOM_REAL`).

    Unstable eigenvalues (real part >= 0) are drawn larger, as red-edged diamonds
    (``gid="unstable:<controller>"``), in both panels.

    Parameters
    ----------
    study : LinearStudy
        The linear study (:func:`gncbench.flutter.studies.linear.run_linear_study`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    from matplotlib.lines import Line2D

    names = list(LINEAR_CONTROLLERS)
    fig = Figure(figsize=(11.0, 3.1 * len(names) + 1.0), layout="constrained")
    axes = fig.subplots(len(names), 2, sharey=True, squeeze=False,
                        gridspec_kw={"width_ratios": (1.6, 1.0)})
    allq = [p.q_psf for n in names for p in study.evaluations[n].points]
    vmin, vmax = min(allq), max(allq)
    sc = None
    for row, name in zip(axes, names, strict=True):
        ev = study.evaluations[name]
        upper = [p.eigenvalues[p.eigenvalues.imag >= 0] for p in ev.points]
        for ax in row:
            # one collection per run of points with the same marker: drawn in the same order
            # as one per point (they share the z-order), with far fewer artists to draw
            for run in _marker_runs(ev.points):
                e = np.concatenate([upper[i] for i in run])
                q = np.concatenate([np.full(upper[i].size, ev.points[i].q_psf) for i in run])
                sc = ax.scatter(e.real, e.imag / (2 * np.pi), c=q, s=22, cmap="viridis",
                                vmin=vmin, vmax=vmax, marker=_pole_marker(ev.points[run[0]]))
            for e in upper:
                u = e[e.real >= 0.0]
                if u.size:
                    ax.scatter(u.real, u.imag / (2 * np.pi), s=110, marker="D",
                               facecolors="none", edgecolors="r", linewidths=1.8, zorder=5,
                               clip_on=False, gid=f"unstable:{name}")
            ax.axvline(0.0, color="k", lw=0.8)
            ax.set_ylim(0, 8)
            ax.grid(alpha=0.3)
        n_st = sum(p.stable for p in ev.points)
        row[0].set_title(f"{name} (order {ev.order}): stable at {n_st}/24")
        row[0].set_xlim(-12, 2)
        worst = max(p.max_real_eig for p in ev.points)
        row[1].set_xlim(POLE_ZOOM_REAL[0], max(POLE_ZOOM_REAL[1], 1.25 * worst))
        row[1].set_title(f"{name}: zoom near the imaginary axis", fontsize=10)
        row[0].set_ylabel("frequency (Hz)")
    for ax in axes[-1]:
        ax.set_xlabel("real part (1/s)")
    fig.colorbar(sc, ax=axes, label="q (psf)", shrink=0.6)
    fig.legend(handles=[
        Line2D([], [], marker="o", color="0.4", ls="none", label="Mach <= 0.6"),
        Line2D([], [], marker="^", color="0.4", ls="none", label="Mach >= 0.7"),
        Line2D([], [], marker="D", mfc="none", mec="r", mew=1.8, ms=9, ls="none",
               label="unstable eigenvalue (real part >= 0)")],
        loc="outside lower center", ncol=3, frameon=False)
    return fig


def fig_hsv(study: LinearStudy) -> Any:
    """Hankel singular values of the (stable part of the) max-q LQG controller.

    A log axis cannot show a zero: zero values are drawn at a floor
    :data:`HSV_FLOOR_DECADES` below the smallest nonzero one, as open triangles
    (``gid="hsv-zero"``), and the legend says so.

    Parameters
    ----------
    study : LinearStudy
        The linear study (:func:`gncbench.flutter.studies.linear.run_linear_study`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    hsv = np.asarray(study.reduced.hankel_singular_values, dtype=float)
    keep = study.reduced.controller.order - study.reduced.n_unstable
    fig = Figure(figsize=(6.5, 4.2), layout="constrained")
    ax = fig.subplots()
    idx = np.arange(1, hsv.size + 1)
    pos = hsv > 0.0
    floor = (float(hsv[pos].min()) if np.any(pos) else 1.0) * 10.0 ** -HSV_FLOOR_DECADES
    kept = np.zeros(hsv.size, bool)
    kept[:keep] = True
    ax.bar(idx[kept & pos], hsv[kept & pos], color="C0", label="kept (order 6)")
    ax.bar(idx[~kept & pos], hsv[~kept & pos], color="C3", label="discarded")
    zero = ~pos
    if np.any(zero):
        ax.plot(idx[zero], np.full(zero.sum(), floor), "v", ms=9, mfc="none", mec="k",
                mew=1.5, ls="none", clip_on=False, gid="hsv-zero",
                label=f"zero (numerically; drawn at {floor:.0e})")
        ax.set_ylim(bottom=floor / 3.0)
    ax.set_yscale("log")
    ax.set_xlabel("index")
    ax.set_ylabel("Hankel singular value (rad per m/s^2)")
    ax.set_title(f"max-q LQG controller ({study.reduced.n_unstable} unstable modes kept)")
    ax.legend(fontsize=9, loc="upper right")
    ax.grid(alpha=0.3, which="both")
    return fig


def fig_boundaries(study: LinearStudy) -> Any:
    """Stable dynamic-pressure band(s) per controller and Mach, with the design grid.

    Each controller's stable q intervals (scan plus bisection, ``stable_intervals_psf``) are
    drawn as shaded bars side by side at each Mach number; an ``x`` marks only a crossing from
    stable to unstable that the scan found (the top of a band below the scan end), never the
    scan start. A band reaching the scan end is stable up to there at least. The legend sits
    below the axes so that it covers neither the bands nor the scan limits.

    Parameters
    ----------
    study : LinearStudy
        The linear study (:func:`gncbench.flutter.studies.linear.run_linear_study`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    from matplotlib.colors import to_rgb
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig = Figure(figsize=(7.5, 5.6), layout="constrained")
    ax = fig.subplots()
    names = list(study.boundaries)
    machs = sorted({b.mach for pts in study.boundaries.values() for b in pts})
    pitch = min(np.diff(machs)) if len(machs) > 1 else 0.1
    width = 0.85 * pitch / (len(names) + 1)  # one slot more, for the design points
    handles: list[Any] = []
    q_lo, q_hi = math.inf, -math.inf
    for k, name in enumerate(names):
        color, _ls = _STYLE.get(name, ("k", "-"))
        hatch = HATCH.get(name, "")
        off = (k + 1 - 0.5 * len(names)) * width
        for b in study.boundaries[name]:
            q_lo, q_hi = min(q_lo, b.q_min_psf), max(q_hi, b.q_max_psf)
            x = b.mach + off
            for lo, hi in b.stable_intervals_psf:
                ax.bar(x, hi - lo, bottom=lo, width=0.9 * width, facecolor=(*to_rgb(color), 0.35),
                       edgecolor=color, linewidth=1.2, hatch=hatch,
                       gid=f"stable:{name}:{b.mach:g}")
                if hi < b.q_max_psf:  # the scan crossed from stable to unstable here
                    ax.plot(x, hi, marker="x", color="k", ms=6, mew=1.5, ls="none",
                            gid=f"onset:{name}:{b.mach:g}")
        handles.append(Patch(facecolor=(*to_rgb(color), 0.35), edgecolor=color, hatch=hatch,
                             label=f"{name}: stable q"))
    ev = study.evaluations.get("open-loop")
    if ev is not None:
        off = -0.5 * len(names) * width  # the slot left of the bars
        ax.plot([p.mach + off for p in ev.points], [p.q_psf for p in ev.points], "k+", ms=6,
                ls="none")
    if math.isfinite(q_lo):
        for q in (q_lo, q_hi):
            ax.axhline(q, color="0.4", lw=0.8, ls=":")
        handles.append(Line2D([], [], color="0.4", lw=0.8, ls=":",
                              label=f"scan limits {q_lo:g} and {q_hi:g} psf"))
        ax.set_ylim(0, q_hi * 1.06)
    handles += [Line2D([], [], marker="x", color="k", ms=6, mew=1.5, ls="none",
                       label="stable -> unstable crossing found by the scan"),
                Line2D([], [], marker="+", color="k", ms=6, ls="none",
                       label="design points (left of the bars)")]
    ax.set_xticks(machs, [f"{m:g}" for m in machs])
    ax.set_xlim(machs[0] - 0.6 * pitch, machs[-1] + 0.6 * pitch)
    ax.set_xlabel("Mach number")
    ax.set_ylabel("dynamic pressure q (psf)")
    ax.set_title("Closed-loop stability along q: stable band(s) per controller")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(handles=handles, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13),
              ncol=2, frameon=False)
    return fig
