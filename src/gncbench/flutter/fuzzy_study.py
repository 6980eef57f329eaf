"""The fuzzy part of the flutter note, end to end: the shipped controller, its sweep, claims.

Runs the 24-point nonlinear sweep of the shipped fuzzy gain-scheduled controller
(:func:`gncbench.flutter.controllers.fuzzy_evaluate.sweep`), the linear evaluation of the
reduced-order controller beside it (the comparison the note's claim asks for) and the note's
own K1-K4 at the maximum dynamic pressure point, and checks the note's three claims about the
fuzzy controller with stated, fixed criteria. Pure computation (no plotting): the report
section :mod:`gncbench.report.flutter_fuzzy_section` renders it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..claims import Claim
from .conditions import DESIGN_POINTS
from .controllers.fuzzy import NOTE_GAINS, FuzzyController
from .controllers.fuzzy_evaluate import FuzzySweep, sweep
from .controllers.fuzzy_loop import affine_closed_loop, frozen_gain_scan
from .controllers.fuzzy_tuning import STABILITY_MARGIN, tuned_controller
from .evaluate import Evaluation, evaluate_controller
from .law import ControllerLaw
from .plant import plant
from .registry import build_controller

__all__ = [
    "RESEMBLANCE_FACTOR",
    "FuzzyStudy",
    "check_claims",
    "run_fuzzy_study",
]

RESEMBLANCE_FACTOR: float = 2.0
"""Criterion for "its performance resembles the reduced-order controller's": at every point
where both are stable, the fuzzy controller's RMS pitch in turbulence and its peak command in
the disturbance response are within this factor of the reduced controller's (either way). The
note gives no number; a factor of 2 is a generous reading of "resembles"."""

_DEG = 180.0 / math.pi


def _ratio(a: float, b: float) -> float:
    return a / b if b and math.isfinite(a) and math.isfinite(b) else math.nan


@dataclass(frozen=True)
class FuzzyStudy:
    """Everything the fuzzy part of the report shows.

    Attributes
    ----------
    controller : FuzzyController
        The shipped (tuned) controller, observer designed at the maximum dynamic pressure point.
    sweep : FuzzySweep
        Its 24-point nonlinear sweep.
    reduced_law : ControllerLaw
        The sixth-order reduced controller.
    reduced : Evaluation
        Its linear evaluation at the 24 points (no margins, no seeded realisation).
    stable : tuple of bool
        Per point: the fuzzy loop is stable (every frozen gain stable, the disturbance response
        decays, the turbulence response is bounded).
    ratio_rms_pitch, ratio_peak_u : tuple of float
        Fuzzy / reduced RMS pitch in turbulence and peak command after the 1 deg disturbance
        (-), at the points where both are stable, in point order.
    note_best_frozen_max_real : float
        With the note's K1-K4 at the maximum dynamic pressure point: the smallest, over the
        frozen Kfuzz in [1e-9, 1] (91 values, log spaced), largest closed-loop real part (1/s).
    note_best_k : float
        The frozen Kfuzz (-) where it is reached.
    """

    controller: FuzzyController
    sweep: FuzzySweep
    reduced_law: ControllerLaw
    reduced: Evaluation
    stable: tuple[bool, ...]
    ratio_rms_pitch: tuple[float, ...]
    ratio_peak_u: tuple[float, ...]
    note_best_frozen_max_real: float
    note_best_k: float

    @property
    def n_stable(self) -> int:
        """Points where the fuzzy loop is stable."""
        return sum(self.stable)

    @property
    def n_reduced_stable(self) -> int:
        """Points where the reduced controller's loop is stable."""
        return sum(p.stable for p in self.reduced.points)

    @property
    def n_both_stable(self) -> int:
        """Points where both are stable."""
        return len(self.ratio_rms_pitch)

    @property
    def worst_frozen_max_real(self) -> float:
        """Largest frozen-gain closed-loop real part over all points (1/s)."""
        return max(p.frozen_max_real for p in self.sweep.points)


def run_fuzzy_study(progress: Callable[[str], None] | None = None) -> FuzzyStudy:
    """Run the fuzzy study (see the module docstring), about 15 s on two shared cores.

    Parameters
    ----------
    progress : callable, optional
        Called with a short message before each stage (a progress display).
    """
    say = progress if progress is not None else (lambda _msg: None)
    say("flutter fuzzy: controller and 24-point sweep")
    mq = DESIGN_POINTS.max_q_point
    ctrl = tuned_controller(plant(mq))
    sw = sweep(ctrl)
    say("flutter fuzzy: reduced-order controller for comparison")
    red_law = build_controller("reduced")
    red = evaluate_controller(red_law, margins=False, turbulence_sim=False)

    # Note's K1-K4 on this plant: best frozen gain at the design point.
    note_ctrl = type(ctrl)(ctrl.observer, NOTE_GAINS, ctrl.kfuzz, (1e-9, 1.0))
    note_ks = np.logspace(-9, 0, 91)
    note_scan = frozen_gain_scan(affine_closed_loop(note_ctrl, plant(mq)), note_ks)

    stable, ratios_pitch, ratios_u = [], [], []
    for p, r in zip(sw.points, red.points, strict=True):
        ok = p.frozen_stable and p.decays and p.turbulence_bounded
        stable.append(ok)
        if ok and r.stable:
            ratios_pitch.append(_ratio(p.turbulence_rms_si[1] * _DEG, r.turbulence.rms_pitch_deg))
            ratios_u.append(_ratio(p.initial_peak_si[4] * _DEG, r.initial.peak_u_deg))
    return FuzzyStudy(controller=ctrl, sweep=sw, reduced_law=red_law, reduced=red,
                      stable=tuple(stable), ratio_rms_pitch=tuple(ratios_pitch),
                      ratio_peak_u=tuple(ratios_u),
                      note_best_frozen_max_real=float(note_scan.min()),
                      note_best_k=float(note_ks[int(np.argmin(note_scan))]))


