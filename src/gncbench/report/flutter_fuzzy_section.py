"""Report section ``flutter_fuzzy``: the fuzzy gain-scheduled controller at the 24 points.

Renders :mod:`gncbench.flutter.studies.fuzzy` (for each shipped design, max-q and envelope, the
24-point nonlinear sweep and the design checks of
:mod:`gncbench.flutter.evaluation.fuzzy_diagnostics`;
the reduced-order controller beside them; the note's claims judged there): the design-checks
table, the per-point tables, the figures and the claims.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..flutter.analysis.simulate import closed_loop, initial_response
from ..flutter.controllers.fuzzy.tuning import REQUIRED_DECAY_RATE, RHO_U, shipped_design
from ..flutter.evaluation.fuzzy_diagnostics import FuzzyDiagnostics
from ..flutter.model.conditions import DESIGN_POINTS
from ..flutter.model.plant import plant
from ..flutter.studies.fuzzy import DesignStudy, FuzzyStudy, check_claims, run_fuzzy_study
from ..units import DEG
from . import figures_flutter_fuzzy as ff
from ._format import num
from .build import ReportContext, Section, html_table

__all__ = ["build"]

_DEG = 1.0 / DEG  # deg per rad


def _fmt(x: float, spec: str) -> str:
    return num(x, spec)


def _kernel_vs_engine(ctrl: Any, n: int = 400, seed: int = 0) -> float:
    """Largest |compiled kernel - Python engine| of Kfuzz at seeded random inputs (-)."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(*ctrl.kfuzz.x2_range, n)
    b = rng.uniform(*ctrl.kfuzz.x4_range, n)
    ref = ctrl.diagnostics["fis"].evaluate({"x2hat": a, "x4hat": b})["kfuzz"]
    return float(np.max(np.abs(ctrl.kfuzz(a, b) - ref)))


def _point_rows(d: DesignStudy, red: Any) -> tuple[list[dict[str, Any]], list[tuple[str, ...]]]:
    """JSON points and table rows of one design beside the reduced controller."""
    pts, rows = [], []
    dm = {(q.mach, q.q_psf): q for q in d.diagnostics.points}
    for p, r, ok in zip(d.sweep.points, red.points, d.stable, strict=True):
        f_rms_th = p.turbulence_rms_si[1] * _DEG
        f_peak_u = p.initial_peak_si[4] * _DEG
        f_rms_u = p.turbulence_rms_si[4] * _DEG
        disk = dm[(p.mach, p.q_psf)].disk_margin_min
        pts.append({
            "mach": p.mach, "q_psf": p.q_psf, "stable": ok,
            "frozen_max_real": p.frozen_max_real, "decay_ratio": p.decay_ratio,
            "turbulence_bounded": p.turbulence_bounded,
            "rms_pitch_deg": f_rms_th if ok else None,
            "frozen_lyapunov_rms_pitch_deg": p.frozen_lyapunov_rms_si[1] * _DEG,
            "peak_u_deg": f_peak_u, "rms_u_deg": f_rms_u if ok else None,
            "peak_pitch_deg": p.initial_peak_si[1] * _DEG,
            "kfuzz_min": p.kfuzz_range[0], "kfuzz_max": p.kfuzz_range[1],
            "frozen_disk_margin_min": disk,
            "reduced_stable": r.stable, "reduced_max_real_eig": r.max_real_eig,
            "reduced_rms_pitch_deg": r.turbulence.rms_pitch_deg if r.stable else None,
            "reduced_peak_u_deg": r.initial.peak_u_deg,
            "reduced_rms_u_deg": r.turbulence.rms_u_deg if r.stable else None,
        })
        rows.append((
            f"{p.mach:.2f}", f"{p.q_psf:.0f}", "yes" if ok else "NO",
            _fmt(p.frozen_max_real, ".3f"), _fmt(disk, ".3f"), _fmt(p.decay_ratio, ".3g"),
            _fmt(f_rms_th if ok else math.nan, ".4f"), _fmt(f_peak_u, ".2f"),
            "yes" if r.stable else "NO", _fmt(r.max_real_eig, ".3f"),
            _fmt(r.turbulence.rms_pitch_deg, ".4f"), _fmt(r.initial.peak_u_deg, ".2f"),
        ))
    return pts, rows


def _check_value(c: Any) -> str:
    unit = "" if c.unit == "-" else f" {c.unit}"
    return f"{_fmt(c.value, '.4g')}{unit} {c.verdict}"


def _checks_table(diags: list[FuzzyDiagnostics]) -> str:
    """The design checks of the designs side by side (one row per check, HTML).

    Parameters
    ----------
    diags : list of FuzzyDiagnostics
        The designs' diagnostics (the same checks in the same order).
    """
    heads = ["check", "limit", *(f"{d.design} design" for d in diags)]
    rows = []
    for i, c in enumerate(diags[0].checks):
        unit = "" if c.unit == "-" else f" {c.unit}"
        rows.append((c.label, f"{c.relation} {c.limit:g}{unit}",
                     *(_check_value(d.checks[i]) for d in diags)))
    rows.append(("checks passed", "all", *(f"{sum(c.passed for c in d.checks)} of "
                                            f"{len(d.checks)}" for d in diags)))
    return html_table(heads, rows)


