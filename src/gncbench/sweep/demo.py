"""A representative small numerical case, to benchmark a sweep and try a cluster.

:func:`random_closed_loop` is the kind of work a robustness study does per sample: draw a
random 8-state plant and gain, form the closed loop, take its eigenvalues and integrate a short
initial-condition response. It has no physical meaning; it exists so that the sweep engine can
be measured and a cluster checked end to end before a real study runs on it::

    python -m gncbench.sweep.demo --samples 200 --scheduler serial
    python -m gncbench.sweep.demo --samples 2000 --scheduler tcp://10.0.0.5:8786 --json

The command prints the number of stable closed loops and the sweep's counts. Exit status: 0,
2 for bad input (one line on standard error), 1 if the sweep machinery failed, 130 if
interrupted.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ..errors import InputError
from .arguments import add_sweep_arguments, sweep_options
from .errors import SweepError

if TYPE_CHECKING:
    import numpy as np

# NumPy, SciPy and the engine are imported where they are used, so that ``--help`` and a bad
# option answer at once (the command-line start-up budget, ``benchmarks/bench_cli.py``).

__all__ = ["DEMO_HORIZON", "DEMO_INPUTS", "DEMO_STATES", "main", "random_closed_loop"]

#: States of the random plant (the size of a reduced aeroelastic model with actuator).
DEMO_STATES = 8
#: Control inputs of the random plant.
DEMO_INPUTS = 2
#: Length of the simulated response (s).
DEMO_HORIZON = 1.0
#: Relative and absolute tolerances of the response integration.
DEMO_RTOL = 1e-8
DEMO_ATOL = 1e-10


def random_closed_loop(case: Any, rng: np.random.Generator) -> dict[str, Any]:
    """Draw a random plant and gain; return closed-loop stability and a short response.

    Parameters
    ----------
    case : object
        Unused label of the sample (the randomness comes from ``rng``).
    rng : numpy.random.Generator
        The case's random stream.

    Returns
    -------
    dict
        ``max_real_eig`` (1/s), the largest real part of the closed-loop eigenvalues;
        ``stable`` (bool); ``x_end`` the state after :data:`DEMO_HORIZON` seconds from a random
        unit initial state; ``nfev`` the right-hand-side evaluations of the integration.
    """
    import numpy as np
    from scipy.integrate import solve_ivp

    n, m = DEMO_STATES, DEMO_INPUTS
    a = rng.standard_normal((n, n)) / np.sqrt(n) - np.eye(n)
    b = rng.standard_normal((n, m))
    k = 0.3 * rng.standard_normal((m, n))
    a_cl = a - b @ k
    x0 = rng.standard_normal(n)
    x0 /= np.linalg.norm(x0)
    eig = np.linalg.eigvals(a_cl)
    sol = solve_ivp(lambda _t, x: a_cl @ x, (0.0, DEMO_HORIZON), x0, method="RK45",
                    rtol=DEMO_RTOL, atol=DEMO_ATOL)
    if not sol.success:
        raise RuntimeError(f"response integration failed: {sol.message}")
    max_re = float(np.max(eig.real))
    return {"max_real_eig": max_re, "stable": max_re < 0.0, "x_end": sol.y[:, -1],
            "nfev": int(sol.nfev)}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the demo sweep from the command line; return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        Command-line arguments; default ``sys.argv[1:]``.
    """
    parser = argparse.ArgumentParser(prog="python -m gncbench.sweep.demo",
                                     description="Benchmark/smoke-test sweep of random "
                                     "8-state closed loops.")
    add_sweep_arguments(parser, default_samples=200)
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    args = parser.parse_args(argv)
    from .._io import dumps_json
    from .backends import quiet_dask_logs
    from .engine import run_sweep

    try:
        opts = sweep_options(args)
        with quiet_dask_logs(opts.scheduler):  # a lost scheduler: our one line, no tracebacks
            res = run_sweep(random_closed_loop, opts.samples, **opts.run_kwargs())
    except InputError as exc:
        print(f"gncbench: error: {exc}", file=sys.stderr)
        return 2
    except SweepError as exc:
        print(f"gncbench: sweep failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("gncbench: interrupted (completed cases are in the results file)",
              file=sys.stderr)
        return 130
    n_stable = sum(bool(v and v["stable"]) for v in res.values)
    summary = {**res.summary(), "n_stable": n_stable}
    if args.json:
        sys.stdout.write(dumps_json(summary))
    else:
        print(f"{n_stable} of {res.n_cases} closed loops stable ({res.n_failed} failed) on "
              f"{res.backend} in {res.wall_seconds:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
