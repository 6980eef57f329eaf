"""The fuzzy part of the flutter note, end to end: both shipped designs, their checks, claims.

Runs, for each shipped fuzzy design (:data:`~.controllers.fuzzy_tuning.DESIGNS`: the note's
max-q design and the envelope design of the same structure), the 24-point nonlinear sweep
(:func:`gncbench.flutter.evaluation.fuzzy_sweep.sweep`) and the design checks
(:func:`gncbench.flutter.evaluation.fuzzy_diagnostics.diagnose`); the linear evaluation of the
reduced-order controller beside them (the comparison the note's conclusion asks for); and the
note's own K1-K4 at the maximum dynamic pressure point. :func:`check_claims` then states what
was found on each design, with stated, fixed criteria. Pure computation (no plotting): the
report section :mod:`gncbench.report.flutter_fuzzy_section` renders it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gncbench.claims import Claim, Verdict
from gncbench.errors import InputError
from gncbench.flutter.controllers.fuzzy.controller import NOTE_GAINS, FuzzyController
from gncbench.flutter.controllers.fuzzy.loop import affine_closed_loop, frozen_gain_scan
from gncbench.flutter.controllers.fuzzy.tuning import DESIGNS, REQUIRED_DECAY_RATE, tuned_controller
from gncbench.flutter.controllers.law import ControllerLaw
from gncbench.flutter.evaluation.evaluate import Evaluation, evaluate_controller
from gncbench.flutter.evaluation.fuzzy_diagnostics import (
    INFLUENCE_MIN,
    TRACKING_MAX,
    FuzzyDiagnostics,
    diagnose,
)
from gncbench.flutter.evaluation.fuzzy_sweep import FuzzySweep, sweep
from gncbench.flutter.evaluation.registry import build_controller
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant
from gncbench.units import DEG

__all__ = [
    "RESEMBLANCE_FACTOR",
    "DesignStudy",
    "FuzzyStudy",
    "check_claims",
    "run_fuzzy_study",
]

RESEMBLANCE_FACTOR: float = 2.0
"""Criterion for "its performance resembles the reduced-order controller's": at every point
where both are stable, the fuzzy controller's RMS pitch in turbulence and its peak command in
the disturbance response are within this factor of the reduced controller's (either way). The
note gives no number; a factor of 2 is a generous reading of "resembles"."""

_DEG = 1.0 / DEG  # deg per rad
_TRACKING_KEYS = ("tracking_x2hat_disturbance", "tracking_x4hat_disturbance",
                  "tracking_x2hat_turbulence", "tracking_x4hat_turbulence")


def _ratio(a: float, b: float) -> float:
    return a / b if b and math.isfinite(a) and math.isfinite(b) else math.nan


@dataclass(frozen=True)
class DesignStudy:
    """One shipped fuzzy design at the 24 points.

    Attributes
    ----------
    design : str
        ``"max-q"`` or ``"envelope"``.
    controller : FuzzyController
        The controller, observer designed at the maximum dynamic pressure point.
    sweep : FuzzySweep
        Its nonlinear sweep.
    diagnostics : FuzzyDiagnostics
        Its design checks.
    stable : tuple of bool
        Per point: every frozen gain stable, the disturbance response decays, the turbulence
        response is bounded.
    ratio_rms_pitch, ratio_peak_u : tuple of float
        Fuzzy / reduced RMS pitch in turbulence and peak command after the 1 deg disturbance
        (-), at the points where both are stable, in point order.
    """

    design: str
    controller: FuzzyController
    sweep: FuzzySweep
    diagnostics: FuzzyDiagnostics
    stable: tuple[bool, ...]
    ratio_rms_pitch: tuple[float, ...]
    ratio_peak_u: tuple[float, ...]

    @property
    def n_stable(self) -> int:
        """Points where the loop is stable."""
        return sum(self.stable)

    @property
    def n_both_stable(self) -> int:
        """Points where it and the reduced controller are stable."""
        return len(self.ratio_rms_pitch)

    @property
    def worst_frozen_max_real(self) -> float:
        """Largest frozen-gain closed-loop real part over all points (1/s)."""
        return max(p.frozen_max_real for p in self.sweep.points)

    @property
    def n_within(self) -> int:
        """Points where both ratios are within :data:`RESEMBLANCE_FACTOR` either way."""
        f = RESEMBLANCE_FACTOR
        return sum((1 / f <= a <= f) and (1 / f <= b <= f)
                   for a, b in zip(self.ratio_rms_pitch, self.ratio_peak_u, strict=True))

    @property
    def tracks(self) -> bool:
        """Every tracking check of :attr:`diagnostics` passes."""
        return all(self.diagnostics.check(k).passed for k in _TRACKING_KEYS)


@dataclass(frozen=True)
class FuzzyStudy:
    """Everything the fuzzy part of the report shows.

    Attributes
    ----------
    designs : tuple of DesignStudy
        The shipped designs, max-q first.
    reduced_law : ControllerLaw
        The sixth-order reduced controller.
    reduced : Evaluation
        Its linear evaluation at the same points (no margins, no seeded realisation).
    note_best_frozen_max_real : float
        With the note's K1-K4 at the maximum dynamic pressure point: the smallest, over the
        frozen Kfuzz in [1e-9, 1] (91 values, log spaced), largest closed-loop real part (1/s).
    note_best_k : float
        The frozen Kfuzz (-) where it is reached.
    """

    designs: tuple[DesignStudy, ...]
    reduced_law: ControllerLaw
    reduced: Evaluation
    note_best_frozen_max_real: float
    note_best_k: float

    def design(self, name: str) -> DesignStudy:
        """The study of design ``name``.

        Parameters
        ----------
        name : str
            ``"max-q"`` or ``"envelope"``.

        Returns
        -------
        DesignStudy
            The study of that design.
        """
        for d in self.designs:
            if d.design == name:
                return d
        raise InputError("name", name, "one of " + ", ".join(d.design for d in self.designs))

    @property
    def max_q(self) -> DesignStudy:
        """The note's max-q design (the one the note's claims are judged on)."""
        return self.design("max-q")

    @property
    def controller(self) -> FuzzyController:
        """The max-q design's controller."""
        return self.max_q.controller

    @property
    def sweep(self) -> FuzzySweep:
        """The max-q design's sweep."""
        return self.max_q.sweep

    @property
    def stable(self) -> tuple[bool, ...]:
        """The max-q design's per-point stability."""
        return self.max_q.stable

    @property
    def n_stable(self) -> int:
        """Points where the max-q design is stable."""
        return self.max_q.n_stable

    @property
    def n_reduced_stable(self) -> int:
        """Points where the reduced controller's loop is stable."""
        return sum(p.stable for p in self.reduced.points)


