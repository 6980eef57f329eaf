"""Nonlinear simulation of the fuzzy closed loop: classical RK4, compiled with Numba.

:func:`simulate_batch` integrates ``z' = A(Kfuzz(z)) z`` with
``A(k) = A0 + K2 k M2 + K1 k**K4 M4`` (:class:`.loop.AffineLoop`) by the classical
fourth-order Runge-Kutta method at a fixed step of at most :data:`RK4_MAX_STEP_S`, batched over
the loops, and evaluates ``Kfuzz`` with the exact compiled Mamdani kernel
(:func:`gncbench.fuzzy.eval_point2_ws`, the same closed-form centroid as
:meth:`gncbench.fuzzy.FuzzySystem.evaluate`) at every stage of every step
(:class:`.fuzzy.KfuzzSurface`): four kernel evaluations per step, no lookup table, no
tabulated transition matrices. It is checked in the tests against
:func:`scipy.integrate.solve_ivp` (DOP853) on :func:`.loop.nonlinear_rhs` calling the
Python engine, and at a frozen gain (:class:`.fuzzy.ConstantKfuzz`) against the exact matrix
exponential.

Hand-written (rather than :func:`scipy.integrate.solve_ivp` or a Python loop) because the
24-point sweep needs about a million right-hand-side evaluations: at the 50-100 microseconds
of a Python call of the engine that is minutes, here it is about a second. The matrices enter
exactly: ``A0`` dense, ``M2`` and ``M4`` by their nonzero columns only (two each: they are
rank one).

Gust noise (when the loop has a gust filter): the increments of the exact discretisation of the
filter over each record interval (one draw per interval, :func:`gust_noise`) are added to the
filter states at the end of each interval, and the RK4 substeps integrate the deterministic
flow in between.

Numba compiles the loop (:func:`simulate_compiled`) on first use and caches the machine code on
disk (``cache=True``; the cache is keyed on this file, so an edit of the engine's kernel alone
needs the cache cleared, Numba's documented limitation for functions called across files).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gncbench._validate import check_int, check_positive
from gncbench.errors import InputError
from gncbench.flutter.analysis.simulate import exact_noise_discretisation
from gncbench.flutter.controllers.fuzzy.controller import (
    ConstantKfuzz,
    FuzzyController,
    KfuzzSurface,
)
from gncbench.flutter.controllers.fuzzy.loop import AffineLoop
from gncbench.fuzzy import eval_point2_ws, jit, make_workspace

__all__ = [
    "KFUZZ_CONSTANT",
    "KFUZZ_KERNEL",
    "RK4_MAX_STEP_S",
    "SimulationBatch",
    "gust_noise",
    "rk4_substeps",
    "simulate_batch",
    "simulate_compiled",
]

RK4_MAX_STEP_S: float = 1e-3
"""Largest step of the classical RK4 integrator (s). The fastest closed-loop eigenvalues are
those of the aerodynamic lag states, near -790 1/s at max q, so ``|h lambda| <= 0.8``, inside
RK4's stability interval (2.78 on the real axis). Where ``Kfuzz`` switches across its range
faster than one step (the shipped tuning saturates its ``x2hat`` sets at 2e-5 rad, so each zero
crossing of the pitch estimate switches it within about 0.1 ms), the fixed step does not
resolve the switching and the error is set by it, not by the fourth order: the accuracy
against a tight-tolerance ODE solution is measured in the tests."""
KFUZZ_KERNEL: int = 0
"""Mode code: Kfuzz from the packed Mamdani system (``idata``, ``fdata``)."""
KFUZZ_CONSTANT: int = 1
"""Mode code: Kfuzz frozen at ``k_const`` (the frozen-gain linear loop)."""


@dataclass(frozen=True)
class SimulationBatch:
    """Nonlinear responses of a batch of closed loops, sampled every ``dt``.

    Attributes
    ----------
    t : ndarray, shape (nt,)
        Time (s).
    y : ndarray, shape (batch, 5, nt)
        ``h`` (m), ``theta`` (rad), ``delta`` (rad), ``deltadot`` (rad/s), ``u`` (rad).
    kfuzz : ndarray, shape (batch, nt)
        ``Kfuzz`` at the samples (-).
    z_final : ndarray, shape (batch, n)
        Final states.
    z : ndarray, shape (batch, nt, n), optional
        The states at the samples (only with ``record_states=True``).
    diagnostics : dict
        ``method``, ``step_s`` (the RK4 step), ``substeps`` (per sample interval),
        ``kfuzz_evaluations`` (kernel calls, all loops), ``loop_seconds`` (compiled loop).
    """

    t: NDArray[np.float64]
    y: NDArray[np.float64]
    kfuzz: NDArray[np.float64]
    z_final: NDArray[np.float64]
    z: NDArray[np.float64] | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)


def rk4_substeps(dt_s: float, max_step_s: float = RK4_MAX_STEP_S) -> int:
    """RK4 steps per sample interval ``dt_s``: the fewest with a step <= ``max_step_s``.

    Parameters
    ----------
    dt_s : float
        Sample interval (s), > 0.
    max_step_s : float
        Largest RK4 step (s), > 0.

    Returns
    -------
    int
        ``ceil(dt_s / max_step_s)`` (-), at least 1 (a ratio within 1e-12 of an integer is
        rounded down).
    """
    dt = check_positive("dt_s", dt_s)
    hmax = check_positive("max_step_s", max_step_s)
    return max(1, math.ceil(dt / hmax * (1.0 - 1e-12)))


def gust_noise(
    loops: Sequence[AffineLoop], noise_seed: Sequence[Any], dt_s: float, n_steps: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Seeded gust-filter realisation: stationary initial states and per-interval increments.

    For each loop, with the filter ``xf' = Af xf + bf w`` (unit white noise ``w``), its
    stationary covariance ``X`` (Lyapunov) and ``Phi = expm(Af dt)``: the initial filter state
    is ``chol(X) n0`` and the increment added after interval ``j`` is ``chol(Q_d) n_j`` with
    ``Q_d = X - Phi X Phi'`` (the exact discretisation of the filter over ``dt``), all normals
    from ``numpy.random.default_rng(noise_seed[b])`` in that order.

    Parameters
    ----------
    loops : sequence of AffineLoop
        The closed loops (batch), each with the same number ``ng`` of gust-filter states,
        the last ``ng`` of its state.
    noise_seed : sequence
        One seed for :func:`numpy.random.default_rng` per loop.
    dt_s : float
        Sample interval (s), > 0.
    n_steps : int
        Number of sample intervals (-).

    Returns
    -------
    x0 : ndarray, shape (batch, ng)
        Initial filter states (filter-state units).
    increments : ndarray, shape (batch, n_steps, ng)
        Increments (filter-state units).
    """
    dt = check_positive("dt_s", dt_s)
    if len(noise_seed) != len(loops):
        raise InputError("noise_seed", len(noise_seed), f"one seed per loop ({len(loops)})")
    ng = loops[0].n_gust
    x0 = np.zeros((len(loops), ng))
    inc = np.empty((len(loops), n_steps, ng))
    for b, lp in enumerate(loops):
        n = lp.a0.shape[0]
        af = lp.a0[n - ng:, n - ng:]
        bf = lp.b_noise[n - ng:]
        disc = exact_noise_discretisation(af, bf, dt)
        rng = np.random.default_rng(noise_seed[b])
        x0[b] = np.linalg.cholesky(disc.x_stationary) @ rng.standard_normal(ng)
        inc[b] = rng.standard_normal((n_steps, ng)) @ np.linalg.cholesky(disc.q_d).T
    return x0, inc


