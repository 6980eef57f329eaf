"""The tether section of the reproduction report.

Reproduces the note's Figs. 2 and 3 (deployment 1 -> 10 and retrieval 1 -> 0.1 in one
orbit), checks the note's claims with measured verdicts, compares with the fixed-duration
optimum and a classical tension law, and draws the design map. Every number printed in the
HTML is read from the section's ``results`` dictionary.
"""

from __future__ import annotations

import time
from typing import Any

from ..tether.study import NOTE, run_study
from . import figures_tether as figs
from .build import ReportContext, Section, html_table

__all__ = ["ASSUMPTIONS", "MODEL", "NOTE", "build"]

MODEL = ("the note's own model: the planar space pendulum on a circular orbit with its "
         "equations of motion and canonical equations re-derived symbolically, solved "
         "by spectral collocation and checked by re-integrating the libration equation.")
"""Where this section's numbers come from (the report's "How to read this report")."""

ASSUMPTIONS: tuple[str, ...] = (
    "Tether: planar space pendulum, point subsatellite on a massless rigid tether; only the "
    "in-plane libration is modelled (note, Sec. II).",
    "Mother ship: its centre of mass stays on a circular orbit of constant rate Omega, i.e. it "
    "is much heavier than the subsatellite (note, Sec. II).",
    "Gravity: first-order gravity gradient of Hill/Clohessy-Wiltshire, coefficient 3 Omega^2 "
    "(GRAVITY_GRADIENT in tether/dynamics.py); no drag, no J2, no tether flexibility.",
    "Eqs. (1a)/(1b) are used as derived from the orbit-frame Lagrangian; they agree with the "
    "print. The canonical equations are the derived ones: the printed (8) and (10b) contain "
    "misprints (docs/tether.md).",
    "Boundary conditions fix l, theta and theta_dot at both ends, as in the note; l_dot is "
    "free, so the geodesic jumps from and to rest in l_dot; the tension impulses these jumps "
    "need are reported, not modelled.",
    "Tension law for comparison: Rupp-type length/rate feedback around 3 Omega^2 l with an "
    "exponential length profile; gains (omega_n = 3 Omega, critical damping) chosen here, not "
    "from a source (tether/laws.py).",
)


def _fmt(x: float, digits: int = 6) -> str:
    return f"{x:.{digits}g}"


def build(ctx: ReportContext) -> Section:
    """Build the tether section (``ctx.quick``: a 4 x 4 design map instead of 10 x 10).

    Parameters
    ----------
    ctx : ReportContext
        Output folder, ``quick`` setting and progress hook.

    Returns
    -------
    Section
        The section's HTML, figures, results and the claims judged by
        :func:`gncbench.tether.study.run_study`.
    """
    t0 = time.perf_counter()
    study = run_study(quick=ctx.quick, progress=ctx.progress)
    results = study.results
    dep, ret = study.trajectories["deployment"], study.trajectories["retrieval"]
    dep_opt = study.trajectories["deployment_fixed_duration"]
    law_d = study.laws["deployment"]
    dm, dms = study.design_map, study.design_map_short
    n, n_s = len(dm.ratios), len(dms.ratios)
    ctx.progress("tether: figures")
    figures = [
        ctx.save_figure(figs.phase_plane([dep, ret, dep_opt]), "tether_phase_plane",
                        "Phase plane of tether rotation (note Fig. 2): deployment 1 -> 10 "
                        "(solid), retrieval 1 -> 0.1 (dashed), fixed-duration optimum (dotted)."),
        ctx.save_figure(figs.orbital_plane([dep, ret]), "tether_orbital_plane",
                        "Orbital X-Y plane (note Fig. 3), lengths / longest length: the "
                        "retrieval mirrors the deployment about the local vertical."),
        ctx.save_figure(figs.histories([dep, ret, dep_opt]), "tether_histories",
                        "Length, libration and tension T/(m Omega^2 l_longest) against t*."),
        ctx.save_figure(figs.law_comparison(dep, law_d), "tether_law_comparison",
                        "Geodesic vs Rupp-type tension law on the full Eqs. (1), deployment."),
        ctx.save_figure(figs.design_map_figure(dm), "tether_design_map",
                        f"Design map ({n} x {n}) of geodesic deployments: J, peak libration, "
                        "minimum tension during the manoeuvre (red marks: tension < 0) and the "
                        "tension impulse needed at the start (negative: a push)."),
        ctx.save_figure(figs.design_map_figure(dms), "tether_design_map_short",
                        f"Short manoeuvres ({n_s} x {n_s}, 0.2-0.5 orbits): the tension goes "
                        "negative during the manoeuvre (red) below about a quarter orbit."),
    ]
    results["section_seconds"] = time.perf_counter() - t0
    return Section(key="tether", title="Tethered subsatellite: geodesic deployment/retrieval",
                   html=_html(results), figures=figures, results=results,
                   claims=study.claims, assumptions=list(ASSUMPTIONS), model=MODEL)


