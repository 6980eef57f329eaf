"""Figures of the tether part: the note's Figs. 2 and 3, histories, the design map.

Plotting lives here, in the reporting layer, so that importing :mod:`gncbench.tether` never
imports matplotlib. Lengths in the path figures are divided by the longest length of each
manoeuvre (lf for a deployment, l0 for a retrieval), as the note does, so deployment and
retrieval share one picture.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from .._io import atomic_path

__all__ = [
    "design_map_figure",
    "histories",
    "law_comparison",
    "orbital_plane",
    "phase_plane",
    "save",
]

_STYLES = MappingProxyType({"deployment": ("-", "C0"), "retrieval": ("--", "C3")})


def _label(res: Any) -> str:
    pr = res.problem
    extra = "" if res.diagnostics.formulation == "note" else " (fixed-duration optimum)"
    return f"{pr.kind} {pr.l0:g} -> {pr.lf:g}{extra}"


def _style(res: Any, i: int) -> dict[str, Any]:
    ls, c = _STYLES[res.problem.kind]
    if res.diagnostics.formulation != "note":
        ls, c = ":", f"C{2 + i}"
    return {"linestyle": ls, "color": c}


def _longest(res: Any) -> float:
    return max(res.problem.l0, res.problem.lf)


def phase_plane(results: Sequence[Any]) -> Figure:
    """Closed paths in the libration phase plane (q, q'), note's Fig. 2.

    ``q'`` is ``dq/dtau`` with lengths divided by the longest length: since
    ``dtau = dt* / l``, that is ``(l / l_longest) dq/dt*``, in rad per unit of the
    dimensionless time ``t* = Omega t``.

    Parameters
    ----------
    results : sequence of GeodesicResult
        The trajectories (:func:`gncbench.tether.solve_geodesic`), lengths in the unit L of
        each problem, time in t* = Omega t (-).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(5.5, 4.5))
    ax = fig.subplots()
    for i, r in enumerate(results):
        ax.plot(np.degrees(r.q), r.p / _longest(r), label=_label(r), **_style(r, i))
    ax.plot([0], [0], "ko", ms=4)
    ax.axvline(0.0, color="0.7", lw=0.8)
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("libration q [deg]")
    # dtau = dt* / l, so (dq/dtau) / l_longest = (l / l_longest) dq/dt*: rad per unit t*.
    ax.set_ylabel("q' / l_longest = (l / l_longest) dq/dt* [rad]")
    ax.set_title("Phase plane of tether rotation (note Fig. 2)")
    # The legend goes below the axes: every path starts and ends at the origin, the point of
    # the figure, and a legend inside the axes would hide it.
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2,
              frameon=False)
    return fig


def orbital_plane(results: Sequence[Any]) -> Figure:
    """Subsatellite paths in the orbital X-Y plane, note's Fig. 3 (X = local vertical, up).

    Parameters
    ----------
    results : sequence of GeodesicResult
        The trajectories (:func:`gncbench.tether.solve_geodesic`), lengths in the unit L of
        each problem, time in t* = Omega t (-).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(4.5, 5.5))
    ax = fig.subplots()
    for i, r in enumerate(results):
        x = r.length * np.cos(r.q) / _longest(r)
        y = r.length * np.sin(r.q) / _longest(r)
        ax.plot(y, x, label=_label(r), **_style(r, i))
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.plot([0], [0], "ks", ms=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("Y along the orbital velocity / longest length")
    ax.set_ylabel("X local vertical / longest length")
    ax.set_title("Orbital plane (note Fig. 3)")
    ax.legend(fontsize=8, loc="lower right")
    return fig


def histories(results: Sequence[Any]) -> Figure:
    """Length, libration and tension against real time t*.

    Parameters
    ----------
    results : sequence of GeodesicResult
        The trajectories (:func:`gncbench.tether.solve_geodesic`), lengths in the unit L of
        each problem, time in t* = Omega t (-).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(6.5, 7.6), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    for i, r in enumerate(results):
        st = _style(r, i)
        axs[0].plot(r.t_star, r.length / _longest(r), label=_label(r), **st)
        axs[1].plot(r.t_star, np.degrees(r.q), **st)
        axs[2].plot(r.t_star, r.tension / _longest(r), **st)
    axs[2].axhline(0.0, color="k", lw=0.8)
    axs[0].set_ylabel("l / longest [-]")
    axs[1].set_ylabel("theta [deg]")
    axs[2].set_ylabel("T / (m Omega^2 l_longest) [-]")
    axs[2].set_xlabel("t* = Omega t [-]")
    axs[0].set_title("Length, libration and tension histories")
    # Below the panels: the curves fill the length panel from corner to corner.
    fig.legend(*axs[0].get_legend_handles_labels(), loc="outside lower center", ncol=2,
               fontsize=8, frameon=False)
    return fig


