"""The fuzzy gain-scheduled flutter controller of the note (Eq. 9).

Control law (Eq. 9 of the flutter note, ``docs/flutter_fuzzy.md``)::

    u      = -K3 x10dot,     x9dot = x10,
    x10dot = K1 (x4hat - x10) Kfuzz**K4 + K2 (x2hat - x9) Kfuzz,

with ``x2hat`` (pitch, rad) and ``x4hat`` (pitch rate, rad/s) from a full-order Luenberger
observer on the accelerometer (:mod:`.observer`), and ``Kfuzz = Kfuzz(x2hat, x4hat)`` from the
Table 1 Mamdani system of :mod:`.rules`, evaluated by the exact compiled engine
(:class:`KfuzzSurface`) or frozen (:class:`ConstantKfuzz`).

Unit interpretation (stated once): states in SI (rad, rad/s), ``u`` the commanded
control-surface deflection in rad, ``Kfuzz`` dimensionless. Then ``K2`` is in 1/s^2, ``K1`` in
1/s and ``K3`` in s^2. Well above the break frequency ``sqrt(K2 Kfuzz)`` of the ``x9``,
``x10`` filter, Eq. 9 is a pitch proportional-derivative law
``u ~ -K3 (K2 Kfuzz x2hat + K1 Kfuzz**K4 x4hat)``; the filter is a washout
``s^2 / (s^2 + K1 Kfuzz**K4 s + K2 Kfuzz)`` of the static pitch. The note's constants
(:data:`NOTE_GAINS`) do not fit this plant (see :mod:`.tuning` and the documentation
for the evidence); the shipped values are retuned
(:data:`gncbench.flutter.controllers.fuzzy.tuning.TUNED`).

For a frozen ``Kfuzz = k`` the controller is linear (10 states: observer 8, ``x9``, ``x10``;
:func:`frozen_controller`). Its closed loop with a plant is in :mod:`.loop`, the
nonlinear simulation of that loop in :mod:`.simulate`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gncbench._validate import check_finite, check_int, check_positive
from gncbench.errors import InputError
from gncbench.flutter._control import python_control
from gncbench.flutter.controllers.fuzzy.observer import Observer
from gncbench.fuzzy import CompiledSystem, FuzzySystem

if TYPE_CHECKING:  # python-control imports matplotlib; imported lazily in the functions
    import control

__all__ = [
    "FROZEN_GRID",
    "NOTE_GAINS",
    "ConstantKfuzz",
    "Eq9Gains",
    "FuzzyController",
    "KfuzzSurface",
    "compensator_abscissa",
    "compensator_gain",
    "controller_matrices",
    "flutter_frequency",
    "frozen_controller",
    "kfuzz_influence",
]

FROZEN_GRID: int = 41
"""Number of frozen gains, uniform over the whole Kfuzz output range, for stability checks."""


@dataclass(frozen=True)
class Eq9Gains:
    """The constants of Eq. (9).

    Parameters
    ----------
    k1 : float
        Rate gain, 1/s, > 0.
    k2 : float
        Position gain, 1/s^2, > 0.
    k3 : float
        Output gain, s^2 (rad of command per rad/s^2 of ``x10dot``), finite and non-zero (its
        sign sets the feedback sign).
    k4 : float
        Exponent of Kfuzz in the rate term (-), > 0.
    """

    k1: float
    k2: float
    k3: float
    k4: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "k1", check_positive("k1", self.k1))
        object.__setattr__(self, "k2", check_positive("k2", self.k2))
        k3 = check_finite("k3", self.k3)
        if k3 == 0.0:
            raise InputError("k3", k3, "finite and non-zero")
        object.__setattr__(self, "k3", k3)
        object.__setattr__(self, "k4", check_positive("k4", self.k4))

    def coefficients(self, k: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(a2, a4) = (K2 k, K1 k**K4)`` of ``x10dot = a4 (x4hat - x10) + a2 (x2hat - x9)``.

        ``a2`` is in 1/s^2 and ``a4`` in 1/s.

        Parameters
        ----------
        k : array_like
            ``Kfuzz`` (-), >= 0.

        Returns
        -------
        a2 : ndarray
            ``K2 k`` (1/s^2), of the shape of ``k``.
        a4 : ndarray
            ``K1 k**K4`` (1/s), of the shape of ``k``.
        """
        kk = np.asarray(k, dtype=float)
        return self.k2 * kk, self.k1 * np.power(kk, self.k4)


