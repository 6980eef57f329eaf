"""Full-order LQG flutter-suppression controller (the note's Eq. 8 weights).

The regulator and the Kalman filter are the textbook continuous-time designs (Kwakernaak and
Sivan, *Linear Optimal Control Systems*, 1972, ch. 3-5): the regulator gain
``K = R^-1 B' X`` from the control Riccati equation, the filter gain ``L = P C' Theta^-1``
from the filter Riccati equation with process noise of intensity ``Xi`` entering every state
(``G = I``) and measurement noise of intensity ``Theta``. Both Riccati equations are solved by
python-control (:func:`control.lqr`, :func:`control.lqe`) with its SciPy back end
(``method="scipy"``, :func:`scipy.linalg.solve_continuous_are`, which balances the
Hamiltonian pencil): on the BACT plant, whose actuator pole (about -220 rad/s, stiffness
2.5e4 s^-2) makes the problem badly scaled, SLICOT's ``SB02MD`` (python-control's default with
slycot) leaves a relative residual of 1.5e-5 at the max-q point against below 1e-12 for
SciPy (docs/flutter_controllers.md prints both). The tests check the gains
against SLICOT refined by Newton-Kleinman iterations, and every solution is accepted only if
its residual is below :data:`_RICCATI_RESIDUAL_TOL` and the closed loop is stable.
Only the assembly of the controller is written here, because python-control has no LQG
compensator builder that handles the accelerometer's direct feed-through ``D``.

Units on which the weights act
------------------------------
The design works on the plant's SI states, ``x = [h (m), theta (rad), hdot (m/s),
thetadot (rad/s), lag states (-), delta (rad), deltadot (rad/s)]``, on the command ``u`` in rad
and on the accelerometer output in m/s^2. The note's weights (``Q = 100 I, R = 1, Xi = I,
Theta = 1``) are read on its own units, which the package takes to be English units with angles
in radians (:data:`~gncbench.flutter.controllers.note_units.NOTE_UNITS`: ft, rad, accelerometer
in ft/s^2; the source is in :mod:`~gncbench.flutter.controllers.note_units`). If ``x' = S x``
are the states in other units (``S`` diagonal, e.g. ``1/0.3048`` for feet, ``180/pi`` for
angles in degrees), a weight ``Q'`` on ``x'`` equals ``S' Q' S`` on the SI states:
:func:`weights_in_si` does this conversion, and :func:`nominal_note_weights` gives the note's
weights on the nominal units converted to a plant's SI variables, the default of
:func:`design_lqg`. :func:`note_weights` are the bare matrices (on whatever units the plant
given to :func:`design_lqg` is in).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter._control import control_errors, python_control
from gncbench.flutter.controllers.law import LinearController, LqgWeights
from gncbench.flutter.controllers.note_units import NOTE_UNITS, UnitSystem, unit_scales
from gncbench.flutter.stability import is_stable

if TYPE_CHECKING:  # python-control imports matplotlib; imported in the functions
    import control

__all__ = [
    "NOTE_WEIGHTS_SCALARS",
    "RICCATI_METHOD",
    "LinearController",
    "LqgDesign",
    "LqgWeights",
    "assemble_lqg_controller",
    "check_weights",
    "design_lqg",
    "design_lqg_schedule",
    "kalman_gain",
    "lqr_gain",
    "nominal_note_weights",
    "note_weights",
    "weights_in_si",
]

NOTE_WEIGHTS_SCALARS: Mapping[str, float] = MappingProxyType(
    {"R": 1.0, "Q": 100.0, "Theta": 1.0, "Xi": 1.0})
"""The note's Eq. (8): R = 1, Q = 100 I, Theta = 1, Xi = I."""

_RICCATI_RESIDUAL_TOL = 1e-6
"""Largest accepted relative Riccati residual ||res|| / (||A'X|| + ||XA|| + ||Q|| + ...)."""

RICCATI_METHOD: str = "scipy"
"""Back end of :func:`control.lqr` / :func:`control.lqe` (see the module docstring)."""

_PSD_TOL = 1e-10
"""Relative tolerance on the smallest eigenvalue of a weight that must be >= 0 (PSD)."""


