"""The design of the fuzzy flutter controller (Eq. 9): measures, objectives and searches.

Two designs of the same structure (Eq. 9 with the Table 1 Kfuzz system, the full-order
Luenberger observer of :mod:`.observer` designed on the max-q plant, Mach 0.77, 225 psf, by
its pole rule with the speed factor :data:`OBSERVER_SPEED`):

**max-q** (the note's design, ``--controller fuzzy``), tuned at the max-q point only: the
other 23 points are an evaluation, never a tuning target. Objective: maximise the smallest
balanced disk margin (:func:`disk_margin`) of the frozen-gain loop over the Kfuzz range
``[k_min, 1]`` at max q, subject to

* (C1) every frozen-gain closed loop at max q stable;
* (C2) the compensator itself stable at every frozen gain, largest real part at most
  ``-COMPENSATOR_MARGIN`` (1/s);
* (C3) the Kfuzz influence ``R`` (:func:`.fuzzy.kfuzz_influence` at the flutter frequency)
  at least :data:`MAXQ_MIN_INFLUENCE`, so that the schedule does work;
* (C4) the fastest frozen-gain closed-loop eigenvalue ``|lambda| h <= RK4_STEP_BOUND`` at the
  RK4 step ``h`` = :data:`~.fuzzy_simulate.RK4_MAX_STEP_S` (RK4's stability interval reaches
  2.78 on the real axis and 2.83 on the imaginary one);
* (C5) the peak command after the 1 deg pitch disturbance (observer at rest) within
  :data:`PEAK_COMMAND_DESIGN_DEG` at both ends of the Kfuzz range (the frozen-gain linear
  responses, inside the search), and within the flap limit :data:`FLAP_LIMIT_DEG` in the
  nonlinear response simulated at the 1 ms step and at half of it (checked on the result).

During the search the constraints are evaluated on :data:`SEARCH_GAINS` frozen gains (the
envelope's on :data:`ENVELOPE_SEARCH_GAINS` at each point); the
result is checked on :data:`DENSE_GAINS` (C1, C2, C4) and the record states both.

**envelope** (beyond the note, ``--controller fuzzy-envelope``): the same structure and
observer; objective: minimise the worst spectral abscissa (largest real part) of the
frozen-gain closed loops over the 24 design points x the Kfuzz range, subject to
``R >= R_min`` (an exact penalty, then ``k_min`` lowered by bisection until the constraint
holds exactly if the search ends a hair short of it).

Parametrisation (both designs, K4 = 0.85 of the note kept): ``v = (ln omega_f, zeta_f,
ln g, s, ln k_min)`` with ``K2 = omega_f**2`` (1/s^2), ``K1 = 2 zeta_f omega_f`` (1/s),
``K3 = sign(s) g / K1`` (s^2; either sign: ``g`` is the high-frequency rate gain, rad of command
per rad/s of pitch rate, at ``Kfuzz = 1``). The search is a seeded
:func:`scipy.optimize.differential_evolution` (Latin hypercube start, no polish) followed by
Nelder-Mead from its best point; budgets and results go into the record.

Membership functions (both designs, :func:`scale_memberships`): the ``P`` saturation of each
input is the peak of its estimate in the nonlinear 1 deg disturbance response at max q (a
fixed-point iteration, since the response depends on the sets), the ``PS`` peak
:data:`SMALL_FRACTION` of it, the universe :data:`UNIVERSE_FACTOR` times it; the output
centres are equally spaced over ``[k_min, 1]``. The fraction of time each input spends in the
saturated outer terms in the disturbance and the turbulence responses is recorded.

Plant sign conventions (:mod:`gncbench.flutter.model.plant`): pitch nose up, plunge down, flap
trailing edge down, all positive, as in the BACT literature (Waszak); the note does not state
its own, so the sign of its ``K3 = +2300`` cannot be checked against the plant and ``K3`` is
searched with either sign.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter.controllers.fuzzy.controller import (
    ConstantKfuzz,
    Eq9Gains,
    FuzzyController,
    KfuzzSurface,
    controller_matrices,
    flutter_frequency,
)
from gncbench.flutter.controllers.fuzzy.loop import AffineLoop, affine_closed_loop
from gncbench.flutter.controllers.fuzzy.observer import Observer, design_observer
from gncbench.flutter.controllers.fuzzy.rules import Table1Parameters, table1_system
from gncbench.flutter.controllers.fuzzy.simulate import RK4_MAX_STEP_S, simulate_batch
from gncbench.flutter.controllers.law import (
    INITIAL_PITCH_DEG,
    INITIAL_RESPONSE_DT,
    INITIAL_RESPONSE_SECONDS,
)
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant

if TYPE_CHECKING:  # python-control imports matplotlib; imported lazily in the functions
    import control

__all__ = [
    "BOUNDS",
    "COMPENSATOR_MARGIN",
    "DENSE_GAINS",
    "ENVELOPE_BUDGET",
    "ENVELOPE_MARGIN",
    "ENVELOPE_SEARCH_GAINS",
    "FLAP_LIMIT_DEG",
    "FRONTIER_BUDGET",
    "FRONTIER_INFLUENCES",
    "K4_NOTE",
    "MAXQ_BUDGET",
    "MAXQ_MIN_INFLUENCE",
    "MEMBERSHIP_ITERATIONS",
    "OBSERVER_DAMPING",
    "OBSERVER_SPEED",
    "PEAK_COMMAND_DESIGN_DEG",
    "RK4_STEP_BOUND",
    "SEARCH_GAINS",
    "SMALL_FRACTION",
    "UNIVERSE_FACTOR",
    "DesignBudget",
    "DesignProblem",
    "DesignResult",
    "design_problem",
    "design_text",
    "disk_margin",
    "envelope_measures",
    "frontier_text",
    "gains_from_vector",
    "loop_parts",
    "maxq_measures",
    "run_frontier",
    "scale_memberships",
    "tune_envelope",
    "tune_maxq",
    "verify_design",
]

K4_NOTE: float = 0.85
"""K4 of the note, kept (-)."""
FLAP_LIMIT_DEG: float = 12.0
"""Flap deflection limit of the BACT wing (deg, Waszak, NASA/TP-1998-206270)."""
PEAK_COMMAND_DESIGN_DEG: float = 10.0
"""Bound on the frozen-gain peak command after the 1 deg disturbance inside the search (deg),
below the flap limit to leave room for the scheduled (nonlinear) response."""
COMPENSATOR_MARGIN: float = 0.05
"""Required decay rate of the compensator's own modes at every frozen gain (1/s)."""
MAXQ_MIN_INFLUENCE: float = 2.0
"""Smallest Kfuzz influence ``R`` of the max-q design (-): the schedule changes the
compensator gain at the flutter frequency at least twofold over its range."""
RK4_STEP_BOUND: float = 1.0
"""Largest ``|lambda| h`` of the frozen-gain closed loop at the RK4 step (-), well inside RK4's
stability region (2.78 on the real axis)."""
SEARCH_GAINS: int = 9
"""Frozen gains, uniform over ``[k_min, 1]``, at which the search evaluates the constraints."""
ENVELOPE_SEARCH_GAINS: int = 5
"""Frozen gains of the envelope search at each of the 24 points (the cost: 120 eigenvalue
problems of order 34 per evaluation); the result is checked on :data:`DENSE_GAINS`."""
DENSE_GAINS: int = 401
"""Frozen gains of the check of the result (C1, C2, C4 and the envelope abscissa)."""
SMALL_FRACTION: float = 0.3
"""``PS`` peak of each input as a fraction of its ``P`` saturation (-)."""
UNIVERSE_FACTOR: float = 1.25
"""Input universe as a multiple of the ``P`` saturation (-); the surface is flat beyond."""
MEMBERSHIP_ITERATIONS: int = 4
"""Fixed-point iterations of the membership scaling."""
OBSERVER_SPEED: float = 1.5
"""Speed factor of the observer rule (:func:`.observer.observer_poles`) used by both designs
(-), in place of the rule's default 2: with 2, the compensator is unstable (largest real part
+21 to +53 1/s) at every closed-loop-stable sample of the search box tried, with 1.5 and 1 it is
stable (documentation, "Observer"). The minimum damping ratio of the rule (0.5) is kept."""
OBSERVER_DAMPING: float = 0.5
"""Minimum damping ratio of the observer rule used by both designs (-)."""
FRONTIER_INFLUENCES: tuple[float, ...] = (1.0, 1.5, 2.0, 3.0, 5.0)
"""Required influences ``R_min`` of the envelope frontier (-)."""
ENVELOPE_MARGIN: float = 0.05
"""Margin the shipped envelope design needs: worst frozen real part at most -this (1/s)."""
BOUNDS: tuple[tuple[float, float], ...] = (
    (math.log(2.0), math.log(300.0)),   # ln omega_f, rad/s
    (0.05, 2.0),                        # zeta_f
    (math.log(1e-3), math.log(5.0)),    # ln g, rad/(rad/s)
    (-1.0, 1.0),                        # sign of K3
    (math.log(0.01), math.log(0.9)),    # ln k_min
)
"""Search box of ``v`` (see the module docstring)."""
_PENALTY = 1000.0
_FREQ = np.logspace(-1.0, 3.5, 361)
_FREQ.setflags(write=False)