def check_claims(study: FuzzyStudy) -> list[Claim]:
    """Check the note's claims on the fuzzy controller against the study's numbers.

    1. "One fuzzy controller stabilises all 24 design points": holds if the fuzzy loop is
       stable (:attr:`FuzzyStudy.stable`) at every point.
    2. "Its performance resembles the reduced-order controller's": at every point where both
       are stable, both ratios within :data:`RESEMBLANCE_FACTOR` either way; "holds" if so at
       all 24 points, "partly" if at some, "fails" if at none, "not checked" if no point has
       both stable.
    3. "Eq. (9) with the note's K1-K4 suppresses flutter at the maximum dynamic pressure
       point": holds if some frozen Kfuzz gives a decay rate above the tuned design's
       :data:`~gncbench.flutter.controllers.fuzzy_tuning.STABILITY_MARGIN`.

    Parameters
    ----------
    study : FuzzyStudy
        The fuzzy study.

    Returns
    -------
    list of Claim
    """
    n_pts = len(study.stable)
    n_ok, n_red, both = study.n_stable, study.n_reduced_stable, study.n_both_stable
    k_range = study.controller.k_range
    ev1 = (f"stable (frozen gains over Kfuzz in [{k_range[0]:.3f}, {k_range[1]:.3f}] "
           f"all stable, disturbance response decays, turbulence bounded) at {n_ok} of "
           f"{n_pts} points; largest frozen-gain real part over all points "
           f"{study.worst_frozen_max_real:.3f} 1/s (the reduced controller: stable at {n_red} "
           f"of {n_pts})")
    fac = RESEMBLANCE_FACTOR
    rp, ru = study.ratio_rms_pitch, study.ratio_peak_u
    within = [(1 / fac <= a <= fac) and (1 / fac <= b <= fac) for a, b in zip(rp, ru, strict=True)]
    if not rp:
        verdict2, ev2 = "not checked", "no point where both controllers are stable"
    else:
        verdict2 = "holds" if all(within) and both == n_pts else (
            "partly" if any(within) else "fails")
        ev2 = (f"at the {both} points where both are stable: fuzzy/reduced RMS pitch in "
               f"turbulence {min(rp):.2f}-{max(rp):.2f} (median {float(np.median(rp)):.2f}), "
               f"peak command after the 1 deg disturbance {min(ru):.2f}-{max(ru):.2f} (median "
               f"{float(np.median(ru)):.2f}); within a factor {fac:g} both ways at "
               f"{sum(within)} of {both}")
    best = study.note_best_frozen_max_real
    ev3 = (f"best largest real part over frozen Kfuzz in [1e-9, 1]: {best:.2e} 1/s "
           f"(at Kfuzz = {study.note_best_k:.2g}; "
           + (f"a decay time constant of {-1 / best:.3g} s" if best < 0
              else "no decay: not stable")
           + ", against the "
           f"{STABILITY_MARGIN:g} 1/s decay rate required of the tuned design); K1-K3 "
           "retuned at that point only")
    return [
        Claim("Flutter note, Sec. IV",
              "One fuzzy controller stabilises all 24 design points.",
              "holds" if n_ok == n_pts else "fails", ev1,
              numbers={"n_stable": n_ok, "n_points": n_pts, "n_reduced_stable": n_red}),
        Claim("Flutter note, Sec. V (Conclusions)",
              "The fuzzy controller's performance resembles the reduced-order "
              "controller's.", verdict2, ev2,
              numbers={"ratio_rms_pitch": list(rp), "ratio_peak_u": list(ru),
                       "n_within": sum(within)}),
        Claim("Flutter note, Sec. IV, Eq. (9)",
              "Eq. (9) with K1 = 40.375, K2 = 2697.9, K3 = 2300, K4 = 0.85 "
              "(read in SI) suppresses flutter at the maximum dynamic pressure point.",
              "holds" if best < -STABILITY_MARGIN else "fails", ev3,
              numbers={"best_frozen_max_real": best, "best_k": study.note_best_k}),
    ]