def note_weights(n_states: int = 8, n_inputs: int = 1, n_outputs: int = 1) -> LqgWeights:
    """The note's Eq. (8) weights: ``R = 1, Q = 100 I, Theta = 1, Xi = I``.

    Parameters
    ----------
    n_states, n_inputs, n_outputs : int
        Plant dimensions (8, 1, 1 for the BACT plant).

    Returns
    -------
    LqgWeights

    Examples
    --------
    >>> w = note_weights()
    >>> float(w.q[0, 0]), float(w.r[0, 0]), w.xi.shape
    (100.0, 1.0, (8, 8))
    """
    s = NOTE_WEIGHTS_SCALARS
    return LqgWeights(
        q=s["Q"] * np.eye(n_states),
        r=s["R"] * np.eye(n_inputs),
        xi=s["Xi"] * np.eye(n_states),
        theta=s["Theta"] * np.eye(n_outputs),
    )


def weights_in_si(
    weights: LqgWeights,
    state_scale: np.ndarray,
    input_scale: np.ndarray | float = 1.0,
    output_scale: np.ndarray | float = 1.0,
) -> LqgWeights:
    """Convert weights given on other units to the SI states the design acts on.

    Parameters
    ----------
    weights : LqgWeights
        Weights on the scaled variables ``x' = S x``, ``u' = S_u u``, ``y' = S_y y``.
    state_scale : array_like, shape (n,)
        Diagonal of ``S`` (e.g. ``180/pi`` for an angle in degrees, ``1/0.3048`` for feet).
    input_scale, output_scale : float or array_like
        Diagonals of ``S_u`` and ``S_y`` (units of the weights' system per SI unit).

    Returns
    -------
    LqgWeights
        ``Q = S Q' S``, ``R = S_u R' S_u``; the noise intensities transform inversely
        (``Xi = S^-1 Xi' S^-1``, ``Theta = S_y^-1 Theta' S_y^-1``).
    """
    s = np.diag(np.asarray(state_scale, dtype=float))
    su = np.diag(np.atleast_1d(np.asarray(input_scale, dtype=float)))
    sy = np.diag(np.atleast_1d(np.asarray(output_scale, dtype=float)))
    si, syi = np.linalg.inv(s), np.linalg.inv(sy)
    return LqgWeights(
        q=s @ weights.q @ s, r=su @ weights.r @ su, xi=si @ weights.xi @ si,
        theta=syi @ weights.theta @ syi,
    )


def nominal_note_weights(plant: control.StateSpace, units: UnitSystem = NOTE_UNITS
                         ) -> LqgWeights:
    """The note's Eq. (8) read on ``units`` (default the nominal ft, rad), on the plant's SI.

    Parameters
    ----------
    plant : control.StateSpace
        A plant of :mod:`gncbench.flutter.model.plant` (its state, input and output names give
        each variable's unit, :func:`~gncbench.flutter.controllers.note_units.variable_scale`);
        only the design input ``delta_cmd`` and the measured outputs are used.
    units : UnitSystem
        Unit system the weights ``Q = 100 I, R = 1, Xi = I, Theta = 1`` are read on.

    Returns
    -------
    LqgWeights
        :func:`note_weights` converted by :func:`weights_in_si`.

    Raises
    ------
    InputError
        If a state or output name has no known unit (a plant not built by the package: give
        the weights explicitly).

    Examples
    --------
    On ft and rad a plunge weight of 100 per ft^2 is ``100 / 0.3048^2`` per m^2:

    >>> from gncbench.flutter.model.plant import plant
    >>> from gncbench.flutter.model.conditions import DESIGN_POINTS
    >>> w = nominal_note_weights(plant(DESIGN_POINTS.max_q_point))
    >>> round(float(w.q[0, 0]), 3), float(w.q[1, 1]), round(float(w.theta[0, 0]), 8)
    (1076.391, 100.0, 0.09290304)
    """
    states = [str(n) for n in plant.state_labels]
    inputs = [str(n) for n in plant.input_labels][:1]
    outputs = [str(n) for n in plant.output_labels]
    sx, su, sy = unit_scales(states, units, input_names=inputs, output_names=outputs)
    return weights_in_si(note_weights(len(sx), len(su), len(sy)), sx, su, sy)


