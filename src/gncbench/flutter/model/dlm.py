"""Doublet-lattice generalised aerodynamic forces of a rectangular wall-mounted wing (build time).

This module is the only one that runs the doublet-lattice method; it needs the optional
``aero`` extra (PanelAero, ``pip install "gncbench[aero]"``) and is used by the table build
command (``gncbench flutter build-aero``) and by the tests, never by the normal commands, which
read the tables shipped as package data (:mod:`gncbench.flutter.model.aero_tables`).

Method. PanelAero (A. Voss, DLR; BSD-3; validated against MSC.Nastran) gives the aerodynamic
influence matrix ``Qjj(M, k)`` that maps the normalwash ``w_j / U`` at the three-quarter-chord
point of each box to the pressure coefficient ``cp_j`` of the box, acting at its quarter-chord
point (``offset_l``). Its doublet-lattice part is added to the steady vortex-lattice part, so
that ``k = 0`` is the vortex-lattice solution. Measured facts of PanelAero 2025.8 that this
module works around (each checked in ``tests/flutter/test_flutter_dlm.py``):

* ``k`` is ``omega / U`` in the mesh's length unit: the reduced frequency ``k_red = omega b / U``
  is passed as ``k_red / b`` with the mesh in metres.
* Its x-z symmetry option (``xz_symmetry=True``) mirrors the boxes upside down and drops their
  180-degree flip, which gives unsteady forces wrong by up to 27 % (Mach 0.7, k 0.1). The wing
  is therefore meshed over the full span (the wind-tunnel wall is a reflection plane: the
  wall-mounted wing of span ``s`` is half of a free wing of span ``2 s`` in symmetric motion),
  and the generalised forces are folded here: half of the full-span virtual work.
* ``VLM.calc_Ajj`` divides the x coordinates of the grid it is given by ``beta`` in place: it
  is only ever given a copy.
* Importing ``panelaero.DLM`` calls ``numpy.seterr(all="ignore")`` for the whole process: the
  import is done inside :func:`_panelaero` and the previous floating-point error state is
  restored right after it.
* Time dependence ``exp(+i omega t)``; a positive normalwash gives a positive (upward)
  ``cp`` (vortex-lattice lift slope 3.702 /rad at Mach 0 for this wing).

Modes, the generalised coordinates ``xi = [h, theta, delta]`` (SI: m, rad, rad), with ``z`` the
upward displacement of the mean surface:

* plunge ``h``, positive down: ``z = -h``;
* pitch ``theta`` about the pitch axis ``x_p``, nose up: ``z = -(x - x_p) theta``;
* control surface ``delta`` about the hinge line ``x_h``, trailing edge down, on its span only:
  ``z = -(x - x_h) delta`` for ``x > x_h``.

Normalwash ``w / U = -(dz/dx + i (k_red / b) z)``; box force ``f_j = q A_j cp_j`` upward;
generalised force ``F_i = sum_j f_j z_i(x_l,j)`` (virtual work) for the wall-mounted half.
Then ``F = q Q(M, k) xi`` with ``Q`` of shape ``(3, 3)``, rows and columns ``h, theta, delta``,
units ``m^(a+b)`` with ``a, b`` = 1 for h and its force, 2 for the moments and angles.

Hand-written rather than taken from PanelAero: the mesh of a wing with a hinge line and flap
edges on box boundaries, the mode shapes and the folding; PanelAero supplies the kernel.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gncbench._validate import check_int, check_range
from gncbench.errors import InputError
from gncbench.flutter.model.geometry import DEFAULT_MESH, Mesh, PlanformGeometry

__all__ = [
    "K_CHUNK",
    "aero_grid",
    "generalized_forces",
    "mode_shapes",
    "steady_lift",
]




def _share(n: int, lengths: Sequence[float]) -> list[int]:
    """Split ``n`` boxes over segments by length: largest remainder, at least one each."""
    lengths = [max(float(x), 0.0) for x in lengths]
    live = [i for i, x in enumerate(lengths) if x > 0.0]
    if n < len(live):
        raise InputError("mesh", n, f">= {len(live)} boxes (one per segment)")
    total = sum(lengths[i] for i in live)
    counts = [0] * len(lengths)
    for i in live:
        counts[i] = 1
    rest = n - len(live)
    ideal = {i: rest * lengths[i] / total for i in live}
    for i in live:
        counts[i] += math.floor(ideal[i])
    left = n - sum(counts)
    order = sorted(live, key=lambda i: ideal[i] - math.floor(ideal[i]), reverse=True)
    for i in order[:left]:
        counts[i] += 1
    return counts


def _edges(breaks: Sequence[float], counts: Sequence[int]) -> NDArray[np.float64]:
    pieces = [np.linspace(breaks[i], breaks[i + 1], c + 1)[:-1]
              for i, c in enumerate(counts) if c > 0]
    return np.concatenate([*pieces, [breaks[-1]]])


def aero_grid(geom: PlanformGeometry, mesh: Mesh = DEFAULT_MESH) -> dict[str, Any]:
    """PanelAero's ``aerogrid`` of the full span (both halves, boxes left to right).

    Parameters
    ----------
    geom : PlanformGeometry
        Wing and control-surface geometry (m).
    mesh : Mesh
        Box counts on the half span.

    Returns
    -------
    dict
        PanelAero's keys (``offset_j``, ``offset_l``, ``offset_k``, ``offset_P1``,
        ``offset_P3``, ``N``, ``A``, ``l``, ``n``), coordinates in m, x aft, y spanwise,
        z up; plus ``x0``, ``x1``, ``y0``, ``y1`` (box edges, m) for the mode shapes.
    """
    c, s = geom.chord, geom.span
    xh = geom.hinge_fraction * c
    xs = _edges([0.0, xh, c], _share(mesh.n_chord, [xh, c - xh]))
    f0, f1 = geom.flap_span_start * s, geom.flap_span_end * s
    yh = _edges([0.0, f0, f1, s], _share(mesh.n_span, [f0, f1 - f0, s - f1]))
    ys = np.concatenate([-yh[::-1], yh[1:]])
    x0, y0 = np.meshgrid(xs[:-1], ys[:-1])
    x1, y1 = np.meshgrid(xs[1:], ys[1:])
    x0, x1, y0, y1 = (a.ravel() for a in (x0, x1, y0, y1))
    ll = x1 - x0
    ym = 0.5 * (y0 + y1)
    zero = np.zeros_like(x0)
    n = x0.size
    return {
        "offset_P1": np.column_stack([x0 + 0.25 * ll, y0, zero]),
        "offset_P3": np.column_stack([x0 + 0.25 * ll, y1, zero]),
        "offset_j": np.column_stack([x0 + 0.75 * ll, ym, zero]),
        "offset_l": np.column_stack([x0 + 0.25 * ll, ym, zero]),
        "offset_k": np.column_stack([x0 + 0.5 * ll, ym, zero]),
        "N": np.tile([0.0, 0.0, 1.0], (n, 1)),
        "A": ll * (y1 - y0),
        "l": ll,
        "n": n,
        "x0": x0, "x1": x1, "y0": y0, "y1": y1,
    }


def mode_shapes(geom: PlanformGeometry, grid: dict[str, Any]
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Displacements and slopes of the three modes at the boxes' points.

    Parameters
    ----------
    geom : PlanformGeometry
        Geometry the grid was built for.
    grid : dict
        From :func:`aero_grid`.

    Returns
    -------
    z_l : ndarray, shape (n, 3)
        Upward displacement per unit coordinate at the load points (quarter chord of each
        box), m per (m, rad, rad).
    z_j : ndarray, shape (n, 3)
        The same at the normalwash points (three-quarter chord), same units.
    dzdx_j : ndarray, shape (n, 3)
        Slope ``dz/dx`` at the normalwash points, per (m, rad, rad).
    """
    xp = geom.pitch_axis_fraction * geom.chord
    xh = geom.hinge_fraction * geom.chord
    s = geom.span
    yabs = np.abs(0.5 * (grid["y0"] + grid["y1"]))
    on_flap = ((grid["x0"] >= xh - 1e-12 * geom.chord)
               & (yabs >= geom.flap_span_start * s) & (yabs <= geom.flap_span_end * s))

    def shapes(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.column_stack([-np.ones_like(x), -(x - xp), np.where(on_flap, -(x - xh), 0.0)])

    z_l = shapes(grid["offset_l"][:, 0])
    z_j = shapes(grid["offset_j"][:, 0])
    n = grid["n"]
    dzdx = np.column_stack([np.zeros(n), -np.ones(n), np.where(on_flap, -1.0, 0.0)])
    return z_l, z_j, dzdx


def _panelaero() -> tuple[Any, Any]:
    """Import PanelAero's DLM and VLM, leaving NumPy's floating-point error state unchanged."""
    old = np.geterr()
    try:
        from panelaero import DLM, VLM
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise InputError(
            "aero", "panelaero not installed",
            'the optional "aero" extra (pip install "gncbench[aero]")',
            "the doublet-lattice tables of a new wing geometry are built with PanelAero",
        ) from exc
    finally:
        np.seterr(**old)
    return DLM, VLM


def _copy_grid(grid: dict[str, Any]) -> dict[str, Any]:
    return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in grid.items()}


