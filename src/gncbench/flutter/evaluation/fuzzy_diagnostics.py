"""Design checks of a fuzzy flutter controller: the numbers that expose a degenerate design.

A fuzzy controller (Eq. 9 with a Kfuzz surface,
:mod:`gncbench.flutter.controllers.fuzzy.controller`) can pass "stable at
the design point" while being no usable controller: an unstable compensator, no margin, a
command beyond the flap's travel, a Kfuzz that does nothing or that is a switch, estimates
that do not estimate. :func:`diagnose` measures each of these and judges it against a stated
limit (:class:`DesignCheck`); :attr:`FuzzyDiagnostics.checks` lists them in a fixed order, so a
degenerate design shows at a glance (``gncbench flutter evaluate --controller fuzzy`` prints
them first; the report's fuzzy section tabulates them for each design).

What is measured (``ctrl`` at the 24 design points, the frozen gains ``k`` uniform over the
whole Kfuzz output range ``[k_min, k_max]``, 41 of them by default):

* **Influence of Kfuzz.** ``R = |K(j w_f)|`` at one end of the range over the other (the larger
  over the smaller; :func:`gncbench.flutter.controllers.fuzzy.controller.kfuzz_influence`), ``w_f``
  the open-loop
  flutter frequency of the max-q plant; and the least-damped closed-loop mode at max q at
  ``k_min`` and ``k_max`` (eigenvalue and damping ratio).
* **Compensator stability.** The largest real part of the compensator's own eigenvalues over
  the frozen range (:func:`gncbench.flutter.controllers.fuzzy.controller.compensator_abscissa`).
* **Frozen-gain disk margins.** The balanced disk margin of ``L = -K P`` at the plant input
  (the definition of :mod:`gncbench.flutter.analysis.margins`), smallest over the frozen gains, at
  max q and per
  point; 0 where a frozen loop is unstable. Computed by :func:`frozen_disk_margins`, a
  frequency-response form that is checked against :func:`.margins.loop_margins` (SLICOT
  ``AB13DD``) in the tests.
* **Peak command.** ``max |u|`` after the 1 deg pitch disturbance at max q, sampled at every
  RK4 step, against the +-12 deg flap travel (:data:`FLAP_LIMIT_DEG`).
* **Saturation of the inputs.** The fraction of the samples at which ``|x2hat|`` (``|x4hat|``)
  lies beyond the outermost point where a membership function of that input still changes
  (:func:`flat_bounds`: for the Table 1 partitions, the P and N shoulders' saturation), so
  that the Kfuzz surface is flat in that input: in the disturbance response and in the
  turbulence record at max q.
* **Tracking of the estimates.** ``RMS(x2hat - theta) / RMS(theta)`` and
  ``RMS(x4hat - thetadot) / RMS(thetadot)`` in the same two records (the observer starts at
  rest in the disturbance case, as in the sweep).
* **Integration step.** The fastest closed-loop eigenvalue over the 24 points and the frozen
  gains times the RK4 step, against RK4's real-axis stability bound 2.785
  (:data:`RK4_REAL_AXIS_BOUND`); the check also requires every stable ``h lambda`` inside the
  RK4 stability region (amplification ``|R(h lambda)| <= 1``, :func:`rk4_amplification`),
  because that region does not contain the whole half-disc of radius 2.785.

The simulations are those of :mod:`.fuzzy_sweep` (the same initial state,
records, seeds) at the RK4 step ``max_step_s``; halving it must leave every verdict unchanged
(a test runs both).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gncbench._validate import check_int, check_positive
from gncbench.errors import InputError
from gncbench.flutter.analysis.simulate import DEFAULT_GUST, DrydenGust
from gncbench.flutter.controllers.fuzzy.controller import (
    FROZEN_GRID,
    FuzzyController,
    compensator_abscissa,
    compensator_gain,
    flutter_frequency,
    kfuzz_influence,
)
from gncbench.flutter.controllers.fuzzy.loop import AffineLoop, affine_closed_loop
from gncbench.flutter.controllers.fuzzy.simulate import RK4_MAX_STEP_S
from gncbench.flutter.controllers.law import siso
from gncbench.flutter.evaluation.fuzzy_sweep import (
    disturbance_response,
    turbulence_response,
    turbulence_seed,
)
from gncbench.flutter.model.conditions import DESIGN_POINTS, airspeed
from gncbench.flutter.model.plant import plant as _default_plant
from gncbench.units import DEG

if TYPE_CHECKING:  # python-control imports matplotlib; imported lazily in the functions
    import control

__all__ = [
    "CHECK_KEYS",
    "DISK_MARGIN_MIN",
    "FLAP_LIMIT_DEG",
    "INFLUENCE_MIN",
    "RK4_REAL_AXIS_BOUND",
    "SATURATION_MAX",
    "TRACKING_MAX",
    "DesignCheck",
    "FuzzyDiagnostics",
    "Mode",
    "PointDiagnostics",
    "RecordDiagnostics",
    "diagnose",
    "flat_bounds",
    "frozen_disk_margins",
    "rk4_amplification",
    "saturation_fraction",
    "tracking_error",
]

FLAP_LIMIT_DEG: float = 12.0
"""Travel of the BACT trailing-edge flap (deg, either way; Waszak, NASA/TP-1998-206270)."""
INFLUENCE_MIN: float = 1.5
"""Smallest accepted influence ``R`` of Kfuzz on ``|K(j w_f)|`` (-): below it (3.5 dB between
the ends of the range) the schedule hardly changes the loop at the flutter frequency, and the
controller is a fixed linear filter with a fuzzy label."""
DISK_MARGIN_MIN: float = 0.4
"""Smallest accepted frozen-gain disk margin at max q (-). ``alpha = 0.4`` tolerates loop-gain
factors 0.67-1.5 (-3.5 to +3.5 dB) together with +-22.6 deg of phase: half the decibels of the
classical +-6 dB, 45 deg requirement, a floor that separates a usable loop from a degenerate
one, not a flight requirement."""
SATURATION_MAX: float = 0.5
"""Largest accepted fraction of a record with an input of the Kfuzz system on the flat part of
the surface (-): beyond it the membership universes are not scaled to the estimates' range and
Kfuzz acts as a switch rather than a schedule."""
TRACKING_MAX: float = 0.5
"""Largest accepted ``RMS(estimate - state) / RMS(state)`` of ``x2hat`` and ``x4hat`` (-):
beyond it the "estimates" Kfuzz is scheduled on are not estimates of pitch and pitch rate."""
RK4_REAL_AXIS_BOUND: float = 2.785293563405282
"""Stability bound of the classical RK4 method on the negative real axis (-): the root of
``R(-x) = -1`` with ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``."""
MARGIN_FREQUENCIES: int = 2400
"""Log-spaced frequencies of the disk-margin search, 1e-2 to 1e4 rad/s; the frequencies of the
closed-loop poles are added, and the peaks refined (:func:`frozen_disk_margins`)."""
_W_RANGE = (1e-2, 1e4)

_DEG = 1.0 / DEG  # deg per rad

CHECK_KEYS: tuple[str, ...] = (
    "max_q_stable", "compensator_stable", "kfuzz_influence", "disk_margin_max_q",
    "peak_command", "saturation_x2hat_disturbance", "saturation_x4hat_disturbance",
    "saturation_x2hat_turbulence", "saturation_x4hat_turbulence",
    "tracking_x2hat_disturbance", "tracking_x4hat_disturbance",
    "tracking_x2hat_turbulence", "tracking_x4hat_turbulence", "rk4_step",
)


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class DesignCheck:
    """One design check: a measured value against a stated limit.

    Attributes
    ----------
    key : str
        Identifier (stable; the JSON key).
    label : str
        What is measured, in words.
    value : float
        The measured value (in ``unit``).
    limit : float
        The limit (in ``unit``).
    relation : {"<", "<=", ">="}
        ``value relation limit`` passes.
    unit : str
        Unit of ``value`` and ``limit`` (``"-"`` if dimensionless).
    passed : bool
        The check holds (a NaN value fails).
    """

    key: str
    label: str
    value: float
    limit: float
    relation: str
    unit: str
    passed: bool

    @classmethod
    def judge(cls, key: str, label: str, value: float, relation: str, limit: float,
              unit: str = "-") -> DesignCheck:
        """Build the check, deciding ``passed`` from ``value relation limit``.

        Parameters
        ----------
        key : str
            Identifier.
        label : str
            What is measured.
        value : float
            Measured value (units of ``unit``).
        relation : {"<", "<=", ">="}
            The passing relation.
        limit : float
            The limit (units of ``unit``).
        unit : str
            Unit of value and limit.

        Returns
        -------
        DesignCheck
            The check, ``passed`` True when ``value relation limit`` holds (False for a NaN
            value).
        """
        v, lim = float(value), float(limit)
        ops = {"<": v < lim, "<=": v <= lim, ">=": v >= lim}
        if relation not in ops:
            raise InputError("relation", relation, "one of <, <=, >=")
        return cls(key, label, v, lim, relation, unit, bool(ops[relation] and not math.isnan(v)))

    @property
    def verdict(self) -> str:
        """``"PASS"`` or ``"FAIL"``."""
        return "PASS" if self.passed else "FAIL"

    def to_json(self) -> dict[str, Any]:
        """The check as a JSON-ready dict (a non-finite value as ``None``).

        Returns
        -------
        dict of str to object
            ``key``, ``label``, ``value`` (None if not finite), ``limit``, ``relation``,
            ``unit`` and ``passed``.
        """
        return {"key": self.key, "label": self.label, "value": _finite_or_none(self.value),
                "limit": self.limit, "relation": self.relation, "unit": self.unit,
                "passed": self.passed}


@dataclass(frozen=True)
class Mode:
    """A closed-loop eigenvalue and its damping ratio.

    Attributes
    ----------
    real, imag : float
        Real and (non-negative) imaginary part (1/s, rad/s).
    damping : float
        ``-real / |lambda|`` (-); negative for an unstable mode.
    """

    real: float
    imag: float
    damping: float

    @classmethod
    def of(cls, lam: complex) -> Mode:
        """The mode of eigenvalue ``lam``.

        Parameters
        ----------
        lam : complex
            The eigenvalue (1/s).

        Returns
        -------
        Mode
            Its real part (1/s), the magnitude of its imaginary part (rad/s) and its damping
            ratio (-; 0 for ``lam = 0``).
        """
        mag = abs(lam)
        return cls(float(lam.real), abs(float(lam.imag)),
                   float(-lam.real / mag) if mag > 0 else 0.0)

    def to_json(self) -> dict[str, float]:
        """``{"real", "imag", "damping"}``.

        Returns
        -------
        dict of str to float
            ``real`` (1/s), ``imag`` (rad/s) and ``damping`` (-).
        """
        return {"real": self.real, "imag": self.imag, "damping": self.damping}


@dataclass(frozen=True)
class RecordDiagnostics:
    """Saturation, tracking and peaks along one simulated record at max q.

    Attributes
    ----------
    saturation_x2hat, saturation_x4hat : float
        Fraction of the samples with the input on the flat part of the surface (-).
    tracking_x2hat, tracking_x4hat : float
        ``RMS(estimate - state) / RMS(state)`` (-).
    rms_theta_rad, rms_x2hat_rad : float
        RMS of the pitch and of its estimate (rad).
    peak_command_deg : float
        ``max |u|`` (deg).
    kfuzz_range : tuple of float
        Smallest and largest Kfuzz met (-).
    seconds : float
        Record length (s).
    dt_s : float
        Sampling interval (s).
    """

    saturation_x2hat: float
    saturation_x4hat: float
    tracking_x2hat: float
    tracking_x4hat: float
    rms_theta_rad: float
    rms_x2hat_rad: float
    peak_command_deg: float
    kfuzz_range: tuple[float, float]
    seconds: float
    dt_s: float

    def to_json(self) -> dict[str, Any]:
        """The fields as a JSON-ready dict.

        Returns
        -------
        dict of str to object
            The fields by name, tuples as lists (a non-finite value as None).
        """
        return {k: (list(v) if isinstance(v, tuple) else _finite_or_none(v))
                for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class PointDiagnostics:
    """The frozen-gain loop at one design point.

    Attributes
    ----------
    mach, q_psf : float
        The point (q in psf).
    frozen_max_real : float
        Largest closed-loop real part over the frozen gains (1/s).
    disk_margin_min : float
        Smallest frozen-gain disk margin over the frozen gains (-); 0 if a frozen loop is
        unstable.
    disk_margin_k : float
        The frozen Kfuzz (-) where it is reached.
    fastest_rad_s : float
        Largest ``|lambda|`` of the frozen closed loops (1/s).
    """

    mach: float
    q_psf: float
    frozen_max_real: float
    disk_margin_min: float
    disk_margin_k: float
    fastest_rad_s: float

    def to_json(self) -> dict[str, float]:
        """The fields as a JSON-ready dict.

        Returns
        -------
        dict of str to float
            The fields by name (a non-finite value as None).
        """
        return {k: _finite_or_none(v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class FuzzyDiagnostics:
    """The design checks of a fuzzy controller and the numbers behind them.

    Attributes
    ----------
    design : str
        Name of the design (``"max-q"``, ``"envelope"`` or the caller's label).
    k_range : tuple of float
        The Kfuzz output range (-).
    n_frozen : int
        Frozen gains over it (-).
    flutter_frequency_rad_s : float
        ``w_f``, the open-loop flutter frequency at max q (rad/s).
    gain_at_k_min, gain_at_k_max : float
        ``|K(j w_f)|`` at the ends of the range (rad of command per unit of the plant's
        accelerometer output).
    influence : float
        ``R`` (-).
    least_damped_k_min, least_damped_k_max : Mode
        Least-damped closed-loop mode at max q at the ends of the range.
    compensator_max_real : float
        Largest real part of the compensator's eigenvalues over the frozen gains (1/s).
    compensator_max_real_k : float
        The Kfuzz where it is reached (-).
    disk_margin_max_q : float
        Smallest frozen-gain disk margin at max q (-).
    disk_margin_max_q_k : float
        The Kfuzz where it is reached (-).
    disk_margin_max_q_ends : tuple of float
        The disk margins at ``k_min`` and ``k_max`` at max q (-).
    flat_x2hat, flat_x4hat : tuple of float
        The bounds beyond which the surface is flat in that input (rad, rad/s).
    disturbance, turbulence : RecordDiagnostics
        The two records at max q.
    points : tuple of PointDiagnostics
        Per design point.
    fastest_rad_s : float
        Largest closed-loop ``|lambda|`` over the points and frozen gains (1/s).
    fastest_at : tuple of float
        ``(mach, q_psf, k)`` where it is reached.
    rk4_step_s : float
        The RK4 step of the simulations (s).
    rk4_amplification : float
        Largest ``|R(h lambda)|`` over the stable closed-loop eigenvalues (-); at most 1 when
        every one of them lies in the RK4 stability region.
    checks : tuple of DesignCheck
        The checks, in a fixed order.
    """

    design: str
    k_range: tuple[float, float]
    n_frozen: int
    flutter_frequency_rad_s: float
    gain_at_k_min: float
    gain_at_k_max: float
    influence: float
    least_damped_k_min: Mode
    least_damped_k_max: Mode
    compensator_max_real: float
    compensator_max_real_k: float
    disk_margin_max_q: float
    disk_margin_max_q_k: float
    disk_margin_max_q_ends: tuple[float, float]
    flat_x2hat: tuple[float, float]
    flat_x4hat: tuple[float, float]
    disturbance: RecordDiagnostics
    turbulence: RecordDiagnostics
    points: tuple[PointDiagnostics, ...]
    fastest_rad_s: float
    fastest_at: tuple[float, float, float]
    rk4_step_s: float
    rk4_amplification: float
    checks: tuple[DesignCheck, ...]

    @property
    def all_pass(self) -> bool:
        """Every check passes."""
        return all(c.passed for c in self.checks)

    @property
    def failed(self) -> tuple[str, ...]:
        """Keys of the failed checks."""
        return tuple(c.key for c in self.checks if not c.passed)

    def check(self, key: str) -> DesignCheck:
        """The check named ``key``.

        Parameters
        ----------
        key : str
            One of the keys of :attr:`checks`.

        Returns
        -------
        DesignCheck
            The check.
        """
        for c in self.checks:
            if c.key == key:
                return c
        raise InputError("key", key, "one of " + ", ".join(c.key for c in self.checks))

    def to_json(self) -> dict[str, Any]:
        """The diagnostics as a JSON-ready dict (``checks`` first).

        Returns
        -------
        dict of str to object
            ``design``, ``all_pass``, ``checks`` (each :meth:`DesignCheck.to_json`), then the
            fields in JSON form, the flat-zone bounds as ``flat_x2hat_rad`` and
            ``flat_x4hat_radps``, and ``points`` (each :meth:`PointDiagnostics.to_json`).
        """
        return {
            "design": self.design, "all_pass": self.all_pass,
            "checks": [c.to_json() for c in self.checks],
            "k_range": list(self.k_range), "n_frozen": self.n_frozen,
            "flutter_frequency_rad_s": self.flutter_frequency_rad_s,
            "gain_at_k_min": self.gain_at_k_min, "gain_at_k_max": self.gain_at_k_max,
            "influence": _finite_or_none(self.influence),
            "least_damped_k_min": self.least_damped_k_min.to_json(),
            "least_damped_k_max": self.least_damped_k_max.to_json(),
            "compensator_max_real": self.compensator_max_real,
            "compensator_max_real_k": self.compensator_max_real_k,
            "disk_margin_max_q": self.disk_margin_max_q,
            "disk_margin_max_q_k": self.disk_margin_max_q_k,
            "disk_margin_max_q_ends": list(self.disk_margin_max_q_ends),
            "flat_x2hat_rad": list(self.flat_x2hat), "flat_x4hat_radps": list(self.flat_x4hat),
            "disturbance": self.disturbance.to_json(), "turbulence": self.turbulence.to_json(),
            "fastest_rad_s": self.fastest_rad_s, "fastest_at": list(self.fastest_at),
            "rk4_step_s": self.rk4_step_s, "rk4_amplification": self.rk4_amplification,
            "points": [p.to_json() for p in self.points],
        }


def _finite_or_none(x: Any) -> Any:
    if isinstance(x, float | np.floating) and not math.isfinite(float(x)):
        return None
    return float(x) if isinstance(x, float | np.floating) else x


# --------------------------------------------------------------------------- pieces


def flat_bounds(var: Any) -> tuple[float, float]:
    """The interval outside which every membership function of ``var`` is constant.

    For a piecewise-linear term with breakpoints ``(x_i, mu_i)`` the function is constant left
    of the last leading breakpoint with the first value and right of the first trailing one
    with the last value; the interval spans those of all terms, within the universe (inputs
    beyond the universe are clipped, so the surface is flat there too). A term that is not
    piecewise linear (a Gaussian) is never constant: the universe is returned.

    Parameters
    ----------
    var : InputVariable
        An input variable of a :class:`gncbench.fuzzy.FuzzySystem` (its unit).

    Returns
    -------
    tuple of float
        ``(lo, hi)`` in the unit of the variable.

    Examples
    --------
    >>> from gncbench.flutter.controllers.fuzzy.rules import Table1Parameters, table1_system
    >>> p = Table1Parameters()
    >>> lo, hi = flat_bounds(table1_system(p).inputs[0])
    >>> (lo, hi) == (-p.x2_large, p.x2_large)
    True
    """
    lo, hi = float(var.hi), float(var.lo)
    for _name, mf in var.terms:
        pts = getattr(mf, "breakpoints", None)
        if not getattr(mf, "is_piecewise_linear", False) or not pts:
            return float(var.lo), float(var.hi)
        mus = [p[1] for p in pts]
        i = 0
        while i + 1 < len(pts) and mus[i + 1] == mus[0]:
            i += 1
        j = len(pts) - 1
        while j > 0 and mus[j - 1] == mus[-1]:
            j -= 1
        lo, hi = min(lo, float(pts[i][0])), max(hi, float(pts[j][0]))
    if lo > hi:  # every term constant: the surface is flat everywhere
        return 0.0, 0.0
    return max(lo, float(var.lo)), min(hi, float(var.hi))


def saturation_fraction(x: ArrayLike, bounds: tuple[float, float]) -> float:
    """Fraction of the samples of ``x`` strictly outside ``bounds`` (-).

    Parameters
    ----------
    x : array_like
        Samples (any unit).
    bounds : tuple of float
        ``(lo, hi)`` in the unit of ``x`` (:func:`flat_bounds`).

    Returns
    -------
    float
        The fraction, in [0, 1] (-).
    """
    a = np.asarray(x, float).ravel()
    if a.size == 0:
        raise InputError("x", 0, "at least one sample")
    return float(np.mean((a < bounds[0]) | (a > bounds[1])))


def tracking_error(estimate: ArrayLike, state: ArrayLike) -> float:
    """``RMS(estimate - state) / RMS(state)`` (-); inf if the state is identically zero.

    Parameters
    ----------
    estimate, state : array_like
        Samples of the estimate and of the true state (the same unit).

    Returns
    -------
    float
        The relative RMS error (-), >= 0; inf if ``state`` is identically zero.
    """
    e, s = np.asarray(estimate, float).ravel(), np.asarray(state, float).ravel()
    if e.shape != s.shape or e.size == 0:
        raise InputError("estimate, state", (e.size, s.size), "two records of equal length")
    den = math.sqrt(float(np.mean(s**2)))
    num = math.sqrt(float(np.mean((e - s) ** 2)))
    return num / den if den > 0 else math.inf


def rk4_amplification(z: ArrayLike) -> NDArray[np.float64]:
    """``|R(z)|`` of the classical RK4 method, ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24`` (-).

    Parameters
    ----------
    z : array_like
        ``h lambda`` (-), complex.

    Returns
    -------
    ndarray
        ``|R(z)|`` (-), of the shape of ``z``; above 1 the step amplifies that mode.
    """
    zz = np.asarray(z, complex)
    return np.abs(1 + zz * (1 + zz * (0.5 + zz * (1 / 6 + zz / 24))))


# --------------------------------------------------------------------------- disk margins


_MODAL_COND_MAX: float = 1e8
"""Largest eigenvector condition number for which a frequency response is evaluated in modal
form (above it, by one linear solve per frequency)."""


@dataclass(frozen=True)
class _Modal:
    """``C (jwI - A)^-1 B + D`` of a state-space block, evaluated in modal form."""

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    c: NDArray[np.float64]
    d: NDArray[np.float64]
    lam: NDArray[np.complex128] | None
    cv: NDArray[np.complex128] | None
    vb: NDArray[np.complex128] | None

    @classmethod
    def of(cls, a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike) -> _Modal:
        a, b, c = (np.asarray(x, float) for x in (a, b, c))
        dd = np.asarray(d, float)
        lam, v = np.linalg.eig(a)
        if np.linalg.cond(v) > _MODAL_COND_MAX:
            return cls(a, b, c, dd, None, None, None)
        return cls(a, b, c, dd, lam, c @ v, np.linalg.solve(v, b))

    def __call__(self, w: NDArray[np.float64]) -> NDArray[np.complex128]:
        """Shape (nw, ny, nu)."""
        s = 1j * np.asarray(w, float)
        if self.lam is None or self.cv is None or self.vb is None:
            m = s[:, None, None] * np.eye(self.a.shape[0]) - self.a
            x = np.linalg.solve(m, np.broadcast_to(self.b, (s.size, *self.b.shape)))
            return self.c @ x + self.d
        r = 1.0 / (s[:, None] - self.lam[None, :])          # (nw, n)
        return np.einsum("yi,wi,iu->wyu", self.cv, r, self.vb) + self.d


@dataclass(frozen=True)
class _Response:
    """Frequency-response pieces of the Eq. (9) compensator, exact in ``(a2, a4)``.

    With ``Ak = Ak0 + g r^T``, ``r = a2 r2 + a4 r4``, ``Bk = bk``, ``Ck = -K3 r^T``
    (:func:`gncbench.flutter.controllers.fuzzy.controller.controller_matrices`), Sherman-Morrison
    gives
    ``K(s) = -K3 (a2 p2 + a4 p4) / (1 - a2 q2 - a4 q4)`` with ``p = r^T R0 bk``,
    ``q = r^T R0 g`` and ``R0 = (sI - Ak0)^-1``, independent of the gains.
    ``Ak0 = blockdiag(A - L C, [[0, 1], [0, 0]])``, so with ``G(s)`` the observer's
    ``(sI - A + L C)^-1 [L, -K3 (B - L D)]`` (rows ``x2hat``, ``x4hat``):
    ``p2, p4 = G[0, 0], G[1, 0]`` and ``q2, q4 = G[0, 1] - 1/s^2, G[1, 1] - 1/s``.
    """

    observer: _Modal
    k3: float

    @classmethod
    def of(cls, ctrl: FuzzyController) -> _Response:
        obs = ctrl.observer
        n = obs.n
        k3 = float(ctrl.gains.k3)
        b = np.column_stack([np.asarray(obs.L, float)[:, 0],
                             -k3 * np.asarray(obs.B - obs.L @ obs.D, float)[:, 0]])
        c = np.zeros((2, n))
        c[0, 1] = c[1, 3] = 1.0
        return cls(_Modal.of(obs.A - obs.L @ obs.C, b, c, np.zeros((2, 2))), k3)

    def parts(self, w: NDArray[np.float64]) -> NDArray[np.complex128]:
        """``(p2, p4, q2, q4)`` at the frequencies ``w`` (rad/s, > 0), shape (4, nw)."""
        g = self.observer(w)
        s = 1j * np.asarray(w, float)
        return np.array([g[:, 0, 0], g[:, 1, 0], g[:, 0, 1] - 1.0 / s**2,
                         g[:, 1, 1] - 1.0 / s])

    def k(self, parts: NDArray[np.complex128], a2: ArrayLike, a4: ArrayLike
          ) -> NDArray[np.complex128]:
        """``K(j w)`` for coefficients ``a2``, ``a4`` (broadcast against the frequencies)."""
        a2 = np.asarray(a2, float)[..., None]
        a4 = np.asarray(a4, float)[..., None]
        p2, p4, q2, q4 = parts
        return -self.k3 * (a2 * p2 + a4 * p4) / (1.0 - a2 * q2 - a4 * q4)


def _plant_modal(pl: control.StateSpace) -> _Modal:
    return _Modal.of(pl.A, np.asarray(pl.B, float)[:, :1], np.asarray(pl.C, float)[:1, :],
                     np.asarray(pl.D, float)[:1, :1])


def _s_half(k: NDArray[np.complex128], p: NDArray[np.complex128]) -> NDArray[np.float64]:
    """``|S - 1/2|`` with ``S = 1 / (1 + L)``, ``L = -K P``."""
    return np.abs(1.0 / (1.0 - k * p) - 0.5)


def frozen_disk_margins(ctrl: FuzzyController, plant: control.StateSpace, gains_k: ArrayLike,
                        *, eigenvalues: Sequence[ArrayLike] | None = None
                        ) -> NDArray[np.float64]:
    """Balanced disk margin of the frozen-gain loop at each ``k`` (``L = -K P`` at the plant
    input, :mod:`gncbench.flutter.analysis.margins`'s definition); 0 where the closed loop is
    unstable.

    ``alpha = 1 / max_w |S(jw) - 1/2|``. The maximum is searched on
    :data:`MARGIN_FREQUENCIES` log-spaced frequencies and at the imaginary parts of the
    closed-loop poles (where the peaks of lightly damped modes are); the two largest local
    maxima are then refined by three zooms of 48 frequencies each across their
    brackets. The compensator's response is exact in the scheduled coefficients (one
    factorisation per frequency serves every gain). Agrees with
    :func:`gncbench.flutter.analysis.margins.loop_margins` (SLICOT ``AB13DD``) to about 1e-10
    relative (``tests/flutter/test_flutter_fuzzy_diagnostics.py``).

    Parameters
    ----------
    ctrl : FuzzyController
        The controller.
    plant : control.StateSpace
        The plant: input 0 ``delta_cmd`` (rad), output 0 the accelerometer.
    gains_k : array_like
        Frozen Kfuzz values (-).
    eigenvalues : sequence of array_like, optional
        The closed-loop eigenvalues (1/s) at each ``k`` (plant and controller), if known;
        computed otherwise.

    Returns
    -------
    ndarray
        ``alpha`` (-) per gain.
    """
    ks = np.asarray(gains_k, float).ravel()
    resp = _Response.of(ctrl)
    if eigenvalues is None:
        loop = affine_closed_loop(ctrl, plant)
        eigenvalues = [loop.eigenvalues(float(k)) for k in ks]
    if len(eigenvalues) != ks.size:
        raise InputError("eigenvalues", len(eigenvalues), f"one set per gain ({ks.size})")
    w = np.geomspace(*_W_RANGE, MARGIN_FREQUENCIES)
    return _disk_margins(resp, w, resp.parts(w), plant, ctrl, ks,
                         [np.asarray(e, complex) for e in eigenvalues])


_ZOOM: int = 48
"""Frequencies per bracket in each refining zoom of :func:`frozen_disk_margins`."""
_N_ZOOMS: int = 3
"""Refining zooms of :func:`frozen_disk_margins` (each narrows a bracket about 24 times)."""


def _disk_margins(resp: _Response, w: NDArray[np.float64], parts_w: NDArray[np.complex128],
                  plant: control.StateSpace, ctrl: FuzzyController, ks: NDArray[np.float64],
                  lams: list[NDArray[np.complex128]]) -> NDArray[np.float64]:
    a2, a4 = ctrl.gains.coefficients(ks)
    pm = _plant_modal(plant)
    f = _s_half(resp.k(parts_w, a2, a4), pm(w)[:, 0, 0][None, :])  # (nk, nw)
    stable = [i for i, lam in enumerate(lams) if lam.real.max() < 0.0]
    out = np.zeros(ks.size)
    if not stable:
        return out
    # the closed-loop pole frequencies of every stable gain, in one batch
    wes = [np.unique(np.abs(lams[i].imag[(np.abs(lams[i].imag) > w[0])
                                         & (np.abs(lams[i].imag) < w[-1])])) for i in stable]
    we_all = np.concatenate(wes)
    pe, ke = pm(we_all)[:, 0, 0], resp.parts(we_all)
    brackets = []
    start = 0
    for j, i in enumerate(stable):
        sl = slice(start, start + wes[j].size)
        start += wes[j].size
        fe = _s_half(resp.k(ke[:, sl], a2[i], a4[i]), pe[sl])
        ww = np.concatenate([w, wes[j]])
        ff = np.concatenate([f[i], fe])
        order = np.argsort(ww)
        brackets.append(_peaks(ww[order], ff[order], 2))
        out[i] = 1.0 / float(ff.max())
    for _zoom in range(_N_ZOOMS):
        # each bracket's geometric grid (rows of one vectorised call: the same numbers as a
        # call per bracket, without its per-call overhead)
        grids = [np.geomspace(br[:, 0], br[:, 1], _ZOOM, axis=1).ravel() for br in brackets]
        wz = np.concatenate(grids)
        pz, kz = pm(wz)[:, 0, 0], resp.parts(wz)
        start = 0
        for j, i in enumerate(stable):
            sl = slice(start, start + grids[j].size)
            start += grids[j].size
            fz = _s_half(resp.k(kz[:, sl], a2[i], a4[i]), pz[sl])
            out[i] = min(out[i], 1.0 / float(fz.max()))
            brackets[j] = _peaks_per_bracket(grids[j], fz)
    return out


def _peaks_per_bracket(w: NDArray[np.float64], f: NDArray[np.float64]) -> NDArray[np.float64]:
    """The bracket around the maximum within each consecutive block of :data:`_ZOOM`."""
    out = []
    for b in range(w.size // _ZOOM):
        ws, fs = w[b * _ZOOM:(b + 1) * _ZOOM], f[b * _ZOOM:(b + 1) * _ZOOM]
        i = int(np.argmax(fs))
        out.append((ws[max(i - 1, 0)], ws[min(i + 1, ws.size - 1)]))
    return np.array(out)


def _peaks(w: NDArray[np.float64], f: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """Brackets ``(w[i-1], w[i+1])`` of the ``n`` largest local maxima of ``f``."""
    inner = np.nonzero((f[1:-1] >= f[:-2]) & (f[1:-1] >= f[2:]))[0] + 1
    cand = [*inner.tolist(), 0, w.size - 1]
    cand = sorted(set(cand), key=lambda i: -f[i])[:n]
    return np.array([(w[max(i - 1, 0)], w[min(i + 1, w.size - 1)]) for i in cand])


# --------------------------------------------------------------------------- diagnose


def _least_damped(lam: NDArray[np.complex128]) -> Mode:
    modes = [Mode.of(complex(x)) for x in lam]
    return min(modes, key=lambda m: m.damping)


def _state_index(pl: control.StateSpace, name: str) -> int:
    labels = list(pl.state_labels)
    if name not in labels:
        raise InputError("plant", f"states {labels}", f"a plant with a state {name!r}")
    return labels.index(name)


def _record(ctrl: FuzzyController, loop: AffineLoop, sim: Any, i_theta: int, i_q: int,
            flat2: tuple[float, float], flat4: tuple[float, float], seconds: float,
            dt: float) -> RecordDiagnostics:
    z = sim.z[0]
    x2, x4 = z[:, loop.index_x2hat], z[:, loop.index_x4hat]
    th, q = z[:, i_theta], z[:, i_q]
    with np.errstate(over="ignore", invalid="ignore"):
        return RecordDiagnostics(
            saturation_x2hat=saturation_fraction(x2, flat2),
            saturation_x4hat=saturation_fraction(x4, flat4),
            tracking_x2hat=tracking_error(x2, th), tracking_x4hat=tracking_error(x4, q),
            rms_theta_rad=math.sqrt(float(np.mean(th**2))),
            rms_x2hat_rad=math.sqrt(float(np.mean(x2**2))),
            peak_command_deg=float(np.max(np.abs(sim.y[0, 4]))) * _DEG,
            kfuzz_range=(float(np.min(sim.kfuzz[0])), float(np.max(sim.kfuzz[0]))),
            seconds=seconds, dt_s=dt)


def diagnose(
    ctrl: FuzzyController,
    *,
    design: str = "custom",
    points: Iterable[Any] | None = None,
    design_condition: Any = None,
    plant_fn: Any = None,
    gust: DrydenGust = DEFAULT_GUST,
    n_frozen: int = FROZEN_GRID,
    max_step_s: float = RK4_MAX_STEP_S,
) -> FuzzyDiagnostics:
    """Measure and judge the design checks of ``ctrl`` (see the module docstring).

    About 2 s for the 24 points (a quarter of it the two simulations at max q).

    Parameters
    ----------
    ctrl : FuzzyController
        The controller; its ``kfuzz`` a :class:`~.controllers.fuzzy.KfuzzSurface` (the
        simulations evaluate the compiled kernel) with ``system`` the Mamdani system.
    design : str
        Label of the design in the results.
    points : iterable of FlightCondition, optional
        Default the 24 design points.
    design_condition : FlightCondition, optional
        Where the design is judged (influence, modes, margins, simulations); default the
        maximum dynamic pressure point, Mach 0.77, 225 psf.
    plant_fn : callable, optional
        ``plant_fn(condition, outputs=("accel",), gust=True)``; default the package plant.
    gust : DrydenGust
        Turbulence of the turbulence record.
    n_frozen : int
        Frozen gains over the Kfuzz output range (-), >= 2.
    max_step_s : float
        RK4 step of the simulations (s), > 0; also the sampling interval of the disturbance
        record (the turbulence record is sampled at
        :data:`~gncbench.flutter.controllers.law.TURBULENCE_SIM_DT`, its realisation fixed).

    Returns
    -------
    FuzzyDiagnostics
    """
    from gncbench.flutter.controllers.law import (
        INITIAL_RESPONSE_SECONDS,
        TURBULENCE_SIM_DT,
        TURBULENCE_SIM_SECONDS,
    )

    h = check_positive("max_step_s", max_step_s)
    n_frozen = check_int("n_frozen", n_frozen, 2)
    fis = getattr(ctrl.kfuzz, "system", None)
    if fis is None:
        raise InputError("ctrl.kfuzz", type(ctrl.kfuzz).__name__,
                         "a KfuzzSurface (the design checks need its membership functions)")
    pf = _default_plant_fn if plant_fn is None else plant_fn
    pts = list(DESIGN_POINTS if points is None else points)
    if not pts:
        raise InputError("points", 0, "at least one flight condition")
    dc = DESIGN_POINTS.max_q_point if design_condition is None else design_condition
    ks = ctrl.frozen_gains(n_frozen)
    k_lo, k_hi = ctrl.k_range
    resp = _Response.of(ctrl)
    w_grid = np.geomspace(*_W_RANGE, MARGIN_FREQUENCIES)
    parts_grid = resp.parts(w_grid)

    # per point: frozen eigenvalues, disk margins, fastest eigenvalue
    per_point, fastest, fastest_at, amp = [], 0.0, (math.nan,) * 3, 0.0
    for cond in pts:
        pg = pf(cond, outputs=("accel",), gust=True)
        pl = siso(pg)
        loop = affine_closed_loop(ctrl, pl)
        lams = [loop.eigenvalues(float(k)) for k in ks]
        dm = _disk_margins(resp, w_grid, parts_grid, pl, ctrl, ks, lams)
        i_dm = int(np.argmin(dm))
        mags = [float(np.abs(lam).max()) for lam in lams]
        i_f = int(np.argmax(mags))
        if mags[i_f] > fastest:
            fastest, fastest_at = mags[i_f], (float(cond.mach), float(cond.q_psf),
                                              float(ks[i_f]))
        for lam in lams:
            st = lam[lam.real < 0]
            if st.size:
                amp = max(amp, float(rk4_amplification(h * st).max()))
        per_point.append(PointDiagnostics(
            mach=float(cond.mach), q_psf=float(cond.q_psf),
            frozen_max_real=max(float(lam.real.max()) for lam in lams),
            disk_margin_min=float(dm[i_dm]), disk_margin_k=float(ks[i_dm]),
            fastest_rad_s=mags[i_f]))

    # the design point: influence, modes, compensator, margins, simulations
    pg = pf(dc, outputs=("accel",), gust=True)
    pl = siso(pg)
    loop = affine_closed_loop(ctrl, pl)
    lam_dc = [loop.eigenvalues(float(k)) for k in ks]
    dm_dc = _disk_margins(resp, w_grid, parts_grid, pl, ctrl, ks, lam_dc)
    i_dm = int(np.argmin(dm_dc))
    wf = flutter_frequency(pl)
    comp = np.array([compensator_abscissa(ctrl, float(k)) for k in ks])
    i_c = int(np.argmax(comp))
    max_q_real = max(float(lam.real.max()) for lam in lam_dc)

    flat2, flat4 = flat_bounds(fis.inputs[0]), flat_bounds(fis.inputs[1])
    i_th, i_q = _state_index(pl, "theta"), _state_index(pl, "thetadot")
    with np.errstate(over="ignore", invalid="ignore"):
        dist = disturbance_response(ctrl, [loop], t_final_s=INITIAL_RESPONSE_SECONDS, dt_s=h,
                                    max_step_s=h, record_states=True)
        loop_t = affine_closed_loop(ctrl, pg, gust=gust, airspeed_mps=airspeed(dc))
        turb = turbulence_response(ctrl, [loop_t], [turbulence_seed(dc)], max_step_s=h,
                                   record_states=True)
    rec_d = _record(ctrl, loop, dist, i_th, i_q, flat2, flat4, INITIAL_RESPONSE_SECONDS, h)
    rec_t = _record(ctrl, loop_t, turb, i_th, i_q, flat2, flat4, TURBULENCE_SIM_SECONDS,
                    TURBULENCE_SIM_DT)

    influence = kfuzz_influence(ctrl, wf)
    where = f"Mach {float(dc.mach):g}, {float(dc.q_psf):g} psf"
    checks = [
        DesignCheck.judge("max_q_stable", f"frozen-gain closed loop at {where}: largest "
                          "real part over the Kfuzz range", max_q_real, "<", 0.0, "1/s"),
        DesignCheck.judge("compensator_stable", "compensator alone: largest real part over "
                          "the Kfuzz range", float(comp[i_c]), "<", 0.0, "1/s"),
        DesignCheck.judge("kfuzz_influence", "Kfuzz influence R on |K(j w_f)| at the "
                          "open-loop flutter frequency", influence, ">=", INFLUENCE_MIN),
        DesignCheck.judge("disk_margin_max_q", f"frozen-gain disk margin at {where}: "
                          "smallest over the Kfuzz range", float(dm_dc[i_dm]), ">=",
                          DISK_MARGIN_MIN),
        DesignCheck.judge("peak_command", f"peak command after the 1 deg pitch disturbance "
                          f"at {where}", rec_d.peak_command_deg, "<=", FLAP_LIMIT_DEG, "deg"),
    ]
    for rec, what in ((rec_d, "disturbance"), (rec_t, "turbulence")):
        for name in ("x2hat", "x4hat"):
            checks.append(DesignCheck.judge(
                f"saturation_{name}_{what}", f"fraction of the {what} record with {name} "
                "on the flat part of the Kfuzz surface", getattr(rec, f"saturation_{name}"),
                "<=", SATURATION_MAX))
    for rec, what in ((rec_d, "disturbance"), (rec_t, "turbulence")):
        for name, state in (("x2hat", "theta"), ("x4hat", "thetadot")):
            checks.append(DesignCheck.judge(
                f"tracking_{name}_{what}", f"RMS({name} - {state}) / RMS({state}), {what} "
                "record", getattr(rec, f"tracking_{name}"), "<=", TRACKING_MAX))
    inside = amp <= 1.0
    checks.append(DesignCheck(
        "rk4_step", "fastest closed-loop |lambda| (all points and frozen gains) x RK4 step; "
        "every stable h lambda also inside the RK4 stability region", fastest * h,
        RK4_REAL_AXIS_BOUND, "<=", "-", bool(fastest * h <= RK4_REAL_AXIS_BOUND and inside)))
    return FuzzyDiagnostics(
        design=design, k_range=(k_lo, k_hi), n_frozen=n_frozen, flutter_frequency_rad_s=wf,
        gain_at_k_min=compensator_gain(ctrl, k_lo, wf),
        gain_at_k_max=compensator_gain(ctrl, k_hi, wf), influence=influence,
        least_damped_k_min=_least_damped(lam_dc[0]), least_damped_k_max=_least_damped(lam_dc[-1]),
        compensator_max_real=float(comp[i_c]), compensator_max_real_k=float(ks[i_c]),
        disk_margin_max_q=float(dm_dc[i_dm]), disk_margin_max_q_k=float(ks[i_dm]),
        disk_margin_max_q_ends=(float(dm_dc[0]), float(dm_dc[-1])),
        flat_x2hat=flat2, flat_x4hat=flat4, disturbance=rec_d, turbulence=rec_t,
        points=tuple(per_point), fastest_rad_s=fastest, fastest_at=fastest_at,  # type: ignore[arg-type]
        rk4_step_s=h, rk4_amplification=amp, checks=tuple(checks))


def _default_plant_fn(condition: Any, **kw: Any) -> control.StateSpace:
    return _default_plant(condition, **kw)
