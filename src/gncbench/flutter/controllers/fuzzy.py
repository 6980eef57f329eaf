"""The fuzzy gain-scheduled flutter controller of the note (Eq. 9).

Control law (Eq. 9 of the flutter note, ``docs/flutter_fuzzy.md``)::

    u      = -K3 x10dot,     x9dot = x10,
    x10dot = K1 (x4hat - x10) Kfuzz**K4 + K2 (x2hat - x9) Kfuzz,

with ``x2hat`` (pitch, rad) and ``x4hat`` (pitch rate, rad/s) from a full-order Luenberger
observer on the accelerometer (:mod:`.observer`), and ``Kfuzz = Kfuzz(x2hat, x4hat)`` from the
Table 1 Mamdani system of :mod:`gncbench.fuzzy.table1`.

Unit interpretation (stated once): states in SI (rad, rad/s), ``u`` the commanded
control-surface deflection in rad, ``Kfuzz`` dimensionless. Then ``K2`` is in 1/s^2, ``K1`` in
1/s and ``K3`` in s^2. Well above the break frequency ``sqrt(K2 Kfuzz)`` of the ``x9``,
``x10`` filter, Eq. 9 is a pitch proportional-derivative law
``u ~ -K3 (K2 Kfuzz x2hat + K1 Kfuzz**K4 x4hat)``; the filter is a washout
``s^2 / (s^2 + K1 Kfuzz**K4 s + K2 Kfuzz)`` of the static pitch. The note's constants
(:data:`NOTE_GAINS`) do not fit this plant (see :mod:`.fuzzy_tuning` and the documentation
for the evidence); the shipped values are retuned
(:data:`gncbench.flutter.controllers.fuzzy_tuning.TUNED`).

For a frozen ``Kfuzz = k`` the controller is linear (10 states: observer 8, ``x9``, ``x10``)
and the closed loop with a plant is ``A(k) = A0 + K2 k M2 + K1 k**K4 M4``: affine in the two
coefficients, built once from three linear interconnections
(:func:`gncbench.flutter.simulate.closed_loop`, the same as the linear controllers use).

Nonlinear simulation (:func:`simulate_batch`): the classical fourth-order Runge-Kutta method
at a fixed step of at most :data:`RK4_MAX_STEP_S`, compiled with Numba (:mod:`.fuzzy_loop`),
batched over the loops, with ``Kfuzz`` from the exact compiled Mamdani kernel (the closed-form
centroid of :mod:`gncbench.fuzzy`) at every stage (:class:`KfuzzSurface`). It is checked in
the tests against :func:`scipy.integrate.solve_ivp` (DOP853) on :func:`nonlinear_rhs` calling
the Python engine, and at a frozen gain (:class:`ConstantKfuzz`) against the exact matrix
exponential. Hand-written because the 24-point sweep must take well under 3 s: a generic ODE
solver calling the Mamdani engine from Python at every stage takes minutes.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from ..._validate import check_finite, check_int, check_positive
from ...errors import InputError
from ...fuzzy import CompiledSystem, FuzzySystem
from ..simulate import DrydenGust, closed_loop
from .observer import Observer

if TYPE_CHECKING:  # python-control imports matplotlib; imported lazily in the functions
    import control

__all__ = [
    "NOTE_GAINS",
    "RK4_MAX_STEP_S",
    "AffineLoop",
    "ConstantKfuzz",
    "Eq9Gains",
    "FuzzyController",
    "KfuzzSurface",
    "SimulationBatch",
    "affine_closed_loop",
    "frozen_controller",
    "frozen_gain_scan",
    "gust_noise",
    "nonlinear_rhs",
    "rk4_substeps",
    "simulate_batch",
]

RK4_MAX_STEP_S: float = 1e-3
"""Largest step of the classical RK4 integrator (s). The fastest closed-loop eigenvalues are
those of the aerodynamic lag states, near -790 1/s at max q, so ``|h lambda| <= 0.8``, inside
RK4's stability interval (2.78 on the real axis). Where ``Kfuzz`` switches across its range
faster than one step (the shipped tuning saturates its ``x2hat`` sets at 2e-5 rad, so each zero
crossing of the pitch estimate switches it within about 0.1 ms), the fixed step does not
resolve the switching and the error is set by it, not by the fourth order: the accuracy
against a tight-tolerance ODE solution is measured in the tests."""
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
        """Packed float data of the kernel."""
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
        """
        a, _ = np.broadcast_arrays(np.asarray(x2, float), np.asarray(x4, float))
        return np.full(a.shape, self.value)


