"""Benchmarks of the flutter plant (pytest-benchmark; run with
``python -m pytest benchmarks/bench_flutter_plant.py --benchmark-only``, or as a script).

Targets: one plant in under 1 ms; the open-loop flutter boundary at 50 Mach numbers
in under 1 s. Timings on a shared 2-core machine are pessimistic.
"""

from __future__ import annotations

import time

import numpy as np

from gncbench.flutter.analysis.boundary import flutter_boundaries
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant, plant_matrices

MACHS = np.linspace(0.3, 0.85, 50)


def test_bench_flutter_plant_statespace(benchmark):
    fc = DESIGN_POINTS.max_q_point
    sys = benchmark(plant, fc)
    assert sys.nstates == 8


def test_bench_flutter_plant_matrices(benchmark):
    fc = DESIGN_POINTS.max_q_point
    pm = benchmark(plant_matrices, fc.mach, fc.q_pa, fc.speed_of_sound)
    assert pm.A.shape == (8, 8)


def test_bench_flutter_plant_boundary_50_machs(benchmark):
    pts = benchmark.pedantic(flutter_boundaries, args=(MACHS,), rounds=5, iterations=1)
    assert len(pts) == 50


def _best(fn, n: int, repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


if __name__ == "__main__":
    fc = DESIGN_POINTS.max_q_point
    t_plant = _best(lambda: plant(fc), 500)
    t_core = _best(lambda: plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound), 500)
    t_bnd = _best(lambda: flutter_boundaries(MACHS), 1)
    print(f"plant (control.StateSpace, named): {1e3 * t_plant:.3f} ms  (target < 1 ms)")
    print(f"plant_matrices (numpy core):       {1e3 * t_core:.3f} ms")
    print(f"boundary at 50 Mach numbers:       {t_bnd:.3f} s   (target < 1 s)")