K_CHUNK: int = 6
"""Reduced frequencies per task of :func:`generalized_forces` [count]: a task is one Mach
number and up to this many reduced frequencies, which share one vortex-lattice matrix (the
doublet-lattice kernel costs about 15 times more per point than that matrix)."""


def generalized_forces(
    geom: PlanformGeometry,
    machs: Sequence[float],
    reduced_frequencies: Sequence[float],
    mesh: Mesh = DEFAULT_MESH,
    *,
    progress: Callable[[int], None] | None = None,
    workers: int = 1,
) -> NDArray[np.complex128]:
    """Generalised aerodynamic force matrices ``Q(M, k)`` by the doublet-lattice method.

    The grid is cut into tasks of one Mach number and up to :data:`K_CHUNK` reduced
    frequencies; with ``workers > 1`` the tasks run in a pool of that many processes (started
    with ``spawn``, each with one BLAS thread), and every entry is computed by the same
    function from the same inputs as in this process.

    Parameters
    ----------
    geom : PlanformGeometry
        Wing geometry (m).
    machs : sequence of float
        Mach numbers (-), each in [0, 0.95].
    reduced_frequencies : sequence of float
        Reduced frequencies ``k = omega b / U`` (-), each >= 0, ``b`` the semichord.
    mesh : Mesh
        Box counts on the half span.
    progress : callable, optional
        Called with the number of (Mach, k) points done after each task (a progress bar's
        ``update``).
    workers : int
        Processes [count, >= 1]; 1 computes in this process, without a pool.

    Returns
    -------
    ndarray, shape (n_mach, n_k, 3, 3), complex
        ``F = q Q xi`` with ``xi = [h, theta, delta]`` (m, rad, rad) and ``F`` the generalised
        forces (N, N m, N m) of the wall-mounted wing, time dependence ``exp(i omega t)``.
    """
    ms = [check_range("mach", m, 0.0, 0.95) for m in machs]
    ks = [check_range("reduced_frequency", k, 0.0, 10.0) for k in reduced_frequencies]
    n_workers = check_int("workers", workers, 1)
    _panelaero()  # the missing extra is one error here, not one per worker
    grid = aero_grid(geom, mesh)
    z_l, z_j, dzdx = mode_shapes(geom, grid)
    tasks = [(im, tuple(range(i, min(i + K_CHUNK, len(ks)))))
             for im in range(len(ms)) for i in range(0, len(ks), K_CHUNK)]
    args = [(grid, z_l, z_j, dzdx, geom.semichord, ms[im], tuple(ks[i] for i in idx))
            for im, idx in tasks]
    out = np.zeros((len(ms), len(ks), 3, 3), dtype=complex)

    def store(n: int, q: NDArray[np.complex128]) -> None:
        im, idx = tasks[n]
        out[im, list(idx)] = q
        if progress is not None:
            progress(len(idx))

    if n_workers == 1 or len(tasks) <= 1:
        for n, a in enumerate(args):
            store(n, _task_forces(*a))
        return out
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")  # no fork of a process with threads
    # the pool's exit terminates its workers, also on an error or an interrupt
    with ctx.Pool(min(n_workers, len(tasks)), initializer=_one_blas_thread) as pool:
        for n, q in pool.imap_unordered(_numbered_task, enumerate(args)):
            store(n, q)
    return out