def gains_from_vector(v: Sequence[float]) -> tuple[Eq9Gains, float]:
    """``(gains, k_min)`` of a design vector ``v`` (module docstring).

    Parameters
    ----------
    v : sequence of 5 floats
        ``(ln omega_f [rad/s], zeta_f [-], ln g [rad/(rad/s)], s [-], ln k_min [-])``.

    Returns
    -------
    gains : Eq9Gains
        ``K1 = 2 zeta_f omega_f`` (1/s, ``zeta_f`` at least 1e-3), ``K2 = omega_f^2``
        (1/s^2), ``K3 = sign(s) g / K1`` (s^2) and the note's K4.
    k_min : float
        ``exp(v[4])`` capped at 0.999 (-).
    """
    wf, zf, g, s, kmin = math.exp(v[0]), abs(v[1]), math.exp(v[2]), v[3], math.exp(v[4])
    k1 = 2.0 * max(zf, 1e-3) * wf
    return Eq9Gains(k1=k1, k2=wf * wf, k3=math.copysign(g / k1, s if s != 0 else 1.0),
                    k4=K4_NOTE), min(kmin, 0.999)


def loop_parts(obs: Observer, p: control.StateSpace) -> dict[str, NDArray[np.float64]]:
    """``A0`` and the parts of ``M2``, ``M4`` and the output rows affine in ``K3``.

    The closed loop of :func:`.loop.affine_closed_loop` does not depend on K1, K2, K4
    except through the scheduled coefficients, and its ``M2``, ``M4`` and output rows are
    affine in ``K3``: built once per plant from two interconnections (``K3`` = 1 and 2), the
    loop of any design is then a sum (checked against the interconnection in the tests).

    Parameters
    ----------
    obs : Observer
        The observer.
    p : control.StateSpace
        The plant (input 0 ``delta_cmd`` in rad, output 0 the accelerometer).

    Returns
    -------
    dict
        ``a0`` (1/s) and ``<name>a``, ``<name>b`` with ``X = Xa + K3 Xb`` for ``m2``, ``m4``,
        ``c0``, ``c2``, ``c4``; ``n_plant``, ``n_controller``.
    """
    def build(k3: float) -> AffineLoop:
        c = FuzzyController(obs, Eq9Gains(1.0, 1.0, k3, 1.0), ConstantKfuzz(1.0), (0.0, 1.0))
        return affine_closed_loop(c, p)

    l1, l2 = build(1.0), build(2.0)
    out = {"a0": l1.a0}
    for name, x1, x2 in (("m2", l1.m2, l2.m2), ("m4", l1.m4, l2.m4),
                         ("c0", l1.c_out[0], l2.c_out[0]), ("c2", l1.c_out[1], l2.c_out[1]),
                         ("c4", l1.c_out[2], l2.c_out[2])):
        out[name + "a"], out[name + "b"] = 2.0 * x1 - x2, x2 - x1
    out["n_plant"] = np.array(l1.n_plant)
    out["n_controller"] = np.array(l1.n_controller)
    return out


def _loop(parts: dict[str, NDArray[np.float64]], gains: Eq9Gains) -> AffineLoop:
    k3 = gains.k3

    def f(name: str) -> NDArray[np.float64]:
        return parts[name + "a"] + k3 * parts[name + "b"]

    return AffineLoop(a0=parts["a0"], m2=f("m2"), m4=f("m4"),
                      b_noise=np.zeros((parts["a0"].shape[0], 0)),
                      c_out=(f("c0"), f("c2"), f("c4")), gains=gains,
                      n_plant=int(parts["n_plant"]), n_controller=int(parts["n_controller"]),
                      n_gust=0)


