"""Report section "flutter_linear": full-order LQG and the sixth-order controller.

Every number printed is read from the section's ``results`` (written to ``results.json``).
"""

from __future__ import annotations

import math
from typing import Any

from ..flutter.analysis.simulate import DEFAULT_GUST, closed_loop, initial_response
from ..flutter.controllers.law import (
    INITIAL_PITCH_DEG,
    INITIAL_RESPONSE_DT,
    INITIAL_RESPONSE_SECONDS,
    default_plant_fn,
    siso,
)
from ..flutter.controllers.note_units import NOTE_UNITS, NOTE_UNITS_REFERENCE, NOTE_UNITS_SOURCE
from ..flutter.evaluation.evaluate import Evaluation
from ..flutter.model.conditions import DESIGN_POINTS
from ..flutter.studies.linear import (
    EFFORT_SIGNIFICANT_RATIO,
    LINEAR_CONTROLLERS,
    check_claims,
    margin_verdict,
    run_linear_study,
)
from ..units import FT
from ._format import num as _num
from .build import ReportContext, Section, html_table
from .figures_flutter_linear import (
    REPRESENTATIVE_POINTS,
    fig_boundaries,
    fig_hsv,
    fig_poles,
    fig_responses,
)

__all__ = ["ASSUMPTIONS", "build"]

NOTE = "Flutter note"

ASSUMPTIONS: tuple[str, ...] = (
    "LQG weights of the note's Eq. (8) (Q = 100 I, R = 1, Xi = I, Theta = 1) read on English "
    "units with angles in radians: h in ft, theta in rad, their rates in ft/s and rad/s, the "
    "aerodynamic lag states dimensionless (parts of the generalised forces over q c s and "
    "q c^2 s, the same in any consistent units), delta in rad and deltadot in rad/s, the "
    "command in rad and the accelerometer in ft/s^2, converted to the package's SI states "
    f"(note_units.NOTE_UNITS; source: {NOTE_UNITS_SOURCE}); the note does not state its "
    "units, and the readings on SI, ft and deg, and in and deg are rows of the sensitivity "
    "table.",
    "Process noise enters every state (G = I); measurement: the trailing-edge accelerometer.",
    "Reduced controller: balanced truncation (SLICOT AB09AD via python-control) of the stable "
    "part of the max-q LQG controller after an ordered-Schur stable/unstable split.",
    f"Turbulence: Dryden vertical gust (MIL-F-8785C), scale length "
    f"{DEFAULT_GUST.scale_length_m / FT:g} ft, sigma_w = {DEFAULT_GUST.sigma_mps / FT:g} ft/s "
    "(unit intensity; responses scale linearly); RMS from the Lyapunov covariance.",
    f"Initial disturbance: {INITIAL_PITCH_DEG:g} deg pitch, other states zero, "
    f"{INITIAL_RESPONSE_SECONDS:g} s record sampled at {INITIAL_RESPONSE_DT * 1e3:g} ms.",
    f"'Significantly more control effort' is taken as >= {EFFORT_SIGNIFICANT_RATIO:g} times "
    "(median over commonly stable points); the note gives no number.",
)


def _highest_stable(b: dict[str, Any]) -> str:
    """'Highest q stable' of a boundary row: the number, or what the scan says instead."""
    if b["q_flutter_psf"] is not None:
        return _num(b["q_flutter_psf"], ".1f")
    if not b["stable_intervals_psf"]:
        return "none (unstable over the scan)"
    return f">= {b['q_max_psf']:g} (scan limit)"


def _eval_results(ev: Evaluation) -> dict[str, Any]:
    pts = []
    for p in ev.points:
        m = p.margins
        pts.append({
            "mach": p.mach, "q_psf": p.q_psf, "stable": p.stable,
            "max_real_eig": p.max_real_eig,
            "eigenvalues": [[float(e.real), float(e.imag)] for e in p.eigenvalues],
            "initial": vars(p.initial), "turbulence": vars(p.turbulence),
            "margins": None if m is None else {
                "gain_margin_upper_db": m.gain_margin_upper_db,
                "gain_margin_lower_db": m.gain_margin_lower_db,
                "phase_margin_deg": m.phase_margin_deg, "disk_margin": m.disk_margin,
                "disk_gain_margin": list(m.disk_gain_margin),
                "disk_phase_margin_deg": m.disk_phase_margin_deg},
        })
    return {"controller": ev.controller, "order": ev.order, "all_stable": ev.all_stable,
            "n_stable": sum(p.stable for p in ev.points), "points": pts,
            "verdict": margin_verdict(ev) if ev.controller != "open-loop" else None,
            "seconds": ev.seconds}


