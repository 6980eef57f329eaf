"""The tether section of the reproduction report.

Reproduces the note's Figs. 2 and 3 (deployment 1 -> 10 and retrieval 1 -> 0.1 in one
orbit), checks the note's claims with measured verdicts, compares with the fixed-duration
optimum and a classical tension law, and draws the design map. Every number printed in the
HTML is read from the section's ``results`` dictionary.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ..claims import Claim
from ..tether import (
    TensionLaw,
    design_map,
    fixed_duration_optimum,
    resimulate,
    simulate_law,
    solve_geodesic,
)
from . import figures_tether as figs
from .build import ReportContext, Section, html_table

__all__ = ["ASSUMPTIONS", "MODEL", "NOTE", "build"]

NOTE = "Tether note"
"""Source prefix of this section's claims (the note; the section is added per claim)."""
MODEL = ("the note's own model: the planar space pendulum on a circular orbit with its "
         "equations of motion and canonical equations re-derived symbolically, solved "
         "by spectral collocation and checked by re-integrating the libration equation.")
"""Where this section's numbers come from (the report's "How to read this report")."""
SYMMETRY_TOL: float = 1e-8
"""Largest deviation (in units of the longest length) accepted as 'symmetric'."""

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


def _paths(res: Any) -> tuple[np.ndarray, np.ndarray]:
    longest = max(res.problem.l0, res.problem.lf)
    s = np.linspace(0.0, 1.0, 401)
    y = res.at(s)
    return y[2] * np.cos(y[0]) / longest, y[2] * np.sin(y[0]) / longest


def build(ctx: ReportContext) -> Section:
    """Build the tether section (``ctx.quick``: a 4 x 4 design map instead of 10 x 10).

    Parameters
    ----------
    ctx : ReportContext
        Output folder, ``quick`` setting and progress hook.

    Returns
    -------
    Section
        The ``tether`` section: its HTML, figures, results and claims.
    """
    t0 = time.perf_counter()
    ctx.progress("tether: geodesics")
    dep = solve_geodesic(1.0, 10.0, 1.0)
    ret = solve_geodesic(1.0, 0.1, 1.0)
    dep_opt = fixed_duration_optimum(dep)
    ret_opt = fixed_duration_optimum(ret)
    sims = {k: resimulate(r) for k, r in (("deployment", dep), ("retrieval", ret),
                                          ("deployment_fixed_duration", dep_opt),
                                          ("retrieval_fixed_duration", ret_opt))}

    # symmetry about the local vertical (lengths / longest length, retrieval reversed in time)
    xd, yd = _paths(dep)
    xr, yr = _paths(ret)
    sym_x = float(np.max(np.abs(xr - xd[::-1])))
    sym_y = float(np.max(np.abs(yr + yd[::-1])))
    ends = [abs(v) for r in (dep, ret) for v in (r.at(0.0)[0], r.at(0.0)[1], r.at(1.0)[0],
                                                 r.at(1.0)[1])]
    straight = float(np.max(np.abs(yd)))  # distance from the straight segment on the vertical

    ctx.progress("tether: tension law")
    law_d = simulate_law(TensionLaw(1.0, 10.0, 1.0))
    law_r = simulate_law(TensionLaw(1.0, 0.1, 1.0))

    ctx.progress("tether: design map")
    n = 4 if ctx.quick else 10
    dm = design_map(np.linspace(2.0, 20.0, n), np.linspace(0.5, 3.0, n))
    # below the note's range: where the tension goes negative during the manoeuvre
    n_s = 3 if ctx.quick else 5
    dms = design_map(np.linspace(2.0, 20.0, n_s), np.linspace(0.2, 0.5, n_s))

    def traj_row(r: Any, sim: Any) -> dict[str, Any]:
        return {
            "l0": r.problem.l0, "lf": r.problem.lf, "orbits": r.problem.orbits,
            "formulation": r.diagnostics.formulation, "tau_f": r.tau_f, "t_f": r.t_f, "J": r.J,
            "path_length": r.path_length,
            "path_length_sq_over_2tf": r.path_length**2 / (2.0 * r.t_f),
            "hamiltonian": r.hamiltonian, "p_t": r.p_t,
            "max_abs_theta_deg": math.degrees(r.max_abs_theta),
            "tension_min": r.tension_min, "tension_max": r.tension_max,
            "l_dot_initial": float(r.l_dot[0]), "l_dot_final": float(r.l_dot[-1]),
            "impulse_initial": r.impulse_initial, "impulse_final": r.impulse_final,
            "resim_theta_end_deg": math.degrees(sim.theta_end),
            "resim_theta_rate_end": sim.theta_dot_end,
            "resim_J": sim.J,
            "nodes": r.diagnostics.nodes, "max_rel_residual": r.diagnostics.max_rel_residual,
            "solve_seconds": r.diagnostics.seconds,
        }

    results: dict[str, Any] = {
        "deployment": traj_row(dep, sims["deployment"]),
        "retrieval": traj_row(ret, sims["retrieval"]),
        "deployment_fixed_duration": traj_row(dep_opt, sims["deployment_fixed_duration"]),
        "retrieval_fixed_duration": traj_row(ret_opt, sims["retrieval_fixed_duration"]),
        "symmetry": {"max_dx": sym_x, "max_dy": sym_y, "max_end_state": max(ends),
                     "max_abs_y_over_longest": straight},
        "fixed_duration_J_reduction": 1.0 - dep_opt.J / dep.J,
        "law": {
            k: {"theta_end_deg": v.theta_end_deg, "theta_dot_end": v.theta_dot_end,
                "length_error": v.length_error, "max_abs_theta_deg": v.max_abs_theta_deg,
                "tension_min": v.tension_min, "tension_max": v.tension_max, "J": v.J}
            for k, v in (("deployment", law_d), ("retrieval", law_r))
        },
        "design_map": {
            "ratios": dm.ratios, "orbits": dm.orbits, "J": dm.J,
            "max_abs_theta_deg": dm.max_abs_theta_deg, "tension_min": dm.tension_min,
            "negative_tension": dm.negative_tension, "impulsive_push": dm.impulsive_push,
            "impulse_initial": dm.impulse_initial,
            "n_impulsive_push": int(dm.impulsive_push.sum()),
            "converged": dm.converged, "seconds": dm.seconds,
            "n_converged": int(dm.converged.sum()), "n_points": int(dm.converged.size),
            "n_negative_tension": int(dm.negative_tension.sum()),
            "tension_min_overall": float(np.nanmin(dm.tension_min)),
            "max_abs_theta_deg_max": float(np.nanmax(dm.max_abs_theta_deg)),
        },
        "design_map_short": {
            "ratios": dms.ratios, "orbits": dms.orbits, "tension_min": dms.tension_min,
            "negative_tension": dms.negative_tension, "converged": dms.converged,
            "J": dms.J, "max_abs_theta_deg": dms.max_abs_theta_deg, "seconds": dms.seconds,
            "n_points": int(dms.converged.size), "n_converged": int(dms.converged.sum()),
            "n_negative_tension": int(dms.negative_tension.sum()),
            "longest_negative_orbits": float(np.max(np.where(dms.negative_tension,
                                                             dms.orbits[None, :], 0.0))),
            "shortest_all_positive_orbits": min(
                (float(o) for j, o in enumerate(dms.orbits)
                 if bool(np.all(~dms.negative_tension[:, j] & dms.converged[:, j]))),
                default=None),
        },
    }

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
                   claims=_claims(results), assumptions=list(ASSUMPTIONS), model=MODEL)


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


