"""Reductions of Monte Carlo sweeps: a probability estimated from n samples, with its interval.

A robustness study reports "probability of closed-loop stability" from a finite number of
random samples; the honest number is the estimate with a confidence interval. The Wilson score
interval is used (Wilson 1927; recommended over the normal-approximation "Wald" interval by
Brown, Cai and DasGupta, Statistical Science 16(2), 2001, because it keeps close to its nominal
coverage for small n and for p near 0 or 1, where stability probabilities usually are). It is
written out here (a closed form of a few lines) so that the core does not need scipy.stats;
the tests check it against ``scipy.stats.binomtest(...).proportion_ci(method="wilson")``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist

from .._validate import check_int, check_range
from ..errors import InputError

__all__ = ["DEFAULT_CONFIDENCE", "ProportionEstimate", "wilson_interval"]

#: Confidence level of the reported intervals unless a study states another.
DEFAULT_CONFIDENCE = 0.95


@dataclass(frozen=True)
class ProportionEstimate:
    """A probability estimated from Bernoulli samples.

    Attributes
    ----------
    successes : int
        Samples where the event happened (e.g. the closed loop was stable).
    trials : int
        Samples.
    p : float
        ``successes / trials``.
    low, high : float
        Wilson score interval at ``confidence``.
    confidence : float
        Confidence level of the interval, e.g. 0.95.
    """

    successes: int
    trials: int
    p: float
    low: float
    high: float
    confidence: float


def wilson_interval(
    successes: int, trials: int, confidence: float = DEFAULT_CONFIDENCE
) -> ProportionEstimate:
    """Estimate a probability from ``successes`` out of ``trials`` with its Wilson interval.

    Parameters
    ----------
    successes : int
        Number of samples where the event happened, ``0 <= successes <= trials``.
    trials : int
        Number of samples, ``trials >= 1``.
    confidence : float, optional
        Confidence level (-), ``0 < confidence < 1`` (default 0.95).

    Returns
    -------
    ProportionEstimate
        ``p = successes / trials`` and the interval ``[low, high]``, with
        ``low = (p + z²/2n - z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n)`` and ``high`` the same
        with ``+``, where ``z`` is the standard normal quantile of ``(1 + confidence) / 2``.

    Examples
    --------
    >>> est = wilson_interval(7, 20)
    >>> round(est.p, 3), round(est.low, 4), round(est.high, 4)
    (0.35, 0.1812, 0.5671)
    """
    n = check_int("trials", trials, 1)
    k = check_int("successes", successes, 0)
    if k > n:
        raise InputError("successes", successes, f"an integer 0 <= successes <= trials = {n}")
    c = check_range("confidence", confidence, 0.0, 1.0, lo_open=True, hi_open=True)
    z = NormalDist().inv_cdf(0.5 * (1.0 + c))
    p = k / n
    z2n = z * z / n
    centre = (p + 0.5 * z2n) / (1.0 + z2n)
    half = z * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / (1.0 + z2n)
    # k = 0 or k = n: the bound at the edge is exactly 0 or 1 (rounding could miss it)
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == n else min(1.0, centre + half)
    return ProportionEstimate(k, n, p, low, high, c)
