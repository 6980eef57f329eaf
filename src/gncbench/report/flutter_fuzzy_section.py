"""Report section ``flutter_fuzzy``: the fuzzy gain-scheduled controller at the 24 points.

Renders :mod:`gncbench.flutter.fuzzy_study` (the 24-point nonlinear sweep of the shipped
controller, the reduced-order controller beside it, the note's claims judged there): the
per-point table, the figures and the claims.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..flutter.conditions import DESIGN_POINTS
from ..flutter.controllers.fuzzy_tuning import RHO_U, STABILITY_MARGIN, TUNED
from ..flutter.fuzzy_study import check_claims, run_fuzzy_study
from ..flutter.plant import plant
from ..flutter.simulate import closed_loop, initial_response
from . import figures_flutter_fuzzy as ff
from ._format import num
from .build import ReportContext, Section, html_table

__all__ = ["build"]

_DEG = 180.0 / math.pi


def _fmt(x: float, spec: str) -> str:
    return num(x, spec)


def _kernel_vs_engine(ctrl: Any, n: int = 400, seed: int = 0) -> float:
    """Largest |compiled kernel - Python engine| of Kfuzz at seeded random inputs (-)."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(*ctrl.kfuzz.x2_range, n)
    b = rng.uniform(*ctrl.kfuzz.x4_range, n)
    ref = ctrl.diagnostics["fis"].evaluate({"x2hat": a, "x4hat": b})["kfuzz"]
    return float(np.max(np.abs(ctrl.kfuzz(a, b) - ref)))


