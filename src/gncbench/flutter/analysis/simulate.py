"""Closed-loop interconnection, initial-disturbance and turbulence responses.

Hand-written rather than :func:`control.feedback` / :func:`control.initial_response`, for
three reasons: the interconnection must keep the plant's named states in known positions
(pitch, plunge, deflection and its rate are read from them) and expose the command ``u`` as an
output, including the algebraic loop through the accelerometer's feed-through; the responses
are evaluated for 72 controller/point pairs in the benchmark, where the exact discretisation
``x_{k+1} = e^{A dt} x_k`` applied to blocks of samples is much faster than a time-stepping
loop; and the turbulence statistics need the Lyapunov covariance of the augmented
(plant + controller + gust filter) system, which python-control does not provide.

Turbulence: the vertical gust is the Dryden spectrum (MIL-F-8785C, sec. 3.7.3; MIL-HDBK-1797
App. A), realised as the output of the shaping filter

    H(s) = sigma_w sqrt(L_w / V) (1 + sqrt(3) (L_w/V) s) / (1 + (L_w/V) s)^2

driven by unit-intensity white noise. Its two-sided PSD is
``Phi(omega) = (sigma_w^2 L_w / (2 pi V)) (1 + 3 (L_w omega / V)^2) / (1 + (L_w omega/V)^2)^2``
(omega in rad/s), whose integral over all omega is ``sigma_w^2``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from gncbench._validate import check_positive
from gncbench.errors import InputError
from gncbench.flutter._control import python_control
from gncbench.flutter.stability import is_stable
from gncbench.units import FT

if TYPE_CHECKING:  # python-control imports matplotlib; imported in the functions
    import control

__all__ = [
    "DEFAULT_GUST",
    "PLANT_STATE_NAMES",
    "ClosedLoop",
    "DrydenGust",
    "InitialResponse",
    "NoiseDiscretisation",
    "TurbulenceSimulation",
    "closed_loop",
    "closed_loop_matrices",
    "dryden_filter",
    "dryden_psd",
    "exact_noise_discretisation",
    "initial_response",
    "simulate_turbulence",
    "turbulence_covariance",
    "turbulence_rms",
]

PLANT_STATE_NAMES: tuple[str, ...] = (
    "h", "theta", "hdot", "thetadot", "delta", "deltadot",
)
"""States every plant must have by name (``gncbench.flutter.model.plant``, SI units); the
aerodynamic lag states between ``thetadot`` and ``delta`` are any in number. ``theta`` is the
second state."""

RESPONSE_SIGNALS: tuple[str, ...] = ("h", "theta", "delta", "deltadot", "u")
"""Signals recorded by the simulations: plunge (m), pitch (rad), deflection (rad), deflection
rate (rad/s) and the command (rad)."""


@dataclass(frozen=True)
class DrydenGust:
    """Dryden vertical-turbulence parameters.

    Attributes
    ----------
    scale_length_m : float
        Scale length ``L_w`` (m). Default: 1750 ft, the MIL-F-8785C value above 2000 ft. The
        tunnel's own turbulence spectrum is not published; the scale length sets where the
        gust energy lies, and 1750 ft puts the break frequency ``V/L_w`` (about 0.5 rad/s at
        Mach 0.77) far below the flutter frequency, so the wing sees a flat spectrum there.
    sigma_mps : float
        RMS vertical gust velocity ``sigma_w`` (m/s). Default 1 ft/s, a unit intensity: every
        RMS response scales linearly with it.
    """

    scale_length_m: float = 1750.0 * FT
    sigma_mps: float = 1.0 * FT

    def __post_init__(self) -> None:
        check_positive("scale_length_m", self.scale_length_m)
        check_positive("sigma_mps", self.sigma_mps)


DEFAULT_GUST = DrydenGust()
"""The turbulence used by :mod:`gncbench.flutter.evaluation.evaluate` unless told otherwise."""


def dryden_filter(gust: DrydenGust, airspeed_mps: float) -> control.StateSpace:
    """Shaping filter from unit white noise to the vertical gust velocity (m/s).

    Parameters
    ----------
    gust : DrydenGust
    airspeed_mps : float
        True airspeed V (m/s).

    Returns
    -------
    control.StateSpace
        Two states, strictly proper; the stationary output variance is ``sigma_w^2``.

    Examples
    --------
    >>> import numpy as np, scipy.linalg
    >>> f = dryden_filter(DrydenGust(100.0, 2.0), 50.0)
    >>> x = scipy.linalg.solve_continuous_lyapunov(f.A, -f.B @ f.B.T)
    >>> round(float((f.C @ x @ f.C.T)[0, 0]), 10)
    4.0
    """
    control = python_control()
    v = check_positive("airspeed_mps", airspeed_mps)
    tau = gust.scale_length_m / v
    k = gust.sigma_mps * np.sqrt(tau)
    # k (1 + sqrt3 tau s) / (tau s + 1)^2 in controllable canonical form.
    a = np.array([[0.0, 1.0], [-1.0 / tau**2, -2.0 / tau]])
    b = np.array([[0.0], [1.0]])
    c = np.array([[k / tau**2, k * np.sqrt(3.0) / tau]])
    return control.ss(a, b, c, [[0.0]], states=["gust1", "gust2"], inputs=["white"],
                      outputs=["w_gust"])


def dryden_psd(omega: np.ndarray, gust: DrydenGust, airspeed_mps: float) -> np.ndarray:
    """Two-sided Dryden vertical-gust PSD ((m/s)^2 per rad/s).

    Parameters
    ----------
    omega : array_like
        Circular frequency (rad/s).
    gust : DrydenGust
    airspeed_mps : float
        True airspeed (m/s).

    Returns
    -------
    ndarray
        ``sigma^2 L/(2 pi V) (1 + 3 (L omega/V)^2) / (1 + (L omega/V)^2)^2``
        [(m/s)^2 per rad/s], of the shape of ``omega``.
    """
    tau = gust.scale_length_m / airspeed_mps
    x2 = (tau * np.asarray(omega, float)) ** 2
    return gust.sigma_mps**2 * tau / (2 * np.pi) * (1 + 3 * x2) / (1 + x2) ** 2


@dataclass(frozen=True)
class ClosedLoop:
    """Plant + controller (+ optional gust filter) in one state-space model.

    States: the plant's 8, then the controller's, then the gust filter's (if any).

    Attributes
    ----------
    a : ndarray
        Closed-loop dynamics (1/s).
    b_noise : ndarray
        Input matrix of the unit white noise driving the gust filter (empty if no gust).
    c_out : ndarray
        Output matrix of :data:`RESPONSE_SIGNALS` (``h, theta, delta, deltadot, u``).
    d_out_noise : ndarray
        Feed-through of the white noise to those outputs (zero: the filter is strictly proper).
    n_plant, n_controller, n_gust : int
        State counts.
    """

    a: np.ndarray
    b_noise: np.ndarray
    c_out: np.ndarray
    d_out_noise: np.ndarray
    n_plant: int
    n_controller: int
    n_gust: int

    @property
    def eigenvalues(self) -> np.ndarray:
        """Closed-loop eigenvalues of plant + controller (1/s), without the gust filter."""
        n = self.n_plant + self.n_controller
        return np.linalg.eigvals(self.a[:n, :n])


def _state_index(plant: control.StateSpace) -> dict[str, int]:
    labels = list(getattr(plant, "state_labels", []))
    if all(name in labels for name in PLANT_STATE_NAMES):
        return {name: labels.index(name) for name in PLANT_STATE_NAMES}
    raise InputError("plant", f"{plant.nstates} states without the contract's names",
                     "states named h, theta, hdot, thetadot, ..., delta, deltadot "
                     "(gncbench.flutter.model.plant)")


def closed_loop_matrices(
    ap: NDArray[np.float64],
    bu: NDArray[np.float64],
    cy: NDArray[np.float64],
    dyu: float | NDArray[np.float64],
    ak: NDArray[np.float64],
    bk: NDArray[np.float64],
    ck: NDArray[np.float64],
    dk: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """State matrices of one plant in the loop ``u = K(s) y`` with each of ``k`` controllers
    (or of ``k`` plants, each with its own controller).

    The interconnection of the study: the measurement ``y = Cy x + Dyu u`` (accelerometer,
    with feed-through of the command), the controller ``xk' = Ak xk + Bk y``,
    ``u = Ck xk + Dk y``, and the algebraic loop through the two feed-throughs solved as
    ``u = (1 - Dk Dyu)^-1 (Ck xk + Dk Cy x)``. Batched over a stack of SISO controllers of one
    order (the frozen-gain systems of a gain-scheduled law; a stack of one for a linear law);
    the closed-loop state is ``[x, xk]``. Given stacks of ``k`` plants (``ap`` of shape
    ``(k, n, n)`` and so on), controller ``i`` closes the loop of plant ``i`` (the points of a
    study at once): the same elementwise operations, so the same values bit for bit as one call
    per plant.

    Parameters
    ----------
    ap : ndarray, shape (n, n) or (k, n, n)
        Plant dynamics (1/s), SI states.
    bu : ndarray, shape (n, 1) or (k, n, 1)
        Plant input column of the command ``u`` = ``delta_cmd`` (state units per rad and s).
    cy : ndarray, shape (1, n) or (k, 1, n)
        Measurement row (m/s^2 per state unit).
    dyu : float or ndarray, shape (k,)
        Feed-through of the command to the measurement (m/s^2 per rad).
    ak : ndarray, shape (k, nk, nk)
        Controller dynamics (1/s); ``nk`` may be 0.
    bk : ndarray, shape (k, nk, 1)
        Controller input columns (controller-state units per m/s^2 and s).
    ck : ndarray, shape (k, 1, nk)
        Controller output rows (rad per controller-state unit).
    dk : ndarray, shape (k, 1, 1)
        Controller feed-throughs (rad per m/s^2).

    Returns
    -------
    a : ndarray, shape (k, n + nk, n + nk)
        Closed-loop state matrices (1/s), states ``[x, xk]``.
    c_u : ndarray, shape (k, 1, n + nk)
        The command ``u`` (rad) as a function of the closed-loop state.

    Raises
    ------
    InputError
        An ill-posed loop, ``|1 - Dk Dyu| < 1e-12``, for any controller of the stack.
    """
    if np.ndim(ap) == 2:  # one plant for the whole stack of controllers
        ap, bu, cy = ap[None], bu[None], cy[None]
    else:
        dyu = np.asarray(dyu)[:, None, None]
    loop = 1.0 - dk * dyu  # (k, 1, 1)
    if np.any(np.abs(loop) < 1e-12):
        raise InputError("controller", "an ill-posed loop", "1 - Dk Dp != 0")
    m_inv = 1.0 / loop
    u_x = m_inv * dk * cy  # (k, 1, n)
    u_k = m_inv * ck  # (k, 1, nk)
    y_x = cy + dyu * u_x
    y_k = dyu * u_k
    n, nk, ns = ap.shape[1], ak.shape[1], max(ak.shape[0], ap.shape[0])
    a = np.empty((ns, n + nk, n + nk))
    a[:, :n, :n] = ap + bu @ u_x
    a[:, :n, n:] = bu @ u_k
    a[:, n:, :n] = bk @ y_x
    a[:, n:, n:] = ak + bk @ y_k
    return a, np.concatenate([u_x, u_k], axis=2)


def closed_loop(
    plant: control.StateSpace,
    controller: control.StateSpace | None,
    *,
    gust: DrydenGust | None = None,
    airspeed_mps: float | None = None,
) -> ClosedLoop:
    """Interconnect ``plant`` with ``u = K(s) y`` (and the gust filter).

    The loop is :func:`closed_loop_matrices` closed around the plant, extended by the gust
    filter when there is one (the filter's output drives the plant's ``w_gust`` input and the
    measurement's gust feed-through); the states are then ordered plant, controller, filter.

    Parameters
    ----------
    plant : control.StateSpace
        Plant with input 0 = ``delta_cmd`` (rad), optional input 1 = ``w_gust`` (m/s), and
        output 0 = the measurement (accelerometer, m/s^2). States as the plant contract.
    controller : control.StateSpace or None
        Controller from the measurement to ``delta_cmd``; ``None`` is the open loop.
    gust : DrydenGust, optional
        If given, a Dryden filter drives the plant's ``w_gust`` input (needs ``airspeed_mps``
        and a plant with two inputs).
    airspeed_mps : float, optional
        True airspeed (m/s), for the gust filter.

    Returns
    -------
    ClosedLoop
    """
    idx = _state_index(plant)
    ap, bp, cp, dp = (np.asarray(m, float) for m in (plant.A, plant.B, plant.C, plant.D))
    n = ap.shape[0]
    if controller is None:
        ak, bk, ck, dk = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.zeros((1, 1))
    else:
        ak, bk, ck, dk = (np.asarray(m, float) for m in
                          (controller.A, controller.B, controller.C, controller.D))
        if controller.ninputs != 1 or controller.noutputs != 1:
            raise InputError("controller", f"{controller.ninputs}x{controller.noutputs}",
                             "a SISO controller from the measurement to delta_cmd")
    nk = ak.shape[0]
    bu, cy, dyu = bp[:, :1], cp[:1, :], float(dp[0, 0])
    if gust is not None:
        if bp.shape[1] < 2:
            raise InputError("plant", "no w_gust input", "a plant built with gust=True")
        if airspeed_mps is None:
            raise InputError("airspeed_mps", None, "> 0 when gust is given")
        filt = dryden_filter(gust, airspeed_mps)
        af, bf, cf = (np.asarray(m, float) for m in (filt.A, filt.B, filt.C))
        ng = af.shape[0]
        # The plant seen by the controller: plant states, then the filter's, which drive the
        # gust input and the measurement's gust feed-through.
        ap_ext = np.zeros((n + ng, n + ng))
        ap_ext[:n, :n], ap_ext[:n, n:], ap_ext[n:, n:] = ap, bp[:, 1:2] @ cf, af
        bu = np.vstack([bu, np.zeros((ng, 1))])
        cy = np.hstack([cy, dp[:1, 1:2] @ cf])
        ap = ap_ext
    else:
        bf, ng = np.zeros((0, 1)), 0
    a_ext, c_u = closed_loop_matrices(ap, bu, cy, dyu, ak[None], bk[None], ck[None], dk[None])
    # [plant, filter, controller] -> [plant, controller, filter]
    order = np.r_[0:n, n + ng:n + ng + nk, n:n + ng]
    a = a_ext[0][np.ix_(order, order)]
    ntot = n + nk + ng
    b_noise = np.zeros((ntot, 1))
    b_noise[n + nk:, :] = bf
    c_out = np.zeros((len(RESPONSE_SIGNALS), ntot))
    for i, name in enumerate(RESPONSE_SIGNALS[:-1]):
        c_out[i, idx[name]] = 1.0
    c_out[-1] = c_u[0, 0, order]
    return ClosedLoop(a=a, b_noise=b_noise, c_out=c_out,
                      d_out_noise=np.zeros((len(RESPONSE_SIGNALS), 1)),
                      n_plant=n, n_controller=nk, n_gust=ng)


@dataclass(frozen=True)
class InitialResponse:
    """Free response of the closed loop from an initial state.

    Attributes
    ----------
    t : ndarray
        Time (s).
    y : ndarray, shape (5, nt)
        ``h`` (m), ``theta`` (rad), ``delta`` (rad), ``deltadot`` (rad/s), ``u`` (rad).
    """

    t: np.ndarray
    y: np.ndarray


def _propagate(phi: np.ndarray, x0: np.ndarray, nt: int, block: int = 64) -> np.ndarray:
    """States at ``nt`` samples of ``x_{k+1} = phi x_k``, computed in blocks of samples."""
    n = x0.size
    first = np.empty((n, block))
    first[:, 0] = x0
    for k in range(1, block):
        first[:, k] = phi @ first[:, k - 1]
    jump = np.linalg.matrix_power(phi, block)
    nblocks = -(-nt // block)
    out = np.empty((n, nblocks * block))
    cur = first
    for j in range(nblocks):
        out[:, j * block:(j + 1) * block] = cur
        cur = jump @ cur
    return out[:, :nt]


def initial_response(
    cl: ClosedLoop,
    *,
    theta0_rad: float = np.deg2rad(1.0),
    t_final_s: float = 2.0,
    dt_s: float = 1e-3,
) -> InitialResponse:
    """Response to an initial pitch disturbance (all other states zero).

    Parameters
    ----------
    cl : ClosedLoop
        Interconnection; the gust filter, if any, starts at rest.
    theta0_rad : float
        Initial pitch angle (rad); the note uses 1 degree.
    t_final_s, dt_s : float
        Length and sampling interval of the record (s). The propagation is exact (matrix
        exponential) at the samples.

    Returns
    -------
    InitialResponse
    """
    t_final_s = check_positive("t_final_s", t_final_s)
    dt_s = check_positive("dt_s", dt_s)
    nt = round(t_final_s / dt_s) + 1
    x0 = np.zeros(cl.a.shape[0])
    x0[1] = theta0_rad  # theta: the plant's second state (PLANT_STATE_NAMES)
    phi = scipy.linalg.expm(cl.a * dt_s)
    x = _propagate(phi, x0, nt)
    return InitialResponse(t=np.arange(nt) * dt_s, y=cl.c_out @ x)


@dataclass(frozen=True)
class NoiseDiscretisation:
    """Exact discretisation of ``x' = A x + B w`` (unit-intensity white ``w``) over ``dt``.

    Attributes
    ----------
    phi : ndarray, shape (n, n)
        Transition matrix ``e^{A dt}`` (-).
    x_stationary : ndarray, shape (n, n)
        Stationary covariance ``X`` (``A X + X A' + B B' = 0``), state units squared.
    q_d : ndarray, shape (n, n)
        Covariance of the noise accumulated over one interval,
        ``Q_d = int_0^dt e^{A s} B B' e^{A' s} ds = X - Phi X Phi'``, state units squared.
    """

    phi: NDArray[np.float64]
    x_stationary: NDArray[np.float64]
    q_d: NDArray[np.float64]


def exact_noise_discretisation(a: ArrayLike, b: ArrayLike, dt_s: float) -> NoiseDiscretisation:
    """Exact discretisation of a stable system driven by unit-intensity white noise.

    ``x_{k+1} = Phi x_k + w_k``, ``w_k ~ N(0, Q_d)``: sampled at ``dt`` the continuous process
    has exactly these statistics. Stationarity gives ``Q_d = X - Phi X Phi'`` exactly; Van
    Loan's block exponential is not used because ``exp(-A dt)`` of the stiff estimator poles
    of a closed loop overflows (a test checks the identity against it on the gust filter).
    Used by the turbulence simulation of the linear loops (:func:`simulate_turbulence`) and by
    the gust input of the fuzzy simulation
    (:func:`gncbench.flutter.controllers.fuzzy.simulate.gust_noise`).

    Parameters
    ----------
    a : array_like, shape (n, n)
        State matrix (1/s), asymptotically stable.
    b : array_like, shape (n, m)
        Noise input matrix (state units per unit noise).
    dt_s : float
        Sampling interval (s), > 0.

    Returns
    -------
    NoiseDiscretisation
        ``Phi``, ``X`` and ``Q_d``, the covariances symmetrised.

    Raises
    ------
    InputError
        If ``a`` is not asymptotically stable (no stationary covariance exists).
    """
    dt = check_positive("dt_s", dt_s)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if not is_stable(np.linalg.eigvals(a)):
        raise InputError("a", "an unstable system", "asymptotically stable")
    x = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    x = 0.5 * (x + x.T)
    phi = scipy.linalg.expm(a * dt)
    qd = x - phi @ x @ phi.T
    return NoiseDiscretisation(phi=phi, x_stationary=x, q_d=0.5 * (qd + qd.T))


def turbulence_covariance(cl: ClosedLoop) -> np.ndarray:
    """Stationary state covariance of the gust-driven closed loop (Lyapunov equation).

    Solves ``A X + X A' + B B' = 0`` for unit-intensity white noise.

    Parameters
    ----------
    cl : ClosedLoop
        Closed loop built with a gust filter (``gust=...``), asymptotically stable.

    Returns
    -------
    ndarray, shape (n, n)
        Symmetric stationary covariance ``X`` of the closed-loop state (state units squared)
        for the unit white noise driving the gust filter.

    Raises
    ------
    InputError
        If the closed loop has no gust filter or is not asymptotically stable (no
        stationary covariance exists).
    """
    if cl.n_gust == 0:
        raise InputError("cl", "no gust filter", "a closed loop built with gust=...")
    if not is_stable(np.linalg.eigvals(cl.a)):
        raise InputError("cl", "an unstable closed loop", "asymptotically stable")
    x = scipy.linalg.solve_continuous_lyapunov(cl.a, -cl.b_noise @ cl.b_noise.T)
    return 0.5 * (x + x.T)


def turbulence_rms(cl: ClosedLoop) -> np.ndarray:
    """Stationary RMS of ``h, theta, delta, deltadot, u`` in turbulence (SI units).

    Parameters
    ----------
    cl : ClosedLoop
        Closed loop built with a gust filter (``gust=...``), asymptotically stable.

    Returns
    -------
    ndarray, shape (5,)
        RMS of ``h`` (m), ``theta`` (rad), ``delta`` (rad), ``deltadot`` (rad/s) and ``u``
        (rad).
    """
    x = turbulence_covariance(cl)
    return np.sqrt(np.maximum(np.diag(cl.c_out @ x @ cl.c_out.T), 0.0))


@dataclass(frozen=True)
class TurbulenceSimulation:
    """A seeded sampled realisation of the turbulence response.

    Attributes
    ----------
    t : ndarray
        Time (s).
    y : ndarray, shape (5, nt)
        ``h, theta, delta, deltadot, u`` (SI), starting from the stationary distribution.
    seed : int
    """

    t: np.ndarray
    y: np.ndarray
    seed: int


def simulate_turbulence(
    cl: ClosedLoop, *, t_final_s: float = 10.0, dt_s: float = 2e-3, seed: int = 0
) -> TurbulenceSimulation:
    """Seeded simulation of the gust response, exact in distribution at the samples.

    The white noise is integrated exactly over each interval: ``x_{k+1} = Phi x_k + w_k``,
    ``w_k ~ N(0, Q_d)`` with ``Q_d = int_0^dt e^{A s} B B' e^{A' s} ds = X - Phi X Phi'``
    (``X`` the stationary covariance). The initial state is drawn from ``X``, so the record is
    stationary from the start. The RMS of a long record therefore estimates the Lyapunov RMS;
    the independent checks in the tests are a frequency-domain integral of the PSD and a
    python-control simulation of a separately generated gust record.

    Parameters
    ----------
    cl : ClosedLoop
        Stable interconnection with a gust filter.
    t_final_s, dt_s : float
        Record length and sampling interval (s).
    seed : int
        Seed of :func:`numpy.random.default_rng`.

    Returns
    -------
    TurbulenceSimulation
    """
    t_final_s = check_positive("t_final_s", t_final_s)
    dt_s = check_positive("dt_s", dt_s)
    if cl.n_gust == 0:
        raise InputError("cl", "no gust filter", "a closed loop built with gust=...")
    if not is_stable(np.linalg.eigvals(cl.a)):
        raise InputError("cl", "an unstable closed loop", "asymptotically stable")
    disc = exact_noise_discretisation(cl.a, cl.b_noise, dt_s)
    x_stat, phi, qd = disc.x_stationary, disc.phi, disc.q_d
    n = cl.a.shape[0]
    rng = np.random.default_rng(seed)
    nt = round(t_final_s / dt_s) + 1
    lq = _psd_factor(qd)
    noise = lq @ rng.standard_normal((lq.shape[1], nt))
    # Row-major recursion x_k = x_{k-1} Phi' + w_k (contiguous rows, no temporaries).
    xs = np.ascontiguousarray(noise.T)
    xs[0] = _psd_factor(x_stat) @ rng.standard_normal(n)
    # compiled (Numba): imported here, so that importing the flutter package loads no JIT
    from gncbench.flutter.analysis._recursion import noise_recursion

    noise_recursion(xs, np.ascontiguousarray(phi.T))
    return TurbulenceSimulation(t=np.arange(nt) * dt_s, y=cl.c_out @ xs.T, seed=seed)


def _psd_factor(m: np.ndarray) -> np.ndarray:
    """A factor ``F`` with ``F F' = m`` for a symmetric PSD ``m`` (eigen-decomposition)."""
    w, v = np.linalg.eigh(m)
    return v * np.sqrt(np.clip(w, 0.0, None))