# --------------------------------------------------------------------------- controller


def _controller_matrices(obs: Observer, k3: float, a2: float, a4: float
                         ) -> tuple[NDArray[np.float64], ...]:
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
    import control  # lazily: python-control imports matplotlib

    k = float(k)
    if not (math.isfinite(k) and k >= 0.0):
        raise InputError("k", k, ">= 0 and finite")
    a2, a4 = gains.coefficients(k)
    m = _controller_matrices(obs, gains.k3, float(a2), float(a4))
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
        """
        return frozen_controller(self.observer, self.gains, k)

    def frozen_gains(self, n: int = FROZEN_GRID) -> NDArray[np.float64]:
        """``n`` gains uniform over the whole output range, ends included.

        Parameters
        ----------
        n : int
            Number of gains (-), >= 2.
        """
        return np.linspace(self.k_range[0], self.k_range[1], check_int("n", n, 2))


# --------------------------------------------------------------------------- closed loop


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
        """
        a2, a4 = self.gains.coefficients(k)
        return self.a0 + float(a2) * self.m2 + float(a4) * self.m4

    def c(self, k: float) -> NDArray[np.float64]:
        """Output matrix at frozen ``Kfuzz = k``.

        Parameters
        ----------
        k : float
            Frozen ``Kfuzz`` (-).
        """
        a2, a4 = self.gains.coefficients(k)
        return self.c_out[0] + float(a2) * self.c_out[1] + float(a4) * self.c_out[2]

    def eigenvalues(self, k: float) -> NDArray[np.complex128]:
        """Eigenvalues of plant + controller at frozen ``k`` (1/s), gust filter excluded.

        Parameters
        ----------
        k : float
            Frozen ``Kfuzz`` (-).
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
    import control  # lazily: python-control imports matplotlib

    obs, g = ctrl.observer, ctrl.gains
    pl = plant if gust is not None else control.ss(
        plant.A, np.asarray(plant.B)[:, :1], np.asarray(plant.C)[:1, :],
        np.asarray(plant.D)[:1, :1], states=list(plant.state_labels))

    def cl(a2: float, a4: float) -> Any:
        k = control.ss(*_controller_matrices(obs, g.k3, a2, a4))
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
    """
    return np.array([float(loop.eigenvalues(float(k)).real.max()) for k in np.ravel(gains_k)])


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


# --------------------------------------------------------------------------- simulation


@dataclass(frozen=True)
class SimulationBatch:
    """Nonlinear responses of a batch of closed loops, sampled every ``dt``.

    Attributes
    ----------
    t : ndarray, shape (nt,)
        Time (s).
    y : ndarray, shape (batch, 5, nt)
        ``h`` (m), ``theta`` (rad), ``delta`` (rad), ``deltadot`` (rad/s), ``u`` (rad).
    kfuzz : ndarray, shape (batch, nt)
        ``Kfuzz`` at the samples (-).
    z_final : ndarray, shape (batch, n)
        Final states.
    z : ndarray, shape (batch, nt, n), optional
        The states at the samples (only with ``record_states=True``).
    diagnostics : dict
        ``method``, ``step_s`` (the RK4 step), ``substeps`` (per sample interval),
        ``kfuzz_evaluations`` (kernel calls, all loops), ``loop_seconds`` (compiled loop).
    """

    t: NDArray[np.float64]
    y: NDArray[np.float64]
    kfuzz: NDArray[np.float64]
    z_final: NDArray[np.float64]
    z: NDArray[np.float64] | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)


def rk4_substeps(dt_s: float, max_step_s: float = RK4_MAX_STEP_S) -> int:
    """RK4 steps per sample interval ``dt_s``: the fewest with a step <= ``max_step_s``.

    Parameters
    ----------
    dt_s : float
        Sample interval (s), > 0.
    max_step_s : float
        Largest RK4 step (s), > 0.
    """
    dt = check_positive("dt_s", dt_s)
    hmax = check_positive("max_step_s", max_step_s)
    return max(1, math.ceil(dt / hmax * (1.0 - 1e-12)))


