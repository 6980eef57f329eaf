"""Figures of the fuzzy flutter controller (matplotlib; only the report imports this).

Each function takes computed data and returns a matplotlib figure; nothing is computed here
beyond unit conversions.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..units import DEG, INCH

__all__ = [
    "fig_kfuzz_surface",
    "fig_kfuzz_time",
    "fig_membership",
    "fig_responses",
]

_DEG = 1.0 / DEG  # deg per rad


def fig_kfuzz_surface(surface: Any) -> Any:
    """Kfuzz over (x2hat, x4hat) from the exact engine (a ``KfuzzSurface``; deg, deg/s axes).

    Parameters
    ----------
    surface : KfuzzSurface
        ``Kfuzz(x2hat, x4hat)`` (rad, rad/s -> -), plotted over its input universes.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(6.0, 4.5))
    ax = fig.subplots()
    x2 = np.linspace(*surface.x2_range, 241)
    x4 = np.linspace(*surface.x4_range, 241)
    m2, m4 = np.meshgrid(x2, x4, indexing="ij")
    k = surface(m2.ravel(), m4.ravel()).reshape(m2.shape)
    cs = ax.contourf(m2 * _DEG, m4 * _DEG, k, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="Kfuzz (-)")
    ax.set_xlabel("x2hat, pitch estimate (deg)")
    ax.set_ylabel("x4hat, pitch-rate estimate (deg/s)")
    ax.set_title("Kfuzz surface of the tuned Table 1 system")
    return fig


def fig_membership(fis: Any) -> Any:
    """The membership functions of the two inputs and the output.

    Parameters
    ----------
    fis : FuzzySystem
        The Kfuzz system: inputs ``x2hat`` (rad) and ``x4hat`` (rad/s), plotted in deg and
        deg/s, and the output ``Kfuzz`` (-).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(12.0, 4.0), layout="constrained")
    axes = fig.subplots(1, 3)
    for ax, var, scale, unit in zip(
        axes, (*fis.inputs, fis.outputs[0]), (_DEG, _DEG, 1.0), ("deg", "deg/s", "-"),
        strict=True,
    ):
        x = np.linspace(var.lo, var.hi, 801)
        for name, mf in var.terms:
            ax.plot(x * scale, mf(x), label=name)
        ax.set_xlabel(f"{var.name} ({unit})")
        ax.set_ylim(-0.05, 1.05)
        # Below the panel: the partitions fill the whole axes, a legend inside hides a line.
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3,
                  frameon=False)
    axes[0].set_ylabel("membership (-)")
    fig.suptitle("Tuned membership functions")
    return fig


def fig_responses(t: NDArray[np.float64], curves: Sequence[tuple[str, NDArray[np.float64]]],
                  title: str) -> Any:
    """Pitch, plunge, deflection and command after the 1 deg pitch disturbance (like Fig. 3).

    ``curves``: (label, y) with ``y`` of shape (5, nt): h (m), theta, delta, deltadot (rad, rad/s),
    u (rad).

    Parameters
    ----------
    t : ndarray, shape (nt,)
        Time (s).
    curves : sequence of (str, ndarray)
        ``(label, y)``, ``y`` of shape (5, nt) as above (SI: m, rad, rad, rad/s, rad).
    title : str
        Title of the figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(10.0, 6.0))
    axes = fig.subplots(2, 2, sharex=True)
    spec = ((1, _DEG, "pitch (deg)"), (0, 1.0 / INCH, "plunge (in)"),
            (2, _DEG, "deflection (deg)"), (4, _DEG, "command u (deg)"))
    for ax, (row, sc, lab) in zip(axes.ravel(), spec, strict=True):
        for name, y in curves:
            ax.plot(t, y[row] * sc, label=name, lw=1.0)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def fig_kfuzz_time(t: NDArray[np.float64], curves: Sequence[tuple[str, NDArray[np.float64]]],
                   k_range: tuple[float, float]) -> Any:
    """Kfuzz against time along disturbance responses.

    Parameters
    ----------
    t : ndarray, shape (nt,)
        Time (s).
    curves : sequence of (str, ndarray)
        ``(label, kfuzz)`` with ``kfuzz`` of shape (nt,), ``Kfuzz`` at the samples (-).
    k_range : tuple of float
        ``(k_min, k_max)``, the output range of the Kfuzz system (-), drawn dotted.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(8.0, 3.5))
    ax = fig.subplots()
    for name, k in curves:
        ax.plot(t, k, label=name, lw=1.0)
    ax.axhline(k_range[0], color="k", ls=":", lw=0.8)
    ax.axhline(k_range[1], color="k", ls=":", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("Kfuzz (-)")
    ax.legend(fontsize=8)
    ax.set_title("Kfuzz after the 1 deg pitch disturbance (dotted: output range)")
    fig.tight_layout()
    return fig
