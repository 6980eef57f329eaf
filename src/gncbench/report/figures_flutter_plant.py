"""Figures of the flutter plant: open-loop boundary against the measured points, root locus.

The functions take computed results (no solving here) and return matplotlib figures; the
report section saves them through :meth:`gncbench.report.build.ReportContext.save_figure`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..flutter.analysis.boundary import FlutterPoint, RootLocus

__all__ = ["boundary_figure", "derivatives_figure", "residue_figure", "root_locus_figure"]


def boundary_figure(
    curves: dict[str, Sequence[FlutterPoint]],
    measured: Sequence[Any],
    model_at_measured: Sequence[FlutterPoint],
) -> Any:
    """Flutter dynamic pressure and frequency against Mach number.

    Parameters
    ----------
    curves : dict of str to sequence of FlutterPoint
        Labelled model boundaries (e.g. the model in air, the model without its fitted
        factor, R-12).
    measured : sequence of MeasuredFlutterPoint
        The measured points (air).
    model_at_measured : sequence of FlutterPoint
        The model at the Mach number and speed of sound of each measured point.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(7.0, 8.2), layout="constrained")
    ax_q, ax_f = fig.subplots(2, 1, sharex=True)
    styles = ["-", "--", "-.", ":"]
    for i, (label, pts) in enumerate(curves.items()):
        m = [p.mach for p in pts]
        ax_q.plot(m, [p.q_psf for p in pts], styles[i % 4], color=f"C{i}", label=label)
        ax_f.plot(m, [p.freq_hz for p in pts], styles[i % 4], color=f"C{i}")
    mm = [p.mach for p in measured]
    ax_q.plot(mm, [p.q_psf for p in measured], "ks", label="measured (Bennett; Rivera et al.)")
    ax_f.plot(mm, [p.freq_hz for p in measured], "ks")
    ax_q.plot(mm, [p.q_psf for p in model_at_measured], "o", mfc="none", color="C0",
              label="model at each measured point's own a")
    ax_f.plot(mm, [p.freq_hz for p in model_at_measured], "o", mfc="none", color="C0")
    for ax, arr in ((ax_q, [p.q_psf for p in measured]), (ax_f, [p.freq_hz for p in measured])):
        a = np.asarray(arr)
        ax.fill_between(mm, a * 0.95, a * 1.05, color="0.85", zorder=0,
                        label="measured +-5 %" if ax is ax_q else None)
        ax.grid(True, alpha=0.4)
    ax_q.set_ylabel("flutter dynamic pressure (psf)")
    ax_f.set_ylabel("flutter frequency (Hz)")
    ax_f.set_xlabel("Mach number")
    # One legend for both panels, below them: inside, it would hide a curve.
    fig.legend(*ax_q.get_legend_handles_labels(), loc="outside lower center", ncol=2,
               fontsize=8, frameon=False)
    ax_q.set_title("Open-loop flutter boundary, NACA 0012 wing on the PAPA")
    return fig


