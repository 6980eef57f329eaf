"""Samples per second of the sweep engine: serial, local processes, a two-worker Dask cluster.

Run from the repository root::

    PYTHONPATH=src python benchmarks/bench_sweep.py --samples 2000

The case is :func:`gncbench.sweep.demo.random_closed_loop` (eigenvalues of a random 8x8 closed
loop and a 1 s RK45 response, ~1-2 ms). Rows:

* ``raw loop``: a plain Python loop over the case function, no engine (the floor), with
  BLAS left at its default thread count, then limited to one thread as in the engine's workers.
* ``serial``: ``run_sweep(..., scheduler="serial")``, BLAS limited to one thread by this script
  (the serial backend leaves the caller's thread pools alone).
* ``serial, streamed``: ``stream_sweep`` with a reducer that counts the stable loops, the
  outcomes kept by case index only to check them (the engine keeps none).
* ``start of 10 000 000 cases``: the time ``stream_sweep`` takes to check, fingerprint and
  start a sweep of the largest size, to its first completed case (the progress bar shows
  before it).
* ``processes``: ``run_sweep(..., scheduler="processes", workers=W)``, including the start-up
  of the worker processes (spawn + import of NumPy/SciPy), which every call pays.
* ``processes, 2 samples``: the same with two samples, i.e. the start-up cost alone.
* ``dask``: ``run_sweep(..., scheduler=ADDRESS)`` on a ``LocalCluster`` of W single-threaded
  worker processes on 127.0.0.1 started before timing (warm workers), connection included.
* ``dask client.map``: the obvious alternative, one Dask task per case, no chunking.

The script also reports the CPU time the engine adds per case to a plain loop (on a trivial
case, with ``time.process_time``, which other jobs' load does not inflate).

All engine rows must give identical values (checked; the script fails otherwise).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import sys
import time

from gncbench._blas import blas_threads
from gncbench.sweep import available_cpus, case_rng, run_sweep, stream_sweep
from gncbench.sweep.demo import random_closed_loop

SEED = 2026


def _raw_case(i: int) -> dict:
    return random_closed_loop(i, case_rng(SEED, i))


def _trivial_case(case: int, rng) -> float:
    return float(rng.random())


def engine_overhead_us(n: int = 20000) -> float:
    """CPU time (process_time, insensitive to other jobs' load) the serial engine adds per
    case to a plain loop, on a trivial case (us)."""
    with blas_threads():  # this script owns the process: the engine's workers' setting
        t0 = time.process_time()
        for i in range(n):
            _trivial_case(i, case_rng(SEED, i))
        raw = time.process_time() - t0
        t0 = time.process_time()
        run_sweep(_trivial_case, n, seed=SEED, scheduler="serial", progress=False)
        return (time.process_time() - t0 - raw) / n * 1e6


class _FirstCase(Exception):
    """Raised by the reducer at the first outcome: the start-up measurement ends there."""


def _first_of_ten_million() -> None:
    def stop(outcome) -> None:
        raise _FirstCase

    try:
        stream_sweep(_trivial_case, 10_000_000, stop, seed=SEED, scheduler="serial",
                     progress=False)
    except _FirstCase:
        return


def _streamed(n: int, kw: dict) -> list:
    values: list = [None] * n
    stable = [0]

    def reduce(outcome) -> None:
        values[outcome.index] = outcome.value
        stable[0] += bool(outcome.ok and outcome.value["stable"])

    stream_sweep(random_closed_loop, n, reduce, scheduler="serial", **kw)
    return values


def _timed(label: str, n: int, fn, repeat: int) -> tuple[dict, object]:
    """Best (shortest) and median wall time of ``repeat`` runs of ``fn``; its last output."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    best, median = min(times), statistics.median(times)
    return {"backend": label, "samples": n, "seconds": best, "median_seconds": median,
            "samples_per_s": n / best, "median_samples_per_s": n / median}, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=3,
                        help="runs per row; the best and the median are reported")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    n, w, r = args.samples, args.workers, args.repeat
    rows = []
    kw = {"seed": SEED, "progress": False}

    row, _ = _timed("raw loop", n, lambda: [_raw_case(i) for i in range(n)], r)
    rows.append(row)
    with blas_threads():  # one BLAS thread, as in the engine's worker processes
        row, _ = _timed("raw loop, BLAS 1 thread", n,
                        lambda: [_raw_case(i) for i in range(n)], r)
        rows.append(row)
        row, serial = _timed("serial", n,
                             lambda: run_sweep(random_closed_loop, n, scheduler="serial", **kw),
                             r)
    rows.append(row)
    with blas_threads():
        row, streamed = _timed("serial, streamed", n, lambda: _streamed(n, kw), r)
    rows.append(row)
    with blas_threads():
        row, _ = _timed("start of 10 000 000 cases", 1, _first_of_ten_million, r)
    rows.append(row)
    row, procs = _timed(f"processes ({w})", n, lambda: run_sweep(
        random_closed_loop, n, scheduler="processes", workers=w, **kw), r)
    rows.append(row)
    startup, _ = _timed(f"processes ({w}), 2 samples", 2, lambda: run_sweep(
        random_closed_loop, 2, scheduler="processes", workers=w, **kw), r)
    rows.append(startup)

    import distributed

    with distributed.LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=":0",
                                  silence_logs=logging.CRITICAL) as cluster, \
            distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        client.wait_for_workers(w)
        client.gather(client.map(_raw_case, range(4 * w), pure=False))  # warm the workers
        addr = cluster.scheduler_address
        row, dask = _timed(f"dask ({w} workers)", n, lambda: run_sweep(
            random_closed_loop, n, scheduler=addr, **kw), r)
        rows.append(row)
        row, _ = _timed(f"dask client.map ({w} workers)", n, lambda: client.gather(
            client.map(_raw_case, range(n), pure=False)), r)
        rows.append(row)

    identical = (json.dumps(serial.values) == json.dumps(procs.values)
                 == json.dumps(dask.values) == json.dumps(streamed))
    meta = {"cpus_available": available_cpus(), "load_average_1min": os.getloadavg()[0],
            "engine_overhead_cpu_us_per_case": min(engine_overhead_us() for _ in range(r)),
            "identical_values": identical}
    if args.json:
        print(json.dumps({"rows": rows, **meta}, indent=2))
    else:
        print(f"best and median of {r} runs")
        print(f"{'backend':<30}{'samples':>8}{'best s':>9}{'samples/s':>11}"
              f"{'median s':>10}{'samples/s':>11}")
        for row in rows:
            print(f"{row['backend']:<30}{row['samples']:>8}{row['seconds']:>9.2f}"
                  f"{row['samples_per_s']:>11.0f}{row['median_seconds']:>10.2f}"
                  f"{row['median_samples_per_s']:>11.0f}")
        print(f"engine overhead against a plain loop (CPU time, trivial case): "
              f"{meta['engine_overhead_cpu_us_per_case']:.1f} us per case")
        print(f"CPUs available: {meta['cpus_available']}, load average (1 min): "
              f"{meta['load_average_1min']:.2f}, identical values serial/processes/dask: "
              f"{identical}")
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
