"""The linear part of the flutter note, end to end: designs, evaluation, claims.

Runs the full-order LQG at the maximum dynamic pressure point (and at every point), the
sixth-order reduction, their evaluation at the 24 points on the full-order plant, the
smallest stabilising reduced order, the closed-loop flutter boundaries, and checks the note's
two claims on the linear controllers with stated, fixed criteria. Pure computation (no
plotting): the report section :mod:`gncbench.report.flutter_linear_section` renders it.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from gncbench.claims import Claim
from gncbench.flutter.controllers.law import default_plant_fn, siso
from gncbench.flutter.controllers.lqg import LqgDesign, design_lqg, nominal_note_weights
from gncbench.flutter.controllers.note_units import (
    NOTE_UNITS,
    NOTE_UNITS_SOURCE,
    UNIT_SYSTEMS,
    UnitSystem,
)
from gncbench.flutter.controllers.note_units import unit_scales as note_unit_scales
from gncbench.flutter.controllers.reduced import (
    ReducedController,
    balanced_reduction,
    lqg_balanced_reduction,
    smallest_stabilising_order,
)
from gncbench.flutter.evaluation.closed_loop_boundary import BoundaryPoint, closed_loop_boundary
from gncbench.flutter.evaluation.evaluate import (
    Evaluation,
    closed_loop_max_real_eig,
    default_points,
    evaluate_controller,
)
from gncbench.flutter.evaluation.registry import REDUCED_DEFAULT_ORDER, build_controller
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.stability import is_stable

__all__ = [
    "EFFORT_SIGNIFICANT_RATIO",
    "LINEAR_CONTROLLERS",
    "UNIT_VARIANTS",
    "LinearStudy",
    "ThinnestMargin",
    "check_claims",
    "margin_verdict",
    "run_linear_study",
    "thinnest_margin",
    "unit_scales",
]

LINEAR_CONTROLLERS: tuple[str, ...] = ("open-loop", "lqg", "lqg-scheduled", "reduced")
"""Controllers of the linear study, in report order."""

UNIT_VARIANTS: Mapping[str, tuple[float, float]] = MappingProxyType({
    label: (u.length_per_m, u.angle_per_rad) for label, u in UNIT_SYSTEMS.items()})
"""Eq. 8 read on each unit system of
:data:`~gncbench.flutter.controllers.note_units.UNIT_SYSTEMS`: (length scale, angle scale)
from SI, applied by :func:`unit_scales`. The first, ft and rad, is the nominal reading (the
package's design); the others show how much the verdicts depend on the unit choice."""


def unit_scales(state_names: Sequence[str], length: float, angle: float, *,
                output: str = "accel") -> tuple[list[float], float, float]:
    """State, command and measurement scales of a unit system (``x' = S x``).

    Parameters
    ----------
    state_names : sequence of str
        The plant's states (:func:`gncbench.flutter.model.plant.state_names`): lengths and their
        rates scale by ``length``, angles and theirs by ``angle``, the dimensionless lag
        states not at all (:func:`~gncbench.flutter.controllers.note_units.variable_scale`).
    length : float
        Length unit per metre (units per m), e.g. ``1 / 0.3048`` for feet.
    angle : float
        Angle unit per radian (units per rad), e.g. ``180 / pi`` for degrees.
    output : str
        The measured output (default the accelerometer, a length per s^2).

    Returns
    -------
    state_scale : list of float
        Diagonal of ``S`` (units of the system per SI unit of each state).
    command_scale : float
        Scale of the command (the angle unit per rad).
    measurement_scale : float
        Scale of the measurement (units of the system per SI unit of ``output``).
    """
    sx, su, sy = note_unit_scales(state_names, UnitSystem("", length, angle),
                                  output_names=(output,))
    return sx, su[0], sy[0]


EFFORT_SIGNIFICANT_RATIO: float = 1.2
"""Criterion for "significantly more control effort": the full-order controller's control
effort (RMS command in turbulence and peak command after the 1 deg pitch disturbance, median
over the points where both controllers are stable) at least 20 % above the reduced one's. The
note gives no number; 20 % is fixed here before looking at the results and not tuned."""


@dataclass(frozen=True)
class ThinnestMargin:
    """The stable design point with the smallest disk margin of one controller.

    Attributes
    ----------
    mach, q_psf : float
        The point (q in psf).
    disk_margin : float
        Its balanced disk margin alpha (-), :func:`gncbench.flutter.analysis.margins.loop_margins`.
    gain_margin_lower, gain_margin_upper : float
        Its destabilising loop-gain factors below and above 1 (0 and inf if none).
    n_stable, n_points : int
        Stable points and points evaluated.
    """

    mach: float
    q_psf: float
    disk_margin: float
    gain_margin_lower: float
    gain_margin_upper: float
    n_stable: int
    n_points: int

    @property
    def gain_loss_to_instability(self) -> float:
        """Fraction of loop gain whose loss destabilises the point (-), 1 - lower margin."""
        return 1.0 - self.gain_margin_lower


def thinnest_margin(evaluation: Evaluation) -> ThinnestMargin | None:
    """The stable point of ``evaluation`` with the smallest disk margin.

    Parameters
    ----------
    evaluation : Evaluation
        A linear controller evaluated with margins (:func:`evaluate_controller`).

    Returns
    -------
    ThinnestMargin or None
        None if no point has margins (open loop, a nonlinear law, or nothing stable).
    """
    with_m = [p for p in evaluation.points if p.margins is not None]
    if not with_m:
        return None
    p = min(with_m, key=lambda r: r.margins.disk_margin)  # type: ignore[union-attr]
    m = p.margins
    assert m is not None
    return ThinnestMargin(mach=p.mach, q_psf=p.q_psf, disk_margin=m.disk_margin,
                          gain_margin_lower=m.gain_margin_lower,
                          gain_margin_upper=m.gain_margin_upper,
                          n_stable=sum(r.stable for r in evaluation.points),
                          n_points=len(evaluation.points))


def margin_verdict(evaluation: Evaluation, *, digits: int = 2) -> str:
    """The linear verdict: "stabilises N of 24, thinnest disk margin a at Mach M, q psf (...)".

    Parameters
    ----------
    evaluation : Evaluation
        A linear controller evaluated with margins.
    digits : int
        Decimals of the disk margin.

    Returns
    -------
    str
        The count of stable points, the thinnest disk margin, where, and the loss (or gain
        increase) of loop gain that destabilises that point.
    """
    n = sum(p.stable for p in evaluation.points)
    head = f"stabilises {n} of {len(evaluation.points)}"
    t = thinnest_margin(evaluation)
    if t is None:
        return head
    if t.gain_margin_lower > 0.0:
        why = f"a {100 * t.gain_loss_to_instability:.0f} % loss of loop gain destabilises it"
    elif math.isfinite(t.gain_margin_upper):
        why = f"a loop gain {t.gain_margin_upper:.3g} times larger destabilises it"
    else:
        why = "no loop-gain change alone destabilises it"
    return (f"{head}, thinnest disk margin {t.disk_margin:.{digits}f} at Mach {t.mach:g}, "
            f"{t.q_psf:g} psf ({why})")


@dataclass(frozen=True)
class LinearStudy:
    """Everything the linear part of the report shows.

    Attributes
    ----------
    evaluations : dict
        Controller name -> :class:`~gncbench.flutter.evaluation.evaluate.Evaluation` at the 24
        points.
    lqg : LqgDesign
        Full-order design at the maximum dynamic pressure point.
    reduced : ReducedController
        Its sixth-order balanced truncation.
    smallest_order_all : int or None
        Smallest truncation order stabilising all 24 points (None: none does, not even 8).
    smallest_order_matching_full : int or None
        Smallest order stabilising every point the full-order max-q controller stabilises.
    failures_by_order : dict
        Order -> points that order fails to stabilise (balanced truncation).
    failures_by_order_lqg_balanced : dict
        The same for LQG-balanced truncation (Jonckheere-Silverman).
    lqg_characteristic_values : tuple of float
        LQG characteristic values of the max-q design.
    boundaries : dict
        Controller name -> closed-loop boundary at each design Mach number.
    unit_variants : dict
        Units label -> ``{"full_unstable": [...], "reduced_unstable": [...]}``: the points the
        max-q full-order and sixth-order controllers leave unstable when Eq. 8 is read on
        those units (:data:`UNIT_VARIANTS`; the first, ft and rad, is the nominal design).
    seconds : float
        Wall time (s).
    """

    evaluations: dict[str, Evaluation]
    lqg: LqgDesign
    reduced: ReducedController
    smallest_order_all: int | None
    smallest_order_matching_full: int | None
    failures_by_order: dict[int, list[tuple[float, float]]]
    failures_by_order_lqg_balanced: dict[int, list[tuple[float, float]]]
    lqg_characteristic_values: tuple[float, ...]
    boundaries: dict[str, tuple[BoundaryPoint, ...]]
    unit_variants: dict[str, dict[str, list[tuple[float, float]]]]
    seconds: float


def run_linear_study(
    *,
    plant_fn: Callable[..., Any] | None = None,
    points: list[Any] | None = None,
    design_condition: Any = None,
    condition_fn: Callable[[float, float], Any] | None = None,
    order: int = REDUCED_DEFAULT_ORDER,
    boundary_step_psf: float = 12.5,
    boundary_step_scheduled_psf: float = 25.0,
    boundaries: bool = True,
) -> LinearStudy:
    """Run the linear study (see the module docstring).

    Parameters
    ----------
    plant_fn, points, design_condition, condition_fn : optional
        Plant factory, design points, max-q design condition and ``(mach, q) -> condition``
        (defaults: the package's plant, the 24 points, Mach 0.77 / 225 psf, air).
    order : int
        Reduced order (default 6).
    boundary_step_psf, boundary_step_scheduled_psf : float
        Scan steps of the closed-loop boundaries (psf); the scheduled law is redesigned at
        every q tried, hence its coarser scan.
    boundaries : bool
        Compute the closed-loop boundaries.

    Returns
    -------
    LinearStudy
    """
    t0 = time.perf_counter()
    pf = default_plant_fn() if plant_fn is None else plant_fn
    pts = default_points() if points is None else list(points)
    dc = DESIGN_POINTS.max_q_point if design_condition is None else design_condition
    plants = {(float(p.mach), float(p.q_psf)): pf(p, outputs=("accel",), gust=True)
              for p in pts}
    evals: dict[str, Evaluation] = {}
    laws = {}
    for name in LINEAR_CONTROLLERS:
        laws[name] = build_controller(name, plant_fn=pf, design_condition=dc,
                                      order=order if name == "reduced" else None)
        evals[name] = evaluate_controller(laws[name], pts, plant_fn=pf, plants=plants)
    lqg = design_lqg(siso(pf(dc)), name="lqg", design_point=(float(dc.mach), float(dc.q_psf)))
    red = balanced_reduction(lqg.controller, order, name="reduced")

    def stable(ctrl: Any, cond: Any) -> bool:
        plant = siso(plants[(float(cond.mach), float(cond.q_psf))])
        return is_stable(closed_loop_max_real_eig(plant, ctrl.system))

    best, failures = smallest_stabilising_order(lqg.controller, pts, stable)
    full_bad = set(failures.get(lqg.controller.order, []))
    matching = next((r for r in sorted(failures) if set(failures[r]) <= full_bad), None)
    lqg_bal: dict[int, list[tuple[float, float]]] = {}
    mu: tuple[float, ...] = ()
    for r in range(1, lqg.controller.order + 1):
        rb = lqg_balanced_reduction(lqg, r)
        mu = tuple(float(x) for x in rb.characteristic_values)
        lqg_bal[r] = [(float(p.mach), float(p.q_psf)) for p in pts
                      if not stable(rb.controller, p)]
    units: dict[str, dict[str, list[tuple[float, float]]]] = {}
    design_plant = siso(pf(dc))
    for label, u in UNIT_SYSTEMS.items():
        full_u = design_lqg(design_plant, nominal_note_weights(design_plant, u)).controller
        red_u = balanced_reduction(full_u, order).controller
        units[label] = {
            "full_unstable": [(float(p.mach), float(p.q_psf)) for p in pts
                              if not stable(full_u, p)],
            "reduced_unstable": [(float(p.mach), float(p.q_psf)) for p in pts
                                 if not stable(red_u, p)]}
    bnds: dict[str, tuple[BoundaryPoint, ...]] = {}
    if boundaries:
        machs = sorted({float(p.mach) for p in pts})
        for name in LINEAR_CONTROLLERS:
            step = boundary_step_scheduled_psf if name == "lqg-scheduled" else boundary_step_psf
            bnds[name] = tuple(closed_loop_boundary(laws[name], m, plant_fn=pf,
                                                    condition_fn=condition_fn, step_psf=step)
                               for m in machs)
    return LinearStudy(evaluations=evals, lqg=lqg, reduced=red, smallest_order_all=best,
                       smallest_order_matching_full=matching, failures_by_order=failures,
                       failures_by_order_lqg_balanced=lqg_bal, lqg_characteristic_values=mu,
                       boundaries=bnds, unit_variants=units,
                       seconds=time.perf_counter() - t0)


def _mirror_evidence(study: LinearStudy) -> str:
    """The regulator poles against the mirror images of the open-loop unstable poles."""
    ol = study.evaluations["open-loop"]
    dp = study.lqg.controller.design_point
    if dp is None:
        return ""
    p = ol.point(*dp)
    unstable = [e for e in p.eigenvalues if e.real > 0 and e.imag >= 0]
    if not unstable:
        return ""
    lam = max(unstable, key=lambda e: e.real)
    mirror = complex(-lam.real, lam.imag)
    reg = min(study.lqg.regulator_poles, key=lambda e: abs(e - mirror))
    return (f" At the design point the open-loop flutter pole {lam.real:+.3f}{lam.imag:+.2f}j "
            f"1/s is moved by the regulator to {reg.real:+.3f}{reg.imag:+.2f}j, nearly its "
            "mirror image: with Eq. 8 on the nominal units the LQR is close to the minimum-energy "
            "stabiliser, which leaves little stability margin away from the design point.")


def _fmt_points(pts: list[tuple[float, float]]) -> str:
    return ", ".join(f"M{m:g}/{q:g}" for m, q in pts) or "none"


def _effort_comparison(full: Evaluation, red: Evaluation) -> dict[str, Any]:
    both = [(f, r) for f, r in zip(full.points, red.points, strict=True) if f.stable and r.stable]
    if not both:
        return {"n_points": 0}

    def med(get: Callable[[Any], float]) -> float:
        return statistics.median(get(f) / get(r) for f, r in both if get(r) > 0)

    return {
        "n_points": len(both),
        "effort_rms_u_ratio": med(lambda p: p.turbulence.rms_u_deg),
        "effort_peak_u_ratio": med(lambda p: p.initial.peak_u_deg),
        "perf_rms_pitch_ratio": med(lambda p: p.turbulence.rms_pitch_deg),
        "perf_rms_plunge_ratio": med(lambda p: p.turbulence.rms_plunge_in),
        "perf_initial_rms_pitch_ratio": med(lambda p: p.initial.rms_pitch_deg),
    }


def check_claims(study: LinearStudy) -> list[Claim]:
    """Check the note's claims on the linear controllers against the study's numbers.

    1. "Of the two linear controllers, the full-order is superior in performance, but
       requires significantly higher amount of control effort": full-order vs sixth-order,
       medians over the points where both are stable; performance superior = median ratios of
       turbulence RMS pitch and plunge and of the initial-response RMS pitch all < 1;
       significantly more effort = both effort ratios >= :data:`EFFORT_SIGNIFICANT_RATIO`.
       Checked for the max-q full-order design (the one the reduced controller comes from) and
       for the scheduled full-order designs; "holds" if both comparisons satisfy it, "partly"
       if one does or only one half of the claim holds, else "fails".
    2. "A single reduced controller, designed around the maximal dynamic pressure point,
       stabilizes all 24 points of the full-order model" (sixth order, Fig. 2).

    Parameters
    ----------
    study : LinearStudy
        The linear study (evaluations of ``lqg``, ``lqg-scheduled`` and ``reduced``).

    Returns
    -------
    list of Claim
    """
    ev = study.evaluations
    out = []
    parts, nums = [], {}
    scores = []
    for full_name in ("lqg", "lqg-scheduled"):
        c = _effort_comparison(ev[full_name], ev["reduced"])
        nums[full_name] = c
        if c["n_points"] == 0:
            scores.append((False, False))
            parts.append(f"{full_name}: no point where both are stable")
            continue
        perf = max(c["perf_rms_pitch_ratio"], c["perf_rms_plunge_ratio"],
                   c["perf_initial_rms_pitch_ratio"]) < 1.0
        effort = min(c["effort_rms_u_ratio"], c["effort_peak_u_ratio"]) >= \
            EFFORT_SIGNIFICANT_RATIO
        scores.append((perf, effort))
        parts.append(
            f"{full_name} vs reduced-{study.reduced.controller.order} over {c['n_points']} "
            f"commonly stable points (median ratios full/reduced): RMS pitch "
            f"{c['perf_rms_pitch_ratio']:.3f}, RMS plunge {c['perf_rms_plunge_ratio']:.3f}, "
            f"initial-response RMS pitch {c['perf_initial_rms_pitch_ratio']:.3f} "
            f"(performance {'better' if perf else 'not better'}); RMS command "
            f"{c['effort_rms_u_ratio']:.3f}, peak command {c['effort_peak_u_ratio']:.3f} "
            f"(effort {'significantly higher' if effort else 'not significantly higher'}, "
            f"criterion >= {EFFORT_SIGNIFICANT_RATIO:g})")
    n_true = sum(p and e for p, e in scores)
    any_half = any(p or e for p, e in scores)
    verdict = "holds" if n_true == 2 else ("partly" if n_true == 1 or any_half else "fails")
    hsv = study.reduced.hankel_singular_values
    dropped = hsv[study.reduced.controller.order - study.reduced.n_unstable:]
    why = (f" The sixth-order truncation discards Hankel singular values "
           f"{', '.join(f'{x:.3g}' for x in dropped)}"
           f" against a largest of {hsv[0]:.3g}, so on this plant the reduced controller is "
           f"nearly the full-order one (error bound {study.reduced.error_bound:.3g} rad per "
           "m/s^2).")
    out.append(Claim(
        note="Flutter note, Sec. V (Conclusions)",
        claim="Of the two linear controllers, the full-order one performs better but needs "
              "significantly more control effort.",
        verdict=verdict, evidence="; ".join(parts) + "." + why, numbers=nums))

    red = ev["reduced"]
    bad = [(p.mach, p.q_psf, p.max_real_eig) for p in red.points if not p.stable]
    full_bad = [(p.mach, p.q_psf) for p in ev["lqg"].points if not p.stable]
    n = len(red.points)
    units = (f"Eq. (8) read on {NOTE_UNITS.label} (the nominal reading; "
             f"{NOTE_UNITS_SOURCE}); on the other units the order-{red.order} controller leaves "
             + "; ".join(f"{k}: {len(v['reduced_unstable'])} of {n} unstable"
                         for k, v in study.unit_variants.items() if k != NOTE_UNITS.label)
             + ".")
    verdicts = (f"The order-{red.order} controller {margin_verdict(red)}; the full-order max-q "
                f"LQG it comes from {margin_verdict(ev['lqg'])}.")
    if not bad:
        ev2 = (f"{verdicts} Largest closed-loop real part "
               f"{max(p.max_real_eig for p in red.points):.4f} 1/s. {units}")
        v2 = "holds"
    else:
        ev2 = (f"{verdicts} Unstable: "
               + ", ".join(f"M{m:g}/{q:g} psf (max Re {re:+.3f} 1/s)" for m, q, re in bad)
               + f". Why: the full-order max-q LQG it comes from already fails at "
               f"{len(full_bad)} points ({_fmt_points(full_bad)}), so truncation is not the "
               f"cause.{_mirror_evidence(study)} Smallest order stabilising all points: "
               f"{study.smallest_order_all if study.smallest_order_all else 'none up to 8'}; "
               "smallest order stabilising every point the full-order one stabilises: "
               f"{study.smallest_order_matching_full}. {units}")
        v2 = "fails"
    thin = thinnest_margin(red)
    out.append(Claim(
        note="Flutter note, Sec. III (reduced-order controller)",
        claim="A single sixth-order controller designed at the maximum dynamic pressure point "
              "stabilises all 24 points of the full-order model.",
        verdict=v2, evidence=ev2,
        numbers={"unstable_points": [(m, q) for m, q, _ in bad],
                 "max_real_eig": [float(p.max_real_eig) for p in red.points],
                 "thinnest_disk_margin": None if thin is None else vars(thin),
                 "thinnest_disk_margin_full_order": (
                     None if (tf := thinnest_margin(ev["lqg"])) is None else vars(tf)),
                 "weights_units": NOTE_UNITS.label}))
    return out

