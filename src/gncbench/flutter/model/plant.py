"""Linear state-space model of the benchmark wing on the PAPA mount, with actuator.

States, in this order (SI), for ``n`` lag terms of the rational approximation::

    x = [h, theta, hdot, thetadot, lag1_fh, lag1_ftheta, ..., lagn_ftheta, delta, deltadot]

* ``h`` -- plunge of the pitch axis, m, **positive down**;
* ``theta`` -- pitch angle, rad, **positive nose up** (the note's ``x2``; ``thetadot`` is
  ``x4``);
* ``hdot``, ``thetadot`` -- their rates, m/s and rad/s;
* ``lagl_fh``, ``lagl_ftheta`` -- aerodynamic lag states of lag ``l`` (-): the part of the
  generalised force on ``h`` (over ``q c s``) and on ``theta`` (over ``q c^2 s``) carried by
  Roger's lag term ``l``;
* ``delta`` -- trailing-edge control-surface deflection, rad, **positive trailing edge down**;
* ``deltadot`` -- its rate, rad/s.

Inputs: ``delta_cmd`` (commanded deflection, rad) and, with ``gust=True``, ``w_gust`` (vertical
gust velocity, m/s, **positive up**). Outputs by name (:data:`OUTPUT_NAMES`): ``accel``
(vertical acceleration at the feedback accelerometer, ``WingAssumptions.accelerometer_chord_
fraction``, m/s^2, positive down like ``h``), ``accel_le``, ``accel_3c4``, ``accel_te`` (the same
at the leading edge, three-quarter chord and trailing edge), and the structural and actuator
states.

Equations (derivation in ``docs/flutter_plant.md``). With ``xi = [h, theta, delta]``,
``V`` the airspeed, ``b`` the semichord and ``A_i`` the Roger coefficients of the
doublet-lattice forces at the Mach number (:mod:`gncbench.flutter.model.rfa`), the generalised
aerodynamic forces on ``h`` and ``theta`` are

    F = q [A0 xi + A1 (b/V) xidot + A2 (b/V)^2 xiddot + S sum_l z_l],
    z_l' = S^-1 A_(l+2) xidot - gamma_l (V/b) z_l,     S = diag(c s, c^2 s),

(Roger's per-coordinate lag states ``x_l = p / (p + gamma_l) xi`` enter the forces only through
the two rows of ``A_(l+2)``, so the model keeps those two combinations, ``z_l = S^-1 A_(l+2)
x_l``: the third combination acts on no force, and keeping it would leave one unobservable
mode per lag), with the structural equations ``M_s [hdd, thdd] + C_s [hd, thd] +
K_s [h, th] = F`` and the second-order actuator
``deltaddot = wa**2 (delta_cmd - delta) - 2 za wa deltadot``. The gust is a vertical velocity
uniform over the wing: it enters as the plunge-rate normalwash it
equals, ``hdot -> hdot + w_gust`` in the ``A1`` and lag terms of the plunge column (the
apparent-mass term of the gust's own acceleration is neglected). The control surface's own
inertia and the hinge moment do not act on the structure (the actuator is stiff).

The matrix core :func:`plant_matrices` works on arrays of dynamic pressure at one Mach number
(used by the boundary solver); :func:`plant` wraps one condition in a python-control
``StateSpace`` with names. Hand-written: the assembly of a rational aeroelastic model is a
few dozen lines of algebra, must be fast (< 1 ms per plant) and exists in no library.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gncbench._validate import check_choice
from gncbench.errors import InputError, InputTypeError
from gncbench.flutter._control import python_control
from gncbench.flutter.model.aero_tables import table_for
from gncbench.flutter.model.conditions import FlightCondition
from gncbench.flutter.model.rfa import RogerFit, roger_fit_cached
from gncbench.flutter.model.wing import DEFAULT_WING, Wing

if TYPE_CHECKING:
    import control

__all__ = [
    "INPUT_NAMES",
    "INPUT_UNITS",
    "OUTPUT_NAMES",
    "OUTPUT_UNITS",
    "STATE_NAMES",
    "STATE_UNITS",
    "PlantMatrices",
    "aero_coefficients",
    "plant",
    "plant_matrices",
    "rational_fit",
    "state_names",
    "state_units",
]

_LAG_ROWS: tuple[str, ...] = ("fh", "ftheta")


def state_names(n_lags: int) -> tuple[str, ...]:
    """State names of the plant with ``n_lags`` lag terms (module docstring).

    Parameters
    ----------
    n_lags : int
        Number of lag terms.

    Returns
    -------
    tuple of str
        ``h, theta, hdot, thetadot``, then two lag states per lag term
        (``lag<j>_fh``, ``lag<j>_ftheta``), then ``delta, deltadot``.
    """
    lags = tuple(f"lag{j + 1}_{c}" for j in range(n_lags) for c in _LAG_ROWS)
    return ("h", "theta", "hdot", "thetadot", *lags, "delta", "deltadot")


def state_units(n_lags: int) -> tuple[str, ...]:
    """Units of :func:`state_names` (SI).

    Parameters
    ----------
    n_lags : int
        Number of lag terms.

    Returns
    -------
    tuple of str
        ``m, rad, m/s, rad/s``, ``-`` for each lag state, then ``rad, rad/s``.
    """
    return ("m", "rad", "m/s", "rad/s", *(("-", "-") * n_lags), "rad", "rad/s")


STATE_NAMES: tuple[str, ...] = state_names(DEFAULT_WING.aero.n_lags)
"""State names of the default plant (five lags: 16 states)."""
STATE_UNITS: tuple[str, ...] = state_units(DEFAULT_WING.aero.n_lags)
"""Their units."""
INPUT_NAMES: tuple[str, ...] = ("delta_cmd", "w_gust")
INPUT_UNITS: tuple[str, ...] = ("rad", "m/s")
SENSORS: Mapping[str, float | None] = MappingProxyType({
    "accel": None, "accel_le": 0.0, "accel_3c4": 0.75, "accel_te": 1.0,
})
"""Accelerometer outputs and their chordwise positions (fraction of chord from the leading
edge); ``accel`` is at ``WingAssumptions.accelerometer_chord_fraction``."""
OUTPUT_NAMES: tuple[str, ...] = (
    *SENSORS, "h", "theta", "hdot", "thetadot", "delta", "deltadot",
)
OUTPUT_UNITS: tuple[str, ...] = (
    "m/s^2", "m/s^2", "m/s^2", "m/s^2", "m", "rad", "m/s", "rad/s", "rad", "rad/s",
)


@dataclass(frozen=True)
class PlantMatrices:
    """State-space matrices ``xdot = A x + B u``, ``y = C x + D u`` (SI), all outputs.

    Attributes
    ----------
    A : ndarray, shape (..., n, n)
        ``n = 6 + 2 n_lags`` states, :func:`state_names` order.
    B : ndarray, shape (..., n, 2)
        Columns: ``delta_cmd`` (rad), ``w_gust`` (m/s).
    C : ndarray, shape (..., 10, n)
        Rows in :data:`OUTPUT_NAMES` order.
    D : ndarray, shape (..., 10, 2)
    aero : ndarray, shape (3 + n_lags, 3, 3)
        The Roger coefficients used (after the factors of ``Wing.aero``), in the units of
        :class:`gncbench.flutter.model.aero_tables.AeroTable`.
    poles : ndarray, shape (n_lags,)
        Lag poles ``gamma_l`` (-).
    """

    A: NDArray[np.float64]
    B: NDArray[np.float64]
    C: NDArray[np.float64]
    D: NDArray[np.float64]
    aero: NDArray[np.float64]
    poles: NDArray[np.float64]


def rational_fit(wing: Wing = DEFAULT_WING) -> RogerFit:
    """Roger's approximation of the wing's doublet-lattice table (cached per geometry).

    Parameters
    ----------
    wing : Wing
        Parameter set (its geometry selects the table, ``aero.n_lags`` the fit).

    Returns
    -------
    RogerFit
        The fit (cached: the same object for the same geometry and number of lags).
    """
    return roger_fit_cached(table_for(wing.geometry()), wing.aero.n_lags)


def aero_coefficients(mach: float, wing: Wing = DEFAULT_WING) -> NDArray[np.float64]:
    """Roger coefficients at one Mach number with the factors of ``wing.aero`` applied.

    Parameters
    ----------
    mach : float
        Mach number (-).
    wing : Wing
        Parameter set.

    Returns
    -------
    ndarray, shape (3 + n_lags, 3, 3)
        ``A0, A1, A2, A3, ...``; rows and columns ``h, theta, delta`` (SI, per unit dynamic
        pressure).
    """
    a = wing.aero
    c = rational_fit(wing).at_mach(mach) * a.section_factor
    if a.flap_effectiveness != 1.0:
        c[:, :, 2] *= a.flap_effectiveness
    if a.centre_shift != 0.0:
        # Lift moved aft by dx c: the nose-up moment changes by -L dx c = F_h dx c.
        c[:, 1, :] += a.centre_shift * wing.data.chord * c[:, 0, :]
    if a.lag_amplitude != 1.0:
        c[3:] *= a.lag_amplitude
    return c


def plant_matrices(
    mach: float, q_pa: ArrayLike, speed_of_sound: float, wing: Wing = DEFAULT_WING
) -> PlantMatrices:
    """Matrices of the plant at one Mach number for one or many dynamic pressures (SI core).

    No input validation beyond the Mach range of the table (use :class:`FlightCondition` and
    :func:`plant` at the API edge).

    Parameters
    ----------
    mach : float
        Mach number (-).
    q_pa : float or array_like, shape (n,)
        Dynamic pressure(s), Pa.
    speed_of_sound : float
        Speed of sound, m/s.
    wing : Wing
        Parameter set.

    Returns
    -------
    PlantMatrices
        With leading shape ``(n,)`` if ``q_pa`` is an array, none if it is a scalar.
    """
    q = np.asarray(q_pa, dtype=float)
    scalar = q.ndim == 0
    q = np.atleast_1d(q)
    nq = q.shape[0]
    d, s = wing.data, wing.assumptions
    c = aero_coefficients(mach, wing)
    gam = rational_fit(wing).poles
    nl = gam.size
    ns = 6 + 2 * nl
    iv = ns - 2  # index of delta
    V = float(mach) * float(speed_of_sound)
    b = wing.geometry().semichord
    w = V / b
    wa = s.actuator_natural_frequency
    za = s.actuator_damping_ratio

    # Structure.
    ms, cs, ks = wing.structural_matrices()

    qq = q[:, None, None]
    a0, a1, a2 = c[0, :2], c[1, :2], c[2, :2]  # rows h, theta: (2, 3)
    mtot = ms[None] - qq * (a2[None, :, :2] / w**2)
    # Right-hand side of mtot [hdd, thdd] = R x + Ru u.
    r = np.zeros((nq, 2, ns))
    ru = np.zeros((nq, 2, 2))
    r[:, :, 0:2] = -ks + qq * a0[None, :, :2]
    r[:, :, 2:4] = -cs + qq * (a1[None, :, :2] / w)
    sc = np.array([d.chord * d.span, d.chord**2 * d.span])  # S: force, moment scales
    for lag in range(nl):
        r[:, 0, 4 + 2 * lag] = q * sc[0]
        r[:, 1, 5 + 2 * lag] = q * sc[1]
    # Control-surface mode: delta, deltadot and deltaddot from the actuator.
    f0, f1, f2 = a0[:, 2], a1[:, 2] / w, a2[:, 2] / w**2
    r[:, :, iv] += q[:, None] * (f0 - wa**2 * f2)[None]
    r[:, :, iv + 1] += q[:, None] * (f1 - 2.0 * za * wa * f2)[None]
    ru[:, :, 0] = q[:, None] * (wa**2 * f2)[None]
    # Gust: plunge-rate normalwash in the A1 term of the plunge column.
    ru[:, :, 1] = q[:, None] * (a1[:, 0] / w)[None]
    acc = np.linalg.solve(mtot, np.concatenate([r, ru], axis=2))  # (nq, 2, ns+2)

    A = np.zeros((nq, ns, ns))
    B = np.zeros((nq, ns, 2))
    A[:, 0, 2] = 1.0
    A[:, 1, 3] = 1.0
    A[:, 2:4, :] = acc[:, :, :ns]
    B[:, 2:4, :] = acc[:, :, ns:]
    rate_cols = (2, 3, iv + 1)  # hdot, thetadot, deltadot
    for lag in range(nl):
        al = c[3 + lag, :2] / sc[:, None]  # (2, 3)
        rows = slice(4 + 2 * lag, 6 + 2 * lag)
        for j, col in enumerate(rate_cols):
            A[:, rows, col] = al[:, j]
        A[:, rows, rows] = -gam[lag] * w * np.eye(2)
        B[:, rows, 1] = al[:, 0]  # gust: hdot -> hdot + w_gust
    A[:, iv, iv + 1] = 1.0
    A[:, iv + 1, iv] = -(wa**2)
    A[:, iv + 1, iv + 1] = -2.0 * za * wa
    B[:, iv + 1, 0] = wa**2

    no = len(OUTPUT_NAMES)
    C = np.zeros((nq, no, ns))
    D = np.zeros((nq, no, 2))
    for i, frac in enumerate(SENSORS.values()):
        xf = s.accelerometer_chord_fraction if frac is None else frac
        x_acc = (xf - d.pitch_axis_fraction) * d.chord
        C[:, i, :] = A[:, 2, :] + x_acc * A[:, 3, :]
        D[:, i, :] = B[:, 2, :] + x_acc * B[:, 3, :]
    for i, k in enumerate((0, 1, 2, 3, iv, iv + 1)):
        C[:, len(SENSORS) + i, k] = 1.0
    if scalar:
        return PlantMatrices(A[0], B[0], C[0], D[0], c, gam)
    return PlantMatrices(A, B, C, D, c, gam)


def plant(
    condition: FlightCondition,
    *,
    wing: Wing = DEFAULT_WING,
    outputs: Sequence[str] = ("accel",),
    gust: bool = False,
) -> control.StateSpace:
    """The plant at one flight condition as a named python-control ``StateSpace``.

    python-control is imported here, not at module level, because it imports matplotlib;
    the matrix core :func:`plant_matrices` and the boundary solver do not need it.

    Parameters
    ----------
    condition : FlightCondition
        Mach number, dynamic pressure, medium and speed of sound.
    wing : Wing, optional
        Parameter set (published data, assumptions, aerodynamic model).
    outputs : sequence of str
        Output names, from :data:`OUTPUT_NAMES` (``accel`` in m/s^2 positive down, states in SI).
    gust : bool
        Add the second input ``w_gust`` (vertical gust velocity, m/s, positive up).

    Returns
    -------
    control.StateSpace
        States :func:`state_names`, inputs ``delta_cmd`` (rad) [, ``w_gust`` (m/s)], the
        requested outputs.

    Raises
    ------
    InputError
        If ``condition`` is not a FlightCondition or an output name is unknown.

    Examples
    --------
    >>> from gncbench.flutter.model.conditions import DESIGN_POINTS
    >>> sys = plant(DESIGN_POINTS.max_q_point)
    >>> sys.nstates, sys.input_labels, sys.output_labels
    (16, ['delta_cmd'], ['accel'])
    """
    control = python_control()
    if not isinstance(condition, FlightCondition):
        raise InputTypeError("condition", condition, "a FlightCondition")
    outs = list(outputs)
    if not outs:
        raise InputError("outputs", outputs, "a non-empty sequence of " + ", ".join(OUTPUT_NAMES))
    rows = [OUTPUT_NAMES.index(check_choice("outputs", o, OUTPUT_NAMES)) for o in outs]
    pm = plant_matrices(condition.mach, condition.q_pa, condition.speed_of_sound, wing)
    cols = [0, 1] if gust else [0]
    return control.StateSpace(
        pm.A, pm.B[:, cols], pm.C[rows, :], pm.D[np.ix_(rows, cols)],
        states=list(state_names(pm.poles.size)),
        inputs=[INPUT_NAMES[c] for c in cols],
        outputs=outs,
        name=f"bact_M{condition.mach:g}_q{condition.q_psf:g}".replace(".", "p"),
    )