def _html(r: dict[str, Any]) -> str:
    cases = (("deployment", "deployment 1 -> 10 (note)"),
             ("retrieval", "retrieval 1 -> 0.1 (note)"),
             ("deployment_fixed_duration", "deployment, fixed-duration optimum"),
             ("retrieval_fixed_duration", "retrieval, fixed-duration optimum"))
    # Two tables, each narrow enough for the page: the solution, then its loads.
    rows = []
    for key, label in cases:
        d = r[key]
        rows.append((label, _fmt(d["tau_f"], 8), _fmt(d["t_f"], 10), _fmt(d["J"], 8),
                     _fmt(d["hamiltonian"], 5), f"{d['resim_theta_end_deg']:.2e}", d["nodes"]))
    t1 = html_table(("case", "tau_f", "t*_f", "J", "H*", "re-sim theta(t_f) [deg]", "nodes"),
                    rows)
    rows = []
    for key, label in cases:
        d = r[key]
        rows.append((label, _fmt(d["max_abs_theta_deg"], 5), _fmt(d["tension_min"], 5),
                     _fmt(d["tension_max"], 5), _fmt(d["impulse_initial"], 5),
                     _fmt(d["impulse_final"], 5)))
    t1 += html_table(("case", "peak |theta| [deg]", "T min", "T max", "impulse at start",
                      "impulse at end"), rows)
    law = r["law"]
    rows2 = []
    for key in ("deployment", "retrieval"):
        g, w = r[key], law[key]
        rows2.append((f"{key}: geodesic", f"{g['resim_theta_end_deg']:.2e}", "0",
                      _fmt(g["max_abs_theta_deg"], 5), _fmt(g["tension_min"], 5),
                      _fmt(g["J"], 6)))
        rows2.append((f"{key}: Rupp-type law", _fmt(w["theta_end_deg"], 5),
                      _fmt(w["length_error"], 5), _fmt(w["max_abs_theta_deg"], 5),
                      _fmt(w["tension_min"], 5), _fmt(w["J"], 6)))
    t2 = html_table(("case", "theta(t_f) [deg]", "l(t_f) - lf", "peak |theta| [deg]",
                     "T min", "J"), rows2)
    tumbling = [k for k in ("deployment", "retrieval") if law[k]["max_abs_theta_deg"] > 90.0]
    if tumbling:
        t2 += (f"<p>Under the tension law the {' and '.join(tumbling)} tumbles (libration beyond "
               "90 deg): libration is not fed back, and retrieval is the unstable direction.</p>")
    dm = r["design_map"]
    sym = r["symmetry"]
    return (
        "<p>Tension is T/(m Omega^2 l_ref) with l_ref = l0 = 1; impulses are the integrals of "
        "the tension over the instantaneous jumps of l_dot at the ends (negative = push). "
        "Re-sim: Eq. (1b) re-integrated in real time with the solution's l(t*).</p>"
        + t1
        + f"<p>Symmetry: largest |X_ret - X_dep| = {sym['max_dx']:.1e}, |Y_ret + Y_dep| = "
        f"{sym['max_dy']:.1e} (lengths / longest). The fixed-duration optimum lowers J by "
        f"{100 * r['fixed_duration_J_reduction']:.2f} %.</p>"
        "<h3>Classical tension law on the full Eqs. (1)</h3>" + t2
        + f"<h3>Design map</h3><p>{dm['n_converged']} of {dm['n_points']} points converged in "
        f"{dm['seconds']:.2f} s; {dm['n_negative_tension']} with negative tension during the "
        f"manoeuvre (overall minimum {dm['tension_min_overall']:.4g}); "
        f"{dm['n_impulsive_push']} need a push impulse at an end; peak libration up to "
        f"{dm['max_abs_theta_deg_max']:.4g} deg.</p>"
        + _short_html(r["design_map_short"])
    )


def _short_html(d: dict[str, Any]) -> str:
    rows = [(f"{o:.3g}", *(_fmt(d["tension_min"][i][j], 5) for i in range(len(d["ratios"]))))
            for j, o in enumerate(d["orbits"])]
    table = html_table(("orbits \\ ratio", *(f"{x:.3g}" for x in d["ratios"])), rows)
    return (
        f"<p>Shorter manoeuvres (0.2-0.5 orbits, {d['n_converged']} of {d['n_points']} "
        f"converged): minimum tension T/(m Omega^2 l0) during the manoeuvre below; "
        f"{d['n_negative_tension']} points are negative (longest negative duration "
        f"{d['longest_negative_orbits']:.3g} orbits; shortest duration with positive "
        f"tension at every ratio: {d['shortest_all_positive_orbits']}).</p>" + table
    )