def _claims(r: dict[str, Any]) -> list[Claim]:
    sym = r["symmetry"]
    dep, opt = r["deployment"], r["deployment_fixed_duration"]
    ret = r["retrieval"]
    sym_ok = max(sym["max_dx"], sym["max_dy"]) < SYMMETRY_TOL
    claims = [
        Claim(f"{NOTE}, Sec. V, Fig. 3", "Deployment and retrieval trajectories are "
              "symmetric about the local vertical.", "holds" if sym_ok else "fails",
              f"retrieval 1 -> 0.1 equals the deployment 1 -> 10 reversed in time with "
              f"theta -> -theta, lengths / longest: max |dX| = {sym['max_dx']:.1e}, "
              f"max |dY| = {sym['max_dy']:.1e}; J_ret = J_dep / 100 "
              f"({ret['J']:.8g} vs {dep['J']:.8g})."),
        Claim(f"{NOTE}, Sec. V, Fig. 2", "The path is a smooth closed curve through the "
              "origin of the phase plane.", "holds" if sym["max_end_state"] < 1e-9 else "fails",
              f"q and q' at both ends within {sym['max_end_state']:.1e} of 0; the path is a "
              f"polynomial in tau (smooth); re-simulated Eq. (1b) ends at theta = "
              f"{dep['resim_theta_end_deg']:.1e} deg."),
        Claim(f"{NOTE}, Sec. V", "The trajectory is a straight line (geodesic) connecting "
              "the initial and final positions.", "partly",
              f"it is an extremal of the metric J subject to Eq. (5), not a straight line in "
              f"the orbital plane: the deployment swings out to |Y| = "
              f"{sym['max_abs_y_over_longest']:.3f} x lf and to "
              f"{dep['max_abs_theta_deg']:.2f} deg of libration."),
        Claim(f"{NOTE}, Sec. IV, Eq. (6)", "The performance index J, Eq. (6), is the "
              "length of the trajectory in the orbital plane.", "partly",
              f"J = 1/2 int |v|^2 dt* is the energy form of the path, not its length: the "
              f"deployment's path is {dep['path_length']:.5g} l0 long (the radial segment is 9 "
              f"l0), and length^2 / (2 t*_f) = {dep['path_length_sq_over_2tf']:.5g} < J = "
              f"{dep['J']:.5g} (equal only at constant speed); minimising J at fixed duration "
              f"also shortens the path (fixed-duration optimum: {opt['path_length']:.5g} l0)."),
        Claim(f"{NOTE}, Secs. I and IV", "Choosing tau_f so that t*(tau_f) = t*_f gives "
              "the optimal trajectory under the constraint on the final real time.", "fails",
              f"the true fixed-duration optimum (costate of t*, H* = 0) has J = "
              f"{opt['J']:.6g} vs the note's {dep['J']:.6g} "
              f"({100 * r['fixed_duration_J_reduction']:.1f} % lower); the note's H* = "
              f"{dep['hamiltonian']:.4g} is not 0."),
        Claim(f"{NOTE}, Sec. I", "The geodesic is a natural deployment/retrieval path "
              "when only the tether length is controlled.", "partly",
              f"the tension stays positive during the manoeuvre (min {dep['tension_min']:.4g}"
              f" deployment, {ret['tension_min']:.4g} retrieval), but l_dot jumps at the ends "
              f"(free in the note's boundary conditions): deployment starts with l_dot = "
              f"{dep['l_dot_initial']:.4g} (push impulse {dep['impulse_initial']:.4g}), "
              f"retrieval ends with l_dot = {ret['l_dot_final']:.4g} (push impulse "
              f"{ret['impulse_final']:.4g}); a tether cannot push."),
    ]
    return claims