def root_locus_figure(rl: RootLocus, q_flutter_psf: float,
                      freq_flutter_hz: float | None = None) -> Any:
    """Aeroelastic roots over dynamic pressure (colour) at one Mach number.

    Parameters
    ----------
    rl : RootLocus
    q_flutter_psf : float
        The flutter dynamic pressure, psf, marked on the colour bar.
    freq_flutter_hz : float, optional
        The flutter frequency, Hz: the flutter root ``s = j 2 pi f`` (rad/s) is marked on
        the locus with a star (``gid="flutter-point"``), labelled with ``q_flutter_psf``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax = fig.subplots()
    ev = rl.eigenvalues
    mask = (np.abs(ev.imag) < 60.0) & (ev.real > -8.0)
    qq = np.broadcast_to(rl.q_psf[:, None], ev.shape)
    sc = ax.scatter(ev.real[mask], ev.imag[mask], c=qq[mask], s=8, cmap="viridis")
    ax.axvline(0.0, color="k", lw=0.8)
    cb = fig.colorbar(sc, ax=ax, label="dynamic pressure (psf)")
    cb.ax.axhline(q_flutter_psf, color="r", lw=2)
    if freq_flutter_hz is not None:
        w = 2.0 * np.pi * freq_flutter_hz
        for sign in (1.0, -1.0):
            if abs(w) < 60.0:
                ax.plot([0.0], [sign * w], marker="*", ms=16, mfc="r", mec="k", mew=0.8,
                        ls="none", zorder=5, clip_on=False, gid="flutter-point")
        ax.annotate(f"flutter: q = {q_flutter_psf:.1f} psf,\nf = {freq_flutter_hz:.2f} Hz",
                    xy=(0.0, w), xytext=(-70, 18), textcoords="offset points", fontsize=9,
                    ha="right", arrowprops={"arrowstyle": "->", "color": "r"})
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    ax.set_title(f"Open-loop root locus over q, Mach {rl.condition_mach:g}: flutter at "
                 f"{q_flutter_psf:.1f} psf (red)")
    ax.grid(True, alpha=0.4)
    return fig


def derivatives_figure(derivs: Sequence[Any]) -> Any:
    """Control-surface lift and pitching-moment derivatives against Mach number.

    Parameters
    ----------
    derivs : sequence of ControlDerivatives
        :func:`gncbench.flutter.analysis.diagnostics.control_derivatives` at ascending Mach numbers
        (``cl_delta`` and ``cm_delta`` in 1/rad).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(6.4, 5.2), constrained_layout=True)
    ax_l, ax_m = fig.subplots(2, 1, sharex=True)
    m = [d.mach for d in derivs]
    ax_l.plot(m, [d.cl_delta for d in derivs], "-o", ms=3, color="C0")
    ax_l.set_ylabel(r"$C_{L\delta}$ (1/rad)")
    ax_m.plot(m, [d.cm_delta for d in derivs], "-o", ms=3, color="C1")
    ax_m.axhline(0.0, color="0.5", lw=0.8)
    ax_m.set_ylabel(r"$C_{m\delta}$ about the pitch axis (1/rad)")
    ax_m.set_xlabel("Mach number")
    ax_l.set_title("Control-surface derivatives (doublet lattice, steady limit)", fontsize=10)
    for ax in (ax_l, ax_m):
        ax.grid(True, alpha=0.3)
    return fig


def residue_figure(residues: Sequence[Any]) -> Any:
    """Flutter-mode residue (magnitude, phase) from the flap command to the sensor.

    Parameters
    ----------
    residues : sequence of ModeResidue
        :func:`gncbench.flutter.analysis.diagnostics.flutter_mode_residue` at the design points
        (``q_psf`` in psf, ``magnitude`` in the sensor's SI unit per rad per s, ``phase_deg``
        in deg), one curve per Mach number.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; the caller saves and closes it).
    """
    fig = Figure(figsize=(9.0, 3.6), constrained_layout=True)
    ax_a, ax_p = fig.subplots(1, 2)
    machs = sorted({r.mach for r in residues})
    for i, mach in enumerate(machs):
        rr = [r for r in residues if r.mach == mach]
        q = [r.q_psf for r in rr]
        ax_a.semilogy(q, [r.magnitude for r in rr], "-o", ms=3, color=f"C{i}",
                      label=f"Mach {mach:.2f}")
        ax_p.plot(q, [r.phase_deg for r in rr], "-o", ms=3, color=f"C{i}")
    ax_a.set_xlabel("dynamic pressure (psf)")
    ax_p.set_xlabel("dynamic pressure (psf)")
    ax_a.set_ylabel("|residue| (m/s$^2$ per rad per s)")
    ax_p.set_ylabel("residue phase (deg)")
    ax_a.legend(fontsize=8)
    for ax in (ax_a, ax_p):
        ax.grid(True, alpha=0.3)
    return fig
