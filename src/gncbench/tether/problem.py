"""The geodesic deployment/retrieval boundary-value problem: the manoeuvre, its ranges, the
nondimensional scaling and the boundary-value problem in s = tau / tau_f.

Problem (note, Secs. IV-V; ``docs/tether.md``): minimise J, Eq. (6), subject to the libration
equation (5) in the transformed time tau, from ``(q, q', l) = (0, 0, l0)`` to ``(0, 0, lf)``.
The note fixes tau_f by hand; here the real time ``t*`` is a state (``t*' = l``, Eq. 4) and
``tau_f`` an unknown parameter, with ``t*(0) = 0`` and ``t*(tau_f) = t*_f``, so the requested
duration is met exactly. Two formulations (:data:`Formulation`):

``"note"``
    The note's: the canonical equations (10) for a fixed tau_f; tau_f is then the one whose
    geodesic lasts t*_f. The costate of t* is zero and H* is a nonzero constant.
``"fixed_duration"``
    The true fixed-duration optimum: Pontryagin's principle with the state t* adds a constant
    costate ``p_t`` (an unknown), and the free tau_f adds ``H* = 0``. Its J is never larger.

The independent variable is ``s = tau / tau_f`` in [0, 1]. Internally lengths are divided by a
reference length (``l0`` unless asked otherwise) so that every unknown is of order one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._validate import check_range
from . import dynamics
from .hamiltonian import (
    canonical_rhs,
    canonical_rhs_and_jacobian,
    hamiltonian,
    hamiltonian_gradient,
)

__all__ = [
    "DEFAULT_TOL",
    "LENGTH_RANGE",
    "ORBITS_RANGE",
    "RATIO_RANGE",
    "SCALE_POWERS",
    "TOL_RANGE",
    "Formulation",
    "GeodesicProblem",
    "check_tol",
    "dimensional",
    "make_bvp",
    "rescale_nd",
]


FloatArray = NDArray[np.float64]
Formulation = Literal["note", "fixed_duration"]
"""The two problems solved (see the module docstring)."""


DEFAULT_TOL: float = 1e-8
"""Default relative residual tolerance (the one of the performance comparison)."""


TOL_RANGE: tuple[float, float] = (1e-10, 1e-3)
"""Allowed tolerances: below 1e-10 the round-off of the spectral derivative (about
n^2 eps ~ 1e-11 at degree 65, measured) dominates the residual test; above 1e-3 the
trajectory is not worth calling a solution."""


RATIO_RANGE = dynamics.RATIO_RANGE
"""Allowed length ratios lf / l0 (beyond, the polynomial degree needed exceeds the cap)."""


ORBITS_RANGE = dynamics.ORBITS_RANGE
"""Allowed durations [orbits]."""


LENGTH_RANGE = dynamics.LENGTH_RANGE
"""Allowed lengths l0, lf in the user's unit (see :data:`dynamics.LENGTH_RANGE`)."""


@dataclass(frozen=True)
class GeodesicProblem:
    """A deployment or retrieval manoeuvre.

    Attributes
    ----------
    l0, lf : float
        Initial and final tether length [any length unit L, within LENGTH_RANGE (1e-6 to
        1e9), lf != l0, lf / l0 within RATIO_RANGE (1/1000 to 1000)].
    orbits : float
        Duration in orbits; ``t*_f = 2 pi orbits``.
    """

    l0: float = 1.0
    lf: float = 10.0
    orbits: float = 1.0

    def __post_init__(self) -> None:
        l0, lf = dynamics.check_lengths(self.l0, self.lf)
        orbits = check_range("orbits", self.orbits, *ORBITS_RANGE)
        object.__setattr__(self, "l0", l0)
        object.__setattr__(self, "lf", lf)
        object.__setattr__(self, "orbits", orbits)

    @property
    def ratio(self) -> float:
        """Length ratio ``lf / l0`` (-)."""
        return self.lf / self.l0

    @property
    def t_f(self) -> float:
        """Duration in normalised time ``t*_f = Omega t_f`` (rad)."""
        return dynamics.ORBIT * self.orbits

    @property
    def kind(self) -> str:
        """``"deployment"`` if the tether gets longer, else ``"retrieval"``."""
        return "deployment" if self.lf > self.l0 else "retrieval"


# ----------------------------------------------------------------------------------------
def check_tol(tol: Any) -> float:
    """Return ``tol`` as a float if it is in :data:`TOL_RANGE`, else raise InputError.

    Parameters
    ----------
    tol : float
        Relative residual tolerance (dimensionless).

    Returns
    -------
    float
        ``tol`` (dimensionless).
    """
    return check_range("tol", tol, *TOL_RANGE,
                       reason="relative residual of the collocation equations")


# ----------------------------------------------------------------------------------------
# nondimensional scaling: value = nondimensional value * L**power, L the reference length
# (tau = tau_nd / L, so p = dq/dtau = L p_nd; costates follow from J = L^2 J_nd)
SCALE_POWERS = np.array([0.0, 1.0, 1.0, 0.0, 2.0, 1.0, 1.0])
SCALE_POWERS.setflags(write=False)


