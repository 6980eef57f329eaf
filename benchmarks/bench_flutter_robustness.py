"""Time of the flutter robustness study, and the exact frozen-gain test against the 41-gain grid.

Run from the repository root::

    PYTHONPATH=src python benchmarks/bench_flutter_robustness.py --samples 1000

One sample = one draw of the 10 parameter errors, the perturbed full-order plant at the 24
design points, and the closed-loop stability of every default controller there (open loop,
lqg, reduced, fuzzy). The controllers are designed once, before timing (``design`` row).

Rows, all in one run:

* ``exact vs grid`` (on the first ``--compare-samples`` samples of the study's seed): per
  point, the fuzzy controller judged by the exact test plus its reported worst real part,
  both from :func:`gncbench.flutter.analysis.frozen_gain.judge_many` over the 24 points of a
  sample as the study calls it (the time of a sample over 24; the verdict of
  :func:`~gncbench.flutter.analysis.frozen_gain.stable_everywhere`, and the worst real part of
  :func:`~gncbench.flutter.analysis.frozen_gain.worst_real_part`, a coarse grid refined at its
  maximum, from one eigendecomposition of the loop at ``kmax``),
  against the 41-gain grid the study would otherwise use (the closed loops of the 41 frozen-gain
  controllers, :func:`gncbench.flutter.analysis.simulate.closed_loop_matrices`, and their
  ``np.linalg.eigvals``): time per point and per sample, their ratio, and how often the two
  verdicts agree (the grid can only miss instability, never invent it);
* ``study``: ``run_robustness(--samples, scheduler="processes", workers=--workers)``, the
  whole study as ``gncbench flutter robustness --samples N`` runs it, with the load average
  (``/proc/loadavg``) read before and after (the machine may be shared) and the CPU seconds
  of this process and its workers: CPU / workers is what the wall time would be on idle
  cores.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time

import numpy as np

from gncbench.flutter.analysis.frozen_gain import judge_many
from gncbench.flutter.analysis.simulate import closed_loop_matrices
from gncbench.flutter.studies.robustness import (
    perturbed_plants,
    prepare_study,
    run_robustness,
    sample_perturbation,
)
from gncbench.sweep import case_rng

SEED = 7


def _load() -> str:
    try:
        with open("/proc/loadavg", encoding="ascii") as fh:
            return " ".join(fh.read().split()[:3])
    except OSError:  # not on Linux
        return "n/a"


def _cpu() -> float:
    """CPU seconds of this process and its finished children (user + system)."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime


def compare(setup, samples: int) -> dict[str, float]:
    """Exact test against the 41-gain grid for the fuzzy controller, same plants.

    The exact side is what the study runs per sample: the 24 families and
    :func:`judge_many` over them (one stacked eigendecomposition); per point is that over 24.
    """
    fz = next(c for c in setup.controllers if c.rank_one is not None)
    # compile (or load from Numba's cache) the exact test's kernels before timing
    judge_many([fz.rank_one.family(*m) for m in perturbed_plants(setup, sample_perturbation(
        setup.model, case_rng(SEED, 0)))])
    t_exact = t_grid = 0.0
    n = agree = exact_unstable_grid_stable = 0
    for s in range(samples):
        plants = perturbed_plants(setup, sample_perturbation(setup.model, case_rng(SEED, s)))
        t0 = time.perf_counter()
        verdicts = [j.stable for j in judge_many([fz.rank_one.family(*m) for m in plants])]
        t_exact += time.perf_counter() - t0
        for i, (ap, bu, cy, dyu) in enumerate(plants):
            t1 = time.perf_counter()
            a = closed_loop_matrices(ap, bu, cy, dyu, *fz.systems[i])[0]
            grid_ok = bool(np.linalg.eigvals(a).real.max() < 0.0)
            t_grid += time.perf_counter() - t1
            n += 1
            agree += verdicts[i] == grid_ok
            exact_unstable_grid_stable += (not verdicts[i]) and grid_ok
    pts = len(setup.points)
    return {"points": n, "exact_ms_per_point": 1e3 * t_exact / n,
            "grid41_ms_per_point": 1e3 * t_grid / n,
            "exact_ms_per_sample": 1e3 * t_exact / n * pts,
            "grid41_ms_per_sample": 1e3 * t_grid / n * pts,
            "ratio_grid_to_exact": t_grid / t_exact, "verdicts_agree": agree,
            "grid_misses_instability": exact_unstable_grid_stable}


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; print a table (or JSON); return the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--compare-samples", type=int, default=10)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    setup = prepare_study()
    design = time.perf_counter() - t0
    cmp_ = compare(setup, args.compare_samples)
    load0 = _load()
    cpu0 = _cpu()
    t1 = time.perf_counter()
    res = run_robustness(args.samples, seed=SEED, setup=setup, scheduler="processes",
                         workers=args.workers, progress=False)
    study = time.perf_counter() - t1
    cpu = _cpu() - cpu0
    doc = {"samples": args.samples, "workers": args.workers, "cores": os.cpu_count(),
           "controllers": list(setup.controller_names), "design_seconds": design,
           "compare": cmp_, "study_seconds": study, "study_sweep_seconds": res.seconds["sweep"],
           "study_cpu_seconds": cpu, "load_before": load0, "load_after": _load(),
           "n_failed": res.n_failed}
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    c = cmp_
    print(f"controllers {', '.join(setup.controller_names)}; design (once) {design:.2f} s")
    print(f"fuzzy, {c['points']} (sample, point) pairs: exact test + worst real part "
          f"{c['exact_ms_per_point']:.2f} ms per point ({c['exact_ms_per_sample']:.1f} ms per "
          f"sample); 41-gain grid {c['grid41_ms_per_point']:.2f} ms per point "
          f"({c['grid41_ms_per_sample']:.1f} ms per sample); ratio "
          f"{c['ratio_grid_to_exact']:.1f}; verdicts agree {c['verdicts_agree']}/{c['points']}"
          f" (grid misses instability {c['grid_misses_instability']})")
    print(f"study, {args.samples} samples on {args.workers} processes: {study:.1f} s "
          f"(sweep {res.seconds['sweep']:.1f} s), CPU {cpu:.1f} s (/ {args.workers} = "
          f"{cpu / args.workers:.1f} s); load average before {load0}, after "
          f"{doc['load_after']}; failed samples {res.n_failed}")
    return 0


if __name__ == "__main__":
    from gncbench._blas import blas_threads

    with blas_threads():  # the benchmark owns its process, as the commands do
        sys.exit(main())
