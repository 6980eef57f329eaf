"""Figures of the fuzzy controller's design: the envelope frontier and its convergence
(matplotlib; report layer only)."""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure

__all__ = ["fig_frontier"]


def fig_frontier(frontier: dict[str, Any]) -> Any:
    """Best worst-case frozen-gain real part against the required Kfuzz influence, and the
    differential evolution's best objective per generation for every run.

    Parameters
    ----------
    frontier : dict
        The frontier document (``gncbench/data/fuzzy_frontier.json``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    rows = frontier["rows"]
    fig = Figure(figsize=(10.5, 4.0))
    ax1, ax2 = fig.subplots(1, 2)
    r = [row["r_min"] for row in rows]
    ax1.plot(r, [row["worst_real_dense"] for row in rows], "o-", color="C0",
             label=f"best seed, {frontier['dense_gains']} gains x 24 points")
    for i, s in enumerate(frontier["seeds"]):
        ax1.plot(r, [next(x for x in row["runs"] if x["seed"] == s)["worst_real_search"]
                     for row in rows], "x", color=f"C{i + 1}",
                 label=f"seed {s}, {frontier['search_gains']} search gains")
    ax1.axhline(0.0, color="k", lw=0.8)
    ax1.axhline(-frontier["envelope_margin"], color="k", lw=0.8, ls=":",
                label="stated margin")
    sh = frontier.get("shipped")
    if sh is not None:
        row = next(x for x in rows if x["r_min"] == sh["r_min"])
        ax1.plot([sh["r_min"]], [row["worst_real_dense"]], "s", ms=11, mfc="none",
                 color="C3", label="shipped envelope design")
    ax1.set_xlabel("required Kfuzz influence R_min (-)")
    ax1.set_ylabel("worst frozen-gain real part (1/s)")
    ax1.set_yscale("symlog", linthresh=0.1)
    ax1.legend(fontsize=7)
    ax1.set_title("envelope frontier")
    for j, row in enumerate(rows):
        for x in row["runs"]:
            h = [min(v, 10.0) for v in x["de_history"]]
            ax2.plot(range(1, len(h) + 1), h, color=f"C{j}", lw=1,
                     ls="-" if x["seed"] == frontier["seeds"][0] else "--",
                     label=f"R_min {row['r_min']:g}" if x["seed"] == frontier["seeds"][0]
                     else None)
    ax2.set_xlabel("differential evolution generation")
    ax2.set_ylabel("best objective (1/s; clipped at 10)")
    ax2.set_yscale("symlog", linthresh=0.1)
    ax2.legend(fontsize=7)
    ax2.set_title("convergence (solid: first seed, dashed: others)")
    fig.tight_layout()
    return fig