def _column_form(loops: Sequence[AffineLoop]
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64],
                            NDArray[np.float64], NDArray[np.int64]]:
    """``A0`` and the nonzero columns of ``M2``, ``M4`` (union over the loops), as rows."""
    a0 = np.ascontiguousarray(np.array([lp.a0 for lp in loops]))

    def cols(name: str) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        ms = [getattr(lp, name) for lp in loops]
        idx = np.nonzero(np.any([np.any(m != 0, axis=0) for m in ms], axis=0))[0]
        return (np.ascontiguousarray(np.array([m[:, idx].T for m in ms])),
                idx.astype(np.int64))

    m2t, c2 = cols("m2")
    m4t, c4 = cols("m4")
    return a0, m2t, c2, m4t, c4


def _kfuzz_mode(kfuzz: Any) -> tuple[int, float, NDArray[np.int64], NDArray[np.float64]]:
    if isinstance(kfuzz, KfuzzSurface):
        return KFUZZ_KERNEL, 0.0, kfuzz.idata, kfuzz.fdata
    if isinstance(kfuzz, ConstantKfuzz):
        # unused by the constant mode: fresh (writable, like the surface's) placeholders
        return KFUZZ_CONSTANT, kfuzz.value, np.zeros(64, dtype=np.int64), np.zeros(1)
    raise InputError("ctrl.kfuzz", type(kfuzz).__name__,
                     "a KfuzzSurface or a ConstantKfuzz",
                     "the compiled simulation evaluates only the packed Mamdani kernel")