def _design_study(name: str, ctrl: FuzzyController, pts: list[Any], red: Evaluation
                  ) -> DesignStudy:
    sw = sweep(ctrl, pts)
    diag = diagnose(ctrl, design=name, points=pts)
    stable, rp, ru = [], [], []
    for p, r in zip(sw.points, red.points, strict=True):
        ok = p.frozen_stable and p.decays and p.turbulence_bounded
        stable.append(ok)
        if ok and r.stable:
            rp.append(_ratio(p.turbulence_rms_si[1] * _DEG, r.turbulence.rms_pitch_deg))
            ru.append(_ratio(p.initial_peak_si[4] * _DEG, r.initial.peak_u_deg))
    return DesignStudy(design=name, controller=ctrl, sweep=sw, diagnostics=diag,
                       stable=tuple(stable), ratio_rms_pitch=tuple(rp), ratio_peak_u=tuple(ru))


def run_fuzzy_study(progress: Callable[[str], None] | None = None, *,
                    points: Iterable[Any] | None = None,
                    designs: Sequence[str] = DESIGNS) -> FuzzyStudy:
    """Run the fuzzy study (see the module docstring), about 15 s on two shared cores.

    Parameters
    ----------
    progress : callable, optional
        Called with a short message before each stage (a progress display).
    points : iterable of FlightCondition, optional
        Default the 24 design points (a subset for quick checks).
    designs : sequence of str
        The designs to run, the first of them ``"max-q"``.

    Returns
    -------
    FuzzyStudy
        The designs' results at the points, the reduced-order comparison and the note's
        best frozen-gain value.
    """
    say = progress if progress is not None else (lambda _msg: None)
    pts = list(DESIGN_POINTS if points is None else points)
    if not designs or designs[0] != "max-q" or any(d not in DESIGNS for d in designs):
        raise InputError("designs", tuple(designs),
                         "shipped design names (" + ", ".join(DESIGNS) + "), 'max-q' first")
    mq = DESIGN_POINTS.max_q_point
    say("flutter fuzzy: reduced-order controller for comparison")
    red_law = build_controller("reduced")
    red = evaluate_controller(red_law, pts, margins=False, turbulence_sim=False)
    out = []
    for name in designs:
        say(f"flutter fuzzy: {name} design, sweep and design checks")
        out.append(_design_study(name, tuned_controller(plant(mq), design=name), pts, red))

    # Note's K1-K4 on this plant: best frozen gain at the design point.
    ctrl = out[0].controller
    note_ctrl = type(ctrl)(ctrl.observer, NOTE_GAINS, ctrl.kfuzz, (1e-9, 1.0))
    note_ks = np.logspace(-9, 0, 91)
    note_scan = frozen_gain_scan(affine_closed_loop(note_ctrl, plant(mq)), note_ks)
    return FuzzyStudy(designs=tuple(out), reduced_law=red_law, reduced=red,
                      note_best_frozen_max_real=float(note_scan.min()),
                      note_best_k=float(note_ks[int(np.argmin(note_scan))]))


