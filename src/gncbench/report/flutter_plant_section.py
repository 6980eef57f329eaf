"""Report section ``flutter_plant``: the plant model, its open-loop boundary and its fidelity."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..flutter.aerodynamics import (
    FINITE_SPAN_LAG_FACTOR,
    LAG_MACH_EXPONENT,
    PLAIN_STRIP_2D,
    jones_finite_span_lag_estimate,
)
from ..flutter.boundary import flutter_boundaries, flutter_boundary, root_locus
from ..flutter.calibration import compare_with_data, load_flutter_data
from ..flutter.conditions import DESIGN_POINTS
from ..flutter.plant import plant_matrices
from ..flutter.wing import DEFAULT_WING
from .build import Claim, ReportContext, Section, html_table

__all__ = ["MODEL", "assumptions", "build"]

MODEL = ("the package's reconstructed model of the BACT wing (see docs/assumptions.md), not "
         "the note's own model, which is not published; the flutter sections below all use it.")
"""Where the flutter numbers come from (the report's "How to read this report")."""


def assumptions() -> list[str]:
    """Every assumption and calibrated value of the plant, one sentence each."""
    w = DEFAULT_WING
    out = list(w.assumptions.descriptions().values())
    out += [
        "Aerodynamics: Theodorsen strip theory (non-circulatory loads 2-D, flap loads over the "
        "flap span) with R. T. Jones' two-lag circulation delay (NACA Rep. 681).",
        "Steady finite-span lift: vortex lattice of the rectangular wing with its wall image "
        "(effective aspect ratio 2 x 32 in / 16 in = 4), Prandtl-Glauert (Goethert) rule for "
        "compressibility; gives the lift slope and the aerodynamic centre.",
        f"Calibrated: finite-span lag factor {FINITE_SPAN_LAG_FACTOR:g} on the lag amplitudes "
        f"(Jones' a-priori bound {jones_finite_span_lag_estimate(4.0):.3f}), and lag Mach "
        f"exponent {LAG_MACH_EXPONENT:g} on beta**p (theory: 2), fitted jointly to the five "
        "measured flutter pressures only (gncbench.flutter.calibration.calibrate_aero).",
        "Gust: uniform vertical gust over the chord, circulation delay of Wagner/Jones type "
        "(Kuessner's function approximated by the same lags).",
        "Section lift efficiency 1.0 (thin airfoil); static unbalance 0; mean angle of attack "
        "0 (the measured points have 0.04-0.07 deg).",
    ]
    return out


def build(ctx: ReportContext) -> Section:
    """Build the ``flutter_plant`` section (tables, figures, claims)."""
    from .figures_flutter_plant import boundary_figure, root_locus_figure

    ctx.progress("flutter plant: boundary vs data")
    measured = load_flutter_data()
    comp = compare_with_data()
    plain = dataclasses.replace(DEFAULT_WING, aero=PLAIN_STRIP_2D)
    comp_plain = compare_with_data(plain)
    n = 12 if ctx.quick else 50
    machs = np.linspace(0.3, 0.85, n)
    a_mean = float(np.mean([p.speed_of_sound_ftps for p in measured]))
    curve_air = flutter_boundaries(machs, speed_of_sound_ftps=a_mean)
    curve_plain = flutter_boundaries(machs, speed_of_sound_ftps=a_mean, wing=plain)
    curve_r12 = flutter_boundaries(machs, medium="r12")
    at_meas = [flutter_boundary(p.mach, speed_of_sound_ftps=p.speed_of_sound_ftps)
               for p in measured]
    figs = [
        ctx.save_figure(
            boundary_figure(
                {f"model, air (a = {a_mean:.0f} ft/s)": curve_air,
                 "plain 2-D incompressible strip theory": curve_plain,
                 "model, R-12 (a = 500 ft/s)": curve_r12},
                measured, at_meas),
            "flutter_plant_boundary",
            "Open-loop flutter dynamic pressure and frequency against Mach number: the model "
            "(air and R-12), plain strip theory, and the measured points with a +-5 % band.",
        )
    ]
    ctx.progress("flutter plant: root locus")
    qf77 = flutter_boundary(0.77, speed_of_sound_ftps=1100.0)
    rl = root_locus(0.77, np.linspace(1.0, 250.0, 60 if ctx.quick else 250),
                    speed_of_sound_ftps=1100.0)
    figs.append(ctx.save_figure(
        root_locus_figure(rl, qf77.q_psf), "flutter_plant_root_locus_M077",
        "Open-loop root locus over dynamic pressure 1-250 psf at Mach 0.77 (a = 1100 ft/s); "
        "the pitch-mode pair crosses the imaginary axis at the flutter pressure.",
    ))

    ctx.progress("flutter plant: design points")
    qf = {m: flutter_boundary(m, speed_of_sound_ftps=1100.0) for m in DESIGN_POINTS.machs}
    design = []
    for fc in DESIGN_POINTS:
        eig = np.linalg.eigvals(plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound).A)
        design.append({"mach": fc.mach, "q_psf": fc.q_psf,
                       "max_real_eig": float(eig.real.max()),
                       "stable": bool(eig.real.max() < 0),
                       "below_boundary": fc.q_psf < qf[fc.mach].q_psf})
    consistent = all(d["stable"] == d["below_boundary"] for d in design)
    n_stable = sum(d["stable"] for d in design)
    max_q_err = max(abs(c["q_error"]) for c in comp)
    max_f_err = max(abs(c["f_error"]) for c in comp)
    mq = next(d for d in design if (d["mach"], d["q_psf"]) == (0.77, 225.0))

    results: dict[str, Any] = {
        "comparison": comp,
        "comparison_plain_strip": comp_plain,
        "max_abs_q_error": max_q_err,
        "max_abs_f_error": max_f_err,
        "boundary_design_machs": [
            {"mach": m, "flutter_q_psf": p.q_psf, "flutter_freq_hz": p.freq_hz}
            for m, p in qf.items()
        ],
        "boundary_air": [{"mach": p.mach, "q_psf": p.q_psf, "freq_hz": p.freq_hz}
                         for p in curve_air],
        "boundary_r12": [{"mach": p.mach, "q_psf": p.q_psf, "freq_hz": p.freq_hz}
                         for p in curve_r12],
        "design_points": design,
        "calibrated": {"finite_span_lag_factor": FINITE_SPAN_LAG_FACTOR,
                       "lag_mach_exponent": LAG_MACH_EXPONENT},
    }
    rows = [
        (f"{c['mach']:.2f}", f"{c['q_measured_psf']:.1f}", f"{c['q_model_psf']:.1f}",
         f"{100 * c['q_error']:+.1f}", f"{100 * cp['q_error']:+.1f}",
         f"{c['f_measured_hz']:.2f}", f"{c['f_model_hz']:.2f}", f"{100 * c['f_error']:+.1f}",
         f"{100 * cp['f_error']:+.1f}")
        for c, cp in zip(comp, comp_plain, strict=True)
    ]
    body = [
        "<p>Plant: two rigid degrees of freedom (plunge, pitch about mid-chord) with the "
        "published masses and stiffnesses, strip aerodynamics with R. T. Jones' lags, "
        "vortex-lattice finite-span lift and aerodynamic centre with Prandtl-Glauert "
        "compressibility, trailing-edge flap and second-order actuator (8 states).</p>",
        "<h3>Model against the measured flutter points (air)</h3>",
        html_table(("Mach", "q meas (psf)", "q model (psf)", "q err (%)", "q err plain (%)",
                    "f meas (Hz)", "f model (Hz)", "f err (%)", "f err plain (%)"), rows),
        "<h3>Open-loop boundary at the design Mach numbers (a = 1100 ft/s)</h3>",
        html_table(("Mach", "flutter q (psf)", "flutter f (Hz)"),
                   [(f"{m:.2f}", f"{p.q_psf:.1f}", f"{p.freq_hz:.3f}") for m, p in qf.items()]),
        "<h3>Design points, open loop</h3>",
        html_table(("Mach", "q (psf)", "max Re(eig) (1/s)", "stable"),
                   [(f"{d['mach']:.2f}", f"{d['q_psf']:.0f}", f"{d['max_real_eig']:+.3f}",
                     "yes" if d["stable"] else "no") for d in design]),
    ]
    claims = [
        Claim(
            note="Flutter note, Sec. III (the design points)",
            claim="Design points below the open-loop flutter boundary are stable open loop; "
            "those above are not.",
            verdict="holds" if consistent else "fails",
            evidence=f"{n_stable} of 24 design points stable; stability agrees with q < q_f "
            f"at every point: {consistent}.",
        ),
        Claim(
            note="Flutter note, Sec. IV (the maximum dynamic pressure design point)",
            claim="The maximum dynamic pressure design point (Mach 0.77, 225 psf) needs "
            "flutter suppression (it is above the open-loop boundary).",
            verdict="holds" if not mq["stable"] else "fails",
            evidence=f"open-loop flutter at Mach 0.77: {qf[0.77].q_psf:.1f} psf, "
            f"{qf[0.77].freq_hz:.2f} Hz; max Re(eig) at 225 psf = {mq['max_real_eig']:+.3f} 1/s.",
        ),
        Claim(
            note="Model check: the measured open-loop flutter points of the wing in air "
            "(Benchmark Models Program; Rivera et al., NASA TM-104211)",
            claim="The model's flutter pressure and frequency are within 5 % of every "
            "measured point.",
            verdict="holds" if max(max_q_err, max_f_err) < 0.05 else "fails",
            evidence=f"max |q error| {100 * max_q_err:.1f} %, max |f error| "
            f"{100 * max_f_err:.1f} % (plain strip theory: "
            f"{100 * max(abs(c['q_error']) for c in comp_plain):.1f} % and "
            f"{100 * max(abs(c['f_error']) for c in comp_plain):.1f} %). Two lag parameters "
            "are calibrated on the five pressures; the frequencies are not fitted.",
        ),
    ]
    return Section(key="flutter_plant", title="Flutter plant and open-loop boundary",
                   html="\n".join(body), figures=figs, results=results, claims=claims,
                   assumptions=assumptions(), model=MODEL)