NOTE_GAINS = Eq9Gains(k1=40.375, k2=2697.9, k3=2300.0, k4=0.85)
"""K1-K4 as printed in the note (read in SI: 1/s, 1/s^2, s^2, -)."""


# --------------------------------------------------------------------------- Kfuzz


@dataclass(frozen=True)
class KfuzzSurface:
    """``Kfuzz(x2hat, x4hat)`` from the exact compiled Mamdani engine.

    A thin wrapper of :class:`gncbench.fuzzy.CompiledSystem` (closed-form centroid, the same
    numbers as :meth:`gncbench.fuzzy.FuzzySystem.evaluate` to rounding); the compiled
    simulation loop calls the same kernel on :attr:`idata` and :attr:`fdata`.

    Attributes
    ----------
    compiled : CompiledSystem
        A two-input (``x2hat`` rad, ``x4hat`` rad/s), one-output (``Kfuzz``, -) system.
    """

    compiled: CompiledSystem

    def __post_init__(self) -> None:
        sys_ = getattr(self.compiled, "system", None)
        if sys_ is None or len(sys_.inputs) != 2 or len(sys_.outputs) != 1:
            raise InputError("compiled", type(self.compiled).__name__,
                             "a CompiledSystem with two inputs and one output")

    @classmethod
    def from_system(cls, fis: FuzzySystem) -> KfuzzSurface:
        """Compile ``fis`` (inputs ``x2hat``, ``x4hat`` in that order; one output).

        Parameters
        ----------
        fis : FuzzySystem
            Mamdani system with inputs ``x2hat`` (rad) and ``x4hat`` (rad/s), in that order,
            and one output ``Kfuzz`` (-).

        Returns
        -------
        KfuzzSurface
            The surface evaluating the compiled ``fis``.
        """
        return cls(fis.compile())

    @property
    def system(self) -> FuzzySystem:
        """The source Mamdani system (the Python engine)."""
        return self.compiled.system

    @property
    def idata(self) -> NDArray[np.int64]:
        """Packed integer data of the kernel."""
        return self.compiled.idata

    @property
    def fdata(self) -> NDArray[np.float64]:
        """Packed float data of the kernel (ranges and points in the variables' units)."""
        return self.compiled.fdata

    @property
    def x2_range(self) -> tuple[float, float]:
        """Universe of ``x2hat`` (rad); inputs beyond it are clipped (the engine's policy)."""
        v = self.system.inputs[0]
        return float(v.lo), float(v.hi)

    @property
    def x4_range(self) -> tuple[float, float]:
        """Universe of ``x4hat`` (rad/s)."""
        v = self.system.inputs[1]
        return float(v.lo), float(v.hi)

    @property
    def k_range(self) -> tuple[float, float]:
        """Output universe (-): every centroid lies in it."""
        v = self.system.outputs[0]
        return float(v.lo), float(v.hi)

    def __call__(self, x2: ArrayLike, x4: ArrayLike) -> NDArray[np.float64]:
        """``Kfuzz`` at ``(x2hat, x4hat)`` (rad, rad/s), broadcast; NaN inputs are an error.

        Parameters
        ----------
        x2 : array_like
            Pitch estimate ``x2hat`` (rad).
        x4 : array_like
            Pitch-rate estimate ``x4hat`` (rad/s).

        Returns
        -------
        ndarray
            ``Kfuzz`` (-) in the broadcast shape of ``x2`` and ``x4``.
        """
        a, b = np.broadcast_arrays(np.asarray(x2, float), np.asarray(x4, float))
        if np.isnan(a).any() or np.isnan(b).any():
            raise InputError("x2hat, x4hat", "NaN", "finite values")
        out = self.compiled.batch(np.column_stack([a.ravel(), b.ravel()]))
        return out[:, 0].reshape(a.shape)