def _checks_summary(d: DesignStudy) -> str:
    diag = d.diagnostics
    n_pass = sum(c.passed for c in diag.checks)
    failed = ", ".join(diag.failed) if diag.failed else "none"
    return (f"design checks {n_pass} of {len(diag.checks)} pass (failed: {failed}); "
            f"compensator largest real part {diag.compensator_max_real:.3g} 1/s, disk "
            f"margin at max q {diag.disk_margin_max_q:.3f}, peak command "
            f"{diag.disturbance.peak_command_deg:.2f} deg, Kfuzz influence R = "
            f"{diag.influence:.2f}")


def _resemblance(d: DesignStudy, n_pts: int) -> tuple[Verdict, str]:
    """Verdict and evidence of the resemblance criterion on one design."""
    if not d.ratio_rms_pitch:
        return "not checked", (f"{d.design} design: no point where both it and the reduced "
                               "controller are stable")
    rp, ru = d.ratio_rms_pitch, d.ratio_peak_u
    within = d.n_within
    verdict: Verdict = ("holds" if within == d.n_both_stable == n_pts
                        else "partly" if within > 0 else "fails")
    return verdict, (
        f"{d.design} design, at the {d.n_both_stable} points where both are stable: "
        f"fuzzy/reduced RMS pitch in turbulence {min(rp):.2f}-{max(rp):.2f} (median "
        f"{float(np.median(rp)):.2f}), peak command after the 1 deg disturbance "
        f"{min(ru):.2f}-{max(ru):.2f} (median {float(np.median(ru)):.2f}); within a factor "
        f"{RESEMBLANCE_FACTOR:g} both ways at {within} of {d.n_both_stable}")


def _combine(verdicts: Sequence[Verdict]) -> Verdict:
    """Over the designs: holds (fails) if it holds (fails) on all checked, else partly."""
    checked = [v for v in verdicts if v != "not checked"]
    if not checked:
        return "not checked"
    if all(v == "holds" for v in checked):
        return "holds"
    if all(v == "fails" for v in checked):
        return "fails"
    return "partly"