def build(ctx: ReportContext) -> Section:
    """Build the "flutter_linear" section: tables, figures and claim checks.

    Parameters
    ----------
    ctx : ReportContext
        Output folder, ``quick`` setting and progress hook.

    Returns
    -------
    Section
        The ``flutter_linear`` section: its HTML, figures, results and claims.
    """
    ctx.progress("linear study")
    step, step_s = (25.0, 50.0) if ctx.quick else (12.5, 25.0)
    study = run_linear_study(boundary_step_psf=step, boundary_step_scheduled_psf=step_s)
    claims = check_claims(study)
    res: dict[str, Any] = {
        "evaluations": {k: _eval_results(v) for k, v in study.evaluations.items()},
        "lqg_max_q": {"k": study.lqg.k.tolist(), "l_gain": study.lqg.l_gain.tolist(),
                      "regulator_poles": [[e.real, e.imag] for e in study.lqg.regulator_poles],
                      "estimator_poles": [[e.real, e.imag] for e in study.lqg.estimator_poles],
                      "riccati_residuals": study.lqg.residuals},
        "reduced": {"order": study.reduced.controller.order,
                    "n_unstable": study.reduced.n_unstable,
                    "hankel_singular_values": study.reduced.hankel_singular_values.tolist(),
                    "error_bound": study.reduced.error_bound},
        "smallest_order_all_24": study.smallest_order_all,
        "smallest_order_matching_full": study.smallest_order_matching_full,
        "failures_by_order": {str(k): v for k, v in study.failures_by_order.items()},
        "failures_by_order_lqg_balanced": {
            str(k): v for k, v in study.failures_by_order_lqg_balanced.items()},
        "lqg_characteristic_values": list(study.lqg_characteristic_values),
        "boundaries": {k: [vars(b) for b in v] for k, v in study.boundaries.items()},
        "unit_variants": study.unit_variants,
        "weights_units": NOTE_UNITS.label,
        # the figures the cited source gives (NOTE_UNITS_SOURCE, printed beside the verdicts)
        "weights_units_source": {"text": NOTE_UNITS_SOURCE, **NOTE_UNITS_REFERENCE},
        "claims": [{"claim": c.claim, "verdict": c.verdict, "evidence": c.evidence,
                    "numbers": c.numbers, "source": c.note} for c in claims],
        "study_seconds": study.seconds,
    }
    figures = []
    ctx.progress("linear figures")
    pf = default_plant_fn()
    ctrls = {"open-loop": None, "lqg": study.lqg.controller.system,
             "reduced": study.reduced.controller.system}
    responses = {}
    for key in REPRESENTATIVE_POINTS:
        plant = siso(pf(DESIGN_POINTS.lookup(*key)))
        responses[key] = {n: initial_response(closed_loop(plant, k),
                                              theta0_rad=math.radians(INITIAL_PITCH_DEG),
                                              t_final_s=INITIAL_RESPONSE_SECONDS)
                          for n, k in ctrls.items()}
    figures.append(ctx.save_figure(
        fig_responses(study, responses), "flutter_linear_responses",
        f"Response to a {INITIAL_PITCH_DEG:g} deg initial pitch disturbance (cf. the note's "
        "Fig. 2): open loop, full-order max-q LQG and sixth-order controller."))
    figures.append(ctx.save_figure(
        fig_poles(study), "flutter_linear_poles",
        "Closed-loop eigenvalues at the 24 design points (upper half plane, flutter region)."))
    figures.append(ctx.save_figure(
        fig_hsv(study), "flutter_linear_hsv",
        "Hankel singular values of the max-q LQG controller (stable part)."))
    if study.boundaries:
        figures.append(ctx.save_figure(
            fig_boundaries(study), "flutter_linear_boundary",
            "Closed-loop stability along the dynamic pressure: shaded bars are the stable q "
            "intervals of each controller at each Mach number (x: the scan crosses from "
            "stable to unstable); + design points."))
    html = _html(res)
    return Section(
        key="flutter_linear",
        title="Flutter suppression: full-order LQG and sixth-order controller",
        html=html, figures=figures, results=res,
        claims=claims,
        assumptions=list(ASSUMPTIONS),
    )


