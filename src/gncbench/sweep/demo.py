"""A representative small numerical case, to benchmark a sweep and try a cluster.

:func:`random_closed_loop` is the kind of work a robustness study does per sample: draw a
random 8-state plant and gain, form the closed loop, take its eigenvalues and integrate a short
initial-condition response. It has no physical meaning; it exists so that the sweep engine can
be measured and a cluster checked end to end before a real study runs on it; the command
``gncbench sweep demo`` (:mod:`gncbench.cli.sweep`) runs it::

    gncbench sweep demo --samples 200 --scheduler serial
    gncbench sweep demo --samples 2000 --scheduler tcp://10.0.0.5:8786 --json
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["DEMO_HORIZON", "DEMO_INPUTS", "DEMO_STATES", "random_closed_loop"]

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