def dimensional(y_nd: FloatArray, scale: float) -> FloatArray:
    """The state ``[q, p, l, t*, p_q, p_p, p_l]`` in user units from its nondimensional form.

    Parameters
    ----------
    y_nd : ndarray, shape (7,) or (7, m)
        Nondimensional state (lengths divided by ``scale``).
    scale : float
        Reference length [L].

    Returns
    -------
    ndarray, same shape as ``y_nd``
        The state in user units (a new array): each component times
        ``scale ** SCALE_POWERS``, i.e. q [rad], p [rad per unit tau], l [L], t* [-] and the
        costates p_q, p_p, p_l scaled as L^2, L and L.
    """
    f = scale**SCALE_POWERS
    return y_nd * (f[:, None] if y_nd.ndim == 2 else f)


def rescale_nd(v: FloatArray, factor: float) -> FloatArray:
    """Change the reference length of a nondimensional state from L to L / ``factor``.

    A state nondimensionalised with L becomes the one nondimensionalised with L / factor
    (each component times ``factor ** power``, see ``SCALE_POWERS``).

    Parameters
    ----------
    v : ndarray, shape (7, m)
        State nondimensionalised with L (dimensionless).
    factor : float
        Ratio of the old to the new reference length (dimensionless).

    Returns
    -------
    ndarray, shape (7, m)
        The state nondimensionalised with L / ``factor`` (a new array, nondimensional).
    """
    f = factor**SCALE_POWERS
    return v * f[:, None]


# ----------------------------------------------------------------------------------------
# boundary-value problem in s = tau / tau_f (nondimensional)
def make_bvp(
    l0: float, lf: float, t_f: float, formulation: Formulation
) -> tuple[Callable[..., Any], Callable[..., Any], Callable[..., Any], Callable[..., Any]]:
    """The boundary-value problem in ``s`` (nondimensional): ``(fun, jac, bc, bc_jac)``.

    The state is ``[q, p, l, t*, p_q, p_p, p_l]``, the parameters ``[tau_f]`` (``"note"``) or
    ``[tau_f, p_t]`` (``"fixed_duration"``), in the form
    :func:`~gncbench.tether._newton.solve_collocation` takes.

    Parameters
    ----------
    l0, lf : float
        Initial and final length, nondimensional (divided by the reference length).
    t_f : float
        Duration in normalised time t* = Omega t (rad).
    formulation : {"note", "fixed_duration"}
        Problem solved.

    Returns
    -------
    fun : callable
        ``fun(s, y, par) -> dy/ds``, shape (7, m).
    jac : callable
        ``jac(s, y, par) -> (df/dy, df/dpar)``, shapes (7, 7, m) and (7, k, m).
    bc : callable
        ``bc(ya, yb, par) -> residuals`` of the 8 (``"note"``) or 9 boundary conditions.
    bc_jac : callable
        ``bc_jac(ya, yb, par) -> (d/dya, d/dyb, d/dpar)`` of the boundary residuals.
    """
    fixed = formulation == "fixed_duration"
    n_bc = 9 if fixed else 8
    ja = np.zeros((n_bc, 7))
    jb = np.zeros((n_bc, 7))
    for i in range(4):  # q, p, l, t* at s = 0 and q, p, l, t* at s = 1
        ja[i, i] = 1.0
        jb[4 + i, i] = 1.0
    jp = np.zeros((n_bc, 2 if fixed else 1))

    def fun(_s: FloatArray, y: FloatArray, par: FloatArray) -> FloatArray:
        return par[0] * canonical_rhs(y, par[1] if fixed else 0.0)

    def jac(_s: FloatArray, y: FloatArray, par: FloatArray) -> tuple[FloatArray, FloatArray]:
        p_t = par[1] if fixed else 0.0
        f, dfdy = canonical_rhs_and_jacobian(y, p_t)
        dfdp = np.zeros((7, par.size, y.shape[1]))
        dfdp[:, 0, :] = f
        if fixed:
            dfdp[6, 1, :] = -par[0]
        dfdy *= par[0]  # in place: one (7, 7, m) array fewer
        return dfdy, dfdp

    def bc(ya: FloatArray, yb: FloatArray, par: FloatArray) -> FloatArray:
        r = [ya[0], ya[1], ya[2] - l0, ya[3], yb[0], yb[1], yb[2] - lf, yb[3] - t_f]
        if fixed:
            r.append(float(hamiltonian(yb, par[1])))
        return np.array(r)

    def bc_jac(ya: FloatArray, yb: FloatArray, par: FloatArray
               ) -> tuple[FloatArray, FloatArray, FloatArray]:
        if not fixed:
            return ja, jb, jp
        jb2 = jb.copy()
        jb2[8] = hamiltonian_gradient(yb, par[1])
        jp2 = jp.copy()
        jp2[8, 1] = yb[2]  # dH/dp_t = l
        return ja, jb2, jp2

    return fun, jac, bc, bc_jac
