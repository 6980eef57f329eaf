"""Compiled evaluation kernel of a Mamdani system packed into two flat arrays.

Written as plain loops over scalars so that Numba (a dependency) compiles it to machine
code, and so that a compiled simulation loop can call :func:`eval_point` directly without a
Python round trip. :func:`jit` is the one JIT decorator of gncbench: the kernel here and the
compiled simulation of the fuzzy flutter loop
(:mod:`gncbench.flutter.controllers.fuzzy.simulate`) both use it.

The packed layout (see :func:`gncbench.fuzzy.compiled.compile_system`) is two arrays:
``fdata`` (float64) and ``idata`` (int64). ``idata[:HEADER]`` holds the dimensions, operator
codes and the offsets of every section; the section names below are the offsets' indices.

The centroid is exact for piecewise-linear output sets: the aggregated set is integrated in
closed form over its breakpoints, which are the term points, the points where a clipped
(min-activated) set meets its clip level, the points where a bounded sum reaches 1, and (for
max accumulation) the points where two activated sets cross. Between consecutive breakpoints
every activated set is linear; its values at the interval ends are recovered from two interior
evaluations, which stays exact across vertical edges of the membership functions.

The scratch sections of one evaluation (firing strengths, memberships, breakpoints, pieces)
are offsets into the one workspace array of :func:`make_workspace`, not array views: at this
size a view per section per call costs a sixth of the evaluation
(``benchmarks/bench_flutter_fuzzy.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from types import MappingProxyType
from typing import Any

import numba
import numpy as np

from ..errors import InputError

__all__ = [
    "FASTMATH",
    "JIT_OPTIONS",
    "eval_batch",
    "eval_point",
    "eval_point2",
    "eval_point2_ws",
    "eval_point_ws",
    "jit",
    "make_workspace",
]

JIT_OPTIONS: MappingProxyType[str, bool] = MappingProxyType({"cache": True, "nogil": True})
"""Options of every compiled function: machine code cached on disk (keyed on the source
file), and the GIL released (so that threads evaluate batches in parallel)."""
FASTMATH: frozenset[str] = frozenset({"reassoc", "contract", "nsz", "arcp"})
"""Floating-point freedoms of :func:`jit` with ``fastmath=True``: reassociation (so that sums
vectorise) and fused multiply-adds; not "no NaN/inf", so that a diverging loop still shows as
inf/NaN. Changes results at the rounding level only."""

# Header of idata.
H_NIN, H_NOUT, H_NR, H_TMAX, H_P = 0, 1, 2, 3, 4
H_AND, H_OR, H_ACT, H_ACCU, H_POLICY = 5, 6, 7, 8, 9
# float sections
F_INLO, F_INHI, F_INPX, F_INPY, F_INGM, F_INGS = 10, 11, 12, 13, 14, 15
F_RW, F_OUTLO, F_OUTHI, F_OUTPX, F_OUTPY, F_OUTDEF = 16, 17, 18, 19, 20, 21
# int sections
I_INNT, I_INKIND, I_INNP, I_ANT, I_NEG, I_CONN = 22, 23, 24, 25, 26, 27
I_CONS, I_OUTNT, I_OUTNP, I_OUTMETH = 28, 29, 30, 31
H_CONT = 32  # 1 when every output term is continuous (no vertical edge)
HEADER = 33

# Operator codes (same order as the tuples in model.py).
AND_MIN, AND_PROD, AND_BDIF = 0, 1, 2
OR_MAX, OR_BSUM, OR_ASUM = 0, 1, 2
ACT_MIN, ACT_PROD = 0, 1
ACCU_MAX, ACCU_BSUM, ACCU_NSUM, ACCU_SUM = 0, 1, 2, 3
DEF_CENTROID, DEF_BISECTOR, DEF_MOM, DEF_LM, DEF_RM = 0, 1, 2, 3, 4
POLICY_CLIP, POLICY_ERROR = 0, 1
KIND_PL, KIND_GAUSS = 0, 1

# Relative tolerance deciding that a value equals the maximum (mean/left/right of maximum).
# Plateaus produced by clipping are exactly equal in floating point; this only absorbs the
# rounding of the linear reconstruction (a few ulps).
NO_RULE_FIRES = "no rule fires"
"""The value of the kernel's InputError where no rule fires and the output has no DEFAULT
(a compile-time constant: :class:`~gncbench.fuzzy.compiled.CompiledSystem` replaces it by the
system's error, which names the inputs)."""
MAX_REL_TOL = 1e-12


def jit(fn: Callable[..., Any] | None = None, *, fastmath: bool = False,
        numpy_errors: bool = False) -> Any:
    """Compile ``fn`` with Numba in nopython mode, with :data:`JIT_OPTIONS`.

    Parameters
    ----------
    fn : callable, optional
        The function (``@jit``); omitted for ``@jit(fastmath=True)``.
    fastmath : bool
        Allow the :data:`FASTMATH` freedoms (for the dense matrix-vector loops of a
        simulation; the fuzzy kernel is compiled without them, exactly as the NumPy engine).
    numpy_errors : bool
        Floating-point division by zero gives inf or nan as in NumPy (Numba's
        ``error_model="numpy"``) instead of raising ``ZeroDivisionError``.

    Returns
    -------
    numba.core.registry.CPUDispatcher or callable
        The compiled function, or a decorator when ``fn`` is omitted.
    """
    options: dict[str, Any] = dict(JIT_OPTIONS, fastmath=set(FASTMATH) if fastmath else False)
    if numpy_errors:
        options["error_model"] = "numpy"
    if fn is None:
        return numba.njit(**options)
    return numba.njit(**options)(fn)


@jit
def _pl(fdata, xo, yo, n, y):  # type: ignore[no-untyped-def]
    """Piecewise-linear membership at y (points at fdata[xo:xo+n], fdata[yo:yo+n])."""
    if n == 1 or y < fdata[xo]:
        return fdata[yo]
    if y > fdata[xo + n - 1]:
        return fdata[yo + n - 1]
    best = 0.0
    for k in range(n - 1):
        x0 = fdata[xo + k]
        x1 = fdata[xo + k + 1]
        if x0 <= y <= x1:
            y0 = fdata[yo + k]
            y1 = fdata[yo + k + 1]
            if x1 == x0:
                v = max(y0, y1)
            else:
                v = y0 + (y1 - y0) * (y - x0) / (x1 - x0)
            best = max(best, v)
    return best


@jit
def _act(act, w, m):  # type: ignore[no-untyped-def]
    return min(w, m) if act == ACT_MIN else w * m


@jit
def _defuzz(meth, lo, hi, ws, ya, yb, fa, fb, npc):  # type: ignore[no-untyped-def]
    """Defuzzify npc linear pieces (ends at ``ws[ya:]``, ``ws[yb:]``, values at ``ws[fa:]``,
    ``ws[fb:]``); returns NaN when the area is zero."""
    c = 0.5 * (lo + hi)
    area = 0.0
    mom = 0.0
    for k in range(npc):
        h = ws[yb + k] - ws[ya + k]
        if h > 0.0:
            area += 0.5 * h * (ws[fa + k] + ws[fb + k])
            ua = ws[ya + k] - c
            ub = ws[yb + k] - c
            mom += h / 6.0 * (ws[fa + k] * (2.0 * ua + ub) + ws[fb + k] * (ua + 2.0 * ub))
    if not area > 0.0:
        return math.nan
    if meth == DEF_CENTROID:
        return c + mom / area
    if meth == DEF_BISECTOR:
        half = 0.5 * area
        acc = 0.0
        for k in range(npc):
            h = ws[yb + k] - ws[ya + k]
            if h <= 0.0:
                continue
            a = 0.5 * h * (ws[fa + k] + ws[fb + k])
            if acc + a >= half:
                r = half - acc
                kq = (ws[fb + k] - ws[fa + k]) / (2.0 * h)
                disc = ws[fa + k] * ws[fa + k] + 4.0 * kq * r
                disc = max(disc, 0.0)
                den = ws[fa + k] + math.sqrt(disc)
                s = 2.0 * r / den if den > 0.0 else 0.0
                return ws[ya + k] + min(max(s, 0.0), h)
            acc += a
        return ws[yb + npc - 1]
    # maxima
    fmax = 0.0
    for k in range(npc):
        if ws[yb + k] - ws[ya + k] > 0.0:
            fmax = max(fmax, ws[fa + k], ws[fb + k])
    thr = fmax * (1.0 - MAX_REL_TOL)
    left = math.inf
    right = -math.inf
    plen = 0.0
    pmom = 0.0
    for k in range(npc):
        h = ws[yb + k] - ws[ya + k]
        if h <= 0.0:
            continue
        if ws[fa + k] >= thr:
            left = min(left, ws[ya + k])
            right = max(right, ws[ya + k])
        if ws[fb + k] >= thr:
            left = min(left, ws[yb + k])
            right = max(right, ws[yb + k])
        if ws[fa + k] >= thr and ws[fb + k] >= thr:
            plen += h
            pmom += h * 0.5 * (ws[ya + k] + ws[yb + k])
    if meth == DEF_LM:
        return left
    if meth == DEF_RM:
        return right
    if plen > 0.0:
        return pmom / plen
    return 0.5 * (left + right)


@jit
def _insertion_sort(a, off, n):  # type: ignore[no-untyped-def]
    """Sort ``a[off:off + n]`` in place (short arrays: a few tens of breakpoints)."""
    for i in range(off + 1, off + n):
        v = a[i]
        j = i - 1
        while j >= off and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@jit
def _output(idata, fdata, o, ws, iws, firing, work_w, fa_s, fb_s, pts, tb, ya, yb, fa, fb,  # type: ignore[no-untyped-def]
            vals):
    """Crisp value of output ``o``; the scratch sections are offsets into ``ws``."""
    nr = idata[H_NR]
    nout = idata[H_NOUT]
    tmax = idata[H_TMAX]
    pmax = idata[H_P]
    act = idata[H_ACT]
    accu = idata[H_ACCU]
    lo = fdata[idata[F_OUTLO] + o]
    hi = fdata[idata[F_OUTHI] + o]
    pxo = idata[F_OUTPX]
    pyo = idata[F_OUTPY]
    cons = idata[I_CONS]
    nto = idata[I_OUTNP]
    # 1. activated sets (weights at ws[work_w:], terms at iws[:])
    nj = 0
    if accu == ACCU_MAX:
        # Merging rules with the same consequent by max is exact for min and prod activation.
        for t in range(tmax):
            ws[work_w + t] = 0.0
        for r in range(nr):
            t = idata[cons + r * nout + o]
            if t >= 0 and ws[firing + r] > ws[work_w + t]:
                ws[work_w + t] = ws[firing + r]
        for t in range(tmax):
            if ws[work_w + t] > 0.0:
                ws[work_w + nj] = ws[work_w + t]
                iws[nj] = t
                nj += 1
    else:
        for r in range(nr):
            t = idata[cons + r * nout + o]
            if t >= 0 and ws[firing + r] > 0.0:
                ws[work_w + nj] = ws[firing + r]
                iws[nj] = t
                nj += 1
    if nj == 0:
        return math.nan
    # 2. breakpoints
    npts = 0
    ws[pts + npts] = lo
    npts += 1
    ws[pts + npts] = hi
    npts += 1
    for j in range(nj):
        t = iws[j]
        seen = False
        for i in range(j):
            if iws[i] == t:
                seen = True
        base = (o * tmax + t) * pmax
        n = idata[nto + o * tmax + t]
        if not seen:
            for k in range(n):
                x = fdata[pxo + base + k]
                if lo < x < hi:
                    ws[pts + npts] = x
                    npts += 1
        if act == ACT_MIN:
            w = ws[work_w + j]
            for k in range(n - 1):
                y0 = fdata[pyo + base + k]
                y1 = fdata[pyo + base + k + 1]
                if (y0 - w) * (y1 - w) < 0.0:
                    x0 = fdata[pxo + base + k]
                    x1 = fdata[pxo + base + k + 1]
                    x = x0 + (w - y0) / (y1 - y0) * (x1 - x0)
                    if lo < x < hi:
                        ws[pts + npts] = x
                        npts += 1
    _insertion_sort(ws, pts, npts)
    cont = idata[H_CONT] == 1
    if cont:
        # continuous terms: the set values at the breakpoints are the piece end values
        for j in range(nj):
            t = iws[j]
            base = (o * tmax + t) * pmax
            n = idata[nto + o * tmax + t]
            w = ws[work_w + j]
            # support of a term that vanishes at its ends (else unbounded)
            s_lo = fdata[pxo + base] if fdata[pyo + base] == 0.0 else -math.inf
            s_hi = fdata[pxo + base + n - 1] if fdata[pyo + base + n - 1] == 0.0 else math.inf
            for q in range(npts):
                y = ws[pts + q]
                if y <= s_lo or y >= s_hi:
                    ws[vals + q * nj + j] = 0.0
                else:
                    ws[vals + q * nj + j] = _act(act, w, _pl(fdata, pxo + base, pyo + base, n, y))
    # 3. linear pieces of the aggregated set
    npc = 0
    for q in range(npts - 1):
        a = ws[pts + q]
        b = ws[pts + q + 1]
        h = b - a
        if h <= 0.0:
            continue
        y1 = a + h / 3.0
        y2 = a + 2.0 * h / 3.0
        for j in range(nj):
            if cont:
                ws[fa_s + j] = ws[vals + q * nj + j]
                ws[fb_s + j] = ws[vals + (q + 1) * nj + j]
                continue
            t = iws[j]
            base = (o * tmax + t) * pmax
            n = idata[nto + o * tmax + t]
            # outside the support of a term that vanishes at its ends the set is zero
            if (fdata[pyo + base] == 0.0 and b <= fdata[pxo + base]) or (
                fdata[pyo + base + n - 1] == 0.0 and a >= fdata[pxo + base + n - 1]
            ):
                ws[fa_s + j] = 0.0
                ws[fb_s + j] = 0.0
                continue
            w = ws[work_w + j]
            v1 = _act(act, w, _pl(fdata, pxo + base, pyo + base, n, y1))
            v2 = _act(act, w, _pl(fdata, pxo + base, pyo + base, n, y2))
            ws[fa_s + j] = 2.0 * v1 - v2
            ws[fb_s + j] = 2.0 * v2 - v1
        if accu == ACCU_MAX:
            nt = 0
            for i in range(nj):
                for j in range(i + 1, nj):
                    da = ws[fa_s + i] - ws[fa_s + j]
                    db = ws[fb_s + i] - ws[fb_s + j]
                    if da * db < 0.0:
                        ws[tb + nt] = da / (da - db)
                        nt += 1
            _insertion_sort(ws, tb, nt)
            s0 = 0.0
            for m in range(nt + 1):
                s1 = ws[tb + m] if m < nt else 1.0
                g0 = 0.0
                g1 = 0.0
                for j in range(nj):
                    g0 = max(g0, ws[fa_s + j] + s0 * (ws[fb_s + j] - ws[fa_s + j]))
                    g1 = max(g1, ws[fa_s + j] + s1 * (ws[fb_s + j] - ws[fa_s + j]))
                ws[ya + npc] = a + s0 * h
                ws[yb + npc] = a + s1 * h if m < nt else b
                ws[fa + npc] = g0
                ws[fb + npc] = g1
                npc += 1
                s0 = s1
        else:
            sa = 0.0
            sb = 0.0
            for j in range(nj):
                sa += ws[fa_s + j]
                sb += ws[fb_s + j]
            if accu == ACCU_BSUM and (sa - 1.0) * (sb - 1.0) < 0.0:
                s = (1.0 - sa) / (sb - sa)
                m = a + s * h
                ws[ya + npc] = a
                ws[yb + npc] = m
                ws[fa + npc] = min(sa, 1.0)
                ws[fb + npc] = 1.0
                npc += 1
                ws[ya + npc] = m
                ws[yb + npc] = b
                ws[fa + npc] = 1.0
                ws[fb + npc] = min(sb, 1.0)
                npc += 1
            else:
                if accu == ACCU_BSUM:
                    sa = min(sa, 1.0)
                    sb = min(sb, 1.0)
                ws[ya + npc] = a
                ws[yb + npc] = b
                ws[fa + npc] = sa
                ws[fb + npc] = sb
                npc += 1
    meth = idata[idata[I_OUTMETH] + o]
    return _defuzz(meth, lo, hi, ws, ya, yb, fa, fb, npc)


@jit
def _fuzzify_and_fire(xs, xo, idata, fdata, ws, firing, mu):  # type: ignore[no-untyped-def]
    """Rule firing strengths into ``ws[firing:]`` for the inputs ``xs[xo:xo + n_in]``."""
    nin = idata[H_NIN]
    nr = idata[H_NR]
    tmax = idata[H_TMAX]
    pmax = idata[H_P]
    and_op = idata[H_AND]
    or_op = idata[H_OR]
    policy = idata[H_POLICY]
    # section offsets hoisted out of the loops
    f_inlo = idata[F_INLO]
    f_inhi = idata[F_INHI]
    f_inpx = idata[F_INPX]
    f_inpy = idata[F_INPY]
    f_ingm = idata[F_INGM]
    f_ings = idata[F_INGS]
    f_rw = idata[F_RW]
    i_innt = idata[I_INNT]
    i_inkind = idata[I_INKIND]
    i_innp = idata[I_INNP]
    ant = idata[I_ANT]
    neg = idata[I_NEG]
    conn = idata[I_CONN]
    for i in range(nin):
        xi = xs[xo + i]
        if math.isnan(xi):
            raise InputError("x", "NaN", "a real number, not NaN")
        lo = fdata[f_inlo + i]
        hi = fdata[f_inhi + i]
        if xi < lo or xi > hi:
            if policy == POLICY_ERROR:
                raise InputError("x", "outside RANGE", "within the input variable's RANGE")
            xi = min(max(xi, lo), hi)
        nt = idata[i_innt + i]
        for t in range(nt):
            k = i * tmax + t
            if idata[i_inkind + k] == KIND_GAUSS:
                z = (xi - fdata[f_ingm + k]) / fdata[f_ings + k]
                ws[mu + k] = math.exp(-0.5 * z * z)
            else:
                ws[mu + k] = _pl(fdata, f_inpx + k * pmax, f_inpy + k * pmax, idata[i_innp + k], xi)
    for r in range(nr):
        conj = idata[conn + r] == 0
        started = False
        v = 0.0
        for i in range(nin):
            t = idata[ant + r * nin + i]
            if t < 0:
                continue
            m = ws[mu + i * tmax + t]
            if idata[neg + r * nin + i] != 0:
                m = 1.0 - m
            if not started:
                v = m
                started = True
            elif conj:
                if and_op == AND_MIN:
                    v = min(v, m)
                elif and_op == AND_PROD:
                    v = v * m
                else:
                    v = max(0.0, v + m - 1.0)
            elif or_op == OR_MAX:
                v = max(v, m)
            elif or_op == OR_BSUM:
                v = min(1.0, v + m)
            else:
                v = v + m - v * m
        ws[firing + r] = v * fdata[f_rw + r]


@jit
def _sizes(idata):  # type: ignore[no-untyped-def]
    nr = idata[H_NR]
    tmax = idata[H_TMAX]
    pmax = idata[H_P]
    nbuf = max(nr, tmax)
    npmax = 2 + tmax * pmax + nbuf * pmax
    npcmax = npmax * (tmax * tmax + 2)
    # the last n_in + n_out slots hold x and out for eval_point2_ws
    nf = nr + idata[H_NIN] * tmax + 3 * nbuf + npmax + tmax * tmax + 1 + 4 * npcmax
    nf += npmax * nbuf
    nf += idata[H_NIN] + idata[H_NOUT]
    return nbuf, npmax, npcmax, nf


@jit
def make_workspace(idata):  # type: ignore[no-untyped-def]
    """Scratch arrays ``(fws, iws)`` for :func:`eval_point_ws` (allocate once per loop)."""
    nbuf, _, _, nf = _sizes(idata)
    return np.empty(nf), np.empty(nbuf, dtype=np.int64)


@jit
def _eval_ws(xs, xo, idata, fdata, out, oo, fws, iws):  # type: ignore[no-untyped-def]
    """Evaluate at ``xs[xo:xo + n_in]`` into ``out[oo:oo + n_out]`` (scratch in fws, iws)."""
    nr = idata[H_NR]
    tmax = idata[H_TMAX]
    nout = idata[H_NOUT]
    nbuf, npmax, npcmax, _ = _sizes(idata)
    # scratch sections: offsets into fws (no array views: a view costs more than the work
    # it holds at this size)
    firing = 0
    mu = firing + nr
    work_w = mu + idata[H_NIN] * tmax
    fa_s = work_w + nbuf
    fb_s = fa_s + nbuf
    pts = fb_s + nbuf
    tb = pts + npmax
    ya = tb + tmax * tmax + 1
    yb = ya + npcmax
    fa = yb + npcmax
    fb = fa + npcmax
    vals = fb + npcmax
    _fuzzify_and_fire(xs, xo, idata, fdata, fws, firing, mu)
    for o in range(nout):
        v = _output(idata, fdata, o, fws, iws, firing, work_w, fa_s, fb_s, pts, tb, ya, yb, fa,
                    fb, vals)
        if math.isnan(v):
            v = fdata[idata[F_OUTDEF] + o]
            if math.isnan(v):
                raise InputError("x", NO_RULE_FIRES, "inputs where a rule fires (or a DEFAULT)")
        out[oo + o] = v


@jit
def eval_point_ws(x, idata, fdata, out, fws, iws):  # type: ignore[no-untyped-def]
    """:func:`eval_point` with caller-owned scratch arrays from :func:`make_workspace`.

    No allocation: the form to call inside a compiled simulation loop.
    """
    start = np.int64(0)  # typed as eval_point2_ws's offsets: one compiled _eval_ws, not two
    _eval_ws(x, start, idata, fdata, out, start, fws, iws)


@jit
def eval_point(x, idata, fdata, out):  # type: ignore[no-untyped-def]
    """Evaluate the packed system at one input vector.

    Parameters
    ----------
    x : ndarray of float64, shape (n_inputs,)
        Crisp inputs in the order of the system's input variables (their units).
    idata, fdata : ndarray of int64, float64
        The packed system (:attr:`gncbench.fuzzy.CompiledSystem.idata` and ``.fdata``).
    out : ndarray of float64, shape (n_outputs,)
        Filled with the crisp outputs (their units). Where no rule fires the output's
        DEFAULT; if it has none, ``InputError`` is raised.

    Raises
    ------
    InputError
        NaN input; input outside its RANGE under the ``"error"`` policy; no rule fires and no
        DEFAULT.
    """
    fws, iws = make_workspace(idata)
    eval_point_ws(x, idata, fdata, out, fws, iws)


@jit
def eval_point2(x0, x1, idata, fdata):  # type: ignore[no-untyped-def]
    """Evaluate a two-input packed system at ``(x0, x1)``; return its first output."""
    fws, iws = make_workspace(idata)
    return eval_point2_ws(x0, x1, idata, fdata, fws, iws)


@jit
def eval_point2_ws(x0, x1, idata, fdata, fws, iws):  # type: ignore[no-untyped-def]
    """:func:`eval_point2` with scratch arrays from :func:`make_workspace` (no allocation).

    Returns the first output (the workspace's last ``n_in + n_out`` slots hold ``x`` and
    every output, so a system with more outputs is safe, its other outputs discarded)."""
    n = fws.shape[0]
    nout = idata[H_NOUT]
    xo = n - nout - 2
    fws[xo] = x0
    fws[xo + 1] = x1
    _eval_ws(fws, xo, idata, fdata, fws, n - nout, fws, iws)
    return fws[n - nout]


@jit
def eval_batch(xs, idata, fdata, out):  # type: ignore[no-untyped-def]
    """Evaluate the packed system at each row of ``xs`` (n, n_inputs) into ``out`` (n, n_out)."""
    fws, iws = make_workspace(idata)
    for k in range(xs.shape[0]):
        eval_point_ws(xs[k], idata, fdata, out[k], fws, iws)