@dataclass(frozen=True)
class ConstantKfuzz:
    """``Kfuzz`` frozen at ``value`` (the frozen-gain loop, in the compiled simulation too).

    Attributes
    ----------
    value : float
        The gain (-), finite and >= 0.
    """

    value: float

    def __post_init__(self) -> None:
        v = float(self.value)
        if not (math.isfinite(v) and v >= 0.0):
            raise InputError("value", self.value, "finite and >= 0")
        object.__setattr__(self, "value", v)

    def __call__(self, x2: ArrayLike, x4: ArrayLike) -> NDArray[np.float64]:
        """``value`` in the broadcast shape of the inputs.

        Parameters
        ----------
        x2 : array_like
            Pitch estimate ``x2hat`` (rad).
        x4 : array_like
            Pitch-rate estimate ``x4hat`` (rad/s).

        Returns
        -------
        ndarray
            ``value`` (-) in the broadcast shape of ``x2`` and ``x4``.
        """
        a, _ = np.broadcast_arrays(np.asarray(x2, float), np.asarray(x4, float))
        return np.full(a.shape, self.value)


# --------------------------------------------------------------------------- controller


def controller_matrices(obs: Observer, k3: float, a2: float, a4: float
                        ) -> tuple[NDArray[np.float64], ...]:
    """State-space matrices ``(Ak, Bk, Ck, Dk)`` of Eq. (9) at given scheduled coefficients.

    Parameters
    ----------
    obs : Observer
        The Luenberger observer (its 8 states come first).
    k3 : float
        Output gain ``K3`` (s^2).
    a2 : float
        Position coefficient ``K2 Kfuzz`` (1/s^2).
    a4 : float
        Rate coefficient ``K1 Kfuzz**K4`` (1/s).

    Returns
    -------
    tuple of ndarray
        ``Ak`` (10, 10) in 1/s, ``Bk`` (10, 1) from the accelerometer (m/s^2), ``Ck`` (1, 10)
        to the command ``u`` (rad), ``Dk`` (1, 1) zero.
    """
    n = obs.n
    r = np.zeros(n + 2)
    r[1], r[3], r[n], r[n + 1] = a2, a4, -a2, -a4
    ak = np.zeros((n + 2, n + 2))
    ak[:n, :n] = obs.A - obs.L @ obs.C
    ak[:n, :] += (obs.B - obs.L @ obs.D) @ (-k3 * r)[None, :]
    ak[n, n + 1] = 1.0
    ak[n + 1, :] = r
    bk = np.zeros((n + 2, 1))
    bk[:n] = obs.L
    ck = (-k3 * r)[None, :]
    return ak, bk, ck, np.zeros((1, 1))


def frozen_controller(obs: Observer, gains: Eq9Gains, k: float) -> control.StateSpace:
    """The linear controller ``y -> u`` of Eq. (9) with ``Kfuzz`` frozen at ``k``.

    Parameters
    ----------
    obs : Observer
        The Luenberger observer.
    gains : Eq9Gains
    k : float
        Frozen ``Kfuzz`` (-), >= 0.

    Returns
    -------
    control.StateSpace
        States ``xhat_h ... xhat_deltadot, x9, x10``; input ``accel`` (m/s^2); output ``u``
        (rad); strictly proper.
    """
    control = python_control()

    k = float(k)
    if not (math.isfinite(k) and k >= 0.0):
        raise InputError("k", k, ">= 0 and finite")
    a2, a4 = gains.coefficients(k)
    m = controller_matrices(obs, gains.k3, float(a2), float(a4))
    names = [f"xhat{i + 1}" for i in range(obs.n)] + ["x9", "x10"]
    return control.ss(*m, states=names, inputs=["accel"], outputs=["u"])


@dataclass(frozen=True)
class FuzzyController:
    """The fuzzy gain-scheduled controller: observer, Eq. (9) constants, Kfuzz surface.

    Attributes
    ----------
    observer : Observer
    gains : Eq9Gains
    kfuzz : callable
        Vectorised ``kfuzz(x2hat, x4hat) -> Kfuzz`` (rad, rad/s -> -): a
        :class:`KfuzzSurface` (the exact engine) or a :class:`ConstantKfuzz` for the
        simulations; any callable for the frozen-gain analysis.
    k_range : tuple of float
        ``(k_min, k_max)``: the whole output range of the Mamdani system (its universe).
    diagnostics : dict
        E.g. the source Mamdani system (``fis``).
    """

    observer: Observer
    gains: Eq9Gains
    kfuzz: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]
    k_range: tuple[float, float]
    diagnostics: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        lo, hi = (float(v) for v in self.k_range)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
            raise InputError("k_range", self.k_range, "finite 0 <= k_min < k_max")
        object.__setattr__(self, "k_range", (lo, hi))

    @property
    def order(self) -> int:
        """Controller states: observer + x9 + x10."""
        return self.observer.n + 2

    def frozen(self, k: float) -> control.StateSpace:
        """Frozen-gain linear controller (see :func:`frozen_controller`).

        Parameters
        ----------
        k : float
            Frozen ``Kfuzz`` (-), finite and >= 0.

        Returns
        -------
        control.StateSpace
            The controller at ``Kfuzz = k``: input ``accel`` (m/s^2), output ``u`` (rad).
        """
        return frozen_controller(self.observer, self.gains, k)

    def frozen_gains(self, n: int = FROZEN_GRID) -> NDArray[np.float64]:
        """``n`` gains uniform over the whole output range, ends included.

        Parameters
        ----------
        n : int
            Number of gains (-), >= 2.

        Returns
        -------
        ndarray, shape (n,)
            ``Kfuzz`` values (-) from ``k_range[0]`` to ``k_range[1]``.
        """
        return np.linspace(self.k_range[0], self.k_range[1], check_int("n", n, 2))


