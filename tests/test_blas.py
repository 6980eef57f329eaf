"""The BLAS thread setting: library calls leave the process's thread pools alone."""

from __future__ import annotations

import sys
import threading

import pytest
from threadpoolctl import threadpool_info

from gncbench._blas import BLAS_THREADS, blas_threads
from gncbench.tether import solve_geodesic


def _pools() -> list[tuple[str, str, int]]:
    return sorted((p["user_api"], p["filepath"], p["num_threads"]) for p in threadpool_info())


@pytest.mark.slow
def test_two_threads_solving_concurrently_leave_the_blas_pools_as_they_found_them():
    # a limit entered and left inside the solver by two threads at once restored the wrong
    # count (the pools stayed at 1 thread); frequent thread switches make the overlap certain
    before = _pools()
    errors: list[BaseException] = []
    start = threading.Barrier(2)

    def work(ratio: float) -> None:
        try:
            start.wait()
            for k in range(4):
                solve_geodesic(1.0, ratio + 0.5 * k, 1.0, initial_guess="cold")
        except BaseException as exc:  # reported below, in the test's thread
            errors.append(exc)

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    try:
        threads = [threading.Thread(target=work, args=(r,)) for r in (6.0, 9.0)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(interval)
    assert not errors
    assert _pools() == before


def test_blas_threads_limits_and_restores():
    before = _pools()
    with blas_threads():
        inside = [n for api, _, n in _pools() if api == "blas"]
        assert all(n == BLAS_THREADS for n in inside)
    assert _pools() == before


def test_the_tether_cli_restores_the_pools(run_cli):
    before = _pools()
    status, _, _ = run_cli("tether", "solve", "--l0", "1", "--lf", "10", "--json")
    assert status == 0
    assert _pools() == before



def test_two_threads_evaluating_flutter_controllers_leave_the_blas_pools_as_they_found_them():
    """The same for the flutter evaluation (it limited the pools inside the library too)."""
    from gncbench.flutter.evaluation.evaluate import evaluate_controller
    from gncbench.flutter.evaluation.registry import build_controller
    from gncbench.flutter.model.conditions import DESIGN_POINTS

    law = build_controller("lqg")
    pts = list(DESIGN_POINTS)[:4]
    before = _pools()
    errors: list[BaseException] = []
    start = threading.Barrier(2)

    def work() -> None:
        try:
            start.wait()
            evaluate_controller(law, pts, margins=False, turbulence_sim=False)
        except BaseException as exc:
            errors.append(exc)

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert _pools() == before
