"""Canonical equations of the geodesic problem, Eqs. (8)-(10) of the note, as derived.

The note minimises J, Eq. (6), subject to the transformed libration equation (5) with the
vakonomic Lagrangian (7). Eliminating the multipliers through the momenta (8) and taking the
Legendre transform (9) gives, with the control ``v = l'`` (derivative with respect to tau)::

    A   = p_l - 2 p_p - p_p p / l            (so that l' = l A and the real-time rate l_dot = A)
    H*  = p_q p - (3/2) p_p l^2 sin 2q - (1/2) l p^2 + (1/2) l A^2 + p_t l

where ``p_t`` is the costate of the real time t* (zero for the note's problem, a constant
unknown for the true fixed-duration optimum, see :mod:`gncbench.tether.geodesic`). The
canonical equations are::

    q'   =  p                                                       (10a)
    p'   = -(3/2) l^2 sin 2q - (2 l + p) A                          (10b, corrected)
    l'   =  l A                                                     (10c)
    t*'  =  l                                                       (Eq. 4)
    p_q' =  3 p_p l^2 cos 2q                                        (10d)
    p_p' = -p_q + l p + p_p A                                       (10e)
    p_l' =  3 p_p l sin 2q + p^2/2 - (p_l - 2 p_p)^2/2 + (p_p p / l)^2/2 - p_t   (10f)

The printed (10b) has ``-2 p_l`` where the derivation gives ``-2 l p_l``, and the printed (8)
has ``+ 2`` where the derivation gives ``+ 2 lambda_2`` in ``p_l``; everything else agrees
(``docs/tether.md``; the sympy test ``tests/tether/test_tether_hamiltonian.py`` derives the
system from (5)-(7) and checks these functions and their Jacobians against it).

Why hand-written: ``scipy.integrate.solve_bvp`` accepts analytic Jacobians, and with finite
differences it spends most of its time differencing; the closed-form Jacobians below make the
boundary-value solve many times faster (``benchmarks/bench_tether.py``). All functions are
vectorised over the last axis (the mesh) and free of side effects.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "N_STATE",
    "STATE_NAMES",
    "canonical_jacobian",
    "canonical_rhs",
    "canonical_rhs_and_jacobian",
    "control_rate",
    "hamiltonian",
    "hamiltonian_gradient",
    "length_acceleration",
]

FloatArray = NDArray[np.float64]

STATE_NAMES: tuple[str, ...] = ("q", "p", "l", "t_star", "p_q", "p_p", "p_l")
"""Order of the state vector: libration q [rad], p = q' [rad per unit tau], length l [length
unit], real time t* = Omega t [-], and the costates of q, p, l."""
N_STATE: int = len(STATE_NAMES)


def control_rate(y: FloatArray) -> FloatArray:
    """Optimal ``A = p_l - 2 p_p - p_p p / l``: the real-time length rate ``dl/dt*``.

    Parameters
    ----------
    y : ndarray, shape (7,) or (7, m)
        State in the order of :data:`STATE_NAMES` (units as listed there).

    Returns
    -------
    ndarray
        ``dl/dt*`` in length units per unit normalised time (``l' = l A`` in tau).
    """
    p, l_, pp, pl = y[1], y[2], y[5], y[6]
    return pl - 2.0 * pp - pp * p / l_


def _rate(y: FloatArray, p_t: float) -> tuple[FloatArray, tuple[FloatArray, ...]]:
    """The rate of :func:`canonical_rhs` and its shared subexpressions
    ``(sin 2q, cos 2q, b = p_l - 2 p_p, g = p_p p / l, A = b - g, l^2)``, which the Jacobian
    reuses (one definition, so the two cannot drift apart)."""
    q, p, l_, _t, pq, pp, pl = y
    q2 = 2.0 * q
    s2, c2 = np.sin(q2), np.cos(q2)
    b = pl - 2.0 * pp
    g = pp * p / l_
    a = b - g
    l2 = l_ * l_
    pp3 = 3.0 * pp
    out = np.empty_like(y, dtype=float)  # rows written in place: this runs ~20 times a solve
    out[0] = p
    out[1] = -1.5 * l2 * s2 - (2.0 * l_ + p) * a
    out[2] = l_ * a
    out[3] = l_
    out[4] = pp3 * l2 * c2
    out[5] = l_ * p - pq + pp * a
    out[6] = pp3 * l_ * s2 + 0.5 * (p * p - b * b + g * g)
    if p_t != 0.0:  # (x - 0.0 is x: the subtraction only changes something otherwise)
        out[6] -= p_t
    return out, (s2, c2, b, g, a, l2)


def canonical_rhs(y: FloatArray, p_t: float = 0.0) -> FloatArray:
    """Right-hand side ``dy/dtau`` of the canonical equations (10) plus ``t*' = l`` (Eq. 4).

    Parameters
    ----------
    y : ndarray, shape (7,) or (7, m)
        State in the order of :data:`STATE_NAMES` (units as listed there).
    p_t : float
        Costate of t* (constant) [L^2 in the length unit of ``y``]; 0 for the note's problem.

    Returns
    -------
    ndarray, same shape as ``y``
        Derivatives with respect to tau [units of each component of ``y`` per unit tau].
    """
    return _rate(y, p_t)[0]


def canonical_jacobian(y: FloatArray) -> FloatArray:
    """Analytic Jacobian ``d(dy/dtau)/dy`` of :func:`canonical_rhs`.

    It does not depend on ``p_t`` (which enters additively in ``p_l'``, derivative -1).

    Parameters
    ----------
    y : ndarray, shape (7,) or (7, m)
        State in the order of :data:`STATE_NAMES` (units as listed there).

    Returns
    -------
    ndarray, shape (7, 7) or (7, 7, m)
        ``J[i, j] = d f_i / d y_j`` [units of ``f_i`` over units of ``y_j``].
    """
    return canonical_rhs_and_jacobian(y)[1]


def canonical_rhs_and_jacobian(y: FloatArray, p_t: float = 0.0) -> tuple[FloatArray, FloatArray]:
    """:func:`canonical_rhs` and :func:`canonical_jacobian` at once, sharing subexpressions.

    A Newton factorisation needs both (the rate is the derivative with respect to the
    parameter tau_f); computed together they cost about a third less than apart (measured).
    The rate is bitwise the one of :func:`canonical_rhs`.

    Parameters
    ----------
    y : ndarray, shape (7,) or (7, m)
        State in the order of :data:`STATE_NAMES` (units as listed there).
    p_t : float
        Costate of t* [L^2 in the length unit of ``y``] (enters only the rate).

    Returns
    -------
    f : ndarray, same shape as ``y``
        Derivatives with respect to tau [units of each component of ``y`` per unit tau].
    jac : ndarray, shape (7, 7) or (7, 7, m)
        ``jac[i, j] = d f_i / d y_j`` [units of ``f_i`` over units of ``y_j``].
    """
    f, (s2, c2, b, g, a, l2) = _rate(y, p_t)
    q, p, l_, _t, _pq, pp, _pl = y
    # partial derivatives of A = b - g: dA/dp, dA/dl, dA/dp_p
    inv_l = 1.0 / l_
    a_p = -pp * inv_l
    a_l = pp * p * inv_l * inv_l
    a_pp = -2.0 - p * inv_l
    w = 2.0 * l_ + p
    jac = np.zeros((7, 7, *np.shape(q)))
    # q' = p
    jac[0, 1] = 1.0
    # p' = -1.5 l^2 sin2q - (2l + p) A
    jac[1, 0] = -3.0 * l2 * c2
    jac[1, 1] = -a - w * a_p
    jac[1, 2] = -3.0 * l_ * s2 - 2.0 * a - w * a_l
    jac[1, 5] = -w * a_pp
    jac[1, 6] = -w
    # l' = l A
    jac[2, 1] = l_ * a_p
    jac[2, 2] = a + l_ * a_l
    jac[2, 5] = l_ * a_pp
    jac[2, 6] = l_
    # t*' = l
    jac[3, 2] = 1.0
    # p_q' = 3 p_p l^2 cos2q
    pp_l = pp * l_
    jac[4, 0] = -6.0 * pp_l * l_ * s2
    jac[4, 2] = 6.0 * pp_l * c2
    jac[4, 5] = 3.0 * l2 * c2
    # p_p' = -p_q + l p + p_p A
    jac[5, 1] = l_ + pp * a_p
    jac[5, 2] = p + pp * a_l
    jac[5, 4] = -1.0
    jac[5, 5] = a + pp * a_pp
    jac[5, 6] = pp
    # p_l' = 3 p_p l sin2q + p^2/2 - b^2/2 + (p_p p / l)^2 / 2 - p_t
    jac[6, 0] = 6.0 * pp_l * c2
    jac[6, 1] = p - g * a_p  # p + p_p^2 p / l^2
    jac[6, 2] = 3.0 * pp * s2 - g * g * inv_l  # ... - p_p^2 p^2 / l^3
    jac[6, 5] = 3.0 * l_ * s2 + 2.0 * b + g * p * inv_l  # ... + p_p p^2 / l^2
    jac[6, 6] = -b
    return f, jac


def hamiltonian(y: FloatArray, p_t: float = 0.0) -> FloatArray:
    """Hamilton function H*, Eq. (9), maximised over the control, plus ``p_t l``.

    Constant along every solution of :func:`canonical_rhs` (the system is autonomous in tau);
    zero on the true fixed-duration optimum (free tau_f).

    Parameters
    ----------
    y : ndarray, shape (7,) or (7, m)
        State in the order of :data:`STATE_NAMES` (units as listed there).
    p_t : float
        Costate of t* [L^2 in the length unit of ``y``].

    Returns
    -------
    ndarray
        H* in units of J per unit tau.
    """
    q, p, l_, _t, pq, pp, _pl = y
    a = control_rate(y)
    return (
        pq * p - 1.5 * pp * l_**2 * np.sin(2.0 * q) - 0.5 * l_ * p**2 + 0.5 * l_ * a**2 + p_t * l_
    )


def hamiltonian_gradient(y: FloatArray, p_t: float = 0.0) -> FloatArray:
    """Gradient ``dH*/dy`` of :func:`hamiltonian` with respect to the state.

    By the canonical equations, ``dH/d(q, p, l) = -(p_q', p_p', p_l')`` and
    ``dH/d(p_q, p_p, p_l) = (q', p', l')``; ``dH/dt* = 0``.

    Parameters
    ----------
    y : ndarray, shape (7,) or (7, m)
        State in the order of :data:`STATE_NAMES` (units as listed there).
    p_t : float
        Costate of t* [L^2 in the length unit of ``y``].

    Returns
    -------
    ndarray, same shape as ``y``
        ``dH*/dy_j`` in the order of :data:`STATE_NAMES` [units of H* over units of ``y_j``].
    """
    f = canonical_rhs(y, p_t)
    return np.array([-f[4], -f[5], -f[6], np.zeros_like(f[0]), f[0], f[1], f[2]])


def length_acceleration(y: FloatArray, p_t: float = 0.0) -> FloatArray:
    """Real-time length acceleration ``d^2 l / dt*^2 = (dA/dtau) / l`` on a solution.

    Parameters
    ----------
    y : ndarray, shape (7,) or (7, m)
        State in the order of :data:`STATE_NAMES` (any length unit L).
    p_t : float
        Costate of t* [L^2 in the length unit of ``y``] (enters ``p_l'``).

    Returns
    -------
    ndarray
        ``l_ddot`` [L per unit t*^2].
    """
    p, l_, pp = y[1], y[2], y[5]
    f = canonical_rhs(y, p_t)
    da = f[6] - 2.0 * f[5] - (f[5] * p + pp * f[1]) / l_ + pp * p * f[2] / l_**2
    return da / l_
