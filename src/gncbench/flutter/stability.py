"""The one test of asymptotic stability used throughout :mod:`gncbench.flutter`.

A continuous-time linear system is asymptotically stable when every eigenvalue ``lambda`` of
its state matrix has a negative real part. Eigenvalues computed in floating point carry a
rounding error of order ``eps * ||A||`` (about 1e-10 1/s for the largest closed-loop matrices
of this package), so a real part within that of zero cannot be told apart from a marginal
mode. The test therefore asks for

    max Re(lambda) < -STABILITY_TOL,

with the tolerance :data:`STABILITY_TOL` stated once here and used by the evaluation, the
closed-loop boundary, the robustness study, the linear study and the stable/unstable split of
the model reduction. It is a numerical tolerance, not a design requirement: the decay rate a
design must achieve is :data:`gncbench.flutter.controllers.fuzzy.tuning.REQUIRED_DECAY_RATE`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["STABILITY_TOL", "is_stable", "stability_excess"]

STABILITY_TOL: float = 1e-9
"""Tolerance of the stability test, 1/s: stable when every ``Re(lambda) < -STABILITY_TOL``."""


def stability_excess(eigenvalues: ArrayLike, axis: int | None = None) -> Any:
    """How far the least stable eigenvalue is from passing the stability test, 1/s.

    ``max Re(lambda) + STABILITY_TOL``: negative exactly when :func:`is_stable` holds, and
    continuous in the eigenvalues, so that its zero along a parameter is the stability
    boundary a root finder looks for.

    Parameters
    ----------
    eigenvalues : array_like of complex or float
        Eigenvalues of the state matrix, or only their real parts (for example the spectral
        abscissa of each of several systems), 1/s.
    axis : int, optional
        Axis along which the eigenvalues of one system lie (default: all of them are one
        system's).

    Returns
    -------
    float or numpy.ndarray
        The excess, 1/s (an array without ``axis`` when ``axis`` is given); ``-inf`` for no
        eigenvalues (a static system is stable).

    Examples
    --------
    >>> stability_excess([-1.0 + 2.0j, -1.0 - 2.0j, -0.5])
    -0.499999999
    """
    re = np.real(np.asarray(eigenvalues))
    if axis is None:
        re = re.ravel()
        return float(np.max(re, initial=-np.inf)) + STABILITY_TOL
    return np.max(re, axis=axis, initial=-np.inf) + STABILITY_TOL


def is_stable(eigenvalues: ArrayLike, axis: int | None = None) -> Any:
    """True when every eigenvalue passes the stability test (:data:`STABILITY_TOL`).

    Parameters
    ----------
    eigenvalues : array_like of complex or float
        Eigenvalues of the state matrix, or only their real parts, 1/s.
    axis : int, optional
        Axis along which the eigenvalues of one system lie (default: all of them are one
        system's).

    Returns
    -------
    bool or numpy.ndarray of bool
        Asymptotically stable with the numerical tolerance (per system when ``axis`` is
        given).

    Examples
    --------
    >>> is_stable([-1.0, -2.0 + 3.0j, -2.0 - 3.0j]), is_stable([-1.0, -1e-14])
    (True, False)
    >>> is_stable([[-1.0], [0.5], [-1e-12]], axis=1).tolist()
    [True, False, False]
    """
    ex = stability_excess(eigenvalues, axis)
    return bool(ex < 0.0) if axis is None else ex < 0.0
