"""Benchmark: design + full evaluation of the three linear controllers at the 24 points.

"Full evaluation" = closed-loop eigenvalues, plant-input margins (gain, phase, disk), the
1 deg initial-disturbance response, the Lyapunov turbulence RMS and the seeded 10 s turbulence
realisation, for ``lqg`` (max-q design), ``lqg-scheduled`` (24 designs) and ``reduced``
(order 6), on the full-order plant. Measured with the BLAS thread pool left alone and limited
to one thread (threadpoolctl); the ``gncbench`` commands use the faster
(``gncbench._blas.BLAS_THREADS``).

Run::

    PYTHONPATH=src python benchmarks/bench_flutter_linear.py [--repeat 3] [--json]

or with pytest-benchmark::

    PYTHONPATH=src python -m pytest benchmarks/bench_flutter_linear.py --benchmark-only
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from threadpoolctl import threadpool_info

from gncbench.flutter.evaluation.evaluate import evaluate_controller
from gncbench.flutter.evaluation.registry import build_controller
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant

VARIANTS = ("lqg", "lqg-scheduled", "reduced")


def run_once(blas_threads: int | None) -> dict[str, float]:
    """Design and evaluate the three variants; return the seconds of each and the total."""
    out: dict[str, float] = {}
    t_all = time.perf_counter()
    plants = {(p.mach, p.q_psf): plant(p, gust=True) for p in DESIGN_POINTS}
    out["plants"] = time.perf_counter() - t_all
    for name in VARIANTS:
        t0 = time.perf_counter()
        law = build_controller(name)
        evaluate_controller(law, DESIGN_POINTS, plants=plants, blas_threads=blas_threads)
        out[name] = time.perf_counter() - t0
    out["total"] = time.perf_counter() - t_all
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    run_once(1)  # warm-up: imports, SLICOT/LAPACK initialisation
    res = {}
    for label, threads in (("default_threads", None), ("one_thread", 1)):
        runs = [run_once(threads) for _ in range(args.repeat)]
        res[label] = min(runs, key=lambda r: r["total"])
    pools = [{k: p.get(k) for k in ("internal_api", "num_threads")} for p in threadpool_info()]
    doc = {"results_best_of": args.repeat, "seconds": res, "blas_pools": pools,
           "cpu_count": os.cpu_count(), "python": sys.version.split()[0]}
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        for label, r in res.items():
            parts = ", ".join(f"{k} {v:.3f}" for k, v in r.items())
            print(f"{label:16s} {parts} (s)")
        print(f"BLAS pools: {pools}; {os.cpu_count()} CPUs (shared: timings pessimistic)")
    return 0


def test_bench_linear_variants(benchmark):  # pytest-benchmark entry point
    benchmark.pedantic(run_once, args=(1,), rounds=3, iterations=1, warmup_rounds=1)


if __name__ == "__main__":
    raise SystemExit(main())