# --------------------------------------------------------------------------- design measures


def flutter_frequency(plant: control.StateSpace) -> float:
    """Frequency of the least-damped open-loop mode of ``plant`` (rad/s).

    At a point above the open-loop flutter boundary this is the unstable flutter mode (at the
    max-q point, Mach 0.77, 225 psf: 23.45 rad/s); it is where the compensator's gain matters.

    Parameters
    ----------
    plant : control.StateSpace
        The plant (any inputs and outputs; only ``A`` is used).

    Returns
    -------
    float
        ``|Im lambda|`` of the eigenvalue of ``A`` with the largest real part among those with
        a non-zero imaginary part (rad/s).
    """
    lam = np.linalg.eigvals(np.asarray(plant.A, float))
    osc = lam[np.abs(lam.imag) > 1e-9]
    if osc.size == 0:
        raise InputError("plant", "no oscillatory mode", "a plant with a flutter mode")
    return float(abs(osc[np.argmax(osc.real)].imag))


def compensator_gain(ctrl: FuzzyController, k: float, omega: float) -> float:
    """``|K(j omega)|`` of the frozen-gain controller at ``Kfuzz = k``.

    Parameters
    ----------
    ctrl : FuzzyController
    k : float
        Frozen ``Kfuzz`` (-), >= 0.
    omega : float
        Frequency (rad/s), > 0.

    Returns
    -------
    float
        Gain from the accelerometer to the command (rad per m/s^2).
    """
    check_positive("omega", omega)
    a2, a4 = ctrl.gains.coefficients(float(k))
    ak, bk, ck, dk = controller_matrices(ctrl.observer, ctrl.gains.k3, float(a2), float(a4))
    n = ak.shape[0]
    h = ck @ np.linalg.solve(1j * omega * np.eye(n) - ak, bk) + dk
    return float(abs(h[0, 0]))


def kfuzz_influence(ctrl: FuzzyController, omega: float) -> float:
    """Influence ``R`` of Kfuzz: the ratio of ``|K(j omega)|`` between the ends of its range.

    ``R = max(g_lo, g_hi) / min(g_lo, g_hi) >= 1`` with ``g = |K(j omega)|`` at
    ``Kfuzz = k_min`` and ``k_max``; ``R = 1`` means the schedule does no work at ``omega``.

    Parameters
    ----------
    ctrl : FuzzyController
    omega : float
        Frequency (rad/s), > 0 (usually :func:`flutter_frequency` of the design plant).

    Returns
    -------
    float
        ``R`` (-); ``inf`` if the gain vanishes at one end.
    """
    g = [compensator_gain(ctrl, k, omega) for k in ctrl.k_range]
    lo, hi = min(g), max(g)
    return math.inf if lo == 0.0 else hi / lo


def compensator_abscissa(ctrl: FuzzyController, k: float) -> float:
    """Largest real part of the frozen-gain compensator's own eigenvalues (1/s).

    A value >= 0 means the controller alone is unstable at ``Kfuzz = k``: a degenerate design.

    Parameters
    ----------
    ctrl : FuzzyController
    k : float
        Frozen ``Kfuzz`` (-), >= 0.

    Returns
    -------
    float
        Spectral abscissa of the compensator's state matrix at ``Kfuzz = k`` (1/s).
    """
    a2, a4 = ctrl.gains.coefficients(float(k))
    ak = controller_matrices(ctrl.observer, ctrl.gains.k3, float(a2), float(a4))[0]
    return float(np.linalg.eigvals(ak).real.max())