def gust_noise(
    loops: Sequence[AffineLoop], noise_seed: Sequence[Any], dt_s: float, n_steps: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Seeded gust-filter realisation: stationary initial states and per-interval increments.

    For each loop, with the filter ``xf' = Af xf + bf w`` (unit white noise ``w``), its
    stationary covariance ``X`` (Lyapunov) and ``Phi = expm(Af dt)``: the initial filter state
    is ``chol(X) n0`` and the increment added after interval ``j`` is ``chol(Q_d) n_j`` with
    ``Q_d = X - Phi X Phi'`` (the exact discretisation of the filter over ``dt``), all normals
    from ``numpy.random.default_rng(noise_seed[b])`` in that order.

    Parameters
    ----------
    loops : sequence of AffineLoop
        The closed loops (batch), each with the same number ``ng`` of gust-filter states,
        the last ``ng`` of its state.
    noise_seed : sequence
        One seed for :func:`numpy.random.default_rng` per loop.
    dt_s : float
        Sample interval (s), > 0.
    n_steps : int
        Number of sample intervals (-).

    Returns
    -------
    x0 : ndarray, shape (batch, ng)
        Initial filter states.
    increments : ndarray, shape (batch, n_steps, ng)
        Increments (filter-state units).
    """
    dt = check_positive("dt_s", dt_s)
    if len(noise_seed) != len(loops):
        raise InputError("noise_seed", len(noise_seed), f"one seed per loop ({len(loops)})")
    ng = loops[0].n_gust
    x0 = np.zeros((len(loops), ng))
    inc = np.empty((len(loops), n_steps, ng))
    for b, lp in enumerate(loops):
        n = lp.a0.shape[0]
        af = lp.a0[n - ng:, n - ng:]
        bf = lp.b_noise[n - ng:]
        xf = scipy.linalg.solve_continuous_lyapunov(af, -bf @ bf.T)
        pf = scipy.linalg.expm(af * dt)
        qd = xf - pf @ xf @ pf.T
        rng = np.random.default_rng(noise_seed[b])
        x0[b] = np.linalg.cholesky(0.5 * (xf + xf.T)) @ rng.standard_normal(ng)
        inc[b] = rng.standard_normal((n_steps, ng)) @ np.linalg.cholesky(0.5 * (qd + qd.T)).T
    return x0, inc


def _column_form(loops: Sequence[AffineLoop]
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64],
                            NDArray[np.float64], NDArray[np.int64]]:
    """``A0`` and the nonzero columns of ``M2``, ``M4`` (union over the loops), as rows."""
    a0 = np.ascontiguousarray(np.array([lp.a0 for lp in loops]))

    def cols(name: str) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        ms = [getattr(lp, name) for lp in loops]
        idx = np.nonzero(np.any([np.any(m != 0, axis=0) for m in ms], axis=0))[0]
        return (np.ascontiguousarray(np.array([m[:, idx].T for m in ms])),
                idx.astype(np.int64))

    m2t, c2 = cols("m2")
    m4t, c4 = cols("m4")
    return a0, m2t, c2, m4t, c4


_DUMMY_IDATA = np.zeros(64, dtype=np.int64)
_DUMMY_FDATA = np.zeros(1)


def _kfuzz_mode(kfuzz: Any) -> tuple[int, float, NDArray[np.int64], NDArray[np.float64]]:
    from .fuzzy_loop import KFUZZ_CONSTANT, KFUZZ_KERNEL

    if isinstance(kfuzz, KfuzzSurface):
        return KFUZZ_KERNEL, 0.0, kfuzz.idata, kfuzz.fdata
    if isinstance(kfuzz, ConstantKfuzz):
        return KFUZZ_CONSTANT, kfuzz.value, _DUMMY_IDATA, _DUMMY_FDATA
    raise InputError("ctrl.kfuzz", type(kfuzz).__name__,
                     "a KfuzzSurface or a ConstantKfuzz",
                     "the compiled simulation evaluates only the packed Mamdani kernel")


def simulate_batch(
    loops: Sequence[AffineLoop],
    ctrl: FuzzyController,
    z0: ArrayLike,
    *,
    dt_s: float,
    n_steps: int,
    noise_seed: Sequence[Any] | None = None,
    record_from: int = 0,
    max_step_s: float = RK4_MAX_STEP_S,
    record_states: bool = False,
) -> SimulationBatch:
    """Simulate the nonlinear closed loops (compiled classical RK4, exact Kfuzz per stage).

    ``z' = A(Kfuzz(z)) z`` is integrated with the classical Runge-Kutta method at the step
    ``dt_s / rk4_substeps(dt_s, max_step_s)``; ``Kfuzz`` comes from the compiled Mamdani
    kernel at every stage (:mod:`.fuzzy_loop`). With ``noise_seed`` (one seed per loop, so a
    loop's realisation does not depend on the batch), loops with a gust filter start from the
    filter's stationary distribution and get the increments of :func:`gust_noise` added to
    the filter states after each interval ``dt_s``.

    Parameters
    ----------
    loops : sequence of AffineLoop
        Closed loops of equal state dimension.
    ctrl : FuzzyController
        Its ``kfuzz`` must be a :class:`KfuzzSurface` or a :class:`ConstantKfuzz`.
    z0 : array_like, shape (n,) or (batch, n)
        Initial states.
    dt_s : float
        Sampling interval (s) (and the interval of the gust increments).
    n_steps : int
        Number of intervals (the record has ``n_steps + 1 - record_from`` samples).
    noise_seed : sequence, optional
        Per loop, a seed of :func:`numpy.random.default_rng` for the gust noise.
    record_from : int
        First interval recorded (a burn-in before it is discarded).
    max_step_s : float
        Largest RK4 step (s); default :data:`RK4_MAX_STEP_S`.
    record_states : bool
        Also return the states at the samples.

    Returns
    -------
    SimulationBatch
    """
    from .fuzzy_loop import simulate_compiled

    dt = check_positive("dt_s", dt_s)
    n_steps = check_int("n_steps", n_steps, 1)
    record_from = check_int("record_from", record_from, 0, n_steps)
    substeps = rk4_substeps(dt, max_step_s)
    if not loops:
        raise InputError("loops", 0, "at least one AffineLoop")
    n = loops[0].a0.shape[0]
    if any(lp.a0.shape[0] != n or lp.n_gust != loops[0].n_gust for lp in loops):
        raise InputError("loops", "mixed state dimensions", "loops of equal dimension")
    mode, k_const, idata, fdata = _kfuzz_mode(ctrl.kfuzz)
    nb = len(loops)
    try:
        z = np.array(np.broadcast_to(np.asarray(z0, float), (nb, n)))
    except ValueError:
        raise InputError("z0", np.shape(z0), f"shape ({n},) or ({nb}, {n})") from None
    if any(lp.gains != ctrl.gains for lp in loops):
        raise InputError("loops", "built with other gains",
                         "loops built by affine_closed_loop with this controller's gains")
    ng = loops[0].n_gust
    if noise_seed is not None and ng == 0:
        raise InputError("noise_seed", noise_seed,
                         "None for loops without a gust filter (affine_closed_loop(gust=...))")
    noise = np.zeros((nb, 0, max(ng, 1)))
    if noise_seed is not None and ng > 0:
        xg, noise = gust_noise(loops, noise_seed, dt, n_steps)
        z[:, n - ng:] = xg
    a0, m2t, c2, m4t, c4 = _column_form(loops)
    c_all = np.ascontiguousarray(np.array([np.stack(lp.c_out) for lp in loops]))
    nrec = n_steps + 1 - record_from
    ys = np.empty((nb, c_all.shape[2], nrec))
    ks = np.empty((nb, nrec))
    zs = np.empty((nb, nrec if record_states else 0, n))
    g = ctrl.gains
    t0 = time.perf_counter()
    n_eval = simulate_compiled(
        a0, m2t, c2, m4t, c4, c_all, z, loops[0].index_x2hat, loops[0].index_x4hat,
        g.k1, g.k2, g.k4, mode, k_const, idata, fdata, dt / substeps, substeps, n_steps,
        record_from, noise, n - ng, ys, ks, zs)
    secs = time.perf_counter() - t0
    t = (np.arange(nrec) + record_from) * dt
    return SimulationBatch(
        t=t, y=ys, kfuzz=ks, z_final=z, z=zs if record_states else None,
        diagnostics={"method": "classical RK4, exact compiled Mamdani kernel per stage",
                     "step_s": dt / substeps, "substeps": substeps,
                     "kfuzz_evaluations": int(n_eval) if mode == 0 else 0,
                     "rhs_evaluations": int(n_eval), "loop_seconds": secs})
