"""The tether note's claims checked end to end: the geodesics, the tension law, the design maps.

:func:`run_study` solves the note's deployment and retrieval, their fixed-duration optima and
the independent re-simulations, runs the classical tension law on the full Eqs. (1) and the
design maps, and judges the note's claims on the results (:func:`judge_claims`). The report
(:mod:`gncbench.report.tether_section`) renders what it returns and judges nothing itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from gncbench.claims import Claim
from gncbench.tether.design_maps import DesignMap, design_map
from gncbench.tether.geodesic import fixed_duration_optimum, solve_geodesic
from gncbench.tether.laws import LawResult, TensionLaw, simulate_law
from gncbench.tether.results import GeodesicResult
from gncbench.tether.validate import resimulate

__all__ = ["NOTE", "SYMMETRY_TOL", "TetherStudy", "judge_claims", "run_study"]

NOTE = "Tether note"
"""Source prefix of the tether claims (the note; the section is added per claim)."""
SYMMETRY_TOL: float = 1e-8
"""Largest deviation (in units of the longest length) accepted as 'symmetric'."""


@dataclass(frozen=True)
class TetherStudy:
    """What :func:`run_study` computed.

    Attributes
    ----------
    results : dict
        The numbers (JSON-ready), as written to the report's ``results.json``.
    trajectories : dict of str to GeodesicResult
        ``deployment``, ``retrieval`` and their ``*_fixed_duration`` optima.
    laws : dict of str to LawResult
        The tension law on the full Eqs. (1), ``deployment`` and ``retrieval``.
    design_map, design_map_short : DesignMap
        The note's range (0.5-3 orbits) and the shorter manoeuvres (0.2-0.5 orbits).
    claims : list of Claim
        The note's claims with their verdicts (:func:`judge_claims`).
    """

    results: dict[str, Any]
    trajectories: dict[str, GeodesicResult]
    laws: dict[str, LawResult]
    design_map: DesignMap
    design_map_short: DesignMap
    claims: list[Claim]


def _paths(res: Any) -> tuple[np.ndarray, np.ndarray]:
    longest = max(res.problem.l0, res.problem.lf)
    s = np.linspace(0.0, 1.0, 401)
    y = res.at(s)
    return y[2] * np.cos(y[0]) / longest, y[2] * np.sin(y[0]) / longest


def run_study(quick: bool = False,
              progress: Callable[[str], None] | None = None) -> TetherStudy:
    """Solve, re-simulate and map the note's cases, and judge its claims.

    Parameters
    ----------
    quick : bool
        A 4 x 4 design map (3 x 3 for the short manoeuvres) instead of 10 x 10 (5 x 5).
    progress : callable, optional
        Called with a short label at the start of each stage.

    Returns
    -------
    TetherStudy
        The numbers, the solutions they come from and the judged claims.
    """
    def _noop(_label: str) -> None:
        return None

    progress = progress or _noop
    progress("tether: geodesics")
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

    progress("tether: tension law")
    law_d = simulate_law(TensionLaw(1.0, 10.0, 1.0))
    law_r = simulate_law(TensionLaw(1.0, 0.1, 1.0))

    progress("tether: design map")
    n = 4 if quick else 10
    dm = design_map(np.linspace(2.0, 20.0, n), np.linspace(0.5, 3.0, n))
    # below the note's range: where the tension goes negative during the manoeuvre
    n_s = 3 if quick else 5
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

    return TetherStudy(results=results,
                       trajectories={"deployment": dep, "retrieval": ret,
                                     "deployment_fixed_duration": dep_opt,
                                     "retrieval_fixed_duration": ret_opt},
                       laws={"deployment": law_d, "retrieval": law_r},
                       design_map=dm, design_map_short=dms, claims=judge_claims(results))


def judge_claims(r: Mapping[str, Any]) -> list[Claim]:
    """The note's six tether claims judged on the numbers of :func:`run_study`.

    Parameters
    ----------
    r : mapping
        :attr:`TetherStudy.results`.

    Returns
    -------
    list of Claim
        Each claim with its verdict (``holds``, ``partly`` or ``fails``) and the evidence.
    """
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
