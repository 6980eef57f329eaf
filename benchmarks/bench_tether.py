"""Speed of the geodesic solver against the plain SciPy route, and of the design map.

Run from the repository root::

    PYTHONPATH=src python benchmarks/bench_tether.py [--repeat N] [--json]

The plain route is what a user would write: ``scipy.integrate.solve_bvp`` on the same
boundary-value problem (canonical equations with t* as a state and tau_f as an unknown
parameter), finite-difference Jacobians (no ``fun_jac``/``bc_jac``), a straight-line initial
guess on 10 nodes, ``tol = 1e-8``.

Headline (solver against solver): ``solve_geodesic(initial_guess="cold")`` on the note's
deployment, from a straight-line guess that encodes nothing of the solution (no packaged
data is read), same tolerance definition (relative residual of the differential equations).
Reported separately and labelled as such:

* the default call ``solve_geodesic()`` on the note's problem: its guess is the packaged seed,
  which already satisfies the collocation equations (0 Newton iterations): a verified warm
  start (the residual test is still run), not a solver speed;
* the default call on a problem that is not the seed (ratio 7, 1.3 orbits), against the plain
  route on that problem.

The plain route is timed twice: with the default BLAS threads (as a user runs it) and with one
BLAS thread; gncbench's solves run with one BLAS thread (``gncbench._blas.blas_threads``, set
by this script as the owner of the process, as the ``gncbench`` command line does). The
headline ratio is against the faster of the two plain routes, since on a shared 2-core
machine BLAS threads can make SciPy slower.

All timings are taken in one run, interleaved, so load changes hit every route. Accuracy: J and
tau_f against a tol = 1e-10 solution and against the plain SciPy solution, and the end
libration of a re-simulation of Eq. (1b). Timings are wall-clock medians; on a loaded machine
they are pessimistic, and the load average is printed with them.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time

import numpy as np
from scipy.integrate import simpson, solve_bvp

from gncbench._blas import blas_threads
from gncbench.tether import design_map, resimulate, solve_geodesic
from gncbench.tether.hamiltonian import canonical_rhs

L0, LF, T_F, TOL = 1.0, 10.0, 2.0 * math.pi, 1e-8
OTHER = (7.0, 1.3)
"""A problem that is not the packaged seed: ratio 7 in 1.3 orbits."""
SETTLE_S = 0.3
"""Pause after a multi-threaded SciPy run: OpenBLAS worker threads keep spinning for a while
after a call and, on this 2-core machine, slowed the next timed route (measured)."""


def plain_scipy(lf: float = LF, t_f: float = T_F) -> tuple[float, float, int]:
    """The plain route; returns (J, tau_f, nodes)."""
    def fun(s, y, par):
        return par[0] * canonical_rhs(y)

    def bc(ya, yb, par):
        return np.array([ya[0], ya[1], ya[2] - L0, ya[3], yb[0], yb[1], yb[2] - lf,
                         yb[3] - t_f])

    s = np.linspace(0.0, 1.0, 10)
    y = np.zeros((7, s.size))
    y[2] = L0 + (lf - L0) * s
    y[3] = t_f * s
    sol = solve_bvp(fun, bc, s, y, p=[t_f / (0.5 * (L0 + lf))], tol=TOL, max_nodes=100_000)
    if sol.status != 0:
        raise RuntimeError(sol.message)
    xs = np.linspace(0.0, 1.0, 20001)
    ys = sol.sol(xs)
    a = ys[6] - 2 * ys[5] - ys[5] * ys[1] / ys[2]
    j = 0.5 * sol.p[0] * simpson(ys[2] * (a**2 + ys[1] ** 2), x=xs)
    return float(j), float(sol.p[0]), int(sol.x.size)


def timed(f, n):
    out, ts = None, []
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        ts.append(time.perf_counter() - t0)
    return out, ts


def _rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=7, help="plain-route repetitions")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    load_before = os.getloadavg()
    r_o, o_o = OTHER
    ref = solve_geodesic(L0, LF, 1.0, tol=1e-10, initial_guess="cold")
    ref_o = solve_geodesic(L0, r_o, o_o, tol=1e-10, initial_guess="cold")
    solve_geodesic()  # warm the imports and the operator caches
    solve_geodesic(L0, r_o, o_o)

    def cold():
        return solve_geodesic(initial_guess="cold")

    def other():
        return solve_geodesic(L0, r_o, o_o)

    t = {k: [] for k in ("plain", "plain1", "cold", "warm", "plain_o", "plain1_o", "other")}
    t_o = 2.0 * math.pi * o_o
    for _ in range(args.repeat):  # interleaved, so load changes hit every route
        # the plain route as a user runs it (default BLAS threads) ...
        (j_plain, tau_plain, nodes_plain), ts = timed(plain_scipy, 1)
        t["plain"] += ts
        time.sleep(SETTLE_S)
        # ... and with one BLAS thread, as gncbench's solves run here
        with blas_threads():
            plain1, ts = timed(plain_scipy, 1)
            t["plain1"] += ts
            ours_cold, ts = timed(cold, 5)
            t["cold"] += ts
            ours_warm, ts = timed(solve_geodesic, 5)
            t["warm"] += ts
        (j_plain_o, tau_plain_o, nodes_plain_o), ts = timed(lambda: plain_scipy(r_o, t_o), 1)
        t["plain_o"] += ts
        time.sleep(SETTLE_S)
        with blas_threads():
            plain1_o, ts = timed(lambda: plain_scipy(r_o, t_o), 1)
            t["plain1_o"] += ts
            ours_o, ts = timed(other, 5)
            t["other"] += ts
    maps = []
    dm = None
    with blas_threads():
        for _ in range(3):
            t0 = time.perf_counter()
            dm = design_map()
            maps.append(time.perf_counter() - t0)
    sim = resimulate(ours_cold)
    sim_warm = resimulate(ours_warm)
    med = {k: statistics.median(v) for k, v in t.items()}
    # the honest ratio is against the faster of the two plain routes (on a shared 2-core
    # machine the default BLAS threads can make SciPy slower, which is no merit of gncbench)
    best_plain = min(med["plain"], med["plain1"])
    best_plain_o = min(med["plain_o"], med["plain1_o"])
    res = {
        "plain_scipy_median_s": med["plain"],
        "plain_scipy_nodes": nodes_plain,
        "plain_scipy_J_rel_error": _rel(j_plain, ref.J),
        "plain_scipy_tau_f_rel_error": _rel(tau_plain, ref.tau_f),
        "cold_median_s": med["cold"],
        "cold_nodes": ours_cold.diagnostics.nodes,
        "cold_degrees": list(ours_cold.diagnostics.degrees),
        "cold_guess": ours_cold.diagnostics.guess,
        "cold_newton_iterations": ours_cold.diagnostics.newton_iterations,
        "cold_J_rel_error": _rel(ours_cold.J, ref.J),
        "cold_tau_f_rel_error": _rel(ours_cold.tau_f, ref.tau_f),
        "cold_vs_plain_J_rel_diff": _rel(ours_cold.J, j_plain),
        "cold_vs_plain_tau_f_rel_diff": _rel(ours_cold.tau_f, tau_plain),
        "cold_resim_theta_end": sim.theta_end,
        "cold_resim_theta_dot_end": sim.theta_dot_end,
        "plain_scipy_1thread_J_rel_error": _rel(plain1[0], ref.J),
        "plain_scipy_1thread_median_s": med["plain1"],
        "speedup_cold_start": med["plain"] / med["cold"],
        "speedup_cold_start_vs_1thread": med["plain1"] / med["cold"],
        "speedup_cold_start_vs_faster_plain": best_plain / med["cold"],
        "warm_seed_median_s": med["warm"],
        "warm_seed_guess": ours_warm.diagnostics.guess,
        "warm_seed_newton_iterations": ours_warm.diagnostics.newton_iterations,
        "warm_seed_J_rel_error": _rel(ours_warm.J, ref.J),
        "warm_seed_tau_f_rel_error": _rel(ours_warm.tau_f, ref.tau_f),
        "warm_seed_vs_plain_J_rel_diff": _rel(ours_warm.J, j_plain),
        "warm_seed_vs_plain_tau_f_rel_diff": _rel(ours_warm.tau_f, tau_plain),
        "warm_seed_resim_theta_end": sim_warm.theta_end,
        "warm_seed_resim_theta_dot_end": sim_warm.theta_dot_end,
        "speedup_warm_seed": best_plain / med["warm"],
        "other_problem": {"ratio": r_o, "orbits": o_o},
        "other_plain_scipy_median_s": med["plain_o"],
        "other_plain_scipy_nodes": nodes_plain_o,
        "other_plain_scipy_J_rel_error": _rel(j_plain_o, ref_o.J),
        "other_plain_scipy_tau_f_rel_error": _rel(tau_plain_o, ref_o.tau_f),
        "other_median_s": med["other"],
        "other_guess": ours_o.diagnostics.guess,
        "other_degrees": list(ours_o.diagnostics.degrees),
        "other_newton_iterations": ours_o.diagnostics.newton_iterations,
        "other_J_rel_error": _rel(ours_o.J, ref_o.J),
        "other_tau_f_rel_error": _rel(ours_o.tau_f, ref_o.tau_f),
        "other_plain_scipy_1thread_median_s": med["plain1_o"],
        "other_plain_scipy_1thread_J_rel_error": _rel(plain1_o[0], ref_o.J),
        "other_vs_plain_J_rel_diff": _rel(ours_o.J, j_plain_o),
        "speedup_other_default": med["plain_o"] / med["other"],
        "speedup_other_default_vs_1thread": med["plain1_o"] / med["other"],
        "speedup_other_default_vs_faster_plain": best_plain_o / med["other"],
        "design_map_10x10_s": maps,
        "design_map_converged": int(dm.converged.sum()),
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "cpu_count": os.cpu_count(),
    }
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    ms = 1e3
    print(f"load average before/after: {load_before} / {res['load_average_after']}")
    print("note's deployment (ratio 10, 1 orbit), tol 1e-8:")
    print(f"  plain SciPy solve_bvp (FD Jacobians, line guess), default BLAS threads: median "
          f"{ms * med['plain']:.1f} ms, {nodes_plain} nodes, "
          f"J rel. err {res['plain_scipy_J_rel_error']:.1e}, "
          f"tau_f rel. err {res['plain_scipy_tau_f_rel_error']:.1e}")
    print(f"  plain SciPy, one BLAS thread: median {ms * med['plain1']:.1f} ms, "
          f"J rel. err {res['plain_scipy_1thread_J_rel_error']:.1e}")
    print(f"  gncbench COLD start (initial_guess='cold'): median {ms * med['cold']:.2f} ms, "
          f"degrees {res['cold_degrees']}, {res['cold_newton_iterations']} Newton its, "
          f"J rel. err {res['cold_J_rel_error']:.1e}, "
          f"tau_f rel. err {res['cold_tau_f_rel_error']:.1e}; against plain SciPy: J "
          f"{res['cold_vs_plain_J_rel_diff']:.1e}, tau_f {res['cold_vs_plain_tau_f_rel_diff']:.1e};"
          f" re-simulated end theta {sim.theta_end:.1e}, theta_dot {sim.theta_dot_end:.1e}")
    print(f"  HEADLINE cold-start speed-up against the faster plain route: "
          f"{res['speedup_cold_start_vs_faster_plain']:.1f}x (default threads "
          f"{res['speedup_cold_start']:.1f}x, one thread "
          f"{res['speedup_cold_start_vs_1thread']:.1f}x)")
    print(f"  default solve_geodesic() = VERIFIED WARM START from the packaged seed: median "
          f"{ms * med['warm']:.2f} ms ({res['warm_seed_newton_iterations']} Newton its), "
          f"{res['speedup_warm_seed']:.0f}x (a verified cache hit, not a solver speed); against "
          f"plain SciPy: J {res['warm_seed_vs_plain_J_rel_diff']:.1e}, tau_f "
          f"{res['warm_seed_vs_plain_tau_f_rel_diff']:.1e}; re-simulated end theta "
          f"{sim_warm.theta_end:.1e}")
    print(f"non-seed problem (ratio {r_o:g}, {o_o:g} orbits), tol 1e-8:")
    print(f"  plain SciPy, default threads: median {ms * med['plain_o']:.1f} ms, "
          f"{nodes_plain_o} nodes, J rel. err {res['other_plain_scipy_J_rel_error']:.1e}, "
          f"tau_f rel. err {res['other_plain_scipy_tau_f_rel_error']:.1e}; one thread: "
          f"{ms * med['plain1_o']:.1f} ms")
    print(f"  gncbench default (guess {res['other_guess']}): median {ms * med['other']:.2f} ms, "
          f"degrees {res['other_degrees']}, J rel. err {res['other_J_rel_error']:.1e}, "
          f"tau_f rel. err {res['other_tau_f_rel_error']:.1e}")
    print(f"  speed-up against the faster plain route: "
          f"{res['speedup_other_default_vs_faster_plain']:.1f}x (default threads "
          f"{res['speedup_other_default']:.1f}x, one thread "
          f"{res['speedup_other_default_vs_1thread']:.1f}x)")
    print(f"design map 10 x 10: {', '.join(f'{x:.2f}' for x in maps)} s, "
          f"{res['design_map_converged']}/100 converged")
    return 0


if __name__ == "__main__":
    sys.exit(main())
