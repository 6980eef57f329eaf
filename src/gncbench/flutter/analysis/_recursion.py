"""The compiled sample recursion of the seeded turbulence simulation.

A module of its own so that :mod:`gncbench.flutter.analysis.simulate` loads Numba only when a
record is simulated (:func:`~gncbench.flutter.analysis.simulate.simulate_turbulence`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gncbench.fuzzy import jit

__all__ = ["noise_recursion"]


@jit
def noise_recursion(xs: NDArray[np.float64], phi_t: NDArray[np.float64]) -> None:
    """``xs[k] += xs[k - 1] @ phi_t`` for k = 1, 2, ... in place (rows: samples; C order).

    Compiled: in a Python loop the per-sample NumPy calls took most of the time of the
    5000-sample records of the 24-point evaluations. Each element of the product is summed
    over the state in index order (the loop over the columns vectorises without reordering a
    sum).

    Parameters
    ----------
    xs : ndarray, shape (nt, n)
        On entry: row 0 the initial state, row k >= 1 the noise increment of sample k; on
        exit: the states (state units of the loop), C order.
    phi_t : ndarray, shape (n, n)
        Transpose of the one-sample transition matrix (-), C order.
    """
    nt, n = xs.shape
    acc = np.empty(n)
    for k in range(1, nt):
        acc[:] = 0.0
        for i in range(n):
            xi = xs[k - 1, i]
            for j in range(n):
                acc[j] += xi * phi_t[i, j]
        for j in range(n):
            xs[k, j] += acc[j]
