"""The top-level parser: lazy command groups, and what ``gncbench --help`` imports."""

from __future__ import annotations

import subprocess
import sys

import pytest

from gncbench.cli import GROUPS, build_parser

HEAVY = ("numpy", "scipy", "numba", "control", "matplotlib", "dask", "panelaero", "tqdm",
         "gncbench.flutter", "gncbench.tether", "gncbench.fuzzy", "gncbench.sweep",
         "gncbench.report")


def _loaded_after(argv: list[str], subprocess_env: dict[str, str]) -> list[str]:
    code = ("import sys\nfrom gncbench.cli import main\n"
            f"try:\n    main({argv!r})\nexcept SystemExit:\n    pass\n"
            f"print(sorted(m for m in {HEAVY!r} if m in sys.modules), file=sys.stderr)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=subprocess_env, timeout=120, check=True)
    return eval(r.stderr.strip().splitlines()[-1])  # a list of str printed by the child


def test_help_imports_no_command_group(subprocess_env):
    assert _loaded_after(["--help"], subprocess_env) == []


@pytest.mark.parametrize("argv", [
    ["fuzzy", "--help"], ["tether", "--help"], ["tether", "map", "--help"],
    ["flutter", "--help"], ["flutter", "robustness", "--help"], ["flutter", "evaluate", "--help"],
    ["flutter", "boundary", "--help"], ["reproduce", "--help"],
    ["flutter", "calibration", "--help"], ["flutter", "sensitivity", "--help"],
    ["tether", "seed", "--help"], ["sweep", "--help"], ["sweep", "demo", "--help"],
])
def test_a_group_help_imports_no_numerical_library(argv, subprocess_env):
    """Every ``--help`` builds its parser from light modules only (the commands import the
    numerical code when they run), so it prints in well under 0.3 s on an idle machine
    (``benchmarks/bench_cli.py``). The robustness parser takes the sweep options from
    ``gncbench.sweep.arguments``, whose package loads its NumPy modules on first use."""
    loaded = set(_loaded_after(argv, subprocess_env))
    assert not loaded - {"gncbench.sweep"}, loaded


def test_help_lists_every_group(run_cli):
    status, out, _ = run_cli("--help")
    assert status == 0
    for name, (_module, text) in GROUPS.items():
        assert name in out and text in out


@pytest.mark.parametrize("group", sorted(GROUPS))
def test_every_group_is_configured_in_the_full_parser(group):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    grp = sub.choices[group]
    assert len(grp._actions) > 1, f"{group} has no options or commands"


def test_unknown_command_is_exit_2_without_loading_groups(run_cli):
    status, out, err = run_cli("tethr", "solve")
    assert status == 2 and out == "" and "invalid choice" in err


@pytest.mark.slow  # a fresh process each
@pytest.mark.parametrize(("module", "command", "argv"), [
    ("gncbench.cli.flutter_plant", "_diagnostics", ["flutter", "diagnostics"]),
    ("gncbench.cli.tether", "_solve", ["tether", "solve", "--l0", "1", "--lf", "2"]),
])
def test_a_command_runs_with_its_blas_thread_limit(subprocess_env, module, command, argv):
    """The limit reaches NumPy's and SciPy's BLAS although the command imports them only when
    it runs (threadpoolctl limits the libraries loaded when it is applied): the command,
    replaced by a probe, sees one thread in every BLAS pool, from a fresh process."""
    code = (f"import {module} as m\n"
            "def probe(args):\n"
            "    import numpy, scipy.linalg\n"
            "    from threadpoolctl import threadpool_info\n"
            "    print(sorted({(i['filepath'].rsplit('/', 1)[-1], i['num_threads'])\n"
            "                  for i in threadpool_info() if i['user_api'] == 'blas'}))\n"
            f"m.{command} = probe\n"
            "from gncbench.cli import main\n"
            f"main({argv!r})\n")
    env = {k: v for k, v in subprocess_env.items()
           if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=120, check=True)
    pools = eval(r.stdout.strip().splitlines()[-1])  # a list of (library, threads)
    assert len(pools) >= 2 and {n for _, n in pools} == {1}, pools