def law_comparison(geodesic: Any, law: Any) -> Figure:
    """Geodesic against the tension-law simulation: libration and length.

    Parameters
    ----------
    geodesic : GeodesicResult
        The geodesic (:func:`gncbench.tether.solve_geodesic`; libration in rad, length in L,
        time t* = Omega t, -).
    law : LawResult
        The tension-law simulation of the same manoeuvre (:func:`gncbench.tether.simulate_law`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(6.5, 5.5))
    axs = fig.subplots(2, 1, sharex=True)
    axs[0].plot(geodesic.t_star, np.degrees(geodesic.q), label="geodesic (note)")
    axs[0].plot(law.t_star, np.degrees(law.theta), "--", label="Rupp-type tension law")
    l0 = geodesic.problem.l0
    axs[1].plot(geodesic.t_star, geodesic.length / l0)
    axs[1].plot(law.t_star, law.length / l0, "--")
    axs[0].set_ylabel("theta [deg]")
    axs[1].set_ylabel("tether length l / l0 [-]")
    axs[1].set_xlabel("t* = Omega t")
    axs[0].legend(fontsize=8)
    axs[0].set_title("Geodesic vs classical tension law (full Eqs. 1)")
    return fig


def design_map_figure(dm: Any) -> Figure:
    """Contours of J, peak libration and minimum tension over (ratio, duration).

    Parameters
    ----------
    dm : DesignMap
        The design map (:func:`gncbench.tether.design_map`): ratio ``lf / l0`` (-), duration
        in orbits, ``J`` in l0^2, libration in deg, tension in ``m Omega^2 l0``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    # Two by two, so that the figure is shown near its own size in the report's column and
    # its labels stay legible; constrained layout keeps titles, labels and colour bars apart.
    fig = Figure(figsize=(11.0, 8.2), layout="constrained")
    axs = fig.subplots(2, 2, sharex=True, sharey=True).ravel()
    rr, oo = np.meshgrid(dm.ratios, dm.orbits, indexing="ij")
    panels = (
        (np.log10(dm.J), "log10 (J / l0^2)"),
        (dm.max_abs_theta_deg, "peak libration [deg]"),
        (dm.tension_min, "min tension during the manoeuvre\nT / (m Omega^2 l0)"),
        (dm.impulse_initial, "start impulse / (m Omega l0)\n(< 0: push)"),
    )
    for ax, (z, title) in zip(axs, panels, strict=True):
        if rr.shape[0] > 1 and rr.shape[1] > 1:
            cs = ax.contourf(rr, oo, z, levels=12)
            cb = fig.colorbar(cs, ax=ax)
            if np.nanmin(dm.tension_min) < 0.0 < np.nanmax(dm.tension_min):
                ax.contour(rr, oo, dm.tension_min, levels=[0.0], colors="r", linewidths=2)
        else:
            sc = ax.scatter(rr.ravel(), oo.ravel(), c=z.ravel(), clip_on=False)
            cb = fig.colorbar(sc, ax=ax)
        cb.ax.tick_params(labelsize=11)
        # Grid points lie on the edges of the contoured area: markers are not clipped there.
        neg = dm.negative_tension
        if np.any(neg):
            ax.plot(rr[neg], oo[neg], "rx", ms=8, mew=2, clip_on=False, zorder=4)
        bad = ~dm.converged
        if np.any(bad):
            ax.plot(rr[bad], oo[bad], "k+", ms=10, mew=2, clip_on=False, zorder=4)
        ax.tick_params(labelsize=11)
        ax.set_title(title, fontsize=12)
    for ax in axs[2:]:
        ax.set_xlabel("length ratio lf / l0 [-]", fontsize=12)
    for ax in axs[::2]:
        ax.set_ylabel("duration [orbits]", fontsize=12)
    fig.suptitle("Design map of geodesic deployments (red: tension < 0, +: not converged;\n"
                 "the start impulse is a push wherever it is negative)", fontsize=12)
    return fig


def save(fig: Figure, target: str | os.PathLike[str], dpi: int = 110) -> None:
    """Write ``fig`` as PNG atomically.

    Parameters
    ----------
    fig : Figure
        The figure (a :class:`matplotlib.figure.Figure`: nothing to close).
    target : str or os.PathLike
        Output PNG file.
    dpi : int
        Resolution (dots per inch).
    """
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi, bbox_inches="tight")
