"""Figures of the flutter robustness study (matplotlib; report layer only)."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

__all__ = ["CMAP", "LABEL_PT", "fig_p_stable", "text_colour"]

LABEL_PT: float = 9.0
"""Font size of the cell labels, points."""

CMAP: str = "cividis"
"""Colour map of P(stable): perceptually uniform and readable with colour-vision deficiency
(no red-green axis)."""


def text_colour(rgba: Any) -> str:
    """Black or white, whichever reads better on ``rgba`` (WCAG relative luminance).

    Parameters
    ----------
    rgba : sequence of float
        Background colour, sRGB components in [0, 1] (-); only the first three are used.

    Returns
    -------
    str
        ``"white"`` or ``"black"``, whichever has the higher contrast ratio with ``rgba``.
    """
    def lin(c: float) -> float:
        return c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4

    r, g, b = (lin(float(c)) for c in rgba[:3])
    lum = 0.2126 * r + 0.7152 * g + 0.0722 * b
    # contrast ratio with white (1.05 / (L + 0.05)) against black ((L + 0.05) / 0.05)
    return "white" if 1.05 / (lum + 0.05) > (lum + 0.05) / 0.05 else "black"


def _grid(points: list[dict[str, Any]], key: str) -> tuple[list[float], list[float], np.ndarray]:
    machs = sorted({p["mach"] for p in points})
    qs = sorted({p["q_psf"] for p in points})
    g = np.full((len(machs), len(qs)), np.nan)
    for p in points:
        v = p[key]
        g[machs.index(p["mach"]), qs.index(p["q_psf"])] = np.nan if v is None else float(v)
    return machs, qs, g


def fig_p_stable(doc: dict[str, Any]) -> Any:
    """Heat map of P(stable) over the design points, one panel per controller.

    ``doc`` is :meth:`gncbench.flutter.studies.robustness.RobustnessResult.to_json`. Each cell shows
    the estimate and its Wilson interval; hatched cells are unstable on the nominal plant.

    Parameters
    ----------
    doc : dict
        The JSON document of a robustness run (``samples``, ``seed`` and, per controller,
        the points with ``mach`` (-), ``q_psf`` (psf), ``p_stable``, ``ci_low``, ``ci_high``
        (-) and ``nominal_stable``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    from matplotlib.patches import Rectangle

    names = list(doc["controllers"])
    ncol = 2 if len(names) > 1 else 1
    nrow = (len(names) + ncol - 1) // ncol
    fig = Figure(figsize=(6.2 * ncol, 4.6 * nrow), layout="constrained")
    axes = fig.subplots(nrow, ncol, squeeze=False)
    im = None
    for ax, name in zip(axes.ravel(), names, strict=False):
        pts = doc["controllers"][name]["points"]
        machs, qs, p = _grid(pts, "p_stable")
        _, _, lo = _grid(pts, "ci_low")
        _, _, hi = _grid(pts, "ci_high")
        _, _, nom = _grid(pts, "nominal_stable")
        im = ax.imshow(p, origin="lower", cmap=CMAP, vmin=0.0, vmax=1.0, aspect="auto")
        for i in range(len(machs)):
            for j in range(len(qs)):
                cell = im.cmap(im.norm(p[i, j])) if np.isfinite(p[i, j]) else (1, 1, 1, 1)
                colour = text_colour(cell)
                if not nom[i, j]:
                    ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False,
                                           hatch="///", edgecolor=colour, lw=0, alpha=0.5))
                # The label sits on a plain box above the hatching: the cell's colour moved
                # half way towards white under black text (towards black under white).
                ink = 1.0 if colour == "black" else 0.0
                box = (*(0.5 * (float(c) + ink) for c in cell[:3]), 1.0)
                ax.text(j, i, f"{p[i, j]:.2f}\n[{lo[i, j]:.2f},{hi[i, j]:.2f}]", ha="center",
                        va="center", fontsize=LABEL_PT, color=colour, linespacing=1.1,
                        bbox={"boxstyle": "round,pad=0.15", "facecolor": box,
                              "edgecolor": "none"}, zorder=4)
        ax.set_xticks(range(len(qs)), [f"{q:g}" for q in qs])
        ax.set_yticks(range(len(machs)), [f"{m:g}" for m in machs])
        ax.set_xlabel("dynamic pressure (psf)")
        ax.set_ylabel("Mach")
        ax.set_title(f"{name}: P(stable)", fontsize=10)
    for ax in axes.ravel()[len(names):]:
        ax.set_visible(False)
    if im is not None:
        fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="P(closed loop stable)")
    fig.suptitle(f"{doc['samples']} samples, seed {doc['seed']}; hatched: unstable on the "
                 "nominal plant", fontsize=10)
    return fig
