"""Reduced-order flutter-suppression controller by balanced truncation.

The LQG compensator of an open-loop unstable plant is often itself unstable, and balanced
truncation is only defined for the stable part of a system. The controller is therefore split
into ``K = K_s + K_u`` (Hsu and Hou, "Reducing unstable linear control systems via real Schur
transformation", Electron. Lett. 27, 1991: an ordered real Schur form and a Sylvester equation
to decouple the blocks). The unstable part is kept exactly and the stable part is truncated in
its balanced realisation (Moore, IEEE TAC 26, 1981) by :func:`control.balred` (SLICOT
``AB09AD``, square-root method). The split is written here, rather than passing the unstable
controller to :func:`control.balred` (which calls ``AB09MD``), so that the Hankel singular
values of the stable part, the number of unstable modes and the error bound are returned and
checked; the tests compare both routes. The truncation error obeys
``||K - K_r||_inf <= 2 (sigma_{r_s+1} + ... + sigma_{n_s})`` on the stable part (Glover,
Int. J. Control 39, 1984; Enns, 1984).

An alternative from the controller-reduction literature, :func:`lqg_balanced_reduction`,
truncates the LQG compensator in the coordinates that balance the two Riccati solutions
(Jonckheere and Silverman, IEEE TAC 28, 1983, "LQG balancing"); it needs no stability of the
controller and weighs states by their closed-loop (regulator and filter) importance. It is
hand-written (python-control has no LQG balancing), by the square-root method.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg

from gncbench._validate import check_int
from gncbench.errors import InputError
from gncbench.flutter._control import python_control
from gncbench.flutter.controllers.lqg import LinearController, LqgDesign
from gncbench.flutter.stability import is_stable

if TYPE_CHECKING:  # python-control imports matplotlib; imported in the functions
    import control

__all__ = [
    "MINIMAL_ORDER_TOL",
    "LqgBalancedController",
    "ReducedController",
    "StableUnstableSplit",
    "balanced_reduction",
    "hankel_singular_values",
    "lqg_balanced_reduction",
    "minimal_order",
    "smallest_stabilising_order",
    "stable_unstable_split",
]

@dataclass(frozen=True)
class StableUnstableSplit:
    """Additive decomposition ``K(s) = K_s(s) + K_u(s) + D``.

    Attributes
    ----------
    stable, unstable : control.StateSpace
        Strictly proper parts with all poles in the open left half plane, resp. the rest.
    d : ndarray
        Direct feed-through of the original system.
    sylvester_residual : float
        Relative residual of the decoupling Sylvester equation.
    """

    stable: control.StateSpace
    unstable: control.StateSpace
    d: np.ndarray
    sylvester_residual: float


@dataclass(frozen=True)
class ReducedController:
    """A reduced-order controller and the data that justify it.

    Attributes
    ----------
    controller : LinearController
        The reduced controller ``u = K_r(s) y``.
    full_order : int
        Order of the controller it was reduced from.
    n_unstable : int
        Unstable modes of the full controller, kept exactly.
    hankel_singular_values : ndarray
        Hankel singular values of the stable part, descending (units of the controller gain,
        rad per m/s^2).
    error_bound : float
        ``2 * sum`` of the discarded Hankel singular values: bound on ``||K - K_r||_inf``.
    """

    controller: LinearController
    full_order: int
    n_unstable: int
    hankel_singular_values: np.ndarray
    error_bound: float


def stable_unstable_split(sys: control.StateSpace) -> StableUnstableSplit:
    """Split ``sys`` into its stable and unstable (incl. marginal) additive parts.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system.

    Returns
    -------
    StableUnstableSplit

    Examples
    --------
    >>> import control
    >>> g = control.ss([[-1.0, 0.0], [0.0, 2.0]], [[1.0], [1.0]], [[1.0, 1.0]], [[0.0]])
    >>> sp = stable_unstable_split(g)
    >>> sp.stable.nstates, sp.unstable.nstates
    (1, 1)
    """
    control = python_control()
    a = np.asarray(sys.A, float)
    b = np.asarray(sys.B, float)
    c = np.asarray(sys.C, float)
    d = np.asarray(sys.D, float)
    n = a.shape[0]

    if n == 0:
        empty = control.ss(np.zeros((0, 0)), np.zeros((0, b.shape[1])),
                           np.zeros((c.shape[0], 0)), np.zeros_like(d))
        return StableUnstableSplit(empty, empty, d, 0.0)
    t, z, ns = scipy.linalg.schur(a, output="real", sort=lambda re, im: is_stable(re))
    a11, a12, a22 = t[:ns, :ns], t[:ns, ns:], t[ns:, ns:]
    # W = [[I, X], [0, I]] decouples the blocks when A11 X - X A22 + A12 = 0.
    x = scipy.linalg.solve_sylvester(a11, -a22, -a12) if 0 < ns < n else np.zeros((ns, n - ns))
    res = float(np.linalg.norm(a11 @ x - x @ a22 + a12)
                / max(1.0, np.linalg.norm(a12)))
    w = np.eye(n)
    w[:ns, ns:] = x
    winv = np.eye(n)
    winv[:ns, ns:] = -x
    bt = winv @ z.T @ b
    ct = c @ z @ w
    zero_d = np.zeros_like(d)
    stable = control.ss(a11, bt[:ns], ct[:, :ns], zero_d)
    unstable = control.ss(a22, bt[ns:], ct[:, ns:], zero_d)
    return StableUnstableSplit(stable, unstable, d, res)


MINIMAL_ORDER_TOL: float = 100.0
"""A Hankel singular value counts as non-zero above ``MINIMAL_ORDER_TOL * n * eps * sigma_1``:
SLICOT ``AB09AD``'s own default tolerance (``n eps sigma_1``) times a safety factor for the
round-off of the Gramians, so an order counted here is one SLICOT also keeps."""


def hankel_singular_values(sys: control.StateSpace) -> np.ndarray:
    """Hankel singular values of a stable continuous-time system, descending.

    Computed by the square-root method from the Cholesky factors of the Gramians,
    ``Wc = Rc' Rc`` and ``Wo = Ro' Ro`` (Hammarling's method, SLICOT ``SB03OD`` through
    :func:`control.gram`), as ``sigma = svd(Ro Rc')``: non-negative by construction and
    accurate to round-off of ``sigma_1`` also for a non-minimal system. The eigenvalues of the
    Gramian product (what :func:`control.hankel_singular_values` takes the square root of)
    are of round-off size and either sign there, and come back NaN.

    Parameters
    ----------
    sys : control.StateSpace
        Stable system (all poles in the open left half plane).

    Returns
    -------
    ndarray
        The ``n`` Hankel singular values (units of the system's gain), descending.
    """
    control = python_control()

    if int(sys.nstates) == 0:
        return np.zeros(0)
    rc = np.asarray(control.gram(sys, "cf"), float)
    ro = np.asarray(control.gram(sys, "of"), float)
    return np.linalg.svd(ro @ rc.T, compute_uv=False)


def minimal_order(hsv: np.ndarray) -> int:
    """Number of Hankel singular values above the tolerance of :data:`MINIMAL_ORDER_TOL`.

    Parameters
    ----------
    hsv : ndarray
        Hankel singular values, descending (units of the system's gain).

    Returns
    -------
    int
        The numerical order of a minimal realisation.
    """
    if hsv.size == 0:
        return 0
    tol = MINIMAL_ORDER_TOL * hsv.size * np.finfo(float).eps * float(hsv[0])
    return int(np.count_nonzero(hsv > tol))


def balanced_reduction(
    controller: LinearController | control.StateSpace, order: int, *, name: str | None = None
) -> ReducedController:
    """Reduce ``controller`` to ``order`` states by balanced truncation of its stable part.

    Parameters
    ----------
    controller : LinearController or control.StateSpace
        Full-order controller.
    order : int
        Target order, ``n_unstable <= order <= full order``.
    name : str, optional
        Name of the reduced controller (default ``"reduced-<order>"``).

    Returns
    -------
    ReducedController

    Raises
    ------
    InputError
        If ``order`` is not an integer in ``[max(1, n_unstable), full order]``.
    """
    control = python_control()
    sys = controller.system if isinstance(controller, LinearController) else controller
    if not isinstance(sys, control.StateSpace):
        raise InputError("controller", type(controller).__name__,
                         "a LinearController or control.StateSpace")
    n = int(sys.nstates)
    order = check_int("order", order, 1, n)
    split = stable_unstable_split(sys)
    nu = int(split.unstable.nstates)
    if order < nu:
        raise InputError("order", order, f"an integer {max(1, nu)} <= order <= {n}",
                         f"the controller has {nu} unstable modes, kept exactly")
    gs = split.stable
    hsv = hankel_singular_values(gs)
    ns_keep = order - nu
    if ns_keep < gs.nstates:
        # SLICOT truncates to at most the order of a minimal realisation (Hankel singular
        # values above n eps sigma_1) and warns when asked for more; ask only for orders that
        # exist: the states beyond are negligible (a non-minimal part of the compensator).
        ns_keep = min(ns_keep, minimal_order(hsv))
    if ns_keep == gs.nstates:
        gs_r = gs
    elif ns_keep == 0:
        gs_r = control.ss(np.zeros((0, 0)), np.zeros((0, gs.ninputs)),
                          np.zeros((gs.noutputs, 0)), np.zeros((gs.noutputs, gs.ninputs)))
    else:
        gs_r = control.balred(gs, ns_keep, method="truncate")
    # The controller has fewer states than asked for when the stable part is not minimal, and
    # says so (its name and order).
    order = nu + int(gs_r.nstates)
    ns_keep = int(gs_r.nstates)
    a = scipy.linalg.block_diag(np.asarray(split.unstable.A), np.asarray(gs_r.A))
    b = np.vstack([np.asarray(split.unstable.B), np.asarray(gs_r.B)])
    c = np.hstack([np.asarray(split.unstable.C), np.asarray(gs_r.C)])
    red = control.ss(a, b, c, split.d, states=[f"xr{i + 1}" for i in range(order)],
                     inputs=list(sys.input_labels), outputs=list(sys.output_labels))
    bound = float(2.0 * hsv[ns_keep:].sum())
    diag: dict[str, Any] = {
        "method": "balanced truncation of the stable part (Hsu-Hou split, SLICOT AB09AD)",
        "n_unstable": nu, "hankel_singular_values": hsv.tolist(), "error_bound": bound,
        "sylvester_residual": split.sylvester_residual, "full_order": n,
    }
    dp = controller.design_point if isinstance(controller, LinearController) else None
    lc = LinearController(name=name or f"reduced-{order}", system=red, design_point=dp,
                          diagnostics=diag)
    return ReducedController(controller=lc, full_order=n, n_unstable=nu,
                             hankel_singular_values=hsv, error_bound=bound)


def smallest_stabilising_order(
    controller: LinearController,
    points: Iterable[Any],
    is_stable: Callable[[LinearController, Any], bool],
) -> tuple[int | None, dict[int, list[tuple[float, float]]]]:
    """Smallest truncation order whose controller stabilises every point.

    Parameters
    ----------
    controller : LinearController
        Full-order controller.
    points : iterable
        Flight conditions (``mach``, ``q_psf``).
    is_stable : callable
        ``is_stable(controller, condition) -> bool`` on the full-order plant.

    Returns
    -------
    order : int or None
        Smallest order that stabilises all points (None if not even the full order does).
    unstable_points : dict
        For each order tried, the ``(mach, q_psf)`` points it fails to stabilise.
    """
    pts = list(points)
    split = stable_unstable_split(controller.system)
    nu = int(split.unstable.nstates)
    failures: dict[int, list[tuple[float, float]]] = {}
    best: int | None = None
    for r in range(max(1, nu), controller.order + 1):
        red = balanced_reduction(controller, r).controller
        bad = [(float(p.mach), float(p.q_psf)) for p in pts if not is_stable(red, p)]
        failures[r] = bad
        if not bad and best is None:
            best = r
    return best, failures


@dataclass(frozen=True)
class LqgBalancedController:
    """An LQG compensator truncated in LQG-balanced coordinates.

    Attributes
    ----------
    controller : LinearController
    characteristic_values : ndarray
        LQG characteristic values ``mu_i = sqrt(eig(P X))``, descending (dimensionless
        product of the filter and control Riccati solutions).
    """

    controller: LinearController
    characteristic_values: np.ndarray


def _sqrt_factor(m: np.ndarray) -> np.ndarray:
    w, v = np.linalg.eigh(0.5 * (m + m.T))
    return v * np.sqrt(np.clip(w, 0.0, None))


def lqg_balanced_reduction(design: LqgDesign, order: int, *, name: str | None = None
                           ) -> LqgBalancedController:
    """Truncate the LQG compensator of ``design`` to ``order`` states by LQG balancing.

    The state transformation ``T`` makes ``T P T' = T^-T X T^-1 = diag(mu)`` (``P`` filter,
    ``X`` control Riccati solution); the compensator is transformed and its last
    ``n - order`` states are dropped.

    Parameters
    ----------
    design : LqgDesign
    order : int
        ``1 <= order <= n``.
    name : str, optional
        Default ``"lqg-balanced-<order>"``.

    Returns
    -------
    LqgBalancedController

    Raises
    ------
    InputError
        If ``order`` is out of range or a Riccati solution is singular (no balancing exists).
    """
    control = python_control()
    sys = design.controller.system
    n = int(sys.nstates)
    order = check_int("order", order, 1, n)
    lp, lx = _sqrt_factor(design.p_est), _sqrt_factor(design.x_reg)
    u, sv, vt = np.linalg.svd(lx.T @ lp)
    if sv.min() <= 1e-12 * sv.max():
        raise InputError("design", "singular Riccati solutions", "P and X positive definite")
    s_inv_half = np.diag(sv ** -0.5)
    t = s_inv_half @ u.T @ lx.T
    ti = lp @ vt.T @ s_inv_half
    a = t @ np.asarray(sys.A) @ ti
    b = t @ np.asarray(sys.B)
    c = np.asarray(sys.C) @ ti
    red = control.ss(a[:order, :order], b[:order], c[:, :order], np.asarray(sys.D),
                     states=[f"xb{i + 1}" for i in range(order)],
                     inputs=list(sys.input_labels), outputs=list(sys.output_labels))
    lc = LinearController(name=name or f"lqg-balanced-{order}", system=red,
                          design_point=design.controller.design_point,
                          diagnostics={"method": "LQG balancing (Jonckheere-Silverman)",
                                       "characteristic_values": sv.tolist()})
    return LqgBalancedController(controller=lc, characteristic_values=sv)