@dataclass(frozen=True)
class LqgDesign:
    """Result of a full-order LQG design.

    Attributes
    ----------
    k : ndarray, shape (m, n)
        Regulator gain, ``u = -K xhat`` (rad per SI state unit).
    l_gain : ndarray, shape (n, p)
        Kalman gain (SI state units per m/s^2).
    x_reg, p_est : ndarray, shape (n, n)
        Stabilising solutions of the control and filter Riccati equations.
    regulator_poles, estimator_poles : ndarray of complex
        Eigenvalues of ``A - B K`` and ``A - L C`` (1/s).
    controller : LinearController
        The compensator ``u = K(s) y``.
    weights : LqgWeights
    residuals : dict of float
        Relative residuals of both Riccati equations.
    """

    k: np.ndarray
    l_gain: np.ndarray
    x_reg: np.ndarray
    p_est: np.ndarray
    regulator_poles: np.ndarray
    estimator_poles: np.ndarray
    controller: LinearController
    weights: LqgWeights
    residuals: dict[str, float]


def _check_sym_matrix(name: str, m: Any, n: int, *, definite: bool) -> np.ndarray:
    try:
        arr = np.atleast_2d(np.asarray(m, dtype=float))
    except (TypeError, ValueError):
        raise InputError(name, m, f"a real {n}x{n} matrix") from None
    if arr.shape != (n, n):
        raise InputError(name, f"shape {arr.shape}", f"shape ({n}, {n})")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "non-finite entries", "a finite matrix")
    scale = max(1.0, float(np.max(np.abs(arr))))
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-12 * scale):
        raise InputError(name, "a non-symmetric matrix", "a symmetric matrix")
    eig_min = float(np.min(np.linalg.eigvalsh(0.5 * (arr + arr.T))))
    if definite and eig_min <= _PSD_TOL * scale:
        raise InputError(name, f"smallest eigenvalue {eig_min:.3g}", "positive definite")
    if not definite and eig_min < -_PSD_TOL * scale:
        raise InputError(name, f"smallest eigenvalue {eig_min:.3g}", "positive semidefinite")
    return 0.5 * (arr + arr.T)


def check_weights(weights: LqgWeights, n: int, m: int, p: int) -> LqgWeights:
    """Validate shapes and definiteness of ``weights``; raise InputError naming the field.

    Parameters
    ----------
    weights : LqgWeights
    n, m, p : int
        Numbers of plant states, inputs and measured outputs.

    Returns
    -------
    LqgWeights
        Symmetrised copies.
    """
    if not isinstance(weights, LqgWeights):
        raise InputError("weights", type(weights).__name__, "an LqgWeights instance")
    return LqgWeights(
        q=_check_sym_matrix("weights.q", weights.q, n, definite=False),
        r=_check_sym_matrix("weights.r", weights.r, m, definite=True),
        xi=_check_sym_matrix("weights.xi", weights.xi, n, definite=False),
        theta=_check_sym_matrix("weights.theta", weights.theta, p, definite=True),
    )


def _care_residual(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray,
                   x: np.ndarray) -> float:
    res = a.T @ x + x @ a - x @ b @ np.linalg.solve(r, b.T) @ x + q
    scale = (np.linalg.norm(a.T @ x) + np.linalg.norm(x @ a) + np.linalg.norm(q)
             + np.linalg.norm(x @ b @ np.linalg.solve(r, b.T) @ x))
    return float(np.linalg.norm(res) / max(scale, np.finfo(float).tiny))