def _design_results(d: DesignStudy, pts: list[dict[str, Any]]) -> dict[str, Any]:
    t = shipped_design(d.design)
    return {
        "gains": {"k1_per_s": t.gains.k1, "k2_per_s2": t.gains.k2, "k3_s2": t.gains.k3,
                  "k4": t.gains.k4},
        "membership": {"x2_small_rad": t.params.x2_small, "x2_large_rad": t.params.x2_large,
                       "x4_small_radps": t.params.x4_small,
                       "x4_large_radps": t.params.x4_large,
                       "k_centres": list(t.params.k_centres)},
        "tuning": dict(t.record), "points": pts, "n_stable": d.n_stable,
        "n_both_stable": d.n_both_stable, "worst_frozen_max_real": d.worst_frozen_max_real,
        "ratio_rms_pitch": list(d.ratio_rms_pitch), "ratio_peak_u": list(d.ratio_peak_u),
        "diagnostics": d.diagnostics.to_json(), "sweep_seconds": d.sweep.seconds,
    }


def build(ctx: ReportContext) -> Section:
    """Build the section (about 30 s on two shared cores: two designs).

    Parameters
    ----------
    ctx : ReportContext
        Output folder, ``quick`` setting and progress hook.

    Returns
    -------
    Section
        The ``flutter_fuzzy`` section: its HTML, figures, results and claims.
    """
    study: FuzzyStudy = run_fuzzy_study(ctx.progress)
    mqs = study.max_q
    ctrl, sw, red, red_law = mqs.controller, mqs.sweep, study.reduced, study.reduced_law
    mq = DESIGN_POINTS.max_q_point
    note_best = study.note_best_frozen_max_real

    per_design: dict[str, Any] = {}
    tables = []
    for d in study.designs:
        pts, rows = _point_rows(d, red)
        per_design[d.design] = _design_results(d, pts)
        tables.append(
            f"<h3>The {d.design} design at the 24 points</h3>"
            + html_table(("Mach", "q psf", "fuzzy stable", "frozen max Re 1/s",
                          "frozen disk margin (min)", "decay ratio", "RMS pitch deg",
                          "peak u deg", "reduced stable", "reduced max Re",
                          "reduced RMS pitch", "reduced peak u"), rows))
    top = per_design["max-q"]
    results: dict[str, Any] = {
        **{k: top[k] for k in ("gains", "membership", "tuning")},
        "rho_u": RHO_U, "required_decay_rate": REQUIRED_DECAY_RATE,
        "observer_poles": [[float(z.real), float(z.imag)] for z in ctrl.observer.poles],
        "note_gains_best_frozen_max_real": note_best, "note_gains_best_k": study.note_best_k,
        "kfuzz_kernel_vs_engine_max_error": _kernel_vs_engine(ctrl),
        "points": top["points"], "n_stable": mqs.n_stable,
        "n_reduced_stable": study.n_reduced_stable, "n_both_stable": mqs.n_both_stable,
        "worst_frozen_max_real": mqs.worst_frozen_max_real,
        "ratio_rms_pitch": list(mqs.ratio_rms_pitch),
        "ratio_peak_u": list(mqs.ratio_peak_u),
        "sweep_seconds": sw.seconds, "designs": per_design,
    }
    claims = check_claims(study)

    figs = []
    ctx.progress("flutter fuzzy: figures")
    figs.append(ctx.save_figure(ff.fig_kfuzz_surface(ctrl.kfuzz), "flutter_fuzzy_surface",
                                "Kfuzz over the pitch and pitch-rate estimates (max-q "
                                "design)."))
    figs.append(ctx.save_figure(ff.fig_membership(ctrl.diagnostics["fis"]),
                                "flutter_fuzzy_membership",
                                "Membership functions of the max-q design."))
    imq = len(sw.points) - 1
    plant_mq = plant(mq)
    ir = initial_response(closed_loop(plant_mq, red_law.linear_at(mq, plant_mq)),
                          theta0_rad=math.radians(1.0), t_final_s=float(sw.t_initial[-1]),
                          dt_s=float(sw.t_initial[1] - sw.t_initial[0]))
    curves = [(f"fuzzy, {d.design} design", d.sweep.y_initial[imq]) for d in study.designs]
    figs.append(ctx.save_figure(
        ff.fig_responses(sw.t_initial, [*curves, ("reduced (6th order)", ir.y)],
                         "1 deg pitch disturbance, Mach 0.77, 225 psf (like the note's Fig. 3)"),
        "flutter_fuzzy_response", "Responses to the 1 deg pitch disturbance at the maximum "
        "dynamic pressure point: the fuzzy designs and the reduced-order controller."))
    sel = [i for i, p in enumerate(sw.points) if p.q_psf in (150.0, 225.0) and p.mach == 0.77]
    figs.append(ctx.save_figure(
        ff.fig_kfuzz_time(sw.t_initial, [
            (f"{d.design}, M {d.sweep.points[i].mach:g}, {d.sweep.points[i].q_psf:g} psf",
             d.sweep.k_initial[i]) for d in study.designs for i in sel], ctrl.k_range),
        "flutter_fuzzy_kfuzz_time", "Kfuzz against time after the disturbance (dotted: the "
        "max-q design's output range)."))

    tuned = shipped_design("max-q")
    g = tuned.gains
    diags = [d.diagnostics for d in study.designs]
    body = (
        "<p>Eq. (9) with Kfuzz from the Table 1 rule base (min AND and implication, bounded "
        "sum, centroid) on the engine of <code>gncbench.fuzzy</code>; x2hat and x4hat from a "
        "full-order Luenberger observer on the accelerometer, designed on the maximum "
        "dynamic pressure plant (its lightly damped and unstable poles moved to "
        f"{tuned.observer_rule[0]:g} times their magnitude with damping ratio "
        f"{tuned.observer_rule[1]:g}, the others kept). The note's K1-K4 do not suppress "
        f"flutter on this plant (best frozen-gain largest real part {note_best:.2e} 1/s), so "
        f"the max-q design retunes them at Mach 0.77, 225 psf only (section "
        f"flutter_fuzzy_design): K1 = {g.k1:.4g} 1/s, K2 = {g.k2:.4g} 1/s^2, "
        f"K3 = {g.k3:.4g} s^2, K4 = {g.k4:g}; largest smallest disk margin at max q "
        f"({tuned.record['verification']['disk_margin_min_41_gains']:.3f}) subject to "
        f"frozen-gain and compensator decay rates above {REQUIRED_DECAY_RATE:g} 1/s (seed "
        f"{tuned.record['seed']}). The envelope design, beyond the note, has the same "
        "structure and observer, tuned for frozen-gain stability at all 24 points.</p>"
        "<h3>Design checks</h3>"
        "<p>Each design is judged as an engineer would judge it: the closed loop and the "
        "compensator alone at every frozen Kfuzz, the influence R of Kfuzz on the "
        "compensator gain at the flutter frequency, the frozen-gain disk margin, the peak "
        "command against the +-12 deg flap travel, the fraction of time each estimate sits "
        "on the flat part of the Kfuzz surface, how well the estimates track the states, "
        "and the fastest closed-loop eigenvalue against the integration step "
        "(<code>gncbench.flutter.evaluation.fuzzy_diagnostics</code>; "
        "<code>gncbench flutter evaluate "
        "--controller fuzzy</code> and <code>--controller fuzzy-envelope</code> print the "
        "same). The simulated checks are at the maximum dynamic pressure point.</p>"
        + _checks_table(diags)
        + "<p>RMS values of the fuzzy designs are from a seeded 10 s nonlinear record in "
        "Dryden turbulence (sigma_w = 1 ft/s); the reduced controller's are the exact "
        "stationary values; peaks are from the 2 s disturbance response. Decay ratio: peak "
        "pitch in the last second of a 10 s response over the first second. Frozen disk "
        "margin: the smallest balanced disk margin of the frozen-gain loops over the Kfuzz "
        "range (0 where one is unstable).</p>"
        + "".join(tables)
    )
    return Section(
        key="flutter_fuzzy", title="Flutter: fuzzy gain-scheduled controller", html=body,
        figures=figs, results=results, claims=claims,
        assumptions=[
            "Eq. (9) read in SI: x2, x4 in rad and rad/s, u in rad, Kfuzz dimensionless "
            "(the note does not state its units).",
            "Observer poles: the design plant's poles with damping ratio below 0.5 (the "
            "flutter and plunge modes) moved to twice their magnitude with damping ratio 0.5, "
            "the well-damped ones (aerodynamic lags, actuator) kept (the note does not give "
            "them; Franklin, Powell and Emami-Naeini's rule of thumb for the speed).",
            "Membership functions: symmetric Ruspini partitions of the inputs and equally "
            "spaced output triangles, tuned by the package (the note's are not published).",
            "Nonlinear simulations: classical RK4 at a 1 ms step, compiled, with Kfuzz from "
            "the exact compiled Mamdani kernel at every stage; turbulence as the exact "
            "discrete increments of the Dryden filter added every 2 ms. The design checks "
            "judge the step against the fastest closed-loop eigenvalue.",
            "Design-check limits (stated, not from the note): disk margin >= 0.4, Kfuzz "
            "influence >= 1.5, at most half of a record on the flat part of the surface, "
            "RMS estimation error at most half the RMS state, the +-12 deg flap travel of "
            "the BACT wing (Waszak, NASA/TP-1998-206270).",
        ],
    )
