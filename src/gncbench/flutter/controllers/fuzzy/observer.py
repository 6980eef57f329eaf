"""Full-order Luenberger observer of the plant states from the accelerometer.

The fuzzy controller of the flutter note (Eq. 9) feeds back the estimates ``x2hat`` (pitch,
rad) and ``x4hat`` (pitch rate, rad/s) of "a full-order Luenberger observer based on the
measurement y". The note does not give the observer poles; they are chosen here by a stated
rule (:data:`OBSERVER_SPEED_FACTOR`, :data:`OBSERVER_MIN_DAMPING`): every lightly damped or
unstable pole of the design plant (damping ratio below the minimum: the flutter and plunge
modes) is moved to ``factor * |lambda|`` in magnitude with the minimum damping ratio (unstable
flutter poles are mirrored into the left half plane); the well-damped poles (the aerodynamic
lags, the actuator) are kept where they are: they already decay fast, and moving them would
only cost gain (with one output, moving the near-repeated lag poles is also ill-conditioned).
The gain is computed by pole placement (:func:`control.place`, the Kautsky-Nichols-Van
Dooren / Tits-Yang algorithm).

The observer uses the accelerometer's feed-through ``D`` (the flap's non-circulatory loads make
the acceleration depend on the commanded deflection through the actuator), so the innovation is
``y - C xhat - D u``.

Observability is checked by the Popov-Belevitch-Hautus test (``|C v| / |v|`` for every
eigenvector ``v`` of ``A``): the rank of the Krylov observability matrix is numerically
meaningless here (its condition number is above 1e30, because the states span
six orders of magnitude in their natural units).

Hand-written around :func:`control.place` only for the pole rule, the checks and the result
type; the linear algebra is python-control's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from gncbench._validate import check_positive, check_range
from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter._control import python_control

if TYPE_CHECKING:  # python-control imports matplotlib; imported lazily in the functions
    import control

__all__ = [
    "OBSERVER_MIN_DAMPING",
    "OBSERVER_SPEED_FACTOR",
    "Observer",
    "design_observer",
    "observer_poles",
    "pbh_observability",
]

OBSERVER_SPEED_FACTOR: float = 2.0
"""Observer pole magnitude as a multiple of the design plant's pole magnitude (-). Twice as
fast as the plant is the textbook rule of thumb (Franklin, Powell and Emami-Naeini, "Feedback
Control of Dynamic Systems", sec. 7.7: estimator poles 2-6 times faster than the controller's);
the lower end is taken because the accelerometer feed-through makes a fast observer a
high-gain one."""
OBSERVER_MIN_DAMPING: float = 0.5
"""Smallest damping ratio of an observer pole (-): the plant's flutter and plunge modes have
damping ratios near zero (or negative), which an observer should not copy."""
_PLACEMENT_RTOL: float = 1e-6
"""Accepted relative distance between the requested and the achieved observer poles."""


@dataclass(frozen=True)
class Observer:
    """A full-order Luenberger observer ``xhat' = A xhat + B u + L (y - C xhat - D u)``.

    Attributes
    ----------
    A, B, C, D : ndarray
        Design-plant matrices (SI; ``B`` and ``D`` for the command input ``delta_cmd`` only).
    L : ndarray, shape (n, 1)
        Observer gain ((state unit) per (m/s^2)).
    poles : ndarray of complex
        Requested observer poles (1/s); :attr:`achieved_poles` are the eigenvalues of
        ``A - L C``.
    plant_poles : ndarray of complex
        Poles of the design plant (1/s).
    diagnostics : dict
        ``pbh_min`` (smallest ``|C v|/|v|`` over the plant's eigenvectors), ``placement_error``
        (largest relative distance between requested and achieved poles), ``speed_factor``,
        ``min_damping``.
    """

    A: NDArray[np.float64]
    B: NDArray[np.float64]
    C: NDArray[np.float64]
    D: NDArray[np.float64]
    L: NDArray[np.float64]
    poles: NDArray[np.complex128]
    plant_poles: NDArray[np.complex128]
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of observer states."""
        return int(self.A.shape[0])

    @property
    def error_dynamics(self) -> NDArray[np.float64]:
        """``A - L C`` (1/s): the estimation error obeys ``e' = (A - L C) e`` on the design
        plant."""
        return self.A - self.L @ self.C

    @property
    def achieved_poles(self) -> NDArray[np.complex128]:
        """Eigenvalues of ``A - L C`` (1/s)."""
        return np.linalg.eigvals(self.error_dynamics)


def observer_poles(
    plant_poles: NDArray[np.complex128],
    speed_factor: float = OBSERVER_SPEED_FACTOR,
    min_damping: float = OBSERVER_MIN_DAMPING,
) -> NDArray[np.complex128]:
    """The observer poles of the stated rule.

    A plant pole ``lambda`` with damping ratio ``-Re lambda / |lambda|`` below ``min_damping``
    becomes ``speed_factor |lambda| (-zeta + j sqrt(1 - zeta^2))`` with ``zeta = min_damping``
    (the sign of the imaginary part kept; a real one, i.e. an unstable real pole, becomes
    ``-speed_factor |lambda|``); the other poles are kept.

    Parameters
    ----------
    plant_poles : array of complex
        Poles of the design plant (1/s), conjugate pairs complete.
    speed_factor : float
        Magnitude multiple (-), > 0.
    min_damping : float
        Smallest damping ratio (-), in [0, 1].

    Returns
    -------
    ndarray of complex
        Observer poles (1/s), same order.

    Examples
    --------
    >>> mu = observer_poles(np.array([0.5 + 25j, 0.5 - 25j, -20.0, 3.0]), 2.0, 0.5)
    >>> [(round(float(z.real), 2), round(float(z.imag), 2)) for z in mu]
    [(-25.0, 43.31), (-25.0, -43.31), (-20.0, 0.0), (-6.0, 0.0)]
    """
    speed_factor = check_positive("speed_factor", speed_factor)
    min_damping = check_range("min_damping", min_damping, 0.0, 1.0)
    lam = np.asarray(plant_poles, dtype=complex)
    mag = np.abs(lam)
    if np.any(mag == 0.0):
        raise InputError("plant_poles", "a pole at s = 0", "non-zero poles")
    out = np.empty_like(lam)
    for i, (p, r) in enumerate(zip(lam, mag, strict=True)):
        if -p.real / r >= min_damping:
            out[i] = p
        elif abs(p.imag) <= 1e-12 * r:
            out[i] = -speed_factor * r
        else:
            z = min_damping
            out[i] = speed_factor * r * complex(-z, math.copysign(math.sqrt(1 - z * z), p.imag))
    return out


def pbh_observability(a: NDArray[np.float64], c: NDArray[np.float64]) -> float:
    """Smallest ``|C v| / |v|`` over the eigenvectors ``v`` of ``A`` (PBH test; 0 = unobservable).

    Parameters
    ----------
    a : ndarray, shape (n, n)
        State matrix (1/s).
    c : ndarray, shape (p, n)
        Output matrix (output units per state unit).

    Returns
    -------
    float
        In the units of ``C`` per unit of the eigenvector (scale-dependent; > 0 means every
        mode is seen by the output).
    """
    _, v = np.linalg.eig(np.asarray(a, float))
    cv = np.linalg.norm(np.asarray(c, float) @ v, axis=0) / np.linalg.norm(v, axis=0)
    return float(cv.min())


def design_observer(
    plant: control.StateSpace,
    *,
    speed_factor: float = OBSERVER_SPEED_FACTOR,
    min_damping: float = OBSERVER_MIN_DAMPING,
) -> Observer:
    """Full-order Luenberger observer of ``plant`` from its first output, poles by the rule.

    Parameters
    ----------
    plant : control.StateSpace
        Design plant; input 0 is ``delta_cmd`` (rad), output 0 the accelerometer (m/s^2).
        Other inputs (the gust) and outputs are ignored.
    speed_factor, min_damping : float
        See :func:`observer_poles` (-).

    Returns
    -------
    Observer

    Raises
    ------
    InputError
        If ``plant`` is not a state-space model or a mode is unobservable from the output.
    ConvergenceError
        If pole placement misses the requested poles by more than a relative 1e-6.

    Examples
    --------
    >>> from gncbench.flutter.model.conditions import DESIGN_POINTS
    >>> from gncbench.flutter.model.plant import plant
    >>> obs = design_observer(plant(DESIGN_POINTS.max_q_point))
    >>> bool(np.all(obs.achieved_poles.real < 0))
    True
    """
    control = python_control()

    if not isinstance(plant, control.StateSpace):
        raise InputError("plant", type(plant).__name__, "a control.StateSpace")
    a = np.asarray(plant.A, float)
    b = np.asarray(plant.B, float)[:, :1]
    c = np.asarray(plant.C, float)[:1, :]
    d = np.asarray(plant.D, float)[:1, :1]
    pbh = pbh_observability(a, c)
    if not pbh > 1e-9 * max(1.0, float(np.abs(c).max())):
        raise InputError("plant", f"PBH minimum {pbh:.3g}", "every mode observable from y")
    lam = np.linalg.eigvals(a)
    poles = observer_poles(lam, speed_factor, min_damping)
    gain = np.asarray(control.place(a.T, c.T, poles), float).T
    achieved = np.linalg.eigvals(a - gain @ c)
    err = max(float(np.min(np.abs(achieved - p)) / abs(p)) for p in poles)
    if not err < _PLACEMENT_RTOL:
        raise ConvergenceError(
            "observer pole placement missed the requested poles",
            {"placement_error": err, "requested": poles.tolist(), "achieved": achieved.tolist()},
        )
    return Observer(
        A=a, B=b, C=c, D=d, L=gain, poles=poles, plant_poles=lam,
        diagnostics={"pbh_min": pbh, "placement_error": err, "speed_factor": speed_factor,
                     "min_damping": min_damping},
    )
