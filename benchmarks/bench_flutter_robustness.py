"""Samples per second of the flutter robustness study: serial, local processes, Dask.

Run from the repository root::

    PYTHONPATH=src python benchmarks/bench_flutter_robustness.py --samples 200

One sample = one draw of the 10 parameter errors, the perturbed full-order plant at the 24
design points, and the closed-loop eigenvalues of every controller there (the fuzzy
controller: its 41 frozen-gain loops). The controllers are designed once, before timing
(``design`` row). Rows, all in one run, on the same study and seed:

* ``serial``: ``run_robustness(..., scheduler="serial")``;
* ``processes``: local worker processes (``--workers``, default 2), start-up included
  (spawn + import of NumPy/SciPy + unpickling the nominal controllers), which every call pays;
* ``dask``: a ``LocalCluster`` of ``--workers`` single-threaded worker processes on
  127.0.0.1, started before timing (warm workers; the connection is included).

The three must give identical estimates and worst cases (checked; the script exits 1
otherwise). Best and median of ``--repeat`` runs.

First (before the back ends, on idle cores), for the closed loops of one sample
(:func:`perturbed_closed_loops`, built once, not timed), two eigenvalue floors, best of
``--floor-repeat``, each repeat also timing :func:`evaluate_perturbation` of that sample:

* ``eigvals floor``: the bare ``np.linalg.eigvals`` calls of the study on exactly those
  matrices (24 points x the stacks of every controller), scaled to 1000 samples on the
  available cores and printed next to the measured 1000-sample time of the local processes
  and their ratio: how close the study is to the LAPACK eigenvalue floor;
* ``Hessenberg rank-one``: the frozen-gain loops of one point are ``A(k) = A0 + c r(k)^T``
  (rank one in the gain), so with ``Q`` orthogonal, ``Q^T c = beta e1`` and ``Q^T A0 Q = H``
  upper Hessenberg, every ``Q^T A(k) Q = H + beta e1 (Q^T r(k))^T`` is upper Hessenberg: the
  same ``np.linalg.eigvals`` calls on those pre-reduced matrices, with the time of the
  reduction (one Hessenberg reduction per point and controller plus the rank-one rows)
  printed beside it, and the largest real parts checked against the plain ones.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import sys
import time

import numpy as np
import scipy.linalg

from gncbench.flutter.robustness import (
    RobustnessSetup,
    evaluate_perturbation,
    perturbed_closed_loops,
    prepare_study,
    run_robustness,
    sample_perturbation,
)
from gncbench.sweep import case_rng

SEED = 7
FLOOR_SAMPLES = 1000  # the target's sample count, to which the floors are scaled


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _hessenberg_rank_one(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The rank-one form ``a[i] = a0 + c r(i)^T`` of a frozen-gain stack ``a`` (k, m, m).

    Returns ``a0``, the rows ``[c, r(0), ..., r(k-1)]`` (``c`` unit, the common column of the
    differences ``a[i] - a[0]``, from their SVD) and the rank-one check: the second singular
    value over the first of the stacked differences.
    """
    a0 = a[0]
    diff = (a[1:] - a0).transpose(1, 0, 2).reshape(a0.shape[0], -1)
    u, s, _ = np.linalg.svd(diff, full_matrices=False)
    c = u[:, 0]
    rows = np.einsum("i,kij->kj", c, a - a0)  # a[i] = a0 + c rows[i]^T (rows[0] = 0)
    return a0, np.stack([c, *rows]), float(s[1] / s[0])


def _reduce(a0: np.ndarray, c_rows: np.ndarray) -> np.ndarray:
    """The stack ``Q^T (a0 + c r(k)^T) Q``, upper Hessenberg, with ``Q^T c = beta e1``."""
    c, rows = c_rows[0], c_rows[1:]
    v = c.copy()
    beta = -np.copysign(np.linalg.norm(c), c[0])
    v[0] -= beta
    p = np.eye(c.size) - 2.0 * np.outer(v, v) / (v @ v)  # p c = beta e1, p = p^T
    h, q2 = scipy.linalg.hessenberg(p @ a0 @ p, calc_q=True)  # q2 e1 = e1
    q = p @ q2
    out = np.repeat(h[None], rows.shape[0], axis=0)
    out[:, 0, :] += beta * (rows @ q)
    return out