@dataclass(frozen=True)
class DesignProblem:
    """The fixed data of a design: observer, plants, their affine loop parts.

    Attributes
    ----------
    observer : Observer
        Designed on the max-q plant.
    design_plant : control.StateSpace
        The max-q plant (accelerometer output).
    omega_f : float
        Flutter frequency of the max-q plant (rad/s).
    parts : tuple of dict
        Affine loop parts per point (:data:`~gncbench.flutter.model.conditions.DESIGN_POINTS`
        order for the envelope, the max-q point alone for the max-q design).
    plant_modal : tuple
        Poles (1/s), residues and feed-through of the max-q plant's ``P(s)`` (m/s^2 per rad).
    """

    observer: Observer
    design_plant: Any
    omega_f: float
    parts: tuple[dict[str, NDArray[np.float64]], ...]
    plant_modal: Any = field(repr=False)


def design_problem(envelope: bool) -> DesignProblem:
    """Build the fixed data: observer at max q, the loop parts at max q (or all 24 points).

    Parameters
    ----------
    envelope : bool
        All 24 design points (True) or the max-q point alone.

    Returns
    -------
    DesignProblem
        The observer and plant at max q, the flutter frequency, the loop parts of the points
        and the plant's modal form.
    """
    dp = plant(DESIGN_POINTS.max_q_point)
    obs = design_observer(dp, speed_factor=OBSERVER_SPEED, min_damping=OBSERVER_DAMPING)
    pts = list(DESIGN_POINTS) if envelope else [DESIGN_POINTS.max_q_point]
    parts = tuple(loop_parts(obs, dp if c == DESIGN_POINTS.max_q_point else plant(c))
                  for c in pts)
    return DesignProblem(obs, dp, flutter_frequency(dp), parts, _plant_modal(dp))