def lqr_gain(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous LQR gain by :func:`control.lqr` (SciPy back end), checked.

    Parameters
    ----------
    a, b : ndarray
        Plant matrices (SI).
    q, r : ndarray
        State and control weights (units of the cost rate per squared state and input unit).

    Returns
    -------
    k : ndarray, shape (m, n)
        Gain of ``u = -K x`` (input units per state unit).
    x : ndarray, shape (n, n)
        Stabilising Riccati solution (units of ``q`` times seconds).
    poles : ndarray
        Eigenvalues of ``A - B K`` (1/s).

    Raises
    ------
    ConvergenceError
        If the Riccati solve fails, its residual is large, or ``A - B K`` is not stable.
    """
    control = python_control()
    try:
        k, x, _ = control.lqr(a, b, q, r, method=RICCATI_METHOD)
    except control_errors() as exc:  # a failed solve; any other error is a bug and propagates
        raise ConvergenceError("LQR Riccati solve failed", {"error": str(exc)}) from exc
    k, x = np.asarray(k, dtype=float), np.asarray(x, dtype=float)
    poles = np.linalg.eigvals(a - b @ k)
    res = _care_residual(a, b, q, r, x)
    if not np.all(np.isfinite(k)) or res > _RICCATI_RESIDUAL_TOL or not is_stable(poles):
        raise ConvergenceError("LQR Riccati solution not stabilising",
                               {"residual": res, "max_real_pole": float(poles.real.max())})
    return k, x, poles


def kalman_gain(a: np.ndarray, c: np.ndarray, xi: np.ndarray, theta: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous Kalman-Bucy filter gain by :func:`control.lqe` with ``G = I`` (SciPy).

    Parameters
    ----------
    a, c : ndarray
        Plant dynamics and measurement matrices (SI).
    xi : ndarray, shape (n, n)
        Process-noise intensity on the states (state units squared per second).
    theta : ndarray, shape (p, p)
        Measurement-noise intensity (measurement units squared times seconds).

    Returns
    -------
    l_gain : ndarray, shape (n, p)
        Filter gain (state units per measurement unit and second).
    p : ndarray, shape (n, n)
        Steady-state error covariance (state units squared).
    poles : ndarray
        Eigenvalues of ``A - L C`` (1/s).

    Raises
    ------
    ConvergenceError
        If the Riccati solve fails, its residual is large, or ``A - L C`` is not stable.
    """
    control = python_control()
    n = a.shape[0]
    try:
        l_gain, p, _ = control.lqe(a, np.eye(n), c, xi, theta, method=RICCATI_METHOD)
    except control_errors() as exc:  # a failed solve; any other error is a bug and propagates
        raise ConvergenceError("Kalman filter Riccati solve failed", {"error": str(exc)}) from exc
    l_gain, p = np.asarray(l_gain, dtype=float), np.asarray(p, dtype=float)
    poles = np.linalg.eigvals(a - l_gain @ c)
    res = _care_residual(a.T, c.T, xi, theta, p)
    if (not np.all(np.isfinite(l_gain)) or res > _RICCATI_RESIDUAL_TOL
            or not is_stable(poles)):
        raise ConvergenceError("Kalman filter Riccati solution not stabilising",
                               {"residual": res, "max_real_pole": float(poles.real.max())})
    return l_gain, p, poles


def assemble_lqg_controller(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray,
                            k: np.ndarray, l_gain: np.ndarray) -> control.StateSpace:
    """The observer-based compensator ``u = K(s) y`` from regulator and filter gains.

    ``xhat' = A xhat + B u + L (y - C xhat - D u)``, ``u = -K xhat``, so
    ``A_k = A - B K - L C + L D K``, ``B_k = L``, ``C_k = -K``, ``D_k = 0``.

    Parameters
    ----------
    a, b, c, d : ndarray
        Plant matrices from ``u`` (rad) to ``y`` (m/s^2), SI states.
    k, l_gain : ndarray
        Regulator gain (input units per state unit) and filter gain (state units per
        measurement unit and second).

    Returns
    -------
    control.StateSpace
        Controller with input ``y`` and output ``u``; its states estimate the plant's states.
    """
    control = python_control()
    ak = a - b @ k - l_gain @ c + l_gain @ d @ k
    n = a.shape[0]
    return control.ss(ak, l_gain, -k, np.zeros((k.shape[0], l_gain.shape[1])),
                      states=[f"xhat{i + 1}" for i in range(n)], inputs=["y"],
                      outputs=["delta_cmd"])


def _plant_matrices(plant: control.StateSpace) -> tuple[np.ndarray, ...]:
    control = python_control()
    if not isinstance(plant, control.StateSpace):
        raise InputError("plant", type(plant).__name__, "a control.StateSpace")
    if plant.ninputs != 1 or plant.noutputs != 1:
        raise InputError("plant", f"{plant.ninputs} inputs, {plant.noutputs} outputs",
                         "one input (delta_cmd) and one output (the measurement)")
    return (np.asarray(plant.A, float), np.asarray(plant.B, float),
            np.asarray(plant.C, float), np.asarray(plant.D, float))


def design_lqg(plant: control.StateSpace, weights: LqgWeights | None = None, *,
               name: str = "lqg", design_point: tuple[float, float] | None = None) -> LqgDesign:
    """Design the full-order LQG compensator of ``plant``.

    Parameters
    ----------
    plant : control.StateSpace
        SISO plant from ``delta_cmd`` (rad) to the measurement (accelerometer, m/s^2), on the
        states the weights act on (the package's SI states).
    weights : LqgWeights, optional
        Defaults to the note's Eq. (8) on its nominal units (ft, rad, accelerometer in
        ft/s^2), :func:`nominal_note_weights`; the plant's variables must then be named as
        the package's. :func:`note_weights` gives the bare matrices on the plant's own units.
    name : str
        Name given to the controller.
    design_point : tuple of float, optional
        ``(mach, q_psf)`` (-, psf) recorded in the controller.

    Returns
    -------
    LqgDesign

    Raises
    ------
    InputError
        If the plant is not SISO, the weights have the wrong shape or definiteness, or they
        are omitted for a plant whose variables have no known unit (parameter ``weights``).
    ConvergenceError
        If a Riccati equation has no stabilising solution.

    Examples
    --------
    >>> import control
    >>> p = control.ss([[0.0, 1.0], [-4.0, 0.1]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    >>> d = design_lqg(p, note_weights(2))
    >>> bool(d.regulator_poles.real.max() < 0), d.controller.order
    (True, 2)
    """
    a, b, c, d = _plant_matrices(plant)
    n = a.shape[0]
    if weights is None:
        try:
            weights = nominal_note_weights(plant)
        except InputError as exc:
            raise InputError("weights", None, "explicit LqgWeights for a plant whose variables "
                             "are not named as the package's", str(exc)) from None
    w = check_weights(weights, n, 1, 1)
    k, x, reg_poles = lqr_gain(a, b, w.q, w.r)
    l_gain, p, est_poles = kalman_gain(a, c, w.xi, w.theta)
    ctrl = assemble_lqg_controller(a, b, c, d, k, l_gain)
    residuals = {"regulator": _care_residual(a, b, w.q, w.r, x),
                 "estimator": _care_residual(a.T, c.T, w.xi, w.theta, p)}
    diag = {"riccati_residuals": residuals,
            "controller_max_real_eig": float(np.linalg.eigvals(ctrl.A).real.max())}
    return LqgDesign(
        k=k, l_gain=l_gain, x_reg=x, p_est=p, regulator_poles=reg_poles, estimator_poles=est_poles,
        controller=LinearController(name=name, system=ctrl, design_point=design_point,
                                    diagnostics=diag),
        weights=w, residuals=residuals,
    )


def design_lqg_schedule(
    points: Iterable[Any],
    plant_fn: Callable[[Any], control.StateSpace],
    weights: LqgWeights | None = None,
) -> dict[tuple[float, float], LqgDesign]:
    """One LQG design at every design point ("lqg-scheduled").

    Parameters
    ----------
    points : iterable
        Flight conditions with ``mach`` and ``q_psf`` attributes.
    plant_fn : callable
        ``plant_fn(condition) -> StateSpace`` from ``delta_cmd`` to the measurement.
    weights : LqgWeights, optional
        Defaults to the note's Eq. (8) on its nominal units (:func:`nominal_note_weights`).

    Returns
    -------
    dict
        ``{(mach, q_psf): LqgDesign}``.
    """
    out: dict[tuple[float, float], LqgDesign] = {}
    for cond in points:
        key = (float(cond.mach), float(cond.q_psf))
        out[key] = design_lqg(plant_fn(cond), weights, name="lqg-scheduled", design_point=key)
    return out