def eigenvalue_floor(setup: RobustnessSetup, repeat: int) -> dict[str, float]:
    """Times (s per sample) of the eigenvalue calls on one sample's closed loops."""
    p = sample_perturbation(setup.model, case_rng(SEED, 0))
    stacks = [a for v in perturbed_closed_loops(setup, p).values() for a in v]
    frozen = [i for i, a in enumerate(stacks) if a.shape[0] > 1]
    parts = {i: _hessenberg_rank_one(stacks[i]) for i in frozen}
    rank = max((r for _, _, r in parts.values()), default=0.0)

    def reduce_all() -> list[np.ndarray]:
        pre = list(stacks)
        for i, (a0, c_rows, _) in parts.items():
            pre[i] = _reduce(a0, c_rows)
        return pre

    pre = reduce_all()
    below = max((float(np.abs(np.tril(stacks[i][0], -2)).max()) for i in frozen),
                default=0.0)  # nonzero: the plain matrices are not Hessenberg already
    off = max(float(np.abs(np.tril(pre[i], -2)).max()) for i in frozen) if frozen else 0.0
    agree = max(abs(float(np.linalg.eigvals(x).real.max() - np.linalg.eigvals(y).real.max()))
                for x, y in zip(stacks, pre, strict=True))
    t_study, t_plain, t_hess, t_red = [], [], [], []
    for _ in range(repeat):
        ts = time.perf_counter()
        evaluate_perturbation(setup, p)
        t0 = time.perf_counter()
        for a in stacks:
            np.linalg.eigvals(a)
        t1 = time.perf_counter()
        for a in pre:
            np.linalg.eigvals(a)
        t2 = time.perf_counter()
        reduce_all()
        t3 = time.perf_counter()
        t_study.append(t0 - ts)
        t_plain.append(t1 - t0)
        t_hess.append(t2 - t1)
        t_red.append(t3 - t2)
    return {"eigvals_s": min(t_plain), "eigvals_median_s": statistics.median(t_plain),
            "sample_s": min(t_study),
            "hessenberg_eigvals_s": min(t_hess), "hessenberg_reduce_s": min(t_red),
            "calls": len(stacks), "matrices": int(sum(a.shape[0] for a in stacks)),
            "frozen_stacks": len(frozen), "rank_one_check": rank,
            "plain_below_subdiagonal": below, "reduced_below_subdiagonal": off,
            "max_real_difference": agree}