def check_claims(study: FuzzyStudy) -> list[Claim]:
    """State what was found on each design, against the note's claims and two model checks.

    1. "One fuzzy controller stabilises all 24 design points", judged on the note's max-q
       design: holds if it is stable (:attr:`DesignStudy.stable`) at every point. The
       evidence reads "the max-q design stabilises N of 24", the envelope design's count and
       both designs' design checks beside it.
    2. "Its performance resembles the reduced-order controller's", on each design: at every
       point where the design and the reduced controller are stable, the RMS pitch in
       turbulence and the peak command after the 1 deg disturbance within
       :data:`RESEMBLANCE_FACTOR` either way; per design "holds" if so at all the points,
       "partly" if at some, "fails" if at none, "not checked" if no point has both stable.
       Over the designs: "holds" ("fails") if it holds (fails) on every checked design, else
       "partly".
    3. "Eq. (9) with the note's K1-K4 suppresses flutter at the maximum dynamic pressure
       point": holds if some frozen Kfuzz gives a decay rate above the tuned design's
       :data:`~gncbench.flutter.controllers.fuzzy.tuning.REQUIRED_DECAY_RATE`.
    4. Model check, beyond the note: "an envelope design with Kfuzz influence >= R was
       found", R = :data:`~gncbench.flutter.evaluation.fuzzy_diagnostics.INFLUENCE_MIN`: holds if
       the
       envelope design is stable at every point and its influence is at least R (the row
       reads "found" or "not found").
    5. Model check: "the estimates x2hat, x4hat track the pitch and pitch rate": on each
       design, every tracking check of its diagnostics passes (``RMS(estimate - state) /
       RMS(state) <=`` :data:`~gncbench.flutter.evaluation.fuzzy_diagnostics.TRACKING_MAX` for both
       estimates in the disturbance and the turbulence records at max q); "holds" if on every
       design, "partly" if on some, "fails" if on none.

    Parameters
    ----------
    study : FuzzyStudy
        The fuzzy study.

    Returns
    -------
    list of Claim
        In the order above.
    """
    mq = study.max_q
    n_pts = len(mq.stable)
    n_red = study.n_reduced_stable
    others = [d for d in study.designs if d is not mq]
    k_range = mq.controller.k_range
    ev1 = (f"the max-q design stabilises {mq.n_stable} of {n_pts} (every frozen gain over "
           f"Kfuzz in [{k_range[0]:.3f}, {k_range[1]:.3f}] stable, disturbance response "
           f"decays, turbulence bounded); largest frozen-gain real part over all points "
           f"{mq.worst_frozen_max_real:.3f} 1/s; {_checks_summary(mq)}. "
           + "".join(f"The {d.design} design (beyond the note) stabilises {d.n_stable} of "
                     f"{n_pts}; {_checks_summary(d)}. " for d in others)
           + f"The reduced controller: stable at {n_red} of {n_pts}")

    per = [_resemblance(d, n_pts) for d in study.designs]
    verdict2 = _combine([v for v, _ in per])
    ev2 = "; ".join(e for _, e in per)

    best = study.note_best_frozen_max_real
    ev3 = (f"best largest real part over frozen Kfuzz in [1e-9, 1]: {best:.2e} 1/s "
           f"(at Kfuzz = {study.note_best_k:.2g}; "
           + (f"a decay time constant of {-1 / best:.3g} s" if best < 0
              else "no decay: not stable")
           + ", against the "
           f"{REQUIRED_DECAY_RATE:g} 1/s decay rate required of the tuned design); K1-K3 "
           "retuned at that point only")

    env = next((d for d in study.designs if d.design == "envelope"), None)
    if env is None:
        verdict4: Verdict = "not checked"
        ev4 = "the envelope design was not run"
    else:
        found = env.n_stable == n_pts and env.diagnostics.influence >= INFLUENCE_MIN
        verdict4 = "holds" if found else "fails"
        ev4 = (f"{'found' if found else 'not found'}: the envelope design stabilises "
               f"{env.n_stable} of {n_pts} with Kfuzz influence R = "
               f"{env.diagnostics.influence:.2f} on |K(j w_f)| at w_f = "
               f"{env.diagnostics.flutter_frequency_rad_s:.2f} rad/s (required: {n_pts} of "
               f"{n_pts} and R >= {INFLUENCE_MIN:g}); {_checks_summary(env)}")

    track = []
    for d in study.designs:
        dd = d.diagnostics
        vals = ", ".join(f"{k.removeprefix('tracking_').replace('_', ' ')} "
                         f"{dd.check(k).value:.3f}" for k in _TRACKING_KEYS)
        track.append(f"the {d.design} design's estimates {'track' if d.tracks else 'do not'} "
                     f"(RMS error / RMS state: {vals})")
    n_track = sum(d.tracks for d in study.designs)
    verdict5: Verdict = ("holds" if n_track == len(study.designs)
                         else "partly" if n_track else "fails")
    ev5 = "; ".join(track) + f" (criterion: every ratio <= {TRACKING_MAX:g})"

    return [
        Claim("Flutter note, Sec. IV",
              "One fuzzy controller stabilises all 24 design points.",
              "holds" if mq.n_stable == n_pts else "fails", ev1,
              numbers={"n_stable": mq.n_stable, "n_points": n_pts, "n_reduced_stable": n_red,
                       "n_stable_by_design": {d.design: d.n_stable for d in study.designs},
                       "checks_failed_by_design": {d.design: list(d.diagnostics.failed)
                                                   for d in study.designs}}),
        Claim("Flutter note, Sec. V (Conclusions)",
              "The fuzzy controller's performance resembles the reduced-order "
              "controller's.", verdict2, ev2,
              numbers={"ratio_rms_pitch": list(mq.ratio_rms_pitch),
                       "ratio_peak_u": list(mq.ratio_peak_u), "n_within": mq.n_within,
                       "by_design": {d.design: {"verdict": v,
                                                "ratio_rms_pitch": list(d.ratio_rms_pitch),
                                                "ratio_peak_u": list(d.ratio_peak_u),
                                                "n_within": d.n_within}
                                     for d, (v, _) in zip(study.designs, per, strict=True)}}),
        Claim("Flutter note, Sec. IV, Eq. (9)",
              "Eq. (9) with K1 = 40.375, K2 = 2697.9, K3 = 2300, K4 = 0.85 "
              "(read in SI) suppresses flutter at the maximum dynamic pressure point.",
              "holds" if best < -REQUIRED_DECAY_RATE else "fails", ev3,
              numbers={"best_frozen_max_real": best, "best_k": study.note_best_k}),
        Claim("Model check: fuzzy envelope design (beyond the note)",
              f"An envelope design of the Eq. (9) structure with Kfuzz influence R >= "
              f"{INFLUENCE_MIN:g} on the compensator gain at the flutter frequency "
              "stabilises all 24 points.", verdict4, ev4,
              numbers={} if env is None else {
                  "n_stable": env.n_stable, "influence": env.diagnostics.influence,
                  "influence_min": INFLUENCE_MIN}),
        Claim("Model check: the observer estimates of both fuzzy designs",
              "x2hat and x4hat track the pitch and the pitch rate at the maximum dynamic "
              "pressure point.", verdict5, ev5,
              numbers={d.design: {k: d.diagnostics.check(k).value for k in _TRACKING_KEYS}
                       for d in study.designs}),
    ]
