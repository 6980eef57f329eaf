"""Compiled integration loop of the nonlinear fuzzy closed loop (classical RK4, Numba).

The loop integrates ``z' = A(Kfuzz(z)) z`` with ``A(k) = A0 + K2 k M2 + K1 k**K4 M4``
(:class:`gncbench.flutter.controllers.fuzzy.AffineLoop`) by the classical fourth-order
Runge-Kutta method at a fixed step, and evaluates ``Kfuzz`` with the exact compiled Mamdani
kernel (:func:`gncbench.fuzzy.eval_point2_ws`, the same closed-form centroid as
:meth:`gncbench.fuzzy.FuzzySystem.evaluate`) at every stage of every step: four kernel
evaluations per step, no lookup table, no tabulated transition matrices.

Hand-written (rather than :func:`scipy.integrate.solve_ivp` or a Python loop) because the
24-point sweep needs about a million right-hand-side evaluations: at the 50-100 microseconds
of a Python call of the engine that is minutes, here it is about a second. The matrices enter
exactly: ``A0`` dense, ``M2`` and ``M4`` by their nonzero columns only (two each: they are
rank one).

Gust noise (when the loop has a gust filter): the caller passes the increments of the exact
discretisation of the filter over each record interval (one draw per interval, see
:func:`gncbench.flutter.controllers.fuzzy.gust_noise`); they are added to the filter states at
the end of each interval, and the RK4 substeps integrate the deterministic flow in between.

Numba compiles the loop on first use and caches the machine code on disk (``cache=True``; the
cache is keyed on this file, so an edit of the engine's kernel alone needs the cache cleared,
Numba's documented limitation for functions called across files).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...fuzzy import eval_point2_ws, make_workspace

__all__ = ["KFUZZ_CONSTANT", "KFUZZ_KERNEL", "simulate_compiled"]

KFUZZ_KERNEL: int = 0
"""Mode code: Kfuzz from the packed Mamdani system (``idata``, ``fdata``)."""
KFUZZ_CONSTANT: int = 1
"""Mode code: Kfuzz frozen at ``k_const`` (the frozen-gain linear loop)."""
_FASTMATH = {"reassoc", "contract", "nsz", "arcp"}
"""Floating-point freedoms of the matrix-vector product: reassociation (so that the row sums
vectorise, about 3x faster) and fused multiply-adds; not "no NaN/inf", so that a diverging
loop still shows as inf/NaN. Changes results at the rounding level only."""


@njit(cache=True, nogil=True)
def _kfuzz(x2, x4, mode, k_const, idata, fdata, fws, iws):  # type: ignore[no-untyped-def]
    if mode == KFUZZ_CONSTANT:
        return k_const
    if x2 != x2 or x4 != x4:  # NaN state (a diverged loop): propagate, do not raise
        return math.nan
    return eval_point2_ws(x2, x4, idata, fdata, fws, iws)


@njit(cache=True, nogil=True, fastmath=_FASTMATH)
def _rhs(z, k, a0, m2t, m4t, c2, c4, k1, k2, k4, out):  # type: ignore[no-untyped-def]
    """``out = A(k) z``: dense rows of ``A0``, then the nonzero columns of ``M2``, ``M4``."""
    a2 = k2 * k
    a4 = k1 * k**k4
    n = out.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += a0[i, j] * z[j]
        out[i] = acc
    for c in range(c2.shape[0]):
        t = a2 * z[c2[c]]
        for i in range(n):
            out[i] += m2t[c, i] * t
    for c in range(c4.shape[0]):
        t = a4 * z[c4[c]]
        for i in range(n):
            out[i] += m4t[c, i] * t


@njit(cache=True, nogil=True, fastmath=_FASTMATH)
def simulate_compiled(  # type: ignore[no-untyped-def]
    a0, m2t, c2, m4t, c4, c_out, z0, i2, i4, k1, k2, k4, mode, k_const, idata, fdata,
    h, substeps, n_steps, record_from, noise, g_start, y_out, k_out, z_out,
):
    """Integrate a batch of loops; fill the records; return the number of Kfuzz evaluations.

    Parameters
    ----------
    a0 : float64 (nb, n, n)
        ``A0`` (1/s), per loop.
    m2t, m4t : float64 (nb, n2, n), (nb, n4, n)
        The nonzero columns of ``M2`` and ``M4`` (as rows), per loop.
    c2, c4 : int64 (n2,), (n4,)
        Their column indices (the same for every loop).
    c_out : float64 (nb, 3, n_out, n)
        Output matrices ``c0``, ``c2``, ``c4`` (``y = c0 z + a2 c2 z + a4 c4 z``).
    z0 : float64 (nb, n)
        Initial states (overwritten with the final states).
    i2, i4 : int
        State indices of ``x2hat``, ``x4hat``.
    k1, k2, k4 : float
        Eq. (9) constants (1/s, 1/s^2, -).
    mode, k_const : int, float
        :data:`KFUZZ_KERNEL` or :data:`KFUZZ_CONSTANT` and the constant.
    idata, fdata : int64, float64 arrays
        The packed Mamdani system (any valid pair in constant mode).
    h : float
        RK4 step (s).
    substeps : int
        Steps per record interval.
    n_steps : int
        Record intervals.
    record_from : int
        First recorded interval index.
    noise : float64 (nb, n_steps or 0, ng)
        Increments added to the states ``g_start:`` after each interval (empty: none).
    g_start : int
        First gust-filter state.
    y_out : float64 (nb, n_out, nrec)
    k_out : float64 (nb, nrec)
    z_out : float64 (nb, nrec or 0, n)
        State record (empty: not recorded).
    """
    nb = z0.shape[0]
    n = z0.shape[1]
    n_out = c_out.shape[2]
    fws, iws = make_workspace(idata)
    s1 = np.empty(n)
    s2 = np.empty(n)
    s3 = np.empty(n)
    s4 = np.empty(n)
    zt = np.empty(n)
    has_noise = noise.shape[1] > 0
    keep_z = z_out.shape[1] > 0
    n_eval = 0
    # Per-loop data are copied into the same scratch buffers, so that every loop runs on
    # identically aligned memory: the vectorised sums then round the same way whatever the
    # loop's position in the batch (a loop's result does not depend on the batch).
    z = np.empty(n)
    a0_b = np.empty((n, n))
    m2_b = np.empty((m2t.shape[1], n))
    m4_b = np.empty((m4t.shape[1], n))
    c_b = np.empty((3, n_out, n))
    for b in range(nb):
        z[:] = z0[b]
        a0_b[:, :] = a0[b]
        m2_b[:, :] = m2t[b]
        m4_b[:, :] = m4t[b]
        c_b[:, :, :] = c_out[b]
        for step in range(n_steps + 1):
            k = _kfuzz(z[i2], z[i4], mode, k_const, idata, fdata, fws, iws)
            n_eval += 1
            if step >= record_from:
                r = step - record_from
                k_out[b, r] = k
                a2 = k2 * k
                a4 = k1 * k**k4
                for o in range(n_out):
                    acc = 0.0
                    for j in range(n):
                        acc += (c_b[0, o, j] + a2 * c_b[1, o, j] + a4 * c_b[2, o, j]) * z[j]
                    y_out[b, o, r] = acc
                if keep_z:
                    for j in range(n):
                        z_out[b, r, j] = z[j]
            if step == n_steps:
                break
            for sub in range(substeps):
                if sub > 0:
                    k = _kfuzz(z[i2], z[i4], mode, k_const, idata, fdata, fws, iws)
                    n_eval += 1
                _rhs(z, k, a0_b, m2_b, m4_b, c2, c4, k1, k2, k4, s1)
                for j in range(n):
                    zt[j] = z[j] + 0.5 * h * s1[j]
                k = _kfuzz(zt[i2], zt[i4], mode, k_const, idata, fdata, fws, iws)
                _rhs(zt, k, a0_b, m2_b, m4_b, c2, c4, k1, k2, k4, s2)
                for j in range(n):
                    zt[j] = z[j] + 0.5 * h * s2[j]
                k = _kfuzz(zt[i2], zt[i4], mode, k_const, idata, fdata, fws, iws)
                _rhs(zt, k, a0_b, m2_b, m4_b, c2, c4, k1, k2, k4, s3)
                for j in range(n):
                    zt[j] = z[j] + h * s3[j]
                k = _kfuzz(zt[i2], zt[i4], mode, k_const, idata, fdata, fws, iws)
                _rhs(zt, k, a0_b, m2_b, m4_b, c2, c4, k1, k2, k4, s4)
                n_eval += 3
                for j in range(n):
                    z[j] += h / 6.0 * (s1[j] + 2.0 * s2[j] + 2.0 * s3[j] + s4[j])
            if has_noise:
                for j in range(noise.shape[2]):
                    z[g_start + j] += noise[b, step, j]
        z0[b] = z
    return n_eval
