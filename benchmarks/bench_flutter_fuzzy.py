"""Benchmark: the fuzzy controller's 24-point nonlinear sweep, both disturbance cases.

One sweep = at each of the 24 design points on the full-order plant: the frozen-gain closed
loops over the whole Kfuzz range (41 gains), the nonlinear response to the 1 deg pitch
disturbance (2 s sampled at 1 ms, RK4 step 1 ms; then to 10 s sampled at 4 ms, RK4 step 2 ms,
for the decay check) and the nonlinear response to Dryden turbulence (2 s burn-in and a 10 s
record at 2 ms, RK4 step 2 ms), all points in one compiled loop per case, with Kfuzz from the
exact compiled Mamdani kernel at every RK4 stage. Target: under 3 s per sweep.

Measured separately:

* ``numba``: the one-off cost of the first call of the compiled loop in a fresh interpreter,
  with an empty cache (compilation of the loop and the engine's kernel) and with the cache
  of the first run (loading machine code from disk);
* ``kernel``: the time per Kfuzz evaluation inside the loop, three ways: the whole loop per
  right-hand-side evaluation; the same simulations with Kfuzz frozen (no kernel call) to
  isolate the kernel's share; and the kernel alone, compiled, replaying the (x2hat, x4hat)
  of the max-q disturbance trajectory; and, on the same inputs, the throughput of the
  compiled batch call ``CompiledSystem.batch`` (evaluations per second).

Run::

    PYTHONPATH=src python benchmarks/bench_flutter_fuzzy.py [--repeat 3] [--json]

or with pytest-benchmark::

    PYTHONPATH=src python -m pytest benchmarks/bench_flutter_fuzzy.py --benchmark-only
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

from gncbench.flutter.controllers.fuzzy.controller import ConstantKfuzz
from gncbench.flutter.controllers.fuzzy.loop import affine_closed_loop
from gncbench.flutter.controllers.fuzzy.simulate import simulate_batch
from gncbench.flutter.controllers.fuzzy.tuning import tuned_controller
from gncbench.flutter.evaluation.fuzzy_sweep import sweep
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant
from gncbench.fuzzy import _kernel

TARGET_SECONDS = 3.0
KERNEL_TARGET_US = 2.0

_FIRST_CALL = """
import time, numpy as np
t0 = time.perf_counter()
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.controllers.fuzzy.loop import affine_closed_loop
from gncbench.flutter.controllers.fuzzy.simulate import simulate_batch
from gncbench.flutter.controllers.fuzzy.tuning import tuned_controller
from gncbench.flutter.model.plant import plant
ctrl = tuned_controller(plant(DESIGN_POINTS.max_q_point))
lp = affine_closed_loop(ctrl, plant(DESIGN_POINTS.max_q_point))
t1 = time.perf_counter()
simulate_batch([lp], ctrl, np.zeros(lp.a0.shape[0]), dt_s=1e-3, n_steps=2)
print(time.perf_counter() - t1)
"""


def _first_call_seconds(cache_dir: str | None) -> float:
    """Seconds of the first compiled-loop call in a fresh interpreter."""
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[1] / "src")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", _FIRST_CALL], env=env, capture_output=True,
                         text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def numba_costs() -> dict[str, float]:
    """Cold compile (empty cache directory) and cache load (the same directory, second run)."""
    with tempfile.TemporaryDirectory() as d:
        cold = _first_call_seconds(d)
        warm = _first_call_seconds(d)
    return {"compile_seconds": cold, "cache_load_seconds": warm}


@njit(cache=False)
def _replay(x2, x4, idata, fdata):  # type: ignore[no-untyped-def]
    fws, iws = _kernel.make_workspace(idata)
    acc = 0.0
    for i in range(x2.size):
        acc += _kernel.eval_point2_ws(x2[i], x4[i], idata, fdata, fws, iws)
    return acc


def kernel_costs(ctrl: Any, repeat: int) -> dict[str, float]:
    """Microseconds per Kfuzz evaluation: in the loop, its kernel share, kernel alone."""
    best: dict[str, float] = {}
    frozen = dataclasses.replace(ctrl, kfuzz=ConstantKfuzz(float(ctrl.kfuzz(0.0, 0.0))))
    for _ in range(repeat):
        sw = sweep(ctrl)
        sc = sweep(frozen)
        n = sw.diagnostics["kfuzz_evaluations"]
        per = sw.diagnostics["loop_seconds"] / n * 1e6
        share = (sw.diagnostics["loop_seconds"] - sc.diagnostics["loop_seconds"]) / n * 1e6
        best["loop_us_per_evaluation"] = min(best.get("loop_us_per_evaluation", math.inf), per)
        best["kernel_share_us"] = min(best.get("kernel_share_us", math.inf), share)
        best["kfuzz_evaluations_per_sweep"] = n
    lp = affine_closed_loop(ctrl, plant(DESIGN_POINTS.max_q_point))
    z0 = np.zeros(lp.a0.shape[0])
    z0[1] = math.radians(1.0)
    sim = simulate_batch([lp], ctrl, z0, dt_s=1e-3, n_steps=2000, record_states=True)
    x2 = np.ascontiguousarray(np.tile(sim.z[0, :, lp.index_x2hat], 50))
    x4 = np.ascontiguousarray(np.tile(sim.z[0, :, lp.index_x4hat], 50))
    sf = ctrl.kfuzz
    _replay(x2[:10], x4[:10], sf.idata, sf.fdata)
    alone = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        _replay(x2, x4, sf.idata, sf.fdata)
        alone = min(alone, (time.perf_counter() - t) / x2.size * 1e6)
    best["kernel_alone_us"] = alone
    xy = np.column_stack([x2, x4])
    sf.compiled.batch(xy[:10])
    batch = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        sf.compiled.batch(xy)
        batch = min(batch, time.perf_counter() - t)
    best["batch_evaluations_per_s"] = x2.size / batch
    return best


def run(repeat: int, numba: bool = True) -> dict[str, object]:
    """Build once, then time ``repeat`` sweeps; return the best and all timings (s)."""
    load0 = Path("/proc/loadavg").read_text().split()[:3] if Path("/proc/loadavg").exists() else []
    costs = numba_costs() if numba else {}
    t0 = time.perf_counter()
    ctrl = tuned_controller(plant(DESIGN_POINTS.max_q_point))
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    sweep(ctrl)  # warm-up: loads the compiled loop
    first = time.perf_counter() - t0
    runs = []
    for _ in range(repeat):
        t = time.perf_counter()
        sw = sweep(ctrl)
        runs.append({"wall": time.perf_counter() - t, **sw.seconds,
                     "loop_seconds": sw.diagnostics["loop_seconds"]})
    best = min(runs, key=lambda r: r["wall"])
    kern = kernel_costs(ctrl, repeat)
    load1 = Path("/proc/loadavg").read_text().split()[:3] if Path("/proc/loadavg").exists() else []
    return {"build_seconds": build, "first_sweep_seconds": first, "numba": costs,
            "best": best, "runs": runs, "kernel": kern,
            "rk4_step_s": sw.diagnostics["rk4_step_s"],
            "target_seconds": TARGET_SECONDS, "meets_target": best["wall"] < TARGET_SECONDS,
            "kernel_target_us": KERNEL_TARGET_US,
            "meets_kernel_target": kern["loop_us_per_evaluation"] <= KERNEL_TARGET_US,
            "loadavg_start": load0, "loadavg_end": load1,
            "cpu_count": os.cpu_count(), "python": sys.version.split()[0]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-compile-timing", action="store_true",
                    help="skip the two fresh-interpreter runs that time numba")
    args = ap.parse_args(argv)
    res = run(args.repeat, numba=not args.no_compile_timing)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    b, k, c = res["best"], res["kernel"], res["numba"]
    print(f"load average {' '.join(res['loadavg_start'])} (start), "
          f"{' '.join(res['loadavg_end'])} (end); {res['cpu_count']} cpus")
    if c:
        print(f"numba: cold compile {c['compile_seconds']:.2f} s, cache load "
              f"{c['cache_load_seconds']:.2f} s (first call in a fresh interpreter, once)")
    print(f"controller build {res['build_seconds']:.2f} s (once); first sweep "
          f"{res['first_sweep_seconds']:.2f} s")
    print(f"24-point sweep, best of {args.repeat}: {b['wall']:.2f} s (frozen gains + setup "
          f"{b['build_and_frozen']:.2f}, disturbance {b['initial']:.2f}, turbulence "
          f"{b['turbulence']:.2f}; inside the compiled loops {b['loop_seconds']:.2f}); target "
          f"< {TARGET_SECONDS:g} s: {'met' if res['meets_target'] else 'NOT met'}")
    print(f"Kfuzz evaluations per sweep: {k['kfuzz_evaluations_per_sweep']}; per evaluation "
          f"(best of {args.repeat}): whole RK4 loop {k['loop_us_per_evaluation']:.3f} us "
          f"(target <= {KERNEL_TARGET_US:g} us: "
          f"{'met' if res['meets_kernel_target'] else 'NOT met'}), kernel share "
          f"{k['kernel_share_us']:.3f} us, kernel alone on the max-q trajectory "
          f"{k['kernel_alone_us']:.3f} us; compiled batch "
          f"{k['batch_evaluations_per_s'] / 1e6:.2f} M evaluations/s")
    return 0


def test_bench_fuzzy_sweep(benchmark) -> None:  # pytest-benchmark entry point
    ctrl = tuned_controller(plant(DESIGN_POINTS.max_q_point))
    benchmark.pedantic(sweep, args=(ctrl,), rounds=3, warmup_rounds=1)


if __name__ == "__main__":
    from gncbench._blas import blas_threads

    with blas_threads():  # the benchmark owns its process, as the commands do
        raise SystemExit(main())
