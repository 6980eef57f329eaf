"""Speed of the fuzzy engine on the 25-rule Table 1 system, against scikit-fuzzy and simpful.

Run from the repository root (all numbers from the same run)::

    PYTHONPATH=src python benchmarks/bench_fuzzy.py [--json]

Measured: the compiled kernel inside a Numba-compiled loop (the closed-loop simulation case),
the Python-level scalar call, the compiled batch, the NumPy batch path, scikit-fuzzy's control
API (max aggregation: it has no bounded sum) and simpful (with a bounded-sum aggregation
function). Each timing is the best of ``--repeat`` runs. The ratios compare per-evaluation
times. The reference libraries' outputs are compared with ours on the same inputs.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from gncbench.flutter.controllers.fuzzy.rules import Table1Parameters, table1_system
from gncbench.fuzzy import FuzzySystem, eval_point2_ws, make_workspace

TERMS_IN = ("N", "NS", "Z", "PS", "P")
TERMS_OUT = ("VS", "S", "M", "L", "XL")


CLOCK = {"cpu": time.process_time, "wall": time.perf_counter}


def _best(fn, repeat, clock="cpu"):
    """Best of ``repeat`` runs, in seconds of CPU time (default) or wall time.

    CPU time of this (single-threaded) process is the primary measure because the benchmark
    machine is shared; wall time is reported alongside it.
    """
    tick = CLOCK[clock]
    best = np.inf
    for _ in range(repeat):
        t = tick()
        fn()
        best = min(best, tick() - t)
    return best


def _loop_kernel():
    import numba

    @numba.njit(cache=False)
    def loop(n, a2, a4, idata, fdata):
        fws, iws = make_workspace(idata)
        s = 0.0
        for i in range(n):
            # a trajectory sweeping the whole input square (like a decaying oscillation)
            s += eval_point2_ws(a2 * np.sin(0.0013 * i), a4 * np.cos(0.0017 * i), idata, fdata,
                                fws, iws)
        return s

    return loop


def _skfuzzy_sim(p: Table1Parameters, n_universe: int):
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    def inp(name, s, lg, mx):
        u = np.linspace(-mx, mx, n_universe)
        a = ctrl.Antecedent(u, name)
        a["N"] = fuzz.trapmf(u, [-3 * mx, -2 * mx, -lg, -s])
        a["NS"] = fuzz.trimf(u, [-lg, -s, 0])
        a["Z"] = fuzz.trimf(u, [-s, 0, s])
        a["PS"] = fuzz.trimf(u, [0, s, lg])
        a["P"] = fuzz.trapmf(u, [s, lg, 2 * mx, 3 * mx])
        return a

    x2 = inp("x2hat", p.x2_small, p.x2_large, p.x2_max)
    x4 = inp("x4hat", p.x4_small, p.x4_large, p.x4_max)
    k = p.k_centres
    uk = np.linspace(k[0], k[4], n_universe)
    kf = ctrl.Consequent(uk, "kfuzz", defuzzify_method="centroid")
    feet = (2 * k[0] - k[1], *k, 2 * k[4] - k[3])
    for i, t in enumerate(TERMS_OUT):
        kf[t] = fuzz.trimf(uk, [feet[i], feet[i + 1], feet[i + 2]])
    fis = table1_system(p)
    rules = [ctrl.Rule(x2[r.antecedent.items[0].term] & x4[r.antecedent.items[1].term],
                       kf[r.consequents[0][1]]) for r in fis.rules]
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


def _simpful(p: Table1Parameters):
    import simpful

    fs = simpful.FuzzySystem(show_banner=False)
    for var, s, lg, mx in (("x2hat", p.x2_small, p.x2_large, p.x2_max),
                           ("x4hat", p.x4_small, p.x4_large, p.x4_max)):
        sets = [simpful.TrapezoidFuzzySet(-3 * mx, -2 * mx, -lg, -s, term="N"),
                simpful.TriangleFuzzySet(-lg, -s, 0.0, term="NS"),
                simpful.TriangleFuzzySet(-s, 0.0, s, term="Z"),
                simpful.TriangleFuzzySet(0.0, s, lg, term="PS"),
                simpful.TrapezoidFuzzySet(s, lg, 2 * mx, 3 * mx, term="P")]
        fs.add_linguistic_variable(var, simpful.LinguisticVariable(
            sets, universe_of_discourse=[-mx, mx]))
    k = p.k_centres
    feet = (2 * k[0] - k[1], *k, 2 * k[4] - k[3])
    fs.add_linguistic_variable("kfuzz", simpful.LinguisticVariable(
        [simpful.TriangleFuzzySet(feet[i], feet[i + 1], feet[i + 2], term=t)
         for i, t in enumerate(TERMS_OUT)], universe_of_discourse=[k[0], k[4]]))
    fis = table1_system(p)
    fs.add_rules([f"IF (x2hat IS {r.antecedent.items[0].term}) AND (x4hat IS "
                  f"{r.antecedent.items[1].term}) THEN (kfuzz IS {r.consequents[0][1]})"
                  for r in fis.rules])
    return fs


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--quick", action="store_true", help="small sizes (a smoke run)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--n-loop", type=int, default=1_000_000)
    ap.add_argument("--n-batch", type=int, default=1_000_000)
    ap.add_argument("--n-ref", type=int, default=40, help="evaluations for skfuzzy/simpful")
    args = ap.parse_args(argv)
    if args.quick:
        args.n_loop, args.n_batch, args.n_ref, args.repeat = 10_000, 10_000, 3, 1

    p = Table1Parameters()
    fis = table1_system(p)
    cs = fis.compile()
    rng = np.random.default_rng(0)
    a2, a4 = 1.2 * p.x2_large, 1.2 * p.x4_large
    xb = rng.uniform(-1, 1, (args.n_batch, 2)) * [a2, a4]
    res: dict[str, float | int | str | bool | None] = {"numba": True}
    if hasattr(os, "getloadavg"):
        res["load_average_1min"] = os.getloadavg()[0]
        res["cpus"] = os.cpu_count()

    t0 = time.perf_counter()
    cs.eval2(0.001, 0.002)
    cs.batch(xb[:10])
    res["first_call_s (compile or load cache)"] = time.perf_counter() - t0

    loop = _loop_kernel()
    if loop is not None:
        loop(10, a2, a4, cs.idata, cs.fdata)
        t = _best(lambda: loop(args.n_loop, a2, a4, cs.idata, cs.fdata), args.repeat)
        res["kernel_in_compiled_loop_us"] = t / args.n_loop * 1e6
        t = _best(lambda: loop(args.n_loop, a2, a4, cs.idata, cs.fdata), args.repeat, "wall")
        res["kernel_in_compiled_loop_us_wall"] = t / args.n_loop * 1e6
    n_py = 20_000
    xs = xb[:n_py]
    t = _best(lambda: [cs.eval2(a, b) for a, b in xs], args.repeat)
    res["python_scalar_eval2_us"] = t / n_py * 1e6
    nb = args.n_batch
    t = _best(lambda: cs.batch(xb[:nb], workers=1), args.repeat)
    res["compiled_batch_1thread_evals_per_s"] = nb / t
    t = _best(lambda: cs.batch(xb[:nb], workers=1), args.repeat, "wall")
    res["compiled_batch_1thread_evals_per_s_wall"] = nb / t
    # default: the batch split over the available CPUs (threads; the kernel releases the GIL)
    t = _best(lambda: cs.batch(xb[:nb]), args.repeat, "wall")
    res["compiled_batch_evals_per_s_wall"] = nb / t
    res["compiled_batch_threads"] = min(len(os.sched_getaffinity(0)), nb)
    nn = min(args.n_batch, 100_000)
    t = _best(lambda: fis.evaluate({"x2hat": xb[:nn, 0], "x4hat": xb[:nn, 1]}), 2)
    res["numpy_batch_evals_per_s"] = nn / t

    xr = xb[:args.n_ref]
    ours_bsum = cs.batch(xr)[:, 0]
    fis_max = FuzzySystem(fis.inputs, fis.outputs, fis.rules, accumulation="max")
    ours_max = fis_max.evaluate({"x2hat": xr[:, 0], "x4hat": xr[:, 1]})["kfuzz"]
    try:
        sim = _skfuzzy_sim(p, 1001)

        def run_sk():
            out = []
            for a, b in xr:
                sim.input["x2hat"] = a
                sim.input["x4hat"] = b
                sim.compute()
                out.append(sim.output["kfuzz"])
            return out

        t = _best(run_sk, 2)
        res["skfuzzy_max_us"] = t / len(xr) * 1e6
        res["skfuzzy_max_abs_diff_vs_ours_max"] = float(np.abs(np.array(run_sk()) - ours_max).max())
    except ImportError:
        res["skfuzzy_max_us"] = None
    try:
        fs = _simpful(p)

        def run_sp():
            out = []
            for a, b in xr:
                fs.set_variable("x2hat", float(a))
                fs.set_variable("x4hat", float(b))
                out.append(fs.Mamdani_inference(
                    ["kfuzz"], aggregation_function=lambda v: min(1.0, sum(v)))["kfuzz"])
            return out

        t = _best(run_sp, 2)
        res["simpful_bsum_us"] = t / len(xr) * 1e6
        res["simpful_abs_diff_vs_ours"] = float(np.abs(np.array(run_sp()) - ours_bsum).max())
    except ImportError:
        res["simpful_bsum_us"] = None
    fast = res.get("kernel_in_compiled_loop_us")
    for key in ("skfuzzy_max_us", "simpful_bsum_us"):
        if res.get(key) and fast:
            res[f"ratio_{key[:-3]}_over_kernel_loop"] = res[key] / fast
        if res.get(key):
            res[f"ratio_{key[:-3]}_over_python_eval2"] = res[key] / res["python_scalar_eval2_us"]

    if args.json:
        print(json.dumps(res, indent=2))
    else:
        for k_, v in res.items():
            print(f"{k_:48s} {v:.4g}" if isinstance(v, float) else f"{k_:48s} {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
