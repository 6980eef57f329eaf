"""Samples per second of the flutter robustness study: serial, local processes, Dask.

Run from the repository root::

    PYTHONPATH=src python benchmarks/bench_flutter_robustness.py --samples 200

One sample = one draw of the 11 parameter errors, the perturbed full-order plant at the 24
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
"""

from __future__ import annotations

import argparse
import json
import logging
import statistics
import sys
import time

from gncbench.flutter.robustness import prepare_study, run_robustness

SEED = 7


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
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    names = None if args.controllers is None else args.controllers.split(",")
    t0 = time.perf_counter()
    setup = prepare_study(names)
    design = time.perf_counter() - t0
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
    doc = {"samples": args.samples, "workers": args.workers, "repeat": args.repeat,
           "controllers": list(setup.controller_names), "design_seconds": design,
           "rows": table, "identical_results": same}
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
    return 0 if same else 1


if __name__ == "__main__":
    from gncbench._blas import blas_threads

    with blas_threads():  # the benchmark owns its process, as the commands do
        sys.exit(main())
