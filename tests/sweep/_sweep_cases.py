"""Case functions for the sweep tests (importable by worker processes and Dask workers)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

#: Seconds a "slow" case sleeps, so that a worker can be killed while cases are running.
SLOW_CASE_SECONDS = 0.08


def eig_case(case: Any, rng: np.random.Generator) -> dict[str, Any]:
    """Eigenvalues of a random 8x8 matrix shifted by the case value, plus raw draws."""
    shift = float(case["shift"]) if isinstance(case, dict) else 0.0
    a = rng.standard_normal((8, 8)) - shift * np.eye(8)
    eig = np.linalg.eigvals(a)
    return {"max_re": float(np.max(eig.real)), "trace": float(np.trace(a)),
            "draws": rng.random(3), "gram": a @ a.T}


def slow_eig_case(case: Any, rng: np.random.Generator) -> dict[str, Any]:
    """:func:`eig_case` after a short sleep."""
    time.sleep(SLOW_CASE_SECONDS)
    return eig_case(case, rng)


def flaky_case(case: Any, rng: np.random.Generator) -> float:
    """Fails deterministically on every case index that is 3 mod 4."""
    x = float(rng.random())
    if case % 4 == 3:
        raise ValueError(f"case {case} rejected")
    return x


def interrupt_at_five(case: Any, rng: np.random.Generator) -> dict[str, Any]:
    """Like :func:`eig_case`, but case 5 behaves like the user pressing Ctrl-C."""
    if case == 5:
        raise KeyboardInterrupt
    return eig_case(case, rng)


def pid_case(case: Any, rng: np.random.Generator) -> int:
    """The id of the process that ran the case."""
    import os

    return os.getpid()


def scaled_case(case: Any, rng: np.random.Generator, scale: float = 1.0,
                tag: object = None) -> float:
    """A random draw times ``scale`` (``tag`` is ignored; it may be any object)."""
    return scale * float(rng.random())


def die_once_case(case: Any, rng: np.random.Generator, marker: str, victim: int) -> Any:
    """Like :func:`eig_case`, but the process running case ``victim`` dies abruptly the
    first time (``marker`` records that it happened); ``victim = -1`` dies every time on
    case 1."""
    import os
    from pathlib import Path

    if victim == -1 and case == 1:
        os._exit(70)
    if case == victim and not Path(marker).exists():
        Path(marker).write_text("died")
        os._exit(70)
    return eig_case(case, rng)


def interrupt_at(case: Any, rng: np.random.Generator, stop: int) -> dict[str, Any]:
    """Like :func:`eig_case`, but case ``stop`` behaves like the user pressing Ctrl-C."""
    if case == stop:
        raise KeyboardInterrupt
    return eig_case(case, rng)


def slow_marked_case(case: Any, rng: np.random.Generator, started: str) -> dict[str, Any]:
    """:func:`slow_eig_case` that first leaves a file ``{case}-{pid}`` in folder ``started``."""
    import os
    from pathlib import Path

    (Path(started) / f"{case}-{os.getpid()}").touch()
    return slow_eig_case(case, rng)


def blas_threads_case(case: Any, rng: np.random.Generator) -> int:
    """The largest thread count of the BLAS pools of the process that ran the case."""
    from threadpoolctl import threadpool_info

    return max((p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"),
               default=1)
