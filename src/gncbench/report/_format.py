"""Number formatting shared by the report's tables (private to the report layer).

One rule for every table: a missing value prints ``-``, and a value that is infinite or larger
in magnitude than :data:`DIVERGED_ABOVE` prints ``diverged``, never a 23-digit number.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["DIVERGED", "DIVERGED_ABOVE", "MISSING", "UNBOUNDED", "num"]

DIVERGED_ABOVE: float = 1.0e4
"""Magnitude above which a tabulated response is printed as ``diverged``. The report's
responses are to a 1 deg pitch disturbance or a 1 ft/s gust, and its ratios compare such
responses; ten thousand degrees (28 turns), or a ratio of ten thousand, is far past the
small-angle range in which the linear aerodynamics hold, so the run has diverged, and its
digits mean nothing. (The largest value in the report's tables that has not diverged is a
gain margin of about 80 dB.)"""
DIVERGED: str = "diverged"
"""Text of a diverged value."""
MISSING: str = "-"
"""Text of a value that was not computed (``None`` or NaN)."""
UNBOUNDED: str = "\u221e"
"""Text of a value that is infinite by definition, not by divergence (a gain margin with no
phase crossover), signed: ``-`` + UNBOUNDED for minus infinity."""


def num(x: Any, fmt: str = ".3f", *, unbounded: bool = False) -> str:
    """Format one table value: ``-`` if missing, ``diverged`` if beyond the threshold.

    Parameters
    ----------
    x : float or None
        The value, in the unit of its column.
    fmt : str
        :func:`format` code of a finite value (e.g. ``".3f"``, ``".2e"``).
    unbounded : bool
        The quantity may be infinite by definition (a gain margin, in dB): an infinite value
        prints as :data:`UNBOUNDED` with its sign instead of ``diverged``.

    Returns
    -------
    str
        ``MISSING`` for ``None`` or NaN, ``DIVERGED`` for an infinite value or one with
        ``abs(x) > DIVERGED_ABOVE``, else ``format(x, fmt)``.

    Examples
    --------
    >>> num(0.1234), num(None), num(float("nan")), num(1.5e22, ".2f"), num(3.46e96, ".3g")
    ('0.123', '-', '-', 'diverged', 'diverged')
    >>> num(float("-inf"), ".2f", unbounded=True)
    '-\u221e'

    """
    if x is None:
        return MISSING
    v = float(x)
    if math.isnan(v):
        return MISSING
    if math.isinf(v) and unbounded:
        return UNBOUNDED if v > 0 else f"-{UNBOUNDED}"
    if math.isinf(v) or abs(v) > DIVERGED_ABOVE:
        return DIVERGED
    return format(x, fmt)