def _timed(setup, samples: int, **kw) -> tuple[float, object]:
    t0 = time.perf_counter()
    res = run_robustness(samples, seed=SEED, setup=setup, progress=False, **kw)
    return time.perf_counter() - t0, res


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; print a table (or JSON); return the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--controllers", default=None, help="comma-separated (default: study's)")
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--floor-repeat", type=int, default=5,
                    help="repeats of the eigenvalue-floor timing (best is reported)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    names = None if args.controllers is None else args.controllers.split(",")
    t0 = time.perf_counter()
    setup = prepare_study(names)
    design = time.perf_counter() - t0
    fl = eigenvalue_floor(setup, max(1, args.floor_repeat))  # before the back ends: idle cores
    rows: dict[str, list[float]] = {"serial": [], "processes": [], "dask": []}
    results = {}
    for _ in range(args.repeat):
        dt, results["serial"] = _timed(setup, args.samples, scheduler="serial")
        rows["serial"].append(dt)
        dt, results["processes"] = _timed(setup, args.samples, scheduler="processes",
                                          workers=args.workers)
        rows["processes"].append(dt)
    if not args.no_dask:
        import distributed

        with distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1,
                                      processes=True, host="127.0.0.1",
                                      dashboard_address=":0",
                                      silence_logs=logging.ERROR) as cl:
            with distributed.Client(cl.scheduler_address) as client:
                client.wait_for_workers(args.workers, timeout=120)
            for _ in range(args.repeat):
                dt, results["dask"] = _timed(setup, args.samples,
                                             scheduler=cl.scheduler_address)
                rows["dask"].append(dt)
    ref = results["serial"]
    same = all(r.estimates == ref.estimates and r.worst == ref.worst
               for r in results.values())
    table = {k: {"best_samples_per_s": args.samples / min(v),
                 "median_samples_per_s": args.samples / statistics.median(v),
                 "best_seconds": min(v)} for k, v in rows.items() if v}
    cores = _cores()
    par = min(args.workers, cores)
    measured = FLOOR_SAMPLES / table["processes"]["best_samples_per_s"]
    measured_serial = FLOOR_SAMPLES / table["serial"]["best_samples_per_s"]
    floor = {**fl, "cores": cores, "parallel": par,
             "floor_1000_s": FLOOR_SAMPLES * fl["eigvals_s"] / par,
             "hessenberg_1000_s": FLOOR_SAMPLES * fl["hessenberg_eigvals_s"] / par,
             "hessenberg_with_reduction_1000_s":
                 FLOOR_SAMPLES * (fl["hessenberg_eigvals_s"] + fl["hessenberg_reduce_s"]) / par,
             "measured_processes_1000_s": measured,
             "measured_serial_1000_s": measured_serial}
    floor["ratio_measured_to_floor"] = measured / floor["floor_1000_s"]
    floor["sample_eigvals_share"] = fl["eigvals_s"] / fl["sample_s"]
    floor["ratio_hessenberg_to_floor"] = fl["hessenberg_eigvals_s"] / fl["eigvals_s"]
    doc = {"samples": args.samples, "workers": args.workers, "repeat": args.repeat,
           "controllers": list(setup.controller_names), "design_seconds": design,
           "rows": table, "identical_results": same, "eigenvalue_floor": floor}
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(f"controllers {', '.join(setup.controller_names)}; {args.samples} samples; "
              f"design (once) {design:.2f} s")
        print(f"{'backend':<12} {'best samples/s':>15} {'median samples/s':>17} {'best s':>8}")
        for k, v in table.items():
            print(f"{k:<12} {v['best_samples_per_s']:>15.1f} "
                  f"{v['median_samples_per_s']:>17.1f} {v['best_seconds']:>8.2f}")
        print("identical results across backends:", same)
        f = floor
        print(f"eigenvalue floor, one sample: {f['calls']} np.linalg.eigvals calls on "
              f"{f['matrices']} closed-loop matrices, {1e3 * f['eigvals_s']:.1f} ms "
              f"(median {1e3 * f['eigvals_median_s']:.1f} ms); evaluate_perturbation of the "
              f"same sample {1e3 * f['sample_s']:.1f} ms: {100 * f['sample_eigvals_share']:.0f}"
              f" % of it is eigvals")
        print(f"1000 samples on {f['parallel']} of {f['cores']} cores: measured (processes) "
              f"{f['measured_processes_1000_s']:.1f} s, eigvals floor {f['floor_1000_s']:.1f} s,"
              f" ratio {f['ratio_measured_to_floor']:.2f}")
        print(f"Hessenberg rank-one variant: eigvals on pre-reduced matrices "
              f"{1e3 * f['hessenberg_eigvals_s']:.1f} ms per sample "
              f"({f['ratio_hessenberg_to_floor']:.2f} x the floor) + reduction "
              f"{1e3 * f['hessenberg_reduce_s']:.1f} ms: 1000 samples "
              f"{f['hessenberg_1000_s']:.1f} s ({f['hessenberg_with_reduction_1000_s']:.1f} s "
              f"with the reduction); rank-one check {f['rank_one_check']:.1e}, max |Re| "
              f"difference {f['max_real_difference']:.1e} 1/s")
    return 0 if same else 1


if __name__ == "__main__":
    from gncbench._blas import blas_threads

    with blas_threads():  # the benchmark owns its process, as the commands do
        sys.exit(main())
