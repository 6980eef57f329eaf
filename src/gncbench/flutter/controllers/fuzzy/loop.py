"""The closed loop of a plant and the Eq. (9) controller, affine in its scheduled coefficients.

For a frozen ``Kfuzz = k`` the controller (:func:`.fuzzy.frozen_controller`) is linear and the
closed loop with a plant is ``A(k) = A0 + K2 k M2 + K1 k**K4 M4``: affine in the two
coefficients. :func:`affine_closed_loop` builds it once from three linear interconnections
(:func:`gncbench.flutter.analysis.simulate.closed_loop`, the same as the linear controllers use).
The
frozen-gain stability scan on a gain grid (:func:`frozen_gain_scan`) and the nonlinear
right-hand side ``z' = A(Kfuzz(z)) z`` for a reference ODE solver (:func:`nonlinear_rhs`) are
read off it; :mod:`.simulate` integrates it.

The frozen-gain loop without the gust filter is also rank one in the gain
(:func:`rank_one_family`): ``A(k) = A0 + c r(k)^T`` with ``r(k) = k**K4 r1 + k r2``, because
``a2 = K2 k`` and ``a4 = K1 k**K4`` enter Eq. (9) only through the row vector
``r . x_k = a2 (x2hat - x9) + a4 (x4hat - x10)`` and the command ``u = -K3 r . x_k`` reaches the
plant (``Bu``), the observer (``B - L D``, and ``L`` through the accelerometer's feed-through
``Dyu``) and ``x10`` (``x10dot = r . x_k``) through one column ``c``. It is derived here from the
observer and the gains, not fitted; :func:`gncbench.flutter.analysis.frozen_gain.stable_set` decides
stability on it over the continuous Kfuzz interval.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gncbench.flutter._control import python_control
from gncbench.flutter.analysis.frozen_gain import FrozenGainFamily, RankOneController
from gncbench.flutter.analysis.simulate import DrydenGust, closed_loop
from gncbench.flutter.controllers.fuzzy.controller import (
    Eq9Gains,
    FuzzyController,
    controller_matrices,
)

if TYPE_CHECKING:  # python-control imports matplotlib; imported lazily in the functions
    import control

__all__ = ["AffineLoop", "affine_closed_loop", "frozen_gain_scan", "nonlinear_rhs",
           "rank_one_controller", "rank_one_family"]


@dataclass(frozen=True)
class AffineLoop:
    """Closed loop of a plant and the Eq. (9) controller, ``A(k) = a0 + a2(k) m2 + a4(k) m4``.

    States: plant 8, controller 10 (observer 8, x9, x10), gust filter 2 (if any).

    Attributes
    ----------
    a0, m2, m4 : ndarray, shape (n, n)
        Closed-loop matrix at ``a2 = a4 = 0`` and its derivatives (1/s).
    b_noise : ndarray, shape (n, 1)
        White-noise input of the gust filter.
    c_out : tuple of three ndarray, each shape (5, n)
        Outputs ``h, theta, delta, deltadot`` (SI) and ``u`` (rad) at unit ``(a2, a4)``
        offsets: ``c0 + a2 c2 + a4 c4`` (rows stacked as ``c_out[0]``, ``[1]``, ``[2]``).
    gains : Eq9Gains
    n_plant, n_controller, n_gust : int
    """

    a0: NDArray[np.float64]
    m2: NDArray[np.float64]
    m4: NDArray[np.float64]
    b_noise: NDArray[np.float64]
    c_out: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
    gains: Eq9Gains
    n_plant: int
    n_controller: int
    n_gust: int

    @property
    def index_x2hat(self) -> int:
        """State index of ``x2hat``."""
        return self.n_plant + 1

    @property
    def index_x4hat(self) -> int:
        """State index of ``x4hat``."""
        return self.n_plant + 3

    def a(self, k: float) -> NDArray[np.float64]:
        """Closed-loop matrix at frozen ``Kfuzz = k`` (1/s).

        Parameters
        ----------
        k : float
            Frozen ``Kfuzz`` (-).

        Returns
        -------
        ndarray, shape (n, n)
            ``a0 + a2 m2 + a4 m4`` at ``(a2, a4)`` of ``k`` (1/s).
        """
        a2, a4 = self.gains.coefficients(k)
        return self.a0 + float(a2) * self.m2 + float(a4) * self.m4

    def c(self, k: float) -> NDArray[np.float64]:
        """Output matrix at frozen ``Kfuzz = k``.

        Parameters
        ----------
        k : float
            Frozen ``Kfuzz`` (-).

        Returns
        -------
        ndarray, shape (5, n)
            Output matrix of ``h, theta, delta, deltadot`` (SI) and ``u`` (rad) at ``k`` (output
            units per state unit).
        """
        a2, a4 = self.gains.coefficients(k)
        return self.c_out[0] + float(a2) * self.c_out[1] + float(a4) * self.c_out[2]

    def eigenvalues(self, k: float) -> NDArray[np.complex128]:
        """Eigenvalues of plant + controller at frozen ``k`` (1/s), gust filter excluded.

        Parameters
        ----------
        k : float
            Frozen ``Kfuzz`` (-).

        Returns
        -------
        ndarray of complex, shape (n_plant + n_controller,)
            The eigenvalues (1/s).
        """
        n = self.n_plant + self.n_controller
        return np.linalg.eigvals(self.a(k)[:n, :n])


def affine_closed_loop(
    ctrl: FuzzyController,
    plant: control.StateSpace,
    *,
    gust: DrydenGust | None = None,
    airspeed_mps: float | None = None,
) -> AffineLoop:
    """Build :class:`AffineLoop` of ``plant`` with ``ctrl`` (and the Dryden gust filter).

    Parameters
    ----------
    ctrl : FuzzyController
    plant : control.StateSpace
        Input 0 ``delta_cmd`` (rad) [, input 1 ``w_gust`` (m/s)], output 0 the accelerometer.
    gust : DrydenGust, optional
        Turbulence (needs a plant with the gust input and ``airspeed_mps``).
    airspeed_mps : float, optional
        True airspeed (m/s) for the gust filter.

    Returns
    -------
    AffineLoop
    """
    control = python_control()

    obs, g = ctrl.observer, ctrl.gains
    pl = plant if gust is not None else control.ss(
        plant.A, np.asarray(plant.B)[:, :1], np.asarray(plant.C)[:1, :],
        np.asarray(plant.D)[:1, :1], states=list(plant.state_labels))

    def cl(a2: float, a4: float) -> Any:
        k = control.ss(*controller_matrices(obs, g.k3, a2, a4))
        return closed_loop(pl, k, gust=gust, airspeed_mps=airspeed_mps)

    c00, c10, c01 = cl(0.0, 0.0), cl(1.0, 0.0), cl(0.0, 1.0)
    return AffineLoop(
        a0=c00.a, m2=c10.a - c00.a, m4=c01.a - c00.a, b_noise=c00.b_noise,
        c_out=(c00.c_out, c10.c_out - c00.c_out, c01.c_out - c00.c_out), gains=g,
        n_plant=c00.n_plant, n_controller=c00.n_controller, n_gust=c00.n_gust,
    )


def frozen_gain_scan(loop: AffineLoop, gains_k: ArrayLike) -> NDArray[np.float64]:
    """Largest real part (1/s) of the frozen-gain closed loop at each ``k`` in ``gains_k``.

    Parameters
    ----------
    loop : AffineLoop
        The closed loop.
    gains_k : array_like
        Frozen ``Kfuzz`` values (-), flattened.

    Returns
    -------
    ndarray, shape (n_k,)
        Spectral abscissa of the plant and frozen-gain controller at each gain (1/s); the gust
        filter is left out.
    """
    return np.array([float(loop.eigenvalues(float(k)).real.max()) for k in np.ravel(gains_k)])


def rank_one_controller(ctrl: FuzzyController) -> RankOneController:
    """Eq. (9) with a frozen ``Kfuzz`` as a :class:`~gncbench.flutter.analysis.frozen_gain.
    RankOneController` (derived from the observer and the gains, not fitted).

    With the observer ``(A, B, C, D, L)`` of ``n`` states and ``rho = r(k) . x_k``
    (:func:`.fuzzy.controller_matrices`): ``ak0`` is the controller at ``a2 = a4 = 0``,
    ``bk = [L; 0; 0]``, ``e = [-K3 (B - L D); 0; 1]``, ``d = -K3``,
    ``r1 = K1 (e(x4hat) - e(x10))`` and ``r2 = K2 (e(x2hat) - e(x9))``.

    Parameters
    ----------
    ctrl : FuzzyController

    Returns
    -------
    RankOneController
    """
    obs, g = ctrl.observer, ctrl.gains
    n = obs.n
    ak0, bk = controller_matrices(obs, g.k3, 0.0, 0.0)[:2]
    gk = (np.asarray(obs.B, float) - obs.L @ np.asarray(obs.D, float)).reshape(-1)
    e = np.zeros(n + 2)
    e[:n] = -g.k3 * gk
    e[n + 1] = 1.0
    r1 = np.zeros(n + 2)
    r2 = np.zeros(n + 2)
    r1[3], r1[n + 1] = g.k1, -g.k1
    r2[1], r2[n] = g.k2, -g.k2
    return RankOneController(ak0=ak0, bk=bk.reshape(-1), e=e, d=-g.k3, r1=r1, r2=r2,
                             k4=g.k4, k_range=ctrl.k_range)


def rank_one_family(ctrl: FuzzyController, ap: ArrayLike, bu: ArrayLike, cy: ArrayLike,
                    dyu: float) -> FrozenGainFamily:
    """The frozen-gain loop ``A(k) = A0 + c (k**K4 r1 + k r2)^T`` of a plant and ``ctrl``.

    The loop of :func:`gncbench.flutter.analysis.simulate.closed_loop_matrices` with the frozen
    controller of :func:`.fuzzy.controller_matrices` (states: plant, then observer, ``x9``,
    ``x10``; no gust filter), over the whole output range ``ctrl.k_range``:
    ``A0 = [[Ap, 0], [Bk Cy, Ak(0, 0)]]``, ``c = [-K3 Bu; -K3 (B - L D + Dyu L); 0; 1]``,
    ``r1 = K1 (e(x4hat) - e(x10))``, ``r2 = K2 (e(x2hat) - e(x9))``
    (:func:`rank_one_controller`).

    Parameters
    ----------
    ctrl : FuzzyController
    ap : array_like, shape (n, n)
        Plant dynamics (1/s).
    bu : array_like, shape (n,) or (n, 1)
        Plant input column of ``delta_cmd`` (state units per rad and s).
    cy : array_like, shape (n,) or (1, n)
        Accelerometer row (m/s^2 per state unit).
    dyu : float
        Feed-through of ``delta_cmd`` to the accelerometer (m/s^2 per rad).

    Returns
    -------
    FrozenGainFamily
    """
    return rank_one_controller(ctrl).family(ap, bu, cy, dyu)


def nonlinear_rhs(loop: AffineLoop, kfuzz: Callable[..., Any]
                  ) -> Callable[[float, NDArray[np.float64]], NDArray[np.float64]]:
    """Right-hand side ``z' = A(Kfuzz(z)) z`` of the nonlinear closed loop (no gust noise).

    Parameters
    ----------
    loop : AffineLoop
    kfuzz : callable
        ``kfuzz(x2hat, x4hat)`` (vectorised or scalar).

    Returns
    -------
    callable
        ``f(t, z)`` for :func:`scipy.integrate.solve_ivp`; ``z`` may also be (n, m) (vectorised).
    """
    a0, m2, m4, g = loop.a0, loop.m2, loop.m4, loop.gains
    i2, i4 = loop.index_x2hat, loop.index_x4hat

    def f(t: float, z: NDArray[np.float64]) -> NDArray[np.float64]:
        del t
        k = np.asarray(kfuzz(z[i2], z[i4]), float)
        a2, a4 = g.coefficients(k)
        return a0 @ z + a2 * (m2 @ z) + a4 * (m4 @ z)

    return f