def simulate_batch(
    loops: Sequence[AffineLoop],
    ctrl: FuzzyController,
    z0: ArrayLike,
    *,
    dt_s: float,
    n_steps: int,
    noise_seed: Sequence[Any] | None = None,
    record_from: int = 0,
    max_step_s: float = RK4_MAX_STEP_S,
    record_states: bool = False,
) -> SimulationBatch:
    """Simulate the nonlinear closed loops (compiled classical RK4, exact Kfuzz per stage).

    ``z' = A(Kfuzz(z)) z`` is integrated with the classical Runge-Kutta method at the step
    ``dt_s / rk4_substeps(dt_s, max_step_s)``; ``Kfuzz`` comes from the compiled Mamdani
    kernel at every stage (:func:`simulate_compiled`). With ``noise_seed`` (one seed per loop, so a
    loop's realisation does not depend on the batch), loops with a gust filter start from the
    filter's stationary distribution and get the increments of :func:`gust_noise` added to
    the filter states after each interval ``dt_s``.

    Parameters
    ----------
    loops : sequence of AffineLoop
        Closed loops of equal state dimension.
    ctrl : FuzzyController
        Its ``kfuzz`` must be a :class:`KfuzzSurface` or a :class:`ConstantKfuzz`.
    z0 : array_like, shape (n,) or (batch, n)
        Initial states.
    dt_s : float
        Sampling interval (s) (and the interval of the gust increments).
    n_steps : int
        Number of intervals (the record has ``n_steps + 1 - record_from`` samples).
    noise_seed : sequence, optional
        Per loop, a seed of :func:`numpy.random.default_rng` for the gust noise.
    record_from : int
        First interval recorded (a burn-in before it is discarded).
    max_step_s : float
        Largest RK4 step (s); default :data:`RK4_MAX_STEP_S`.
    record_states : bool
        Also return the states at the samples.

    Returns
    -------
    SimulationBatch
    """
    dt = check_positive("dt_s", dt_s)
    n_steps = check_int("n_steps", n_steps, 1)
    record_from = check_int("record_from", record_from, 0, n_steps)
    substeps = rk4_substeps(dt, max_step_s)
    if not loops:
        raise InputError("loops", 0, "at least one AffineLoop")
    n = loops[0].a0.shape[0]
    if any(lp.a0.shape[0] != n or lp.n_gust != loops[0].n_gust for lp in loops):
        raise InputError("loops", "mixed state dimensions", "loops of equal dimension")
    mode, k_const, idata, fdata = _kfuzz_mode(ctrl.kfuzz)
    nb = len(loops)
    try:
        z = np.array(np.broadcast_to(np.asarray(z0, float), (nb, n)))
    except ValueError:
        raise InputError("z0", np.shape(z0), f"shape ({n},) or ({nb}, {n})") from None
    if any(lp.gains != ctrl.gains for lp in loops):
        raise InputError("loops", "built with other gains",
                         "loops built by affine_closed_loop with this controller's gains")
    ng = loops[0].n_gust
    if noise_seed is not None and ng == 0:
        raise InputError("noise_seed", noise_seed,
                         "None for loops without a gust filter (affine_closed_loop(gust=...))")
    noise = np.zeros((nb, 0, max(ng, 1)))
    if noise_seed is not None and ng > 0:
        xg, noise = gust_noise(loops, noise_seed, dt, n_steps)
        z[:, n - ng:] = xg
    a0, m2t, c2, m4t, c4 = _column_form(loops)
    c_all = np.ascontiguousarray(np.array([np.stack(lp.c_out) for lp in loops]))
    nrec = n_steps + 1 - record_from
    ys = np.empty((nb, c_all.shape[2], nrec))
    ks = np.empty((nb, nrec))
    zs = np.empty((nb, nrec if record_states else 0, n))
    g = ctrl.gains
    t0 = time.perf_counter()
    n_eval = simulate_compiled(
        a0, m2t, c2, m4t, c4, c_all, z, loops[0].index_x2hat, loops[0].index_x4hat,
        g.k1, g.k2, g.k4, mode, k_const, idata, fdata, dt / substeps, substeps, n_steps,
        record_from, noise, n - ng, ys, ks, zs)
    secs = time.perf_counter() - t0
    t = (np.arange(nrec) + record_from) * dt
    return SimulationBatch(
        t=t, y=ys, kfuzz=ks, z_final=z, z=zs if record_states else None,
        diagnostics={"method": "classical RK4, exact compiled Mamdani kernel per stage",
                     "step_s": dt / substeps, "substeps": substeps,
                     "kfuzz_evaluations": int(n_eval) if mode == KFUZZ_KERNEL else 0,
                     "rhs_evaluations": int(n_eval), "loop_seconds": secs})


# --------------------------------------------------------------------------- compiled loop


@jit
def _kfuzz(x2, x4, mode, k_const, idata, fdata, fws, iws):  # type: ignore[no-untyped-def]
    if mode == KFUZZ_CONSTANT:
        return k_const
    if x2 != x2 or x4 != x4:  # NaN state (a diverged loop): propagate, do not raise
        return math.nan
    return eval_point2_ws(x2, x4, idata, fdata, fws, iws)


@jit(fastmath=True)  # the row sums vectorise (about 3x faster), rounding-level changes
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


@jit(fastmath=True)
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
    # (element loops, not slice assignments: Numba's broadcasting assignment compiles its
    # shape-mismatch message formatting, about half of this function's first compile)
    for b in range(nb):
        for i in range(n):
            z[i] = z0[b, i]
            for j in range(n):
                a0_b[i, j] = a0[b, i, j]
            for c in range(m2_b.shape[0]):
                m2_b[c, i] = m2t[b, c, i]
            for c in range(m4_b.shape[0]):
                m4_b[c, i] = m4t[b, c, i]
            for o in range(n_out):
                for r in range(3):
                    c_b[r, o, i] = c_out[b, r, o, i]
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
        for j in range(n):
            z0[b, j] = z[j]
    return n_eval