def _modal(a: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64]
           ) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Poles and residues of ``c (sI - a)^-1 b`` (SISO) from an eigendecomposition."""
    lam, v = np.linalg.eig(a)
    res = (c @ v).ravel() * np.linalg.solve(v, b).ravel()
    return lam, res


def _eval_modal(lam: NDArray[np.complex128], res: NDArray[np.complex128],
                w: NDArray[np.float64]) -> NDArray[np.complex128]:
    return (res[None, :] / (1j * w[:, None] - lam[None, :])).sum(axis=1)


def _controller_modal(obs: Observer, gains: Eq9Gains, k: float
                      ) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    a2, a4 = gains.coefficients(k)
    ak, bk, ck, _ = controller_matrices(obs, gains.k3, float(a2), float(a4))
    return _modal(ak, bk, ck)


def _controller_freq(obs: Observer, gains: Eq9Gains, k: float, w: NDArray[np.float64]
                     ) -> NDArray[np.complex128]:
    a2, a4 = gains.coefficients(k)
    ak, bk, ck, _ = controller_matrices(obs, gains.k3, float(a2), float(a4))
    n = ak.shape[0]
    m = 1j * w[:, None, None] * np.eye(n)[None] - ak[None]
    x = np.linalg.solve(m, np.broadcast_to(bk, (w.size, n, 1)))
    return (ck[None] @ x)[:, 0, 0]


def _plant_modal(p: control.StateSpace) -> tuple[NDArray[np.complex128],
                                                 NDArray[np.complex128], float]:
    lam, res = _modal(np.asarray(p.A, float), np.asarray(p.B, float)[:, :1],
                      np.asarray(p.C, float)[:1, :])
    return lam, res, float(np.asarray(p.D, float)[0, 0])


def disk_margin(obs: Observer, gains: Eq9Gains, k: float, design_plant: Any = None,
                *, plant_modal: Any = None) -> float:
    """Balanced disk margin ``1 / max_w |S(jw) - 1/2|`` of the frozen-gain loop (-).

    ``S = 1 / (1 + L)``, ``L = -K P`` at the plant input, evaluated from the modal forms of
    ``K`` and ``P`` on a log grid of 361 frequencies (0.1 to 3162 rad/s) refined twice around
    its peak; valid when the closed loop is stable (the caller checks). Checked against
    :func:`gncbench.flutter.analysis.margins.loop_margins` (SLICOT ``AB13DD``, no grid) in the
    tests.

    Parameters
    ----------
    obs : Observer
    gains : Eq9Gains
    k : float
        Frozen Kfuzz (-).
    design_plant : control.StateSpace, optional
        The plant (default the max-q plant, or give ``plant_modal``).
    plant_modal : tuple, optional
        Poles, residues and feed-through of the plant (prebuilt, to skip the decomposition).

    Returns
    -------
    float
        The balanced disk margin (-), > 0.
    """
    if plant_modal is None:
        plant_modal = _plant_modal(design_plant if design_plant is not None
                                   else plant(DESIGN_POINTS.max_q_point))
    pl, pr, pd = plant_modal
    kl, kr = _controller_modal(obs, gains, k)

    def s_half(w: NDArray[np.float64]) -> NDArray[np.float64]:
        lw = _eval_modal(kl, kr, w) * (_eval_modal(pl, pr, w) + pd)
        return np.abs(1.0 / (1.0 - lw) - 0.5)

    w = _FREQ
    v = s_half(w)
    i = int(np.argmax(v))
    peak = float(v[i])
    for _ in range(2):
        wr = np.linspace(w[max(i - 1, 0)], w[min(i + 1, w.size - 1)], 41)
        vr = s_half(wr)
        i = int(np.argmax(vr))
        peak = max(peak, float(vr[i]))
        w = wr
    return 1.0 / peak


def _abscissae(loop: AffineLoop, ks: NDArray[np.float64]) -> tuple[NDArray[np.float64],
                                                                  NDArray[np.float64]]:
    """Largest real part and largest modulus of the frozen-gain loop at each ``k`` (1/s)."""
    n = loop.n_plant + loop.n_controller
    mats = np.array([loop.a(float(k))[:n, :n] for k in ks])
    lam = np.linalg.eigvals(mats)
    return lam.real.max(axis=1), np.abs(lam).max(axis=1)


def _compensator_abscissae(obs: Observer, gains: Eq9Gains, ks: NDArray[np.float64]
                           ) -> NDArray[np.float64]:
    a2, a4 = gains.coefficients(ks)
    mats = np.array([controller_matrices(obs, gains.k3, float(x), float(y))[0]
                     for x, y in zip(a2, a4, strict=True)])
    return np.linalg.eigvals(mats).real.max(axis=1)


def _influence(obs: Observer, gains: Eq9Gains, kmin: float, wf: float) -> float:
    w = np.array([wf])
    g = [abs(_controller_freq(obs, gains, k, w)[0]) for k in (kmin, 1.0)]
    return max(g) / min(g) if min(g) > 0 else math.inf


def _linear_peak_command_deg(loop: AffineLoop, k: float) -> float:
    """Peak ``|u|`` (deg) of the frozen-gain linear 1 deg disturbance response, sampled at
    ``INITIAL_RESPONSE_DT`` over ``INITIAL_RESPONSE_SECONDS`` (modal solution, exact for a
    diagonalisable loop; checked against the matrix exponential in the tests)."""
    n = loop.n_plant + loop.n_controller
    z0 = np.zeros((n, 1))
    z0[1, 0] = math.radians(INITIAL_PITCH_DEG)
    lam, res = _modal(loop.a(k)[:n, :n], z0, loop.c(k)[4:5, :n])
    if lam.real.max() >= 0.0:
        return math.inf
    t = np.arange(1, round(INITIAL_RESPONSE_SECONDS / INITIAL_RESPONSE_DT) + 1) \
        * INITIAL_RESPONSE_DT
    keep = lam.imag >= 0.0  # one of each conjugate pair, counted twice
    lam, res = lam[keep], np.where(lam[keep].imag > 0.0, 2.0, 1.0) * res[keep]
    tr, ti = np.multiply.outer(t, lam.real), np.multiply.outer(t, lam.imag)
    u = np.exp(tr) * (np.cos(ti) * res.real - np.sin(ti) * res.imag)
    u = u.sum(axis=1)
    return math.degrees(float(np.abs(u).max()))


# --------------------------------------------------------------------------- objectives


def maxq_measures(problem: DesignProblem, gains: Eq9Gains, kmin: float, n_gains: int,
                  *, peak: bool = True) -> dict[str, float]:
    """Objective and constraint values of the max-q design on ``n_gains`` frozen gains.

    Parameters
    ----------
    problem : DesignProblem
        Of the max-q design (one point).
    gains : Eq9Gains
    kmin : float
        Lower end of the Kfuzz range (-), the upper being 1.
    n_gains : int
        Frozen gains, uniform over ``[kmin, 1]``.
    peak : bool
        Also the frozen-gain peak commands at both ends (deg).

    Returns
    -------
    dict
        ``disk_margin_min`` (-), ``closed_loop_abscissa`` and ``compensator_abscissa``
        (largest real parts, 1/s), ``fastest_rad_s`` (largest ``|lambda|``, 1/s),
        ``rk4_h_lambda`` (-), ``influence`` (-), ``peak_command_linear_deg`` (deg).
    """
    ks = np.linspace(kmin, 1.0, n_gains)
    loop = _loop(problem.parts[0], gains)
    re, mod = _abscissae(loop, ks)
    comp = _compensator_abscissae(problem.observer, gains, ks)
    out = {"closed_loop_abscissa": float(re.max()), "compensator_abscissa": float(comp.max()),
           "fastest_rad_s": float(mod.max()),
           "rk4_h_lambda": float(mod.max()) * RK4_MAX_STEP_S,
           "influence": _influence(problem.observer, gains, kmin, problem.omega_f)}
    if out["closed_loop_abscissa"] < 0.0 and (not peak or out["compensator_abscissa"] < 0.0):
        out["disk_margin_min"] = min(
            disk_margin(problem.observer, gains, float(k), problem.design_plant,
                        plant_modal=problem.plant_modal) for k in ks)
    else:
        out["disk_margin_min"] = 0.0
    if peak:
        out["peak_command_linear_deg"] = (
            max(_linear_peak_command_deg(loop, k) for k in (kmin, 1.0))
            if out["closed_loop_abscissa"] < 0.0 and out["compensator_abscissa"] < 0.0
            else math.inf)
    return out


def _maxq_cost(m: dict[str, float]) -> float:
    viol = (max(0.0, m["closed_loop_abscissa"] + COMPENSATOR_MARGIN)
            + max(0.0, m["compensator_abscissa"] + COMPENSATOR_MARGIN)
            + max(0.0, 1.0 - m["influence"] / MAXQ_MIN_INFLUENCE)
            + max(0.0, m["rk4_h_lambda"] / RK4_STEP_BOUND - 1.0)
            + max(0.0, min(m.get("peak_command_linear_deg", 0.0), 1e6)
                  / PEAK_COMMAND_DESIGN_DEG - 1.0))
    return -m["disk_margin_min"] + _PENALTY * viol if viol > 0 else -m["disk_margin_min"]


def envelope_measures(problem: DesignProblem, gains: Eq9Gains, kmin: float, n_gains: int
                      ) -> dict[str, Any]:
    """Worst frozen-gain real part over the points of ``problem`` and the influence.

    Parameters
    ----------
    problem : DesignProblem
        Of the envelope design (24 points).
    gains : Eq9Gains
    kmin : float
        Lower end of the Kfuzz range (-).
    n_gains : int
        Frozen gains, uniform over ``[kmin, 1]``.

    Returns
    -------
    dict
        ``worst_real`` (1/s), ``per_point`` (largest real part per point, 1/s),
        ``fastest_rad_s`` (1/s), ``influence`` (-), ``compensator_abscissa`` (1/s).
    """
    ks = np.linspace(kmin, 1.0, n_gains)
    per, fast = [], 0.0
    for parts in problem.parts:
        re, mod = _abscissae(_loop(parts, gains), ks)
        per.append(float(re.max()))
        fast = max(fast, float(mod.max()))
    return {"worst_real": max(per), "per_point": per, "fastest_rad_s": fast,
            "influence": _influence(problem.observer, gains, kmin, problem.omega_f),
            "compensator_abscissa": float(
                _compensator_abscissae(problem.observer, gains, ks).max())}


def _envelope_cost(m: dict[str, Any], r_min: float) -> float:
    return float(m["worst_real"]) + _PENALTY * max(0.0, 1.0 - m["influence"] / r_min)


# --------------------------------------------------------------------------- searches


@dataclass(frozen=True)
class DesignBudget:
    """Search budget.

    Attributes
    ----------
    popsize : int
        Differential evolution population multiplier (scipy's ``popsize``), >= 2.
    maxiter : int
        Differential evolution generations, >= 1.
    nm_maxiter : int
        Nelder-Mead iterations after it, >= 0.
    """

    popsize: int = 8
    maxiter: int = 25
    nm_maxiter: int = 200

    def __post_init__(self) -> None:
        for name, lo in (("popsize", 2), ("maxiter", 1), ("nm_maxiter", 0)):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < lo:
                raise InputError(name, v, f"an integer >= {lo}")

    @property
    def evaluations(self) -> int:
        """Upper bound of the objective evaluations (-)."""
        n = self.popsize * len(BOUNDS)
        return n * (self.maxiter + 1) + self.nm_maxiter * 2 + len(BOUNDS) + 1


@dataclass(frozen=True)
class DesignResult:
    """A tuned design: constants, memberships and the record of the search.

    Attributes
    ----------
    design : str
        ``"max-q"`` or ``"envelope"``.
    gains : Eq9Gains
    params : Table1Parameters
    vector : tuple of float
        The design vector ``v`` found (module docstring).
    record : dict
        Seed, budget, evaluations, objective, constraint values, convergence history.
    """

    design: str
    gains: Eq9Gains
    params: Table1Parameters
    vector: tuple[float, ...]
    record: dict[str, Any]


def _search(cost: Callable[[NDArray[np.float64]], float], seed: int, budget: DesignBudget,
            progress: Callable[[int], None] | None) -> tuple[NDArray[np.float64], dict[str, Any]]:
    calls = [0]
    history: list[float] = []

    def f(v: NDArray[np.float64]) -> float:
        calls[0] += 1
        if progress is not None:
            progress(1)
        try:
            c = cost(np.asarray(v, float))
        except (InputError, np.linalg.LinAlgError, ValueError):
            return 1e9
        return c if math.isfinite(c) else 1e9

    def cb(intermediate_result: Any) -> None:
        history.append(float(intermediate_result.fun))

    t0 = time.perf_counter()
    de = scipy.optimize.differential_evolution(
        f, BOUNDS, seed=seed, popsize=budget.popsize, maxiter=budget.maxiter, tol=0.0,
        atol=0.0, polish=False, init="latinhypercube", updating="immediate", callback=cb)
    x, fun = np.asarray(de.x, float), float(de.fun)
    nm_nfev = 0
    if budget.nm_maxiter > 0:
        lo = np.array([b[0] for b in BOUNDS])
        hi = np.array([b[1] for b in BOUNDS])
        nm = scipy.optimize.minimize(
            lambda v: f(np.clip(v, lo, hi)), x, method="Nelder-Mead",
            options={"maxiter": budget.nm_maxiter, "xatol": 1e-6, "fatol": 1e-7})
        nm_nfev = int(nm.nfev)
        if float(nm.fun) <= fun:
            x, fun = np.clip(np.asarray(nm.x, float), lo, hi), float(nm.fun)
    return x, {"seed": seed, "popsize": budget.popsize, "de_maxiter": budget.maxiter,
               "nm_maxiter": budget.nm_maxiter, "de_nfev": int(de.nfev), "nm_nfev": nm_nfev,
               "evaluations": calls[0], "objective": fun, "de_objective": float(de.fun),
               "de_history": history, "seconds": time.perf_counter() - t0}


def scale_memberships(ctrl_gains: Eq9Gains, kmin: float, obs: Observer, design_plant: Any,
                      iterations: int = MEMBERSHIP_ITERATIONS) -> tuple[Table1Parameters,
                                                                        dict[str, Any]]:
    """Membership functions scaled to the estimates' range at max q (module docstring).

    Starts from the frozen-gain (``Kfuzz = 1``) response and iterates: simulate the nonlinear
    1 deg disturbance response with the current sets, set each input's ``P`` saturation to the
    peak of its estimate. Returns the parameters and ``{"iterations", "change"}`` (the
    relative change of the saturations in the last iteration).

    Parameters
    ----------
    ctrl_gains : Eq9Gains
    kmin : float
        Lower end of the Kfuzz range (-).
    obs : Observer
    design_plant : control.StateSpace
        The max-q plant.
    iterations : int
        Fixed-point iterations (-), >= 1.

    Returns
    -------
    params : Table1Parameters
        The scaled membership functions (rad, rad/s); the Kfuzz centres uniform from ``kmin``
        to 1.
    record : dict
        ``{"iterations": number run, "change": relative change of the saturations in the
        last one (-)}``.
    """
    loop = affine_closed_loop(FuzzyController(obs, ctrl_gains, ConstantKfuzz(1.0), (0.0, 1.0)),
                              design_plant)
    kc = tuple(float(x) for x in np.linspace(kmin, 1.0, 5))
    z0 = np.zeros(loop.a0.shape[0])
    z0[1] = math.radians(INITIAL_PITCH_DEG)
    nt = round(INITIAL_RESPONSE_SECONDS / INITIAL_RESPONSE_DT)
    ctrl: FuzzyController = FuzzyController(obs, ctrl_gains, ConstantKfuzz(1.0), (kmin, 1.0))
    sat = np.zeros(2)
    change = math.inf
    for _ in range(max(1, iterations)):
        sim = simulate_batch([loop], ctrl, z0, dt_s=INITIAL_RESPONSE_DT, n_steps=nt,
                             record_states=True)
        zs = sim.z[0]  # type: ignore[index]
        new = np.array([np.abs(zs[:, loop.index_x2hat]).max(),
                        np.abs(zs[:, loop.index_x4hat]).max()])
        if not (np.all(np.isfinite(new)) and np.all(new > 0)):
            raise ConvergenceError("membership scaling: the disturbance response diverged",
                                   {"peaks": new.tolist()})
        change = float(np.max(np.abs(new - sat) / new))
        sat = new
        params = Table1Parameters(
            x2_small=SMALL_FRACTION * sat[0], x2_large=sat[0], x2_max=UNIVERSE_FACTOR * sat[0],
            x4_small=SMALL_FRACTION * sat[1], x4_large=sat[1], x4_max=UNIVERSE_FACTOR * sat[1],
            k_centres=kc)  # type: ignore[arg-type]
        ctrl = FuzzyController(obs, ctrl_gains, KfuzzSurface.from_system(table1_system(params)),
                               (kmin, 1.0))
    return params, {"iterations": max(1, iterations), "change": change}


def _progress_total(budget: DesignBudget) -> int:
    return budget.evaluations


def tune_maxq(seed: int = 1, budget: DesignBudget | None = None, *,
              progress: Callable[[int], None] | None = None,
              problem: DesignProblem | None = None) -> DesignResult:
    """Tune the max-q design (module docstring); deterministic for a seed and budget.

    Parameters
    ----------
    seed : int
        Seed of the differential evolution.
    budget : DesignBudget, optional
        Default :class:`DesignBudget()`.
    progress : callable, optional
        Called with 1 after every objective evaluation (a progress bar).
    problem : DesignProblem, optional
        Prebuilt :func:`design_problem` ``(False)``.

    Returns
    -------
    DesignResult
        The ``"max-q"`` design; its record adds the membership scaling and the search
        measures.
    """
    budget = DesignBudget() if budget is None else budget
    prob = design_problem(False) if problem is None else problem

    def cost(v: NDArray[np.float64]) -> float:
        g, kmin = gains_from_vector(v)
        return _maxq_cost(maxq_measures(prob, g, kmin, SEARCH_GAINS))

    x, rec = _search(cost, seed, budget, progress)
    gains, kmin = gains_from_vector(x)
    if not _maxq_cost(maxq_measures(prob, gains, kmin, SEARCH_GAINS)) < 0:
        raise ConvergenceError("max-q fuzzy design: no design met the constraints",
                               {"objective": rec["objective"], "seed": seed})
    params, mrec = scale_memberships(gains, kmin, prob.observer, prob.design_plant)
    rec.update({"membership_scaling": mrec, "search_gains": SEARCH_GAINS,
                "search_measures": maxq_measures(prob, gains, kmin, SEARCH_GAINS)})
    return DesignResult("max-q", gains, params, tuple(float(a) for a in x), rec)


def tune_envelope(r_min: float, seed: int = 1, budget: DesignBudget | None = None, *,
                  progress: Callable[[int], None] | None = None,
                  problem: DesignProblem | None = None,
                  measures: Callable[[Eq9Gains, float, int], dict[str, Any]] | None = None
                  ) -> DesignResult:
    """Tune the envelope design for ``R >= r_min`` (module docstring).

    Parameters
    ----------
    r_min : float
        Required Kfuzz influence (-), >= 1.
    seed : int
        Seed of the differential evolution.
    budget : DesignBudget, optional
        Default :class:`DesignBudget()`.
    progress : callable, optional
        Called with 1 after every objective evaluation.
    problem : DesignProblem, optional
        Prebuilt :func:`design_problem` ``(True)``.
    measures : callable, optional
        ``measures(gains, kmin, n_gains)``: :func:`envelope_measures` on ``problem`` (the
        default), or a cache of it that several searches share (:func:`run_frontier`).

    Returns
    -------
    DesignResult
        The ``"envelope"`` design; its record adds ``r_min``, the membership scaling and the
        search measures.
    """
    if not (isinstance(r_min, float | int) and math.isfinite(r_min) and r_min >= 1.0):
        raise InputError("r_min", r_min, "a finite number >= 1")
    budget = DesignBudget() if budget is None else budget
    prob = design_problem(True) if problem is None else problem

    def measure(g: Eq9Gains, kmin: float, n_gains: int) -> dict[str, Any]:
        if measures is not None:
            return measures(g, kmin, n_gains)
        return envelope_measures(prob, g, kmin, n_gains)

    def cost(v: NDArray[np.float64]) -> float:
        g, kmin = gains_from_vector(v)
        return _envelope_cost(measure(g, kmin, ENVELOPE_SEARCH_GAINS), float(r_min))

    x, rec = _search(cost, seed, budget, progress)
    gains, kmin = gains_from_vector(x)
    kmin = _restore_influence(prob, gains, kmin, float(r_min))
    x = np.array([*x[:4], math.log(kmin)])
    params, mrec = scale_memberships(gains, kmin, prob.observer, prob.design_plant)
    rec.update({"r_min": float(r_min), "membership_scaling": mrec,
                "search_gains": ENVELOPE_SEARCH_GAINS,
                "search_measures": measure(gains, kmin, ENVELOPE_SEARCH_GAINS)})
    return DesignResult("envelope", gains, params, tuple(float(a) for a in x), rec)


def _restore_influence(prob: DesignProblem, gains: Eq9Gains, kmin: float, r_min: float) -> float:
    """``k_min``, lowered by bisection (in ``ln k``) until ``R >= r_min`` if it is short."""
    def short(k: float) -> bool:
        return _influence(prob.observer, gains, k, prob.omega_f) < r_min

    if not short(kmin):
        return kmin
    lo = math.exp(BOUNDS[4][0])
    if short(lo):
        return kmin  # cannot be met; the record shows the influence
    a, b = math.log(lo), math.log(kmin)
    for _ in range(60):
        m = 0.5 * (a + b)
        a, b = (a, m) if not short(math.exp(m)) else (m, b)
    return math.exp(a)


# --------------------------------------------------------------------------- verification


def _saturation(zs: NDArray[np.float64], i: int, large: float) -> float:
    return float(np.mean(np.abs(zs[:, i]) >= large))


def verify_design(gains: Eq9Gains, params: Table1Parameters, *,
                  problem: DesignProblem | None = None,
                  envelope_problem: DesignProblem | None = None) -> dict[str, Any]:
    """The stated constraints and measures of a design, checked on the dense grid.

    At max q (over :data:`DENSE_GAINS` frozen gains on ``[k_VS, k_XL]``): the smallest disk
    margin (on :data:`SEARCH_GAINS` gains and on 41), the closed-loop and compensator
    abscissae, the fastest eigenvalue and ``|lambda| h``, the influence ``R``; the nonlinear
    1 deg disturbance response at the 1 ms step and at half of it (peak command, saturation
    fractions of both inputs, peak estimates); the turbulence response (saturation fractions).
    Over the 24 points (dense grid): the largest frozen real part per point and the number of
    points stable at every frozen gain.

    Parameters
    ----------
    gains : Eq9Gains
    params : Table1Parameters
    problem, envelope_problem : DesignProblem, optional
        Prebuilt :func:`design_problem` ``(False)`` and ``(True)``.

    Returns
    -------
    dict
        Plain numbers (JSON-ready); angles in deg where the key says so.
    """
    from gncbench.flutter.analysis.simulate import DEFAULT_GUST
    from gncbench.flutter.controllers.law import (
        TURBULENCE_SEED,
        TURBULENCE_SIM_DT,
        TURBULENCE_SIM_SECONDS,
    )
    from gncbench.flutter.model.conditions import airspeed

    prob = design_problem(False) if problem is None else problem
    env = design_problem(True) if envelope_problem is None else envelope_problem
    kmin, kmax = params.k_centres[0], params.k_centres[-1]
    if kmax != 1.0:
        raise InputError("params.k_centres", params.k_centres, "a last centre of 1")
    m = maxq_measures(prob, gains, kmin, DENSE_GAINS, peak=False)
    out: dict[str, Any] = {
        "dense_gains": DENSE_GAINS, "k_range": [kmin, kmax],
        "maxq_closed_loop_abscissa": m["closed_loop_abscissa"],
        "compensator_abscissa": m["compensator_abscissa"],
        "fastest_rad_s": m["fastest_rad_s"], "rk4_step_s": RK4_MAX_STEP_S,
        "rk4_h_lambda": m["rk4_h_lambda"], "influence": m["influence"],
        "flutter_frequency_rad_s": prob.omega_f,
        "disk_margin_min_search_gains": maxq_measures(prob, gains, kmin, SEARCH_GAINS,
                                                      peak=False)["disk_margin_min"],
    }
    ks41 = np.linspace(kmin, 1.0, 41)
    out["disk_margin_min_41_gains"] = (
        min(disk_margin(prob.observer, gains, float(k), prob.design_plant,
                        plant_modal=prob.plant_modal) for k in ks41)
        if m["closed_loop_abscissa"] < 0 else 0.0)
    surface = KfuzzSurface.from_system(table1_system(params))
    ctrl = FuzzyController(prob.observer, gains, surface, (kmin, kmax))
    loop = affine_closed_loop(ctrl, prob.design_plant)
    z0 = np.zeros(loop.a0.shape[0])
    z0[1] = math.radians(INITIAL_PITCH_DEG)
    nt = round(INITIAL_RESPONSE_SECONDS / INITIAL_RESPONSE_DT)
    for tag, h in (("dt", RK4_MAX_STEP_S), ("half_dt", 0.5 * RK4_MAX_STEP_S)):
        sim = simulate_batch([loop], ctrl, z0, dt_s=INITIAL_RESPONSE_DT, n_steps=nt,
                             max_step_s=h, record_states=True)
        zs = sim.z[0]  # type: ignore[index]
        out[f"peak_command_deg_{tag}"] = math.degrees(float(np.abs(sim.y[0, 4]).max()))
        if tag == "dt":
            out["disturbance_saturation_x2hat"] = _saturation(zs, loop.index_x2hat,
                                                               params.x2_large)
            out["disturbance_saturation_x4hat"] = _saturation(zs, loop.index_x4hat,
                                                               params.x4_large)
            out["disturbance_peak_x2hat_rad"] = float(np.abs(zs[:, loop.index_x2hat]).max())
            out["disturbance_peak_x4hat_rad_s"] = float(np.abs(zs[:, loop.index_x4hat]).max())
            out["disturbance_kfuzz_range"] = [float(sim.kfuzz.min()), float(sim.kfuzz.max())]
    out["peak_command_within_limit"] = bool(
        max(out["peak_command_deg_dt"], out["peak_command_deg_half_dt"]) <= FLAP_LIMIT_DEG)
    pg = plant(DESIGN_POINTS.max_q_point, outputs=("accel",), gust=True)
    lt = affine_closed_loop(ctrl, pg, gust=DEFAULT_GUST,
                            airspeed_mps=airspeed(DESIGN_POINTS.max_q_point))
    burn = round(2.0 / TURBULENCE_SIM_DT)
    tur = simulate_batch([lt], ctrl, np.zeros(lt.a0.shape[0]), dt_s=TURBULENCE_SIM_DT,
                         n_steps=burn + round(TURBULENCE_SIM_SECONDS / TURBULENCE_SIM_DT),
                         noise_seed=[[TURBULENCE_SEED, 770, 2250]], record_from=burn,
                         record_states=True)
    zt = tur.z[0]  # type: ignore[index]
    out["turbulence_saturation_x2hat"] = _saturation(zt, lt.index_x2hat, params.x2_large)
    out["turbulence_saturation_x4hat"] = _saturation(zt, lt.index_x4hat, params.x4_large)
    out["turbulence_kfuzz_range"] = [float(tur.kfuzz.min()), float(tur.kfuzz.max())]
    e = envelope_measures(env, gains, kmin, DENSE_GAINS)
    out["envelope_worst_real"] = e["worst_real"]
    out["per_point_max_real"] = e["per_point"]
    out["stable_points"] = int(sum(r < 0 for r in e["per_point"]))
    out["envelope_fastest_rad_s"] = e["fastest_rad_s"]
    return out


# --------------------------------------------------------------------------- budgets, frontier

MAXQ_BUDGET = DesignBudget(popsize=8, maxiter=20, nm_maxiter=150)
"""Budget of the shipped max-q design (about 1000 evaluations of the max-q measures)."""
ENVELOPE_BUDGET = DesignBudget(popsize=4, maxiter=10, nm_maxiter=40)
"""Budget of the shipped envelope design and of each frontier run (at most 306 evaluations
at 24 points x :data:`ENVELOPE_SEARCH_GAINS` gains)."""
FRONTIER_BUDGET = ENVELOPE_BUDGET
"""Budget of each frontier run (the same as the shipped envelope design's)."""


def run_frontier(influences: Sequence[float] = FRONTIER_INFLUENCES,
                 seeds: Sequence[int] = (1, 2, 3), budget: DesignBudget = FRONTIER_BUDGET, *,
                 progress: Callable[[int], None] | None = None) -> dict[str, Any]:
    """The envelope frontier: best worst-case real part against the required influence.

    For each ``R_min`` and seed, :func:`tune_envelope`; the best seed of each ``R_min`` is
    checked on :data:`DENSE_GAINS` frozen gains at the 24 points. Each design is measured
    once on each grid: the searches of one seed start from the same population for every
    ``R_min``, and several ``R_min`` may end on the same design (they share its dense check).

    Parameters
    ----------
    influences : sequence of float
        Required influences (-), each >= 1.
    seeds : sequence of int
        Seeds of the searches.
    budget : DesignBudget
        Budget of each search.
    progress : callable, optional
        Called with 1 after every objective evaluation.

    Returns
    -------
    dict
        ``rows`` (one per ``R_min``: per-seed results, the best, its dense check and
        design), ``budget``, ``shipped`` (the ``R_min`` and seed of the shipped envelope
        design: the largest ``R_min`` whose best design is stable at 24/24 with the
        worst dense real part at most ``-ENVELOPE_MARGIN``).
    """
    prob = design_problem(True)
    rows = []
    measured: dict[tuple[float, ...], dict[str, Any]] = {}

    def measures(g: Eq9Gains, kmin: float, n_gains: int) -> dict[str, Any]:
        key = (g.k1, g.k2, g.k3, g.k4, kmin, float(n_gains))
        if key not in measured:
            measured[key] = envelope_measures(prob, g, kmin, n_gains)
        return measured[key]

    for r in influences:
        runs = []
        for s in seeds:
            res = tune_envelope(float(r), int(s), budget, progress=progress, problem=prob,
                                measures=measures)
            m = res.record["search_measures"]
            runs.append({"seed": int(s), "worst_real_search": m["worst_real"],
                         "influence": m["influence"], "objective": res.record["objective"],
                         "evaluations": res.record["evaluations"],
                         "de_history": res.record["de_history"],
                         "seconds": res.record["seconds"], "vector": list(res.vector)})
        best = min(runs, key=lambda x: x["worst_real_search"]
                   + _PENALTY * max(0.0, 1.0 - x["influence"] / float(r)))
        g, kmin = gains_from_vector(best["vector"])
        dense = measures(g, kmin, DENSE_GAINS)
        rows.append({"r_min": float(r), "runs": runs, "best_seed": best["seed"],
                     "worst_real_dense": dense["worst_real"],
                     "stable_points_dense": int(sum(x < 0 for x in dense["per_point"])),
                     "influence": dense["influence"],
                     "compensator_abscissa": dense["compensator_abscissa"],
                     "gains": {"k1_per_s": g.k1, "k2_per_s2": g.k2, "k3_s2": g.k3,
                               "k4": g.k4}, "k_min": kmin})
    ok = [row for row in rows if row["stable_points_dense"] == len(prob.parts)
          and row["worst_real_dense"] <= -ENVELOPE_MARGIN
          and row["influence"] >= row["r_min"] * (1 - 1e-9)]
    pick = max(ok, key=lambda row: row["r_min"]) if ok else None
    return {"rows": rows, "seeds": [int(s) for s in seeds],
            "budget": {"popsize": budget.popsize, "maxiter": budget.maxiter,
                       "nm_maxiter": budget.nm_maxiter},
            "search_gains": ENVELOPE_SEARCH_GAINS, "dense_gains": DENSE_GAINS,
            "envelope_margin": ENVELOPE_MARGIN,
            "shipped": None if pick is None else {"r_min": pick["r_min"],
                                                  "seed": pick["best_seed"]}}


def frontier_text(doc: dict[str, Any]) -> str:
    """A plain-text table of a frontier document (:func:`run_frontier`).

    Parameters
    ----------
    doc : dict
        The frontier document.

    Returns
    -------
    str
        A heading line, one line per ``R_min`` row and the shipped design (no final newline).
    """
    lines = ["R_min  best worst real part (1/s, dense)  stable  R      per seed (search grid)"]
    for row in doc["rows"]:
        seeds = ", ".join(f"{x['seed']}: {x['worst_real_search']:+.3f}" for x in row["runs"])
        lines.append(f"{row['r_min']:<6g} {row['worst_real_dense']:+.4f}"
                     f"{'':25s}{row['stable_points_dense']:>2d}/24  {row['influence']:<6.3f} "
                     f"{seeds}")
    sh = doc.get("shipped")
    lines.append("shipped envelope design: " + ("none meets the margin" if sh is None else
                                                 f"R_min = {sh['r_min']:g}, seed {sh['seed']}"))
    return "\n".join(lines)


def design_text(doc: dict[str, Any]) -> str:
    """A plain-text summary of a design document.

    Parameters
    ----------
    doc : dict
        The design document (:func:`.tuning.design_document`).

    Returns
    -------
    str
        Lines: the design and its search, the constants and Kfuzz range, the max-q margins and
        abscissas, the peak commands, the RK4 step, the saturation fractions and the 24-point
        frozen-gain result (no final newline).
    """
    g, v, r = doc["gains"], doc["verification"], doc["record"]
    return "\n".join([
        f"fuzzy {doc['design']} design (seed {r['seed']}, {r['evaluations']} evaluations, "
        f"{r['seconds']:.1f} s)",
        f"K1 = {g['k1_per_s']:.6g} 1/s, K2 = {g['k2_per_s2']:.6g} 1/s^2, "
        f"K3 = {g['k3_s2']:.6g} s^2, K4 = {g['k4']:g}; Kfuzz range "
        f"[{v['k_range'][0]:.4g}, {v['k_range'][1]:.4g}]",
        f"max q: smallest disk margin {v['disk_margin_min_41_gains']:.3f} (41 gains), closed "
        f"loop {v['maxq_closed_loop_abscissa']:+.3f} 1/s, compensator "
        f"{v['compensator_abscissa']:+.3f} 1/s ({v['dense_gains']} gains), influence R = "
        f"{v['influence']:.3f}",
        f"peak command after 1 deg: {v['peak_command_deg_dt']:.2f} deg at 1 ms, "
        f"{v['peak_command_deg_half_dt']:.2f} deg at 0.5 ms (limit {FLAP_LIMIT_DEG:g})",
        f"|lambda| h = {v['rk4_h_lambda']:.2f} at h = {v['rk4_step_s'] * 1e3:g} ms",
        f"saturation fraction x2hat/x4hat: disturbance {v['disturbance_saturation_x2hat']:.3f}"
        f"/{v['disturbance_saturation_x4hat']:.3f}, turbulence "
        f"{v['turbulence_saturation_x2hat']:.3f}/{v['turbulence_saturation_x4hat']:.3f}",
        f"24 points: frozen-gain stable at {v['stable_points']} of 24, worst real part "
        f"{v['envelope_worst_real']:+.4f} 1/s",
    ])
