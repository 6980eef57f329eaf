"""Exact frozen-gain stability of a rank-one gain family over a continuous gain interval.

The family. ``A(k) = A0 + c r(k)^T`` with ``r(k) = k**K4 r1 + k r2`` for ``k`` in
``[kmin, kmax]`` (``kmin >= 0``, ``K4 > 0``): the frozen-gain closed loop of the fuzzy
controller of Eq. (9) has this form (:func:`gncbench.flutter.controllers.fuzzy.loop.
rank_one_family`), because ``Kfuzz`` enters only through ``a2 = K2 k`` and ``a4 = K1 k**K4``
in one row vector ``r`` and the command ``u = -K3 r . x_k`` drives both the plant and the
observer through one column ``c``. :func:`stable_set` decides, without a gain grid, for which
``k`` the matrix ``A(k)`` is Hurwitz.

Method.

1. *One eigendecomposition.* At a reference gain ``kr`` (``kmax``; ``A0`` itself has the
   Jordan block of the ``x9, x10`` double integrator at 0 and is not diagonalisable),
   ``A(kr) = V diag(mu) V^-1`` and ``A(k) = A(kr) + c (X(k) r1 + Y(k) r2)^T`` with
   ``X = k**K4 - kr**K4`` and ``Y = k - kr``. The transfer functions
   ``g_i(s) = r_i^T (sI - A(kr))^-1 c = sum_j rho_ij / (s - mu_j)`` follow from the residues
   ``rho_ij = (r_i^T V)_j (V^-1 c)_j``: O(n) per frequency. The residues are checked against
   identities that do not use the eigenvectors (:data:`RESIDUE_RTOL`); a failed check is a
   :class:`ConvergenceError`.
2. *Crossing equation.* ``s`` not an eigenvalue of ``A(kr)`` is an eigenvalue of ``A(k)`` iff
   ``det(sI - A(k)) = det(sI - A(kr)) (1 - X g1(s) - Y g2(s)) = 0`` (matrix determinant lemma),
   i.e. ``Phi(w, k) = 1 - X(k) g1(jw) - Y(k) g2(jw) = 0`` for an eigenvalue ``jw`` on the
   imaginary axis (``w >= 0``: the spectrum is symmetric). Eigenvalues move continuously with
   ``k``, so the Hurwitz property can change only at such a gain.
3. *w = 0 apart* (a real eigenvalue through 0, ``det A(k) = 0``). ``g_i(0) = -sum rho/mu`` is
   real and ``Phi(0, k) = alpha k**K4 + beta k + gamma``. Its derivative
   ``alpha K4 k**(K4-1) + beta`` has at most one zero for ``k > 0``, so ``Phi(0, .)`` is
   monotone on at most two pieces and every root is bracketed by a sign change on a piece
   (found by Brent's method), except a double root at the turning point, tested directly.
4. *w > 0.* With ``v = w**2``, ``Re g(jw) = -sum rho mu / (v + mu**2)`` and
   ``Im g(jw) / w = -sum rho / (v + mu**2)``: two real functions ``F = Re Phi`` and
   ``G = Im Phi / w`` that are smooth in ``v`` down to ``v = 0`` (dividing by ``w`` removes the
   trivial zero of ``Im Phi`` at ``w = 0``). A crossing with ``w > 0`` is a common zero of ``F``
   and ``G``. The rectangle ``[0, Vmax] x [kmin, kmax]`` is subdivided (bisection) and a cell
   is discarded when ``|F|`` or ``|G|`` at its centre exceeds a bound on its variation over the
   cell: with ``d_j`` the distance of ``-mu_j**2`` to the cell's ``v`` interval,
   ``|d/dv 1/(v + mu_j**2)| <= 1/d_j**2``, and in ``k`` the variation of ``X`` and ``Y`` is
   exact (both are monotone). The bound is rigorous (up to rounding, for which an allowance is
   added), so a discarded cell holds no crossing; cells that survive down to
   :data:`CELL_RTOL` of the rectangle are the crossings, polished by Newton's method on
   ``Phi``. No crossing can lie beyond ``w = Wmax = max|mu| + sum_j (X* |rho_1j| + Y* |rho_2j|)``
   (``X*``, ``Y*`` the largest ``|X|``, ``|Y|`` on the interval): there ``|X g1 + Y g2| < 1``.
5. *Stable set.* Between consecutive crossing gains the number of unstable eigenvalues is
   constant: one eigenvalue solve per sub-interval (at its midpoint; the last one is the
   reference itself) labels it. A crossing gain is itself not Hurwitz (an eigenvalue on the
   axis).

The verdict "Hurwitz at every ``k`` in ``[kmin, kmax]``" is therefore exact over the
continuous interval, not a grid: it holds iff no crossing is found and ``A(kmax)`` is
Hurwitz. The study needs only that verdict (:func:`stable_everywhere`, which stops at the
first piece of evidence). The *worst real part* (:func:`worst_real_part`) is a different
number, the largest real part of the eigenvalues of ``A(k)`` over the interval: it is taken on
a coarse gain grid (:data:`COARSE_GAINS`) refined by a bounded scalar search at its maximum, so
it is a lower bound of the true maximum, not exact; its sign is made to agree with the exact
verdict (if the grid misses a narrow unstable band, the band midpoints of :func:`stable_set`
are sampled too). :func:`judge` gives both from one eigendecomposition; :func:`judge_many`
judges several families (the study's 24 points) with their eigendecompositions and linear
solves stacked into one LAPACK call each, with the same values as :func:`judge` on each.

Spectra at other gains (for the worst real part). With the residues of step 1, the
eigenvalues of ``A(k)`` are the roots of the secular equation
``1 = sum_j rho_j(k) / (lambda - mu_j)``, ``rho_j(k) = X(k) rho_1j + Y(k) rho_2j`` (the same
determinant lemma), i.e. of the degree-``n`` polynomial ``prod_j (lambda - mu_j) (1 - ...)``.
All ``n`` roots are found at once by the Ehrlich-Aberth iteration (O(n^2) a step), started
from the first-order eigenvalues ``mu_j + rho_j(k)`` or from the roots at a nearby gain
already solved (the coarse grid is walked from ``kmax`` down). A spectrum is accepted only if
every root converged (:data:`ABERTH_RTOL`) and the roots reproduce ``trace A(k)`` and
``trace A(k)^2`` computed from the family's matrices, not from its eigenvectors
(``trace a0 + r(k).c`` and ``trace a0^2 + 2 r(k).(a0 c) + (r(k).c)^2``;
:data:`SPECTRUM_RTOL`: a lost or doubled root fails it); otherwise that gain falls back to
``numpy.linalg.eigvals``. The sweeps and the checks of one spectrum are one compiled call.
A value that would contradict the exact verdict is recomputed by ``numpy.linalg.eigvals``
before it is reported (or raised as a disagreement).

Limits: the reference ``A(kmax)`` must be diagonalisable and nonsingular (checked; a
:class:`ConvergenceError` otherwise), and a crossing is located to :data:`CELL_RTOL` of the
ranges (a touching crossing within that of the axis counts as a crossing).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from gncbench.errors import ConvergenceError, InputError
from gncbench.fuzzy import jit

__all__ = [
    "ABERTH_RTOL",
    "CELL_RTOL",
    "COARSE_GAINS",
    "RESIDUE_RTOL",
    "SPECTRUM_RTOL",
    "FrozenGainFamily",
    "Judgement",
    "RankOneController",
    "StableSet",
    "crossings",
    "judge",
    "judge_many",
    "stable_everywhere",
    "stable_set",
    "worst_real_part",
]

CELL_RTOL: float = 1e-7
"""Relative size (of ``v`` and of the ``k`` range) at which a surviving cell is a crossing (-)."""
RESIDUE_RTOL: float = 1e-7
"""Accepted relative error of the residues against the identities ``sum rho = r^T c``,
``sum rho mu = r^T A c`` and ``sum rho / mu = r^T A^-1 c`` (-)."""
COARSE_GAINS: int = 5
"""Gains of the coarse grid of :func:`worst_real_part` (-), ends included."""
REFINE_EVALUATIONS: int = 6
"""Most eigenvalue solves of the bounded scalar search that refines the coarse maximum."""
REFINE_STEP: float = 1e-3
"""Resolution of the refinement, relative to the gain interval (-): a maximum at an end of the
interval is refined only if the abscissa this far inside is larger."""
ABERTH_RTOL: float = 1e-14
"""Relative size of the last Ehrlich-Aberth correction at which a root has converged (-)."""
ABERTH_MAX_ITER: int = 80
"""Most Ehrlich-Aberth sweeps for one spectrum before it falls back to ``eigvals``."""
SPECTRUM_RTOL: float = 1e-9
"""Accepted relative error of the roots' sum and sum of squares against ``trace A(k)`` and
``trace A(k)^2`` (-)."""
MAX_CELLS: int = 2_000_000
"""Most cells the subdivision may examine before it is declared non-converged."""
_NEWTON_STEPS: int = 30


@dataclass(frozen=True)
class FrozenGainFamily:
    """``A(k) = a0 + c (k**k4 r1 + k r2)^T`` for ``k`` in ``k_range``.

    Attributes
    ----------
    a0 : ndarray, shape (n, n)
        State matrix at ``r = 0`` (1/s).
    c : ndarray, shape (n,)
        Column of the rank-one term (state units per unit of ``r . x``, 1/s).
    r1, r2 : ndarray, shape (n,)
        Row vectors multiplying ``k**k4`` and ``k`` (-).
    k4 : float
        Exponent of ``k`` in the first term (-), > 0.
    k_range : tuple of float
        ``(kmin, kmax)``, ``0 <= kmin < kmax`` (-).
    """

    a0: NDArray[np.float64]
    c: NDArray[np.float64]
    r1: NDArray[np.float64]
    r2: NDArray[np.float64]
    k4: float
    k_range: tuple[float, float]

    def __post_init__(self) -> None:
        a0 = np.asarray(self.a0, float)
        if a0.ndim != 2 or a0.shape[0] != a0.shape[1] or a0.shape[0] == 0:
            raise InputError("a0", a0.shape, "a square (n, n) matrix, n >= 1")
        n = a0.shape[0]
        finite = bool(np.isfinite(a0).all())
        for name in ("c", "r1", "r2"):
            v = np.asarray(getattr(self, name), float).ravel()
            if v.shape != (n,):
                raise InputError(name, v.shape, f"a vector of {n} values")
            finite = finite and bool(np.isfinite(v).all())
            object.__setattr__(self, name, v)
        if not finite:
            raise InputError("family", "non-finite entries", "finite a0, c, r1, r2")
        k4 = float(self.k4)
        if not (math.isfinite(k4) and k4 > 0.0):
            raise InputError("k4", self.k4, "finite and > 0")
        lo, hi = (float(x) for x in self.k_range)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
            raise InputError("k_range", self.k_range, "finite 0 <= kmin < kmax")
        object.__setattr__(self, "a0", a0)
        object.__setattr__(self, "k4", k4)
        object.__setattr__(self, "k_range", (lo, hi))

    @property
    def n(self) -> int:
        """States."""
        return int(self.a0.shape[0])

    def r(self, k: float) -> NDArray[np.float64]:
        """``r(k) = k**k4 r1 + k r2`` (-).

        Parameters
        ----------
        k : float
            Gain (-), >= 0.

        Returns
        -------
        ndarray, shape (n,)
            The row ``r(k)`` (-).
        """
        return k**self.k4 * self.r1 + k * self.r2

    def a(self, k: float) -> NDArray[np.float64]:
        """``A(k)`` (1/s).

        Parameters
        ----------
        k : float
            Gain (-), >= 0.

        Returns
        -------
        ndarray, shape (n, n)
            ``A(k) = a0 + c r(k)^T`` (1/s).
        """
        return self.a0 + np.outer(self.c, self.r(float(k)))

    def abscissa(self, k: float) -> float:
        """Largest real part of the eigenvalues of ``A(k)`` (1/s).

        Parameters
        ----------
        k : float
            Gain (-), >= 0.

        Returns
        -------
        float
            Spectral abscissa of ``A(k)`` (1/s); < 0 means Hurwitz.
        """
        return float(np.linalg.eigvals(self.a(k)).real.max())


@dataclass(frozen=True)
class RankOneController:
    """A SISO controller scheduled through one row vector: ``rho = r(k) . xk``,
    ``xk' = ak0 xk + bk y + e rho``, ``u = d rho``, with ``r(k) = k**k4 r1 + k r2``.

    In the loop with a plant ``x' = Ap x + Bu u``, ``y = Cy x + Dyu u`` it gives the family
    ``A(k) = A0 + c (k**k4 R1 + k R2)^T`` on the state ``[x, xk]`` (:meth:`family`).

    Attributes
    ----------
    ak0 : ndarray, shape (m, m)
        Controller dynamics at ``r = 0`` (1/s).
    bk : ndarray, shape (m,)
        Measurement column (controller-state units per measurement unit and s).
    e : ndarray, shape (m,)
        Column of ``rho`` in the controller dynamics (1/s per unit of ``rho``).
    d : float
        Command per unit of ``rho`` (rad).
    r1, r2 : ndarray, shape (m,)
        Scheduled row vectors (-).
    k4 : float
        Exponent of ``k`` (-), > 0.
    k_range : tuple of float
        Gain interval (-).
    """

    ak0: NDArray[np.float64]
    bk: NDArray[np.float64]
    e: NDArray[np.float64]
    d: float
    r1: NDArray[np.float64]
    r2: NDArray[np.float64]
    k4: float
    k_range: tuple[float, float]

    def family(self, ap: ArrayLike, bu: ArrayLike, cy: ArrayLike, dyu: float
               ) -> FrozenGainFamily:
        """The closed-loop family with a plant (no feed-through from ``y`` to ``u``).

        ``A0 = [[Ap, 0], [bk Cy, ak0]]``, ``c = [d Bu; e + Dyu d bk]``, ``R_i = [0; r_i]``.

        Parameters
        ----------
        ap : array_like, shape (n, n)
            Plant dynamics (1/s).
        bu : array_like, shape (n,) or (n, 1)
            Plant input column of the command (state units per rad and s).
        cy : array_like, shape (n,) or (1, n)
            Measurement row (measurement units per state unit).
        dyu : float
            Feed-through of the command to the measurement (measurement units per rad).

        Returns
        -------
        FrozenGainFamily
            The closed loop of plant and controller, of order ``n + m``, over the controller's
            gain range.
        """
        ap = np.asarray(ap, float)
        bu = np.asarray(bu, float).reshape(-1)
        cy = np.asarray(cy, float).reshape(-1)
        n, m = ap.shape[0], self.ak0.shape[0]
        a0 = np.zeros((n + m, n + m))
        a0[:n, :n] = ap
        a0[n:, :n] = np.outer(self.bk, cy)
        a0[n:, n:] = self.ak0
        c = np.concatenate([self.d * bu, self.e + float(dyu) * self.d * self.bk])
        z = np.zeros(n)
        return FrozenGainFamily(a0=a0, c=c, r1=np.concatenate([z, self.r1]),
                                r2=np.concatenate([z, self.r2]), k4=self.k4,
                                k_range=self.k_range)


@dataclass(frozen=True)
class StableSet:
    """Where ``A(k)`` is Hurwitz over the gain interval.

    Attributes
    ----------
    k_range : tuple of float
        The interval (-).
    crossings : tuple of (float, float)
        ``(k, w)`` of every eigenvalue on the imaginary axis (gain -, frequency rad/s, w >= 0),
        sorted by ``k``.
    bands : tuple of (float, float, bool)
        ``(k_lo, k_hi, hurwitz)``: the open sub-intervals between consecutive crossing gains
        (and the ends), each Hurwitz throughout or not at all.
    reference_abscissa : float
        Largest real part at ``kmax`` (1/s).
    seconds : float
        Wall time (s).
    """

    k_range: tuple[float, float]
    crossings: tuple[tuple[float, float], ...]
    bands: tuple[tuple[float, float, bool], ...]
    reference_abscissa: float
    seconds: float = 0.0

    @property
    def stable_everywhere(self) -> bool:
        """``A(k)`` is Hurwitz at every ``k`` of the closed interval."""
        return not self.crossings and all(b[2] for b in self.bands)

    def hurwitz_at(self, k: ArrayLike) -> NDArray[np.bool_]:
        """The exact verdict at given gains (a crossing gain counts as not Hurwitz).

        Parameters
        ----------
        k : array_like
            Gains (-) inside :attr:`k_range`.

        Returns
        -------
        ndarray of bool, same shape as ``k``
            True where ``A(k)`` is Hurwitz; False at the crossing gains and outside :attr:`k_range`.
        """
        kk = np.asarray(k, float)
        out = np.zeros(kk.shape, bool)
        for lo, hi, ok in self.bands:
            inside = (kk > lo) & (kk < hi)
            if lo == self.k_range[0]:
                inside |= kk == lo
            if hi == self.k_range[1]:
                inside |= kk == hi
            out[inside] = ok
        for kc, _ in self.crossings:
            out[kk == kc] = False
        return out


@dataclass(frozen=True)
class _Residues:
    mu: NDArray[np.complex128]
    rho1: NDArray[np.complex128]
    rho2: NDArray[np.complex128]
    kr: float
    xr: float
    abscissa: float


def _residues(fam: FrozenGainFamily) -> _Residues:
    """The residues of one family (see :func:`_residue_stack`); a failed check raises."""
    res = _residue_stack((fam,))[0]
    if isinstance(res, ConvergenceError):
        raise res
    return res


def _residue_stack(fams: Sequence[FrozenGainFamily]) -> list[_Residues | ConvergenceError]:
    """The residues at ``kmax`` of several families of one order, checked (step 1).

    The eigendecompositions and the linear solves of all the families are each one stacked
    LAPACK call (the same routine on each matrix: the values are those of one call per
    family); a family whose reference is defective or singular, or whose residues fail the
    identities ``sum rho = r^T c``, ``sum rho mu = r^T A c`` and ``sum rho / mu = r^T A^-1 c``
    (:data:`RESIDUE_RTOL`), gets a :class:`ConvergenceError` in its place (returned, not
    raised).
    """
    if not fams:
        return []
    n = fams[0].n
    if len(fams) > 1 and any(f.n != n for f in fams):  # different orders: one at a time
        return [r for f in fams for r in _residue_stack((f,))]
    kr = [f.k_range[1] for f in fams]
    aref = np.stack([f.a(k) for f, k in zip(fams, kr, strict=True)])
    c = np.stack([f.c for f in fams])
    mu, vec = np.linalg.eig(aref)
    if np.iscomplexobj(mu):
        # a stack is complex if any member's spectrum is: a real spectrum is given back as
        # numpy gives it for that matrix alone (the real parts, as views)
        real = [not m.imag.any() for m in mu]
        mus = [m.real if r else m for m, r in zip(mu, real, strict=True)]
        vecs = [v.real if r else v for v, r in zip(vec, real, strict=True)]
    else:
        mus, vecs = list(mu), list(vec)
    try:
        u = np.linalg.solve(vec, c.astype(complex)[..., None])[..., 0]
    except np.linalg.LinAlgError:  # a defective reference: its eigenvectors are singular
        if len(fams) > 1:  # which one: each alone
            return [r for f in fams for r in _residue_stack((f,))]
        return [ConvergenceError("the reference A(kmax) is defective", {"k": kr[0]})]
    try:
        ainv_c = np.linalg.solve(aref, c[..., None])[..., 0]
    except np.linalg.LinAlgError:
        if len(fams) > 1:
            return [r for f in fams for r in _residue_stack((f,))]
        return [ConvergenceError("the reference A(kmax) is singular", {"k": kr[0]})]
    # per family, as one vector-matrix product each (the same rounding as a single family)
    rho1 = np.stack([f.r1 @ v for f, v in zip(fams, vecs, strict=True)]) * u
    rho2 = np.stack([f.r2 @ v for f, v in zip(fams, vecs, strict=True)]) * u
    r1 = np.stack([f.r1 for f in fams])
    r2 = np.stack([f.r2 for f in fams])
    a_c = np.einsum("ijk,ik->ij", aref, c)
    err = np.zeros(len(fams))
    for r, rho in ((r1, rho1), (r2, rho2)):
        for terms, direct in ((rho, np.einsum("ij,ij->i", r, c)),
                              (rho * mu, np.einsum("ij,ij->i", r, a_c)),
                              (rho / mu, np.einsum("ij,ij->i", r, ainv_c))):
            scale = np.abs(terms).sum(axis=1) + np.abs(direct) + 1e-300
            err = np.maximum(err, np.abs(terms.sum(axis=1) - direct) / scale)
    out: list[_Residues | ConvergenceError] = []
    for i, f in enumerate(fams):
        if not err[i] <= RESIDUE_RTOL:
            out.append(ConvergenceError(
                "the residues of the rank-one loop fail their identity checks",
                {"error": float(err[i])}))
            continue
        out.append(_Residues(mu=mus[i], rho1=rho1[i], rho2=rho2[i], kr=kr[i],
                             xr=kr[i]**f.k4, abscissa=float(mus[i].real.max())))
    return out


# --------------------------------------------------------------------------- w > 0 cells


@jit
def _dist(zr, zi, v0, v1):  # type: ignore[no-untyped-def]
    if zr < v0:
        return math.hypot(zr - v0, zi)
    if zr > v1:
        return math.hypot(zr - v1, zi)
    return abs(zi)


@jit
def _copy_rows(src, dst, n):  # type: ignore[no-untyped-def]
    """``dst[:n] = src[:n]`` for (m, 4) arrays, element by element: Numba's slice assignment
    compiles its shape-mismatch message formatting (about 10 s of the first compile)."""
    for i in range(n):
        for j in range(4):
            dst[i, j] = src[i, j]


@jit
def _cells(mu, rho1, rho2, wt, k4, xr, kr, kmin, kmax, vmax, vfloor, rtol, max_cells,
           first):  # type: ignore[no-untyped-def]
    """Bisection of ``[0, vmax] x [kmin, kmax]``; returns the surviving leaf cells. Term ``j``
    counts ``wt[j]`` times (2 for one of a conjugate pair whose partner is left out: the
    terms are real parts, equal for the two)."""
    n = mu.shape[0]
    zr = np.empty(n)
    zi = np.empty(n)
    a1 = np.empty(n)  # |rho1 mu|, |rho2 mu|, |rho1|, |rho2|
    a2 = np.empty(n)
    b1 = np.empty(n)
    b2 = np.empty(n)
    for j in range(n):
        m2 = mu[j] * mu[j]
        zr[j] = -m2.real
        zi[j] = -m2.imag
        a1[j] = wt[j] * abs(rho1[j] * mu[j])
        a2[j] = wt[j] * abs(rho2[j] * mu[j])
        b1[j] = wt[j] * abs(rho1[j])
        b2[j] = wt[j] * abs(rho2[j])
    dk_min = rtol * (kmax - kmin)
    cap = 4096
    stack = np.empty((cap, 4))
    stack[0, 0] = 0.0
    stack[0, 1] = vmax
    stack[0, 2] = kmin
    stack[0, 3] = kmax
    top = 1
    leaves = np.empty((64, 4))
    nleaf = 0
    count = 0
    while top > 0:
        top -= 1
        v0 = stack[top, 0]
        v1 = stack[top, 1]
        k0 = stack[top, 2]
        k1 = stack[top, 3]
        count += 1
        if count > max_cells:
            return leaves[:nleaf], count
        vc = 0.5 * (v0 + v1)
        kc = 0.5 * (k0 + k1)
        hv = 0.5 * (v1 - v0)
        xc = kc**k4
        x_c = xc - xr
        y_c = kc - kr
        x0 = k0**k4 - xr
        x1 = k1**k4 - xr
        xm = max(abs(x0), abs(x1))
        ym = max(abs(k0 - kr), abs(k1 - kr))
        dx = max(xc - (x0 + xr), (x1 + xr) - xc)
        dy = 0.5 * (k1 - k0)
        p1 = 0.0
        p2 = 0.0
        q1 = 0.0
        q2 = 0.0
        s1 = 0.0
        s2 = 0.0
        t1 = 0.0
        t2 = 0.0
        blocked = False
        for j in range(n):
            d = _dist(zr[j], zi[j], v0, v1)
            if d <= 0.0:
                blocked = True
                break
            t = 1.0 / (vc + mu[j] * mu[j])
            rm1 = rho1[j] * mu[j]
            rm2 = rho2[j] * mu[j]
            p1 -= wt[j] * (rm1 * t).real
            p2 -= wt[j] * (rm2 * t).real
            q1 -= wt[j] * (rho1[j] * t).real
            q2 -= wt[j] * (rho2[j] * t).real
            dd = 1.0 / (d * d)
            s1 += a1[j] * dd
            s2 += a2[j] * dd
            t1 += b1[j] * dd
            t2 += b2[j] * dd
        if not blocked:
            f = 1.0 - x_c * p1 - y_c * p2
            g = -(x_c * q1 + y_c * q2)
            bf = hv * (xm * s1 + ym * s2) + dx * abs(p1) + dy * abs(p2)
            bg = hv * (xm * t1 + ym * t2) + dx * abs(q1) + dy * abs(q2)
            ef = 1e-12 * (1.0 + abs(x_c * p1) + abs(y_c * p2))
            eg = 1e-12 * (abs(x_c * q1) + abs(y_c * q2))
            if abs(f) > bf + ef or abs(g) > bg + eg:
                continue
            split_v = hv * (xm * s1 + ym * s2) >= dx * abs(p1) + dy * abs(p2)
        else:
            split_v = True
        small_v = (v1 - v0) <= rtol * max(v1, vfloor)
        small_k = (k1 - k0) <= dk_min
        if small_v and small_k:
            if nleaf == leaves.shape[0]:
                grown = np.empty((2 * nleaf, 4))
                _copy_rows(leaves, grown, nleaf)
                leaves = grown
            leaves[nleaf, 0] = v0
            leaves[nleaf, 1] = v1
            leaves[nleaf, 2] = k0
            leaves[nleaf, 3] = k1
            nleaf += 1
            if first:
                return leaves[:nleaf], count
            continue
        if top + 2 > stack.shape[0]:
            grown = np.empty((2 * stack.shape[0], 4))
            _copy_rows(stack, grown, top)
            stack = grown
        if (split_v and not small_v) or small_k:
            stack[top, 0] = v0
            stack[top, 1] = vc
            stack[top, 2] = k0
            stack[top, 3] = k1
            stack[top + 1, 0] = vc
            stack[top + 1, 1] = v1
            stack[top + 1, 2] = k0
            stack[top + 1, 3] = k1
        else:
            stack[top, 0] = v0
            stack[top, 1] = v1
            stack[top, 2] = k0
            stack[top, 3] = kc
            stack[top + 1, 0] = v0
            stack[top + 1, 1] = v1
            stack[top + 1, 2] = kc
            stack[top + 1, 3] = k1
        top += 2
    return leaves[:nleaf], count


def _phi(res: _Residues, k4: float, w: float, k: float) -> complex:
    s = 1j * w
    x = k**k4 - res.xr
    y = k - res.kr
    return complex(1.0 - x * np.sum(res.rho1 / (s - res.mu))
                   - y * np.sum(res.rho2 / (s - res.mu)))


def _newton(res: _Residues, k4: float, w: float, k: float, k_range: tuple[float, float]
            ) -> tuple[float, float, float]:
    """Newton on ``Phi(w, k) = 0`` (2 real unknowns); returns ``(w, k, |Phi|)``."""
    lo, hi = k_range
    best = (w, k, abs(_phi(res, k4, w, k)))
    for _ in range(_NEWTON_STEPS):
        s = 1j * w
        t = 1.0 / (s - res.mu)
        g1, g2 = np.sum(res.rho1 * t), np.sum(res.rho2 * t)
        dg1, dg2 = np.sum(-res.rho1 * t * t) * 1j, np.sum(-res.rho2 * t * t) * 1j
        x, y = k**k4 - res.xr, k - res.kr
        f = 1.0 - x * g1 - y * g2
        dfw = -x * dg1 - y * dg2
        dfk = -(k4 * k ** (k4 - 1.0) if k > 0 else 0.0) * g1 - g2
        jac = np.array([[dfw.real, dfk.real], [dfw.imag, dfk.imag]])
        try:
            dw, dk = np.linalg.solve(jac, [-f.real, -f.imag])
        except np.linalg.LinAlgError:
            break
        w, k = abs(w + dw), min(max(k + dk, lo), hi)
        e = abs(_phi(res, k4, w, k))
        if e < best[2]:
            best = (w, k, e)
        if abs(dw) <= 1e-14 * max(1.0, w) and abs(dk) <= 1e-14 * max(1.0, k):
            break
    return best


def _w_bound(res: _Residues, fam: FrozenGainFamily) -> float:
    lo, hi = fam.k_range
    xs = max(abs(lo**fam.k4 - res.xr), abs(hi**fam.k4 - res.xr))
    ys = max(abs(lo - res.kr), abs(hi - res.kr))
    return float(np.abs(res.mu).max()
                 + (xs * np.abs(res.rho1) + ys * np.abs(res.rho2)).sum())


def _half(res: _Residues) -> tuple[NDArray[np.complex128], NDArray[np.complex128],
                                    NDArray[np.complex128], NDArray[np.float64]]:
    """The terms of the cell search with each conjugate pair ``(mu, rho)`` as one term of
    weight 2: LAPACK gives a pair as neighbours, ``mu[i + 1] = conj(mu[i])``; if any pair is
    not so (or its residues are not conjugate to rounding), every term is kept."""
    mu, r1, r2 = res.mu, res.rho1, res.rho2
    if not np.iscomplexobj(mu):  # a real spectrum: no pairs
        return mu, r1, r2, np.ones(mu.size)
    return _pair_terms(mu, r1, r2)  # type: ignore[no-any-return]


@jit
def _pair_terms(mu, r1, r2):  # type: ignore[no-untyped-def]
    """:func:`_half` of a complex spectrum: ``(mu, rho1, rho2, weights)`` of the kept terms."""
    n = mu.shape[0]
    ok = True
    n_up = 0
    n_real = 0
    for i in range(n):
        if mu[i].imag > 0.0:
            n_up += 1
            ok = ok and i + 1 < n
        elif mu[i].imag == 0.0:
            n_real += 1
    ok = ok and 2 * n_up + n_real == n
    if ok:
        s1 = 0.0
        s2 = 0.0
        for i in range(n):
            s1 = max(s1, abs(r1[i]))
            s2 = max(s2, abs(r2[i]))
        scale = 1e-12 * (s1 + s2 + 1e-300)
        for i in range(n - 1):
            if mu[i].imag > 0.0:
                ok = (ok and mu[i + 1] == np.conj(mu[i])
                      and abs(r1[i + 1] - np.conj(r1[i])) <= scale
                      and abs(r2[i + 1] - np.conj(r2[i])) <= scale)
    if not ok:
        return mu.copy(), r1.copy(), r2.copy(), np.ones(n)
    m = n_up + n_real
    mk = np.empty(m, mu.dtype)
    k1 = np.empty(m, r1.dtype)
    k2 = np.empty(m, r2.dtype)
    wt = np.empty(m)
    j = 0
    for i in range(n):
        if mu[i].imag >= 0.0:
            mk[j] = mu[i]
            k1[j] = r1[i]
            k2[j] = r2[i]
            wt[j] = 2.0 if mu[i].imag > 0.0 else 1.0
            j += 1
    return mk, k1, k2, wt


def _oscillatory_crossings(res: _Residues, fam: FrozenGainFamily, first: bool = False
                           ) -> list[tuple[float, float]]:
    lo, hi = fam.k_range
    wmax = _w_bound(res, fam)
    # v resolution near v = 0: below the smallest |mu|^2, so that a reference eigenvalue
    # near 0 (a pole of g near v = 0) is resolved rather than taken for a crossing
    vfloor = max(min(1.0, float(np.min(np.abs(res.mu)) ** 2)), 1e-300)
    mu, rho1, rho2, wt = _half(res)
    leaves, count = _cells(mu, rho1, rho2, wt, fam.k4, res.xr, res.kr, lo, hi,
                           wmax * wmax, vfloor, CELL_RTOL, MAX_CELLS, first)
    if count > MAX_CELLS:
        raise ConvergenceError("the crossing search did not converge",
                               {"cells": int(count), "limit": MAX_CELLS})
    if leaves.shape[0] == 0:
        return []
    # group leaves that overlap in k (a crossing on a cell edge survives in its neighbours)
    order = np.argsort(leaves[:, 2])
    dk = 4 * CELL_RTOL * (hi - lo)
    groups: list[list[int]] = []
    for i in order:
        if groups and leaves[i, 2] <= leaves[groups[-1], 3].max() + dk:
            groups[-1].append(int(i))
        else:
            groups.append([int(i)])
    out = []
    for g in groups:
        cell = leaves[g]
        v = 0.5 * (cell[:, 0].min() + cell[:, 1].max())
        k = 0.5 * (cell[:, 2].min() + cell[:, 3].max())
        w, k, _ = _newton(res, fam.k4, math.sqrt(max(v, 0.0)), k, fam.k_range)
        kc = min(max(k, cell[:, 2].min()), cell[:, 3].max())
        out.append((float(kc), float(w)))
    return out


def _real_crossings(res: _Residues, fam: FrozenGainFamily) -> list[tuple[float, float]]:
    """Roots of ``Phi(0, k) = alpha k**k4 + beta k + gamma`` in the interval."""
    if (res.mu == 0).any():
        raise ConvergenceError("the reference A(kmax) is singular", {"k": res.kr})
    g1 = float(np.real(-(res.rho1 / res.mu).sum()))
    g2 = float(np.real(-(res.rho2 / res.mu).sum()))
    k4 = fam.k4

    def f(k: float) -> float:
        return 1.0 - (k**k4 - res.xr) * g1 - (k - res.kr) * g2

    lo, hi = fam.k_range
    cuts = [lo, hi]
    if k4 != 1.0 and g1 != 0.0:
        ratio = -g2 / (g1 * k4)  # critical point: K4 k**(K4-1) g1 + g2 = 0
        if ratio > 0.0:
            kc = ratio ** (1.0 / (k4 - 1.0))
            if lo < kc < hi:
                cuts = [lo, kc, hi]
    roots = []
    for a, b in itertools.pairwise(cuts):
        fa, fb = f(a), f(b)
        if fa == 0.0:
            roots.append(a)
        if fb == 0.0:
            roots.append(b)
        if fa * fb < 0.0:
            roots.append(scipy.optimize.brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps))
    if len(cuts) == 3:  # a double root at the turning point touches zero without a sign change
        kc = cuts[1]
        scale = 1.0 + abs((kc**k4 - res.xr) * g1) + abs((kc - res.kr) * g2)
        if abs(f(kc)) <= 1e-12 * scale:
            roots.append(kc)
    return [(float(k), 0.0) for k in sorted(set(roots))]


def crossings(family: FrozenGainFamily) -> tuple[tuple[float, float], ...]:
    """Every ``(k, w)`` in the interval where ``A(k)`` has the eigenvalue ``jw`` (w >= 0).

    Parameters
    ----------
    family : FrozenGainFamily

    Returns
    -------
    tuple of (float, float)
        Gain (-) and frequency (rad/s), sorted by gain.

    Raises
    ------
    ConvergenceError
        A defective or singular reference, or a search that did not converge.
    """
    res = _residues(family)
    return _crossings(res, family)


def _crossings(res: _Residues, fam: FrozenGainFamily) -> tuple[tuple[float, float], ...]:
    pts = _real_crossings(res, fam) + _oscillatory_crossings(res, fam)
    return tuple(sorted(pts))


def stable_everywhere(family: FrozenGainFamily) -> tuple[bool, float]:
    """The exact verdict alone: is ``A(k)`` Hurwitz at every ``k`` of the closed interval?

    The same test as :func:`stable_set`, stopped at the first piece of evidence: ``A(kmax)``
    not Hurwitz, or a first crossing (a real one, or a cell that survives the subdivision).

    Parameters
    ----------
    family : FrozenGainFamily

    Returns
    -------
    (bool, float)
        The verdict and the largest real part at ``kmax`` (1/s).

    Raises
    ------
    ConvergenceError
        A defective or singular reference, or a search that did not converge.
    """
    top = family.abscissa(family.k_range[1])
    if top >= 0.0:
        return False, top
    res = _residues(family)
    if _real_crossings(res, family):
        return False, res.abscissa
    return not _oscillatory_crossings(res, family, first=True), res.abscissa


def stable_set(family: FrozenGainFamily) -> StableSet:
    """The gains of the interval where ``A(k)`` is Hurwitz, exactly (see the module).

    Parameters
    ----------
    family : FrozenGainFamily

    Returns
    -------
    StableSet

    Raises
    ------
    ConvergenceError
        A defective or singular reference, or a search that did not converge.
    """
    t0 = time.perf_counter()
    res = _residues(family)
    cr = _crossings(res, family)
    lo, hi = family.k_range
    ks = sorted({k for k, _ in cr if lo < k < hi})
    edges = [lo, *ks, hi]
    bands = []
    for i, (a, b) in enumerate(itertools.pairwise(edges)):
        if i == len(edges) - 2:
            ab = res.abscissa  # the last band ends at the reference kmax
            if cr and cr[-1][0] >= hi:  # a crossing at kmax itself: label from the inside
                ab = family.abscissa(0.5 * (a + b))
        else:
            ab = family.abscissa(0.5 * (a + b))
        bands.append((float(a), float(b), bool(ab < 0.0)))
    return StableSet(k_range=(lo, hi), crossings=cr, bands=tuple(bands),
                     reference_abscissa=res.abscissa, seconds=time.perf_counter() - t0)


@dataclass(frozen=True)
class Judgement:
    """The exact verdict and the worst real part of one family, from one eigendecomposition.

    Attributes
    ----------
    stable : bool
        ``A(k)`` is Hurwitz at every ``k`` of the closed interval (exact).
    worst_real_part : float
        Largest real part of the eigenvalues over the interval (1/s), a lower bound from the
        coarse grid refined at its maximum (:func:`worst_real_part`); negative iff ``stable``.
    worst_gain : float
        Gain where it was found (-).
    reference_abscissa : float
        Largest real part at ``kmax`` (1/s).
    """

    stable: bool
    worst_real_part: float
    worst_gain: float
    reference_abscissa: float


@jit(numpy_errors=True)
def _inv(z):  # type: ignore[no-untyped-def]
    """``1 / z`` by real arithmetic (inf or nan at 0, no exception)."""
    q = z.real * z.real + z.imag * z.imag
    return complex(z.real / q, -z.imag / q)


@jit(numpy_errors=True)
def _aberth(mu, rho, z0, tol, max_iter):  # type: ignore[no-untyped-def]
    """All roots of ``prod_j (z - mu_j) (1 - sum_j rho_j / (z - mu_j))`` by Ehrlich-Aberth
    sweeps from ``z0``; returns ``(roots, sweeps)``, sweeps -1 if not converged."""
    n = mu.shape[0]
    z = z0.copy()
    done = np.zeros(n, np.bool_)
    for sweep in range(max_iter):
        converged = True
        for i in range(n):
            if done[i]:
                continue
            zr = z[i].real
            zi = z[i].imag
            s0 = 0j
            f = 1.0 + 0j
            fp = 0j
            rep = 0j
            hit = False
            for j in range(n):
                dr = zr - mu[j].real
                di = zi - mu[j].imag
                if dr == 0.0 and di == 0.0:  # landed on a pole: a mode with rho_j ~ 0
                    hit = True
                    break
                q = 1.0 / (dr * dr + di * di)
                t = complex(dr * q, -di * q)
                s0 += t
                rt = rho[j] * t
                f -= rt
                fp += rt * t
                if j != i:
                    dr = zr - z[j].real
                    di = zi - z[j].imag
                    q = 1.0 / (dr * dr + di * di)
                    rep += complex(dr * q, -di * q)
            if hit:  # the root is mu_j to rounding (the trace checks judge the whole set)
                done[i] = True
                continue
            # p / p' with p'/p = sum 1/(z - mu) + f'/f; a zero divisor gives inf or nan (not
            # an exception: numba's complex division raises), so the set fails its checks
            newton = _inv(s0 + fp * _inv(f))
            step = newton * _inv(1.0 - newton * rep)
            zn = z[i] - step
            z[i] = zn
            if abs(step) <= tol * abs(zn):
                done[i] = True
            else:
                converged = False
        if converged:
            return z, sweep + 1
    return z, -1


@jit(numpy_errors=True)
def _secular(mu, rho, z0, t1, t2, tol, max_iter, spectrum_rtol):  # type: ignore[no-untyped-def]
    """The checked secular spectrum: ``(roots, ok)``.

    A start on a pole (a mode the rank-one term does not move: ``rho_j = 0``) is nudged off
    it, the roots are the Ehrlich-Aberth iteration's (:func:`_aberth`), and ``ok`` says that
    every root converged, is finite and the set reproduces ``trace A(k) = t1`` and
    ``trace A(k)^2 = t2`` to ``spectrum_rtol`` (relative to the sums of ``|z|`` and
    ``|z|^2``)."""
    n = mu.shape[0]
    z = z0.copy()
    for i in range(n):
        for j in range(n):
            if z[i] == mu[j]:
                z[i] = z[i] * (1.0 + 1e-9) + 1e-9
                break
    z, sweeps = _aberth(mu, rho, z, tol, max_iter)
    if sweeps <= 0:
        return z, False
    s1 = 0j
    s2 = 0j
    m1 = 0.0
    m2 = 0.0
    for i in range(n):
        zr = z[i].real
        zi = z[i].imag
        if not (math.isfinite(zr) and math.isfinite(zi)):
            return z, False
        s1 += z[i]
        s2 += z[i] * z[i]
        m1 += math.hypot(zr, zi)
        m2 += zr * zr + zi * zi
    e1 = abs(s1 - t1) / (m1 + abs(t1) + 1e-300)
    e2 = abs(s2 - t2) / (m2 + abs(t2) + 1e-300)
    return z, e1 <= spectrum_rtol and e2 <= spectrum_rtol


@dataclass(frozen=True)
class _Traces:
    """``trace A(k) = t1 + r(k).c`` and ``trace A(k)^2 = t2 + 2 r(k).(a0 c) + (r(k).c)^2``,
    with ``r(k).c = k**k4 c1 + k c2`` and ``r(k).(a0 c) = k**k4 d1 + k d2`` (the products of
    ``r1``, ``r2`` with ``c`` and ``a0 c`` taken once per family)."""

    t1: float
    t2: float
    c1: float
    c2: float
    d1: float
    d2: float

    @classmethod
    def of(cls, fam: FrozenGainFamily) -> _Traces:
        a0c = fam.a0 @ fam.c
        return cls(t1=float(fam.a0.trace()), t2=float((fam.a0 * fam.a0.T).sum()),
                   c1=float(fam.r1 @ fam.c), c2=float(fam.r2 @ fam.c),
                   d1=float(fam.r1 @ a0c), d2=float(fam.r2 @ a0c))

    def at(self, fam: FrozenGainFamily, k: float) -> tuple[float, float]:
        x = k**fam.k4
        rc = x * self.c1 + k * self.c2
        return self.t1 + rc, self.t2 + 2.0 * (x * self.d1 + k * self.d2) + rc * rc


def _spectrum(res: _Residues, fam: FrozenGainFamily, k: float,
              start: NDArray[np.complex128] | None, traces: _Traces
              ) -> NDArray[np.complex128]:
    """Eigenvalues of ``A(k)`` (1/s): secular roots (see the module), checked, or eigvals."""
    rho = (k**fam.k4 - res.xr) * res.rho1 + (k - res.kr) * res.rho2
    z0 = res.mu + rho if start is None else start
    t1, t2 = traces.at(fam, k)
    z, ok = _secular(res.mu, rho, z0, t1, t2, ABERTH_RTOL, ABERTH_MAX_ITER, SPECTRUM_RTOL)
    if ok:
        return z  # type: ignore[no-any-return]
    return np.linalg.eigvals(fam.a(k))


class _Abscissa:
    """Largest real part of ``A(k)`` at gains, by secular roots warm-started from the nearest
    gain solved (or by ``eigvals`` without residues). Local to one call: not shared."""

    def __init__(self, fam: FrozenGainFamily, res: _Residues | None) -> None:
        self.fam = fam
        self.res = res
        self.known: dict[float, NDArray[np.complex128]] = {}
        self.traces = _Traces.of(fam)
        if res is not None:
            self.known[res.kr] = res.mu

    def spectrum(self, k: float) -> NDArray[np.complex128]:
        if k in self.known:
            return self.known[k]
        if self.res is None:
            lam = np.linalg.eigvals(self.fam.a(k))
        else:
            near = min(self.known, key=lambda kk: abs(kk - k))
            start = None if near == self.res.kr else self.known[near]  # first order at kr
            lam = _spectrum(self.res, self.fam, k, start, self.traces)
        self.known[k] = lam
        return lam

    def __call__(self, k: float) -> float:
        return float(self.spectrum(float(k)).real.max())


def _worst(family: FrozenGainFamily, stable: bool, top: float | None, n_coarse: int,
           res: _Residues | None) -> tuple[float, float]:
    lo, hi = family.k_range
    grid = np.linspace(lo, hi, max(2, int(n_coarse)))
    if res is None:  # eigvals throughout, the coarse grid in one stacked call
        ab = _Abscissa(family, None)
        stack = family.a0[None] + np.einsum("i,kj->kij", family.c,
                                            np.stack([family.r(float(k)) for k in grid[:-1]]))
        for k, lam in zip(grid[:-1], np.linalg.eigvals(stack), strict=True):
            ab.known[float(k)] = lam
        vals = [ab(float(k)) for k in grid[:-1]]
        vals.append(ab(hi) if top is None else float(top))
    else:
        ab = _Abscissa(family, res)
        vals = [ab(float(k)) for k in grid[::-1]][::-1]  # walked down from the reference
        if top is not None:
            vals[-1] = float(top)
    i = int(np.argmax(vals))
    best_k, best = float(grid[i]), float(vals[i])
    refine = True
    if i in (0, grid.size - 1):  # at an end: refine only if the abscissa rises inwards
        step = REFINE_STEP * (hi - lo)
        inner = ab(best_k + step if i == 0 else best_k - step)
        refine = inner > best
    if refine:
        a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        opt = scipy.optimize.minimize_scalar(lambda k: -ab(float(k)),
                                             bounds=(a, b), method="bounded",
                                             options={"xatol": REFINE_STEP * (hi - lo),
                                                      "maxiter": REFINE_EVALUATIONS})
        if -float(opt.fun) > best:
            best, best_k = -float(opt.fun), float(opt.x)
    if stable and best >= 0.0 and res is not None:  # confirm on the matrices themselves
        return _worst(family, stable, top, n_coarse, None)
    if stable and best >= 0.0:
        raise ConvergenceError("the exact frozen-gain test and the sampled gains disagree",
                               {"k": best_k, "max_real": best})
    if not stable and best < 0.0:
        st = stable_set(family)
        for k_lo, k_hi, ok in st.bands:
            if not ok:
                km = 0.5 * (k_lo + k_hi)
                v = family.abscissa(km)
                if v > best:
                    best, best_k = v, km
        if best < 0.0:
            return 0.0, float(st.crossings[0][0]) if st.crossings else best_k
    return best, best_k


def worst_real_part(family: FrozenGainFamily, *, stable: bool | None = None,
                    top: float | None = None, n_coarse: int = COARSE_GAINS
                    ) -> tuple[float, float]:
    """Largest real part of the eigenvalues over the interval, from a coarse gain grid
    refined at its maximum (not exact: a lower bound of the true maximum).

    Every value is an eigenvalue of ``A(k)`` at a sampled gain, from ``numpy.linalg.eigvals``
    (:func:`judge` takes the spectra from the secular roots instead, see the module). Its sign
    is made to agree with the exact verdict (:func:`stable_everywhere`): if the loop is not
    Hurwitz everywhere and every sampled value is negative (a narrow unstable band that the
    grid misses, or an eigenvalue that touches the axis), the midpoints of the unstable bands
    of :func:`stable_set` are sampled too, and if all are still negative (a touching crossing)
    the value returned is 0.0.

    Parameters
    ----------
    family : FrozenGainFamily
    stable : bool, optional
        The exact verdict (computed if omitted).
    top : float, optional
        The largest real part at ``kmax`` (1/s), if already known.
    n_coarse : int
        Gains of the coarse grid (-), >= 2, ends included.

    Returns
    -------
    (float, float)
        The largest real part found (1/s) and the gain where it was found (-).

    Raises
    ------
    ConvergenceError
        The exact verdict says stable everywhere and a sampled gain is not Hurwitz (the two
        disagree: a numerical failure).
    """
    if stable is None:
        stable, top = stable_everywhere(family)
    return _worst(family, stable, top, n_coarse, None)


def judge(family: FrozenGainFamily, *, n_coarse: int = COARSE_GAINS) -> Judgement:
    """The exact verdict (:func:`stable_everywhere`) and the worst real part
    (:func:`worst_real_part`) from one eigendecomposition of ``A(kmax)``.

    The spectra of the coarse grid and of its refinement are the secular roots of the module
    (each checked against the traces of ``A(k)``, else ``eigvals``), so the values agree with
    :func:`worst_real_part` to rounding.

    Parameters
    ----------
    family : FrozenGainFamily
    n_coarse : int
        Gains of the coarse grid (-), >= 2, ends included.

    Returns
    -------
    Judgement

    Raises
    ------
    ConvergenceError
        A defective or singular reference when ``A(kmax)`` is Hurwitz (the exact test needs
        it), a crossing search that did not converge, or a disagreement of the exact verdict
        and a sampled gain.
    """
    return _judge(family, _residue_stack((family,))[0], n_coarse)


def judge_many(families: Sequence[FrozenGainFamily], *, n_coarse: int = COARSE_GAINS
               ) -> tuple[Judgement, ...]:
    """:func:`judge` of several families (the study's points), the same values.

    The eigendecompositions of the references ``A(kmax)`` and the linear solves of the
    residues are stacked into one LAPACK call each over the families of one order (the same
    routine on each matrix, so each value equals that of :func:`judge` on its family alone);
    the rest is per family.

    Parameters
    ----------
    families : sequence of FrozenGainFamily
    n_coarse : int
        Gains of the coarse grid (-), >= 2, ends included.

    Returns
    -------
    tuple of Judgement
        One per family, in order.

    Raises
    ------
    ConvergenceError
        As :func:`judge`, for the first family where it raises.
    """
    fams = tuple(families)
    return tuple(_judge(f, r, n_coarse)
                 for f, r in zip(fams, _residue_stack(fams), strict=True))


def _judge(family: FrozenGainFamily, checked: _Residues | ConvergenceError,
           n_coarse: int) -> Judgement:
    res: _Residues | None
    if isinstance(checked, ConvergenceError):
        top = family.abscissa(family.k_range[1])
        if top < 0.0:
            raise checked
        res = None  # unstable at kmax: the verdict needs no residues, the grid uses eigvals
    else:
        res = checked
        top = res.abscissa
    if top >= 0.0:
        stable = False
    else:
        assert res is not None
        stable = not _real_crossings(res, family) and not _oscillatory_crossings(
            res, family, first=True)
    best, best_k = _worst(family, stable, top, n_coarse, res)
    return Judgement(stable=stable, worst_real_part=best, worst_gain=best_k,
                     reference_abscissa=top)
