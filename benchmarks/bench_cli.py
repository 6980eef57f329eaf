"""Start-up time of the command line: every ``--help``, and ``import gncbench``.

Run from the repository root::

    PYTHONPATH=src python benchmarks/bench_cli.py --repeat 5

Rows: the interpreter alone (``python -c pass``, what no package can go below), ``import
gncbench``, then ``--help`` of ``gncbench``, of every command group (reproduce, tether,
flutter, fuzzy, sweep) and of every command of every group (read from the parser, so a new
command is timed without editing this file). Target: every ``--help`` under 0.3 s.

Each time is the best (smallest) wall time over ``--repeat`` fresh interpreters, so other
jobs' load inflates it least, in two conditions:

* ``cached``: with the modules' bytecode cached, as for an installed package (pip compiles
  it at install). The cache goes to a temporary ``PYTHONPYCACHEPREFIX``, written by one
  untimed run of each command; the source tree is not touched.
* ``compiling``: with ``PYTHONDONTWRITEBYTECODE=1`` and no cache, so every run compiles
  gncbench's modules from source (a source checkout in an environment that forbids writing
  bytecode).

Beside each wall time, the smallest CPU time (user + system) of the same runs: what the
command costs itself, much less inflated than the wall time when other jobs load the machine.

The load average is printed before and after.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

TARGET_HELP_S = 0.3


def help_commands() -> list[tuple[str, tuple[str, ...]]]:
    """``(label, python arguments)`` of every ``--help``: the top level, each group, each
    command (from the full parser)."""
    from gncbench.cli import GROUPS, build_parser

    rows: list[tuple[str, tuple[str, ...]]] = [("gncbench --help", ("-m", "gncbench", "--help"))]
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for group in GROUPS:
        rows.append((f"gncbench {group} --help", ("-m", "gncbench", group, "--help")))
        gparser = sub.choices[group]
        gsub = [a for a in gparser._actions if isinstance(a, argparse._SubParsersAction)]
        for name in (gsub[0].choices if gsub else {}):
            rows.append((f"gncbench {group} {name} --help",
                         ("-m", "gncbench", group, name, "--help")))
    return rows


def best_times(args: tuple[str, ...], repeat: int, env: dict[str, str]) -> tuple[float, float]:
    """Smallest wall time and smallest CPU time (user + system) (s) of ``python ARGS`` over
    ``repeat`` fresh interpreters. CPU time is what the command itself costs: on a loaded
    machine the wall time adds the waits for a core, the CPU time much less."""
    wall, cpu = float("inf"), float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, *args], stdout=subprocess.DEVNULL, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = min(wall, time.perf_counter() - t0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            raise subprocess.CalledProcessError(proc.returncode, args)
        cpu = min(cpu, usage.ru_utime + usage.ru_stime)
    return wall, cpu


def main() -> int:
    """Print one row per command: best wall time in both conditions, ratio to the bare
    interpreter, and whether the target is met; exit 1 if a ``--help`` misses it."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    opt = ap.parse_args()
    rows = [("python -c pass (the interpreter alone)", ("-c", "pass")),
            ("import gncbench", ("-c", "import gncbench")), *help_commands()]
    compiling = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    compiling.pop("PYTHONPYCACHEPREFIX", None)
    load_before = os.getloadavg()
    print(f"load average {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f} "
          f"before; best of {opt.repeat}; CPUs {os.cpu_count()}")
    print(f"{'command':46s} {'cached':>9s} {'CPU':>9s} {'compiling':>10s} {'CPU':>9s} "
          f"{'x python':>8s}  target {TARGET_HELP_S * 1e3:.0f} ms")
    missed = []
    helps: list[tuple[float, float, str]] = []
    with tempfile.TemporaryDirectory(prefix="gncbench-pycache-") as cache:
        cached = dict(os.environ, PYTHONPYCACHEPREFIX=cache)
        cached.pop("PYTHONDONTWRITEBYTECODE", None)
        base = None
        for label, args in rows:
            subprocess.run([sys.executable, *args], check=True, stdout=subprocess.DEVNULL,
                           env=cached)  # writes the bytecode cache; untimed
            t_cached, cpu_cached = best_times(args, opt.repeat, cached)
            t_compiling, cpu_compiling = best_times(args, opt.repeat, compiling)
            base = t_cached if base is None else base
            verdict = ""
            if args[-1] == "--help":
                ok = max(t_cached, t_compiling) < TARGET_HELP_S
                verdict = "met" if ok else "NOT met"
                helps.append((t_cached, t_compiling, label))
                if not ok:
                    missed.append(label)
            print(f"{label:46s} {t_cached * 1e3:6.1f} ms {cpu_cached * 1e3:6.1f} ms "
                  f"{t_compiling * 1e3:7.1f} ms {cpu_compiling * 1e3:6.1f} ms "
                  f"{t_cached / base:7.1f}x  {verdict}")
    load_after = os.getloadavg()
    print(f"load average {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f} after")
    worst_cached, worst_compiling = max(helps), max(helps, key=lambda h: h[1])
    print(f"slowest --help: {worst_cached[0] * 1e3:.1f} ms cached ({worst_cached[2]}), "
          f"{worst_compiling[1] * 1e3:.1f} ms compiling ({worst_compiling[2]}); "
          f"{len(helps)} commands")
    print(f"every --help under {TARGET_HELP_S * 1e3:.0f} ms (both conditions): "
          + ("yes" if not missed else "NO: " + ", ".join(missed)))
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
