"""Report section ``flutter_plant``: the plant model, its open-loop boundary and its fidelity."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..flutter.analysis.boundary import flutter_boundaries, flutter_boundary, root_locus
from ..flutter.analysis.calibration import (
    calibrate_section_factor,
    compare_with_data,
    load_flutter_data,
    with_section_factor,
)
from ..flutter.analysis.diagnostics import control_derivatives, flutter_mode_residue
from ..flutter.analysis.pk import pk_flutter
from ..flutter.model.aero_tables import shipped_table
from ..flutter.model.conditions import AIR, DESIGN_POINTS, R12
from ..flutter.model.plant import plant_matrices, rational_fit
from ..flutter.model.wing import DEFAULT_WING, SECTION_FACTOR
from ..flutter.stability import is_stable
from ..flutter.studies.plant import plant_claims
from ..flutter.studies.sensitivity import run_variants
from .build import ReportContext, Section, html_table
from .figures_flutter_plant import (
    boundary_figure,
    derivatives_figure,
    residue_figure,
    root_locus_figure,
)

__all__ = ["MODEL", "assumptions", "build"]

MODEL = ("the package's reconstructed model of the BACT wing: doublet-lattice aerodynamics "
         "(PanelAero) with one fitted section factor, the published masses and stiffnesses "
         "(see docs/assumptions.md); not the note's own model, which is not published. The "
         "flutter sections below all use it.")
"""Where the flutter numbers come from (the report's "How to read this report")."""


def assumptions() -> list[str]:
    """Every assumption and calibrated value of the plant, one sentence each.

    Returns
    -------
    list of str
        The sentences, the wing's assumptions first, then the aerodynamics, the rational
        approximation, the calibration, the gust and the neglected effects.
    """
    w = DEFAULT_WING
    tab = shipped_table()
    out = list(w.assumptions.descriptions().values())
    out += [
        "Aerodynamics: doublet-lattice method (PanelAero) on the full span of the wing and its "
        "wall image, folded to the wall-mounted half; "
        f"{tab.mesh.n_chord} chordwise x {tab.mesh.n_span} spanwise boxes on the half span, "
        "hinge line and control-surface edges on box boundaries; modes plunge, pitch about "
        "mid-chord and flap rotation; Mach 0-0.85, reduced frequency 0-0.5.",
        f"Rational approximation: Roger's method with {w.aero.n_lags} lags (poles shared by "
        "every Mach number, coefficients spline-interpolated in Mach); the fewest lags whose "
        "fit stays within 1 % of each entry's peak at every Mach number of the table; with "
        "them the state-space flutter pressure agrees with the direct p-k solution within "
        "1 % at every measured Mach number.",
        f"Calibrated: one section factor kappa = {SECTION_FACTOR:g} on every aerodynamic force "
        "(thin lifting surface to the NACA 0012 section), fitted to the five measured flutter "
        "pressures (gncbench.flutter.analysis.calibration.calibrate_section_factor); no Mach or "
        "density exponents.",
        "Gust: a vertical velocity uniform over the wing, entering as the plunge-rate "
        "normalwash it equals (no gust penetration; the apparent mass of the gust's "
        "acceleration neglected).",
        "The control surface's inertia and hinge moment do not act on the structure; mean "
        "angle of attack 0 (the measured points have 0.04-0.07 deg); no transonic effects "
        "(linear subsonic theory, Mach <= 0.85).",
    ]
    return out


def _media_change(air: Any, r12: Any, a_air: float, a_r12: float) -> dict[str, Any]:
    """R-12 against air, each at its own speed of sound, at the same Mach numbers.

    Ranges over the Mach numbers of the relative change (R-12 / air - 1) of the flutter
    dynamic pressure, frequency and airspeed, and of the density at flutter (-).
    """
    def rng(v: list[float]) -> dict[str, float]:
        return {"min": min(v), "max": max(v)}

    dq = [r.q_psf / a.q_psf - 1.0 for r, a in zip(r12, air, strict=True)]
    df = [r.freq_hz / a.freq_hz - 1.0 for r, a in zip(r12, air, strict=True)]
    # V = M a and rho = 2 q / V^2 at flutter, at the same Mach number
    v_ratio = a_r12 / a_air
    rho_ratio = [(1.0 + q) / v_ratio**2 for q in dq]
    return {"mach_min": min(p.mach for p in air), "mach_max": max(p.mach for p in air),
            "a_air_ftps": a_air, "a_r12_ftps": a_r12, "q_change": rng(dq),
            "freq_change": rng(df), "speed_ratio": v_ratio, "density_ratio": rng(rho_ratio)}


def _media_html(c: dict[str, Any]) -> str:
    """The R-12 paragraph (every number from :func:`_media_change`)."""
    def pct(r: dict[str, float]) -> str:
        return f"{100 * r['min']:+.1f} % to {100 * r['max']:+.1f} %"

    rho = c["density_ratio"]
    return (
        f"<p>R-12 against air, each at its own speed of sound (R-12 {c['a_r12_ftps']:g} ft/s, "
        f"air {c['a_air_ftps']:g} ft/s), at the same Mach number over Mach "
        f"{c['mach_min']:.2f}-{c['mach_max']:.2f}: the flutter dynamic pressure changes by "
        f"{pct(c['q_change'])} and the flutter frequency by {pct(c['freq_change'])}. In this "
        "model the medium enters only through its speed of sound: at a given Mach number "
        f"the airspeed in R-12 is {c['speed_ratio']:.3f} times that in air (V = M a), so a "
        f"given dynamic pressure needs a denser gas (at flutter {rho['min']:.2f}-"
        f"{rho['max']:.2f} times the density of air) and the wing meets the flow at a higher "
        "reduced frequency (k = omega b / V). No R-12 data are in the package, so the R-12 "
        "boundary is a prediction whose accuracy is that of the air points at best.</p>")


def build(ctx: ReportContext) -> Section:
    """Build the ``flutter_plant`` section (tables, figures, claims).

    Parameters
    ----------
    ctx : ReportContext
        Output folder, ``quick`` setting and progress hook.

    Returns
    -------
    Section
        The ``flutter_plant`` section: its HTML, figures, results and claims.
    """
    ctx.progress("flutter plant: boundary vs data")
    measured = load_flutter_data()
    comp = compare_with_data()
    raw = with_section_factor(DEFAULT_WING, 1.0)
    comp_raw = compare_with_data(raw)
    cal = calibrate_section_factor()
    pk = [pk_flutter(p.mach, p.speed_of_sound_ftps) for p in measured]
    n = 12 if ctx.quick else 50
    machs = np.linspace(0.3, 0.85, n)
    a_air, a_r12 = AIR.speed_of_sound_ftps, R12.speed_of_sound_ftps  # one source: MEDIA
    curve_air = flutter_boundaries(machs, medium="air")
    curve_raw = flutter_boundaries(machs, medium="air", wing=raw)
    curve_r12 = flutter_boundaries(machs, medium="r12")
    at_meas = [flutter_boundary(p.mach, speed_of_sound_ftps=p.speed_of_sound_ftps)
               for p in measured]
    figs = [
        ctx.save_figure(
            boundary_figure(
                {f"model, air (a = {a_air:g} ft/s)": curve_air,
                 f"model without the section factor (kappa = 1), air (a = {a_air:g} ft/s)":
                     curve_raw,
                 f"model, R-12 (a = {a_r12:g} ft/s)": curve_r12},
                measured, at_meas),
            "flutter_plant_boundary",
            "Open-loop flutter dynamic pressure and frequency against Mach number: the model "
            f"in air (a = {a_air:g} ft/s) and in R-12 (a = {a_r12:g} ft/s), the uncalibrated "
            "doublet-lattice model, the model at each measured point's own speed of sound "
            "(circles) and the measured points with a +-5 % band.",
        )
    ]
    ctx.progress("flutter plant: root locus")
    qf77 = flutter_boundary(0.77, medium="air")
    q_rl = (1.0, 250.0)
    rl = root_locus(0.77, np.linspace(*q_rl, 60 if ctx.quick else 250),
                    medium="air")
    figs.append(ctx.save_figure(
        root_locus_figure(rl, qf77.q_psf, qf77.freq_hz), "flutter_plant_root_locus_M077",
        f"Open-loop root locus over dynamic pressure {q_rl[0]:g}-{q_rl[1]:g} psf at Mach 0.77 "
        f"(a = {a_air:g} ft/s); "
        "the pitch-mode pair crosses the imaginary axis at the flutter pressure (red star).",
    ))

    ctx.progress("flutter plant: diagnostics")
    derivs = control_derivatives(np.linspace(0.0, 0.85, 18))
    residues = [flutter_mode_residue(fc) for fc in DESIGN_POINTS]
    figs.append(ctx.save_figure(
        derivatives_figure(derivs), "flutter_plant_control_derivatives",
        "Steady control-surface lift and pitching-moment (about the pitch axis, nose up) "
        "derivatives of the model against Mach number (doublet lattice, with kappa)."))
    figs.append(ctx.save_figure(
        residue_figure(residues), "flutter_plant_residues",
        "Residue of the flutter-mode pole in the open-loop transfer function from the flap "
        "command to the trailing-edge accelerometer, over the 24 design points."))

    ctx.progress("flutter plant: sensitivity of the linear verdicts")
    variants = run_variants()

    ctx.progress("flutter plant: design points")
    qf = {m: flutter_boundary(m, medium="air") for m in DESIGN_POINTS.machs}
    design = []
    for fc in DESIGN_POINTS:
        eig = np.linalg.eigvals(plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound).A)
        design.append({"mach": fc.mach, "q_psf": fc.q_psf,
                       "max_real_eig": float(eig.real.max()),
                       "stable": is_stable(eig),
                       "below_boundary": fc.q_psf < qf[fc.mach].q_psf})
    consistent = all(d["stable"] == d["below_boundary"] for d in design)
    n_stable = sum(d["stable"] for d in design)
    max_q_err = max(abs(c["q_error"]) for c in comp)
    max_f_err = max(abs(c["f_error"]) for c in comp)
    pk_err = [fp.q_psf / p.q_psf - 1.0 for fp, p in zip(at_meas, pk, strict=True)]
    r12_vs_air = _media_change(curve_air, curve_r12, a_air, a_r12)
    top = DESIGN_POINTS.max_q_point
    mq = next(d for d in design if (d["mach"], d["q_psf"]) == (top.mach, top.q_psf))
    fit = rational_fit()
    res_mq = next(r for r in residues if (r.mach, r.q_psf) == (top.mach, top.q_psf))
    res_ratio = [res_mq.magnitude / r.magnitude for r in residues]
    res_rot = [abs((r.phase_deg - res_mq.phase_deg + 180.0) % 360.0 - 180.0) for r in residues]

    results: dict[str, Any] = {
        "comparison": comp,
        "comparison_uncalibrated": comp_raw,
        "max_abs_q_error": max_q_err,
        "max_abs_f_error": max_f_err,
        "section_factor": cal.section_factor,
        "leave_one_out_q_errors": list(cal.leave_one_out_q_errors),
        "pk_q_psf": [p.q_psf for p in pk],
        "state_space_vs_pk_q_error": pk_err,
        "rfa_lags": fit.n_lags,
        "rfa_fit_error": [{"mach": float(m), "error": float(e)}
                          for m, e in zip(fit.machs, fit.errors, strict=True)],
        "speed_of_sound_ftps": {"air": a_air, "r12": a_r12},
        "r12_vs_air_own_conditions": r12_vs_air,
        "boundary_design_machs": [
            {"mach": m, "flutter_q_psf": p.q_psf, "flutter_freq_hz": p.freq_hz}
            for m, p in qf.items()
        ],
        "boundary_air": [{"mach": p.mach, "q_psf": p.q_psf, "freq_hz": p.freq_hz}
                         for p in curve_air],
        "boundary_r12": [{"mach": p.mach, "q_psf": p.q_psf, "freq_hz": p.freq_hz}
                         for p in curve_r12],
        "control_derivatives": [dataclasses.asdict(d) for d in derivs],
        "residues": [{"mach": r.mach, "q_psf": r.q_psf, "magnitude": r.magnitude,
                      "phase_deg": r.phase_deg} for r in residues],
        "residue_max_q_over_point": {"min": min(res_ratio), "max": max(res_ratio)},
        "residue_phase_rotation_deg_max": max(res_rot),
        "design_points": design,
        "root_locus_q_range_psf": list(q_rl),
        "sensitivity": [dataclasses.asdict(v) for v in variants],
    }
    rows = [
        (f"{c['mach']:.2f}", f"{c['q_measured_psf']:.1f}", f"{c['q_model_psf']:.1f}",
         f"{100 * c['q_error']:+.1f}", f"{100 * cr['q_error']:+.1f}", f"{pp.q_psf:.1f}",
         f"{100 * loo:+.1f}",
         f"{c['f_measured_hz']:.2f}", f"{c['f_model_hz']:.2f}", f"{100 * c['f_error']:+.1f}")
        for c, cr, pp, loo in zip(comp, comp_raw, pk, cal.leave_one_out_q_errors, strict=True)
    ]
    body = [
        "<p>Plant: two rigid degrees of freedom (plunge, pitch about mid-chord) with the "
        "published masses and stiffnesses, doublet-lattice aerodynamics (PanelAero) of the "
        "wing and its trailing-edge control surface, Roger's rational approximation with "
        f"{fit.n_lags} lags, second-order actuator ({6 + 3 * fit.n_lags} states). One section "
        f"factor kappa = {cal.section_factor:.4f} on every aerodynamic force is fitted to the "
        "five measured flutter pressures; the frequencies are not fitted.</p>",
        "<h3>Model against the measured flutter points (air)</h3>",
        html_table(("Mach", "q meas (psf)", "q model (psf)", "q err (%)", "q err kappa=1 (%)",
                    "q p-k, kappa=1 (psf)", "leave-one-out q err (%)",
                    "f meas (Hz)", "f model (Hz)", "f err (%)"), rows),
        "<p>The p-k column is the direct frequency-domain solution on the doublet-lattice "
        "table (no rational approximation, kappa = 1); the state-space model with kappa = 1 "
        "agrees with it within "
        f"{100 * max(abs(e) for e in pk_err):.2f} %.</p>",
        f"<h3>Open-loop boundary at the design Mach numbers (air, a = {a_air:g} ft/s)</h3>",
        html_table(("Mach", "flutter q (psf)", "flutter f (Hz)"),
                   [(f"{m:.2f}", f"{p.q_psf:.1f}", f"{p.freq_hz:.3f}") for m, p in qf.items()]),
        _media_html(r12_vs_air),
        "<h3>Control-surface derivatives and the flutter mode's residue</h3>",
        html_table(("Mach", "CL_alpha (1/rad)", "x_ac / c", "CL_delta (1/rad)",
                    "Cm_delta (1/rad)"),
                   [(f"{d.mach:.2f}", f"{d.cl_alpha:.3f}", f"{d.x_ac:.3f}",
                     f"{d.cl_delta:.3f}", f"{d.cm_delta:+.4f}") for d in derivs[::3]]),
        "<p>Residue of the flutter mode, flap command to trailing-edge accelerometer: at the "
        "max-q point it is "
        f"{min(res_ratio):.2f}-{max(res_ratio):.2f} times that of the other design points, "
        f"and its phase differs by up to {max(res_rot):.0f} deg.</p>",
        "<h3>Sensitivity of the linear verdicts to the modelling choices</h3>",
        "<p>Max-q LQG (Eq. 8 weights) and its sixth-order reduction, each evaluated on the "
        "variant's own plant at the 24 design points (gncbench flutter sensitivity)."
        "</p>",
        html_table(("variant", "LQG stable (of 24)", "6th order stable (of 24)"),
                   [(v.name, str(v.lqg_stable), str(v.reduced_stable)) for v in variants]),
        "<h3>Design points, open loop</h3>",
        html_table(("Mach", "q (psf)", "max Re(eig) (1/s)", "stable"),
                   [(f"{d['mach']:.2f}", f"{d['q_psf']:.0f}", f"{d['max_real_eig']:+.3f}",
                     "yes" if d["stable"] else "no") for d in design]),
    ]
    claims = plant_claims(
        n_stable=n_stable, consistent=consistent, max_q_stable=bool(mq["stable"]),
        max_q_max_real_eig=mq["max_real_eig"], flutter_q_psf_077=qf[0.77].q_psf,
        flutter_hz_077=qf[0.77].freq_hz, max_q_error=max_q_err, max_f_error=max_f_err,
        loo_q_error_max=max(abs(e) for e in cal.leave_one_out_q_errors),
        uncalibrated_q_error_max=max(abs(c["q_error"]) for c in comp_raw))
    return Section(key="flutter_plant", title="Flutter plant and open-loop boundary",
                   html="\n".join(body), figures=figs, results=results, claims=claims,
                   assumptions=assumptions(), model=MODEL)