def _one_blas_thread() -> None:
    """Initialiser of a pool worker: its BLAS uses one thread (the process is the pool's)."""
    from gncbench._blas import BLAS_THREADS, blas_threads

    blas_threads(BLAS_THREADS)


def _numbered_task(item: tuple[int, tuple[Any, ...]]) -> tuple[int, NDArray[np.complex128]]:
    n, args = item
    return n, _task_forces(*args)


def _task_forces(grid: dict[str, Any], z_l: NDArray[np.float64], z_j: NDArray[np.float64],
                 dzdx: NDArray[np.float64], b: float, mach: float,
                 ks: tuple[float, ...]) -> NDArray[np.complex128]:
    """``Q`` at one Mach number and the reduced frequencies ``ks``, shape (len(ks), 3, 3)."""
    dlm, vlm = _panelaero()
    area = grid["A"]
    out = np.zeros((len(ks), 3, 3), dtype=complex)
    a_vlm, _ = vlm.calc_Ajj(aerogrid=_copy_grid(grid), Ma=mach)
    for ik, k in enumerate(ks):
        a_jj = a_vlm.astype(complex)
        if k > 0.0:
            # The kernel's expected singularities (coincident points) are masked out by
            # PanelAero itself; silence them here only, not for the process.
            with np.errstate(all="ignore"):
                a_jj = a_jj + dlm.calc_Ajj(aerogrid=_copy_grid(grid), Ma=mach, k=k / b,
                                           method="parabolic")
        w = -(dzdx + 1j * (k / b) * z_j)  # normalwash per unit coordinate, (n, 3)
        cp = -np.linalg.solve(a_jj, w)  # Qjj = -inv(Ajj)
        out[ik] = 0.5 * (z_l * area[:, None]).T @ cp  # fold: half the full span
    return out