def build(ctx: ReportContext) -> Section:
    """Build the section (about 15 s on two shared cores).

    Parameters
    ----------
    ctx : ReportContext
        Output folder, ``quick`` setting and progress hook.
    """
    study = run_fuzzy_study(ctx.progress)
    ctrl, sw, red, red_law = study.controller, study.sweep, study.reduced, study.reduced_law
    mq = DESIGN_POINTS.max_q_point
    note_best = study.note_best_frozen_max_real

    rows, pts = [], []
    for p, r, ok in zip(sw.points, red.points, study.stable, strict=True):
        f_rms_th = p.turbulence_rms_si[1] * _DEG
        f_peak_u = p.initial_peak_si[4] * _DEG
        f_rms_u = p.turbulence_rms_si[4] * _DEG
        pts.append({
            "mach": p.mach, "q_psf": p.q_psf, "stable": ok,
            "frozen_max_real": p.frozen_max_real, "decay_ratio": p.decay_ratio,
            "turbulence_bounded": p.turbulence_bounded,
            "rms_pitch_deg": f_rms_th if ok else None,
            "frozen_lyapunov_rms_pitch_deg": p.frozen_lyapunov_rms_si[1] * _DEG,
            "peak_u_deg": f_peak_u, "rms_u_deg": f_rms_u if ok else None,
            "peak_pitch_deg": p.initial_peak_si[1] * _DEG,
            "kfuzz_min": p.kfuzz_range[0], "kfuzz_max": p.kfuzz_range[1],
            "reduced_stable": r.stable, "reduced_max_real_eig": r.max_real_eig,
            "reduced_rms_pitch_deg": r.turbulence.rms_pitch_deg if r.stable else None,
            "reduced_peak_u_deg": r.initial.peak_u_deg,
            "reduced_rms_u_deg": r.turbulence.rms_u_deg if r.stable else None,
        })
        rows.append((
            f"{p.mach:.2f}", f"{p.q_psf:.0f}", "yes" if ok else "NO",
            _fmt(p.frozen_max_real, ".3f"), _fmt(p.decay_ratio, ".3g"),
            _fmt(f_rms_th if ok else math.nan, ".4f"), _fmt(f_peak_u, ".2f"),
            "yes" if r.stable else "NO", _fmt(r.max_real_eig, ".3f"),
            _fmt(r.turbulence.rms_pitch_deg, ".4f"), _fmt(r.initial.peak_u_deg, ".2f"),
        ))
    results: dict[str, Any] = {
        "gains": {"k1_per_s": TUNED.gains.k1, "k2_per_s2": TUNED.gains.k2,
                  "k3_s2": TUNED.gains.k3, "k4": TUNED.gains.k4},
        "membership": {"x2_small_rad": TUNED.params.x2_small,
                       "x2_large_rad": TUNED.params.x2_large,
                       "x4_small_radps": TUNED.params.x4_small,
                       "x4_large_radps": TUNED.params.x4_large,
                       "k_centres": list(TUNED.params.k_centres)},
        "tuning": dict(TUNED.record), "rho_u": RHO_U, "stability_margin": STABILITY_MARGIN,
        "observer_poles": [[float(z.real), float(z.imag)] for z in ctrl.observer.poles],
        "note_gains_best_frozen_max_real": note_best, "note_gains_best_k": study.note_best_k,
        "kfuzz_kernel_vs_engine_max_error": _kernel_vs_engine(ctrl),
        "points": pts, "n_stable": study.n_stable, "n_reduced_stable": study.n_reduced_stable,
        "n_both_stable": study.n_both_stable,
        "worst_frozen_max_real": study.worst_frozen_max_real,
        "ratio_rms_pitch": list(study.ratio_rms_pitch),
        "ratio_peak_u": list(study.ratio_peak_u),
        "sweep_seconds": sw.seconds,
    }
    claims = check_claims(study)

    figs = []
    ctx.progress("flutter fuzzy: figures")
    figs.append(ctx.save_figure(ff.fig_kfuzz_surface(ctrl.kfuzz), "flutter_fuzzy_surface",
                                "Kfuzz over the pitch and pitch-rate estimates (tuned)."))
    figs.append(ctx.save_figure(ff.fig_membership(ctrl.diagnostics["fis"]),
                                "flutter_fuzzy_membership", "Tuned membership functions."))
    imq = len(sw.points) - 1
    plant_mq = plant(mq)
    ir = initial_response(closed_loop(plant_mq, red_law.linear_at(mq, plant_mq)),
                          theta0_rad=math.radians(1.0), t_final_s=float(sw.t_initial[-1]),
                          dt_s=float(sw.t_initial[1] - sw.t_initial[0]))
    figs.append(ctx.save_figure(
        ff.fig_responses(sw.t_initial, [("fuzzy", sw.y_initial[imq]),
                                        ("reduced (6th order)", ir.y)],
                         "1 deg pitch disturbance, Mach 0.77, 225 psf (like the note's Fig. 3)"),
        "flutter_fuzzy_response", "Responses to the 1 deg pitch disturbance at the maximum "
        "dynamic pressure point: fuzzy and reduced-order controllers."))
    sel = [i for i, p in enumerate(sw.points) if p.q_psf in (150.0, 225.0) and p.mach == 0.77]
    figs.append(ctx.save_figure(
        ff.fig_kfuzz_time(sw.t_initial, [(f"M {sw.points[i].mach:g}, {sw.points[i].q_psf:g} psf",
                                          sw.k_initial[i]) for i in sel], ctrl.k_range),
        "flutter_fuzzy_kfuzz_time", "Kfuzz against time after the disturbance."))

    g = TUNED.gains
    body = (
        "<p>Eq. (9) with Kfuzz from the Table 1 rule base (min AND and implication, bounded "
        "sum, centroid) on the engine of <code>gncbench.fuzzy</code>; x2hat and x4hat from a "
        "full-order Luenberger observer on the accelerometer (the lightly damped and unstable "
        "poles of the design plant moved to twice their magnitude with damping ratio 0.5, "
        "the others kept). The note's K1-K4 do not suppress "
        f"flutter on this plant (best frozen-gain largest real part {note_best:.2e} 1/s), so "
        f"K1-K3 were retuned at Mach 0.77, 225 psf only: K1 = {g.k1:.4g} 1/s, K2 = {g.k2:.4g} "
        f"1/s^2, K3 = {g.k3:.4g} s^2, K4 = {g.k4:g}; membership functions by minimising "
        f"J = ISE(pitch) + {RHO_U:g} ISE(command) of the nonlinear 1 deg disturbance response "
        f"subject to frozen-gain decay rates above {STABILITY_MARGIN:g} 1/s (J = "
        f"{TUNED.record['stage_b_objective_s']:.4g} s, seed {TUNED.record['seed']}).</p>"
        "<p>RMS values of the fuzzy controller are from a seeded 10 s nonlinear record in "
        "Dryden turbulence (sigma_w = 1 ft/s); the reduced controller's are the exact "
        "stationary values; peaks are from the 2 s disturbance response. Decay ratio: peak "
        "pitch in the last second of a 10 s response over the first second.</p>"
        + html_table(("Mach", "q psf", "fuzzy stable", "frozen max Re 1/s", "decay ratio",
                      "RMS pitch deg", "peak u deg", "reduced stable",
                      "reduced max Re", "reduced RMS pitch", "reduced peak u"), rows)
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
            "spaced output triangles, tuned at the maximum dynamic pressure point only (the "
            "note's are not published).",
            "Nonlinear simulations: classical RK4 at a 1 ms step (the fastest closed-loop "
            "eigenvalues, of the aerodynamic lags, near -790 1/s), compiled, with Kfuzz from "
            "the exact compiled Mamdani kernel at every stage; turbulence as the exact "
            "discrete increments of the Dryden filter added every 2 ms.",
        ],
    )
