"""Start-up time of the command line: ``gncbench --help`` and ``import gncbench``.

Run from the repository root::

    PYTHONPATH=src python benchmarks/bench_cli.py --repeat 7

Each row is the best (smallest) wall time over ``--repeat`` fresh interpreters, so other jobs'
load inflates it least. The reference is the interpreter's own start-up (``python -c pass``):
what no package can go below. Target: ``gncbench --help`` < 0.3 s.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

ROWS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("python -c pass (the interpreter alone)", ("-c", "pass")),
    ("import gncbench", ("-c", "import gncbench")),
    ("gncbench --help", ("-m", "gncbench", "--help")),
    ("gncbench flutter --help", ("-m", "gncbench", "flutter", "--help")),
    ("gncbench tether --help", ("-m", "gncbench", "tether", "--help")),
)
TARGET_HELP_S = 0.3


def best_wall_time(args: tuple[str, ...], repeat: int) -> float:
    """Smallest wall time (s) of ``python ARGS`` over ``repeat`` fresh interpreters."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *args], check=True, stdout=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    """Print one row per command: best wall time and its ratio to the bare interpreter."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    opt = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}, best of {opt.repeat}")
    base = None
    for label, args in ROWS:
        t = best_wall_time(args, opt.repeat)
        base = t if base is None else base
        print(f"{label:42s} {t * 1e3:8.1f} ms  {t / base:5.1f}x the interpreter")
        if args[-1] == "--help":  # every help, not only the top-level one
            verdict = "met" if t < TARGET_HELP_S else "NOT met"
            print(f"{'':42s} target {TARGET_HELP_S * 1e3:.0f} ms: {verdict}")


if __name__ == "__main__":
    main()