def _html(res: dict[str, Any]) -> str:
    ev = res["evaluations"]
    parts = [
        "<p>Designs on the package's plant, each judged on the full-order plant at the 24 "
        "design points. <code>lqg</code>: one full-order design at Mach 0.77 / 225 psf; "
        "<code>lqg-scheduled</code>: a design at every point; <code>reduced</code>: order "
        f"{res['reduced']['order']} from the max-q design. Eq. (8) weights read on "
        f"{res['weights_units']} ({NOTE_UNITS_SOURCE}). RMS values per Dryden gust of unit "
        "intensity (1 ft/s); peak command after the 1 deg pitch disturbance; disk: the "
        "balanced disk margin alpha at the plant input of each stable point.</p>",
        "<ul>" + "".join(f"<li><code>{n}</code> {ev[n]['verdict']}.</li>"
                         for n in LINEAR_CONTROLLERS[1:]) + "</ul>"]
    ctrls = LINEAR_CONTROLLERS[1:]
    # Two tables, each narrow enough for the page: stability, then effort and response.
    head = ["Mach", "q psf", "open-loop max Re 1/s"]
    for n in ctrls:
        head += [f"{n} max Re 1/s (stable?)", f"{n} disk alpha"]
    rows = []
    for i, p0 in enumerate(ev["open-loop"]["points"]):
        row = [f"{p0['mach']:.2f}", f"{p0['q_psf']:.0f}", _num(p0["max_real_eig"])]
        for n in ctrls:
            p = ev[n]["points"][i]
            disk = None if p["margins"] is None else p["margins"]["disk_margin"]
            row += [f"{_num(p['max_real_eig'])} {'yes' if p['stable'] else 'NO'}", _num(disk)]
        rows.append(row)
    parts.append("<h3>Stability at the 24 points</h3><p>Largest real part of the closed-loop "
                 "eigenvalues, whether the closed loop is stable, and its disk margin.</p>"
                 + html_table(head, rows))
    head = ["Mach", "q psf"]
    for _n in ctrls:
        head += ["RMS u deg", "peak u deg", "RMS pitch deg"]
    rows = []
    for i, p0 in enumerate(ev["open-loop"]["points"]):
        row = [f"{p0['mach']:.2f}", f"{p0['q_psf']:.0f}"]
        for n in ctrls:
            p = ev[n]["points"][i]
            row += [_num(p["turbulence"]["rms_u_deg"]), _num(p["initial"]["peak_u_deg"], ".2f"),
                    _num(p["turbulence"]["rms_pitch_deg"])]
        rows.append(row)
    parts.append("<h3>Effort at the 24 points</h3><p>RMS command and pitch per unit gust, peak "
                 "command after the disturbance; diverged: the closed loop is unstable, "
                 "so the response grows without bound and has no RMS.</p>"
                 + html_table(head, rows, groups=[("", 2), *((n, 3) for n in ctrls)]))
    head = ["Mach", "q psf"]
    for n in ("lqg", "reduced"):
        head += [f"{n} GM- dB", f"{n} GM+ dB", f"{n} PM deg", f"{n} disk alpha"]
    rows = []
    for i, p0 in enumerate(ev["lqg"]["points"]):
        row = [f"{p0['mach']:.2f}", f"{p0['q_psf']:.0f}"]
        for n in ("lqg", "reduced"):
            m = ev[n]["points"][i]["margins"]
            row += ["-"] * 4 if m is None else [
                _num(m["gain_margin_lower_db"], ".2f", unbounded=True),
                _num(m["gain_margin_upper_db"], ".2f", unbounded=True),
                _num(m["phase_margin_deg"], ".1f"), _num(m["disk_margin"])]
        rows.append(row)
    parts.append("<h3>Margins at the plant input (stable points)</h3>" + html_table(head, rows))
    red = res["reduced"]
    parts.append(
        "<h3>Model reduction</h3>"
        f"<p>Unstable controller modes kept exactly: {red['n_unstable']}. Error bound "
        f"2 &Sigma; discarded HSV = {red['error_bound']:.3g} rad per m/s^2. Smallest order "
        f"stabilising all 24 points: {res['smallest_order_all_24'] or 'none (up to 8)'}; "
        "smallest order stabilising every point the full-order max-q controller stabilises: "
        f"{res['smallest_order_matching_full']}.</p>"
        + html_table(["index", "Hankel singular value"],
                     [(i + 1, f"{h:.4g}") for i, h in
                      enumerate(red["hankel_singular_values"])]))
    fb, fl = res["failures_by_order"], res["failures_by_order_lqg_balanced"]
    rows = [[r, 24 - len(fb[r]) if r in fb else "-", 24 - len(fl[r])] for r in fl]
    parts.append("<h3>Points stabilised by each truncation order</h3><p>Balanced truncation "
                 "(the reduced controller) and LQG balancing (Jonckheere-Silverman) of the "
                 "max-q full-order controller.</p>"
                 + html_table(["order", "balanced truncation: stable points",
                               "LQG balancing: stable points"], rows))
    rows = [[k, len(v["full_unstable"]), len(v["reduced_unstable"]),
             ", ".join(f"M{m:g}/{q:g}" for m, q in v["reduced_unstable"]) or "none"]
            for k, v in res["unit_variants"].items()]
    parts.append("<h3>Eq. 8 read on each unit system</h3><p>The same weights applied to "
                 "scaled variables (x' = S x), converted to SI and redesigned at max q; the "
                 f"first row ({res['weights_units']}) is the nominal design.</p>"
                 + html_table(["units of Eq. 8", "full-order unstable points",
                               "order-6 unstable points", "order-6 unstable at"], rows))
    if res["boundaries"]:
        rows = []
        for n, bl in res["boundaries"].items():
            for b in bl:
                rows.append([n, f"{b['mach']:.2f}", _highest_stable(b),
                             _num(b["freq_hz"], ".2f"),
                             _num(b["onset_psf"], ".1f") if b["onset_psf"] is not None
                             else f"none up to {b['q_max_psf']:g}",
                             "; ".join(f"{a:.1f}-{c:.1f}" for a, c in
                                       b["stable_intervals_psf"])])
        parts.append("<h3>Closed-loop flutter boundary</h3>" + html_table(
            ["controller", "Mach", "highest q stable psf", "freq Hz", "first onset psf",
             "stable intervals psf"], rows))
    return "\n".join(parts)