def steady_lift(geom: PlanformGeometry, mach: float, mesh: Mesh = DEFAULT_MESH
                ) -> dict[str, float]:
    """Steady lift slope, aerodynamic centre and flap effectiveness from PanelAero's VLM.

    An independent route to the steady limit of :func:`generalized_forces`: PanelAero's
    ``VLM.calc_Qjj`` (no doublet-lattice term) on the same full-span grid.

    Parameters
    ----------
    geom : PlanformGeometry
        Wing geometry (m).
    mach : float
        Mach number (-).
    mesh : Mesh
        Box counts on the half span.

    Returns
    -------
    dict
        ``cl_alpha`` (1/rad), ``x_ac`` (aerodynamic centre, fraction of chord from the
        leading edge), ``cl_delta`` (1/rad) and ``cm_delta`` (pitching moment about the pitch
        axis per flap deflection, nose up, 1/rad, on ``q c^2 s``), all on the planform area.
    """
    _, vlm = _panelaero()
    grid = aero_grid(geom, mesh)
    qjj, _ = vlm.calc_Qjj(_copy_grid(grid), Ma=check_range("mach", mach, 0.0, 0.95))
    _, _, dzdx = mode_shapes(geom, grid)
    area = grid["A"]
    x_l = grid["offset_l"][:, 0]
    sref = geom.chord * geom.span * 2.0
    cp_a = qjj @ np.ones(grid["n"])
    cp_d = qjj @ (-dzdx[:, 2])
    cl_a = float(area @ cp_a / sref)
    cl_d = float(area @ cp_d / sref)
    xp = geom.pitch_axis_fraction * geom.chord
    cm_d = float(-(area * (x_l - xp)) @ cp_d / (sref * geom.chord))
    x_ac = float((area * x_l) @ cp_a / (area @ cp_a) / geom.chord)
    return {"cl_alpha": cl_a, "x_ac": x_ac, "cl_delta": cl_d, "cm_delta": cm_d}
