"""The NumPy inference engine of :meth:`FuzzySystem.evaluate`: firing degrees, activated
sets, aggregation and defuzzification, vectorised over a batch of inputs.

Exactness. When every term of an output is piecewise linear (triangular, trapezoidal, point
list), the aggregated set is piecewise linear and is integrated in closed form between its
breakpoints: the term points, the points where a min-clipped set meets its level, the points
where a bounded sum reaches 1 and, for max accumulation, where two activated sets cross. The
result is exact up to floating-point rounding (about 1e-15 relative). With a Gaussian output
term the aggregated set is sampled at ``samples`` equally spaced points of the output range and
integrated by the trapezoidal rule (the *sampled mode*); its error is O(h^2) with h the spacing,
see ``docs/fuzzy.md`` for the measured constant.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from . import _kernel
from .model import Antecedent, Clause, OutputVariable, SystemDefinition

__all__ = ["firing", "output"]


# ---------------------------------------------------------------------- NumPy engine
def _and(op: str, a: NDArray, b: NDArray) -> NDArray:
    if op == "min":
        return np.minimum(a, b)
    if op == "prod":
        return a * b
    return np.maximum(0.0, a + b - 1.0)


def _or(op: str, a: NDArray, b: NDArray) -> NDArray:
    if op == "max":
        return np.maximum(a, b)
    if op == "bsum":
        return np.minimum(1.0, a + b)
    return a + b - a * b


def firing(fis: SystemDefinition, xs: Sequence[NDArray]) -> NDArray:
    """Degrees of fulfilment of every rule (weights included), shape (n, n_rules).

    Parameters
    ----------
    fis : SystemDefinition
        The system.
    xs : sequence of ndarray, shape (n,)
        Input values, one array per input variable in the system's order, already clipped
        (their variables' units).

    Returns
    -------
    ndarray, shape (n, n_rules)
        Degree of fulfilment of each rule at each point, times the rule's weight, in [0, 1]
        (dimensionless).
    """
    cache: dict[tuple[int, str], NDArray] = {}
    pos = {v.name: i for i, v in enumerate(fis.inputs)}

    def mu(c: Clause) -> NDArray:
        key = (pos[c.variable], c.term)
        if key not in cache:
            var = fis.inputs[key[0]]
            cache[key] = np.asarray(var.term(c.term)(xs[key[0]]), dtype=float)
        m = cache[key]
        return 1.0 - m if c.negated else m

    def ev(ant: Antecedent) -> NDArray:
        if isinstance(ant, Clause):
            return mu(ant)
        vals = [ev(item) for item in ant.items]
        acc = vals[0]
        for v in vals[1:]:
            acc = _and(fis.and_op, acc, v) if ant.op == "and" else _or(fis.or_op, acc, v)
        return acc

    n = xs[0].size
    out = np.empty((n, len(fis.rules)))
    for r, rule in enumerate(fis.rules):
        out[:, r] = ev(rule.antecedent) * rule.weight
    return out


def _activated_sets(fis: SystemDefinition, o: int, fire: NDArray) -> tuple[NDArray, list[str]]:
    """Activation levels (n, J) and the term of each activated set."""
    var = fis.outputs[o]
    cols: list[NDArray] = []
    terms: list[str] = []
    if fis.accumulation == "max":
        # max over rules with the same consequent term is exact for min and prod activation
        for t in var.term_names:
            idx = [r for r, rule in enumerate(fis.rules) if (var.name, t) in rule.consequents]
            if idx:
                cols.append(fire[:, idx].max(axis=1))
                terms.append(t)
    else:
        for r, rule in enumerate(fis.rules):
            for v, t in rule.consequents:
                if v == var.name:
                    cols.append(fire[:, r])
                    terms.append(t)
    w = np.stack(cols, axis=1) if cols else np.zeros((fire.shape[0], 0))
    return w, terms


def _set_values(fis: SystemDefinition, var: OutputVariable, w: NDArray, terms: list[str],
                y: NDArray) -> NDArray:
    """Activated-set values at points y (n, m); returns (n, m, J)."""
    out = np.empty((*y.shape, len(terms)))
    for j, t in enumerate(terms):
        m = var.term(t)(y)
        wj = w[:, j][:, None]
        out[..., j] = np.minimum(wj, m) if fis.activation == "min" else wj * m
    return out


def _aggregate(accu: str, vals: NDArray) -> NDArray:
    if accu == "max":
        return vals.max(axis=-1, initial=0.0)
    s = vals.sum(axis=-1)
    return np.minimum(s, 1.0) if accu == "bsum" else s


def output(fis: SystemDefinition, o: int, fire: NDArray, exact: bool) -> NDArray:
    """Crisp values of output ``o`` (its unit) for the firing degrees ``fire``; NaN where no
    rule fires.

    Parameters
    ----------
    fis : SystemDefinition
        The system.
    o : int
        Index of the output variable.
    fire : ndarray, shape (n, n_rules)
        Degrees of fulfilment (:func:`firing`), in [0, 1] (-).
    exact : bool
        Exact (piecewise-linear) integration, else the sampled mode.

    Returns
    -------
    ndarray, shape (n,)
        Crisp value of output ``o`` at each point [its variable's unit]; NaN where no rule
        fires (the caller applies the DEFAULT).
    """
    var = fis.outputs[o]
    w, terms = _activated_sets(fis, o, fire)
    n = fire.shape[0]
    if not terms:
        return np.full(n, np.nan)
    if exact:
        ya, yb, fa, fb = _exact_pieces(fis, var, w, terms)
    else:
        y = np.linspace(var.lo, var.hi, fis.samples)
        f = _aggregate(fis.accumulation, _set_values(fis, var, w, terms,
                                                     np.broadcast_to(y, (n, y.size))))
        ya = np.broadcast_to(y[:-1], (n, y.size - 1))
        yb = np.broadcast_to(y[1:], (n, y.size - 1))
        fa, fb = f[:, :-1], f[:, 1:]
    return _defuzzify(var.method, var.lo, var.hi, ya, yb, fa, fb)


def _exact_pieces(fis: SystemDefinition, var: OutputVariable, w: NDArray,
                  terms: list[str]) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Linear pieces (ya, yb, fa, fb), each (n, M), of the aggregated piecewise-linear set."""
    n = w.shape[0]
    lo, hi = var.lo, var.hi
    fixed = [lo, hi]
    for t in dict.fromkeys(terms):
        fixed += [x for x, _ in var.term(t).breakpoints if lo < x < hi]
    cols = [np.broadcast_to(np.array(fixed), (n, len(fixed)))]
    if fis.activation == "min":
        for j, t in enumerate(terms):
            bp = var.term(t).breakpoints
            wj = w[:, j]
            for (x0, y0), (x1, y1) in itertools.pairwise(bp):
                cross = (y0 - wj) * (y1 - wj) < 0.0
                with np.errstate(all="ignore"):
                    x = x0 + (wj - y0) / (y1 - y0) * (x1 - x0)
                cols.append(np.where(cross, np.clip(x, lo, hi), lo)[:, None])
    pts = np.sort(np.concatenate(cols, axis=1), axis=1)
    a, b = pts[:, :-1], pts[:, 1:]
    h = b - a
    v1 = _set_values(fis, var, w, terms, a + h / 3.0)
    v2 = _set_values(fis, var, w, terms, a + 2.0 * h / 3.0)
    fa_s = 2.0 * v1 - v2  # (n, K, J), exact end values of the linear pieces
    fb_s = 2.0 * v2 - v1
    if fis.accumulation == "max":
        jj = len(terms)
        ts = []
        for i in range(jj):
            for j in range(i + 1, jj):
                da = fa_s[..., i] - fa_s[..., j]
                db = fb_s[..., i] - fb_s[..., j]
                with np.errstate(all="ignore"):
                    t = np.where(da * db < 0.0, da / (da - db), 1.0)
                ts.append(t)
        s = np.sort(np.stack([np.zeros_like(a), *ts, np.ones_like(a)], axis=-1), axis=-1)
        vals = fa_s[..., None, :] + s[..., :, None] * (fb_s - fa_s)[..., None, :]
        g = vals.max(axis=-1)  # (n, K, S)
        ya = a[..., None] + s[..., :-1] * h[..., None]
        yb = a[..., None] + s[..., 1:] * h[..., None]
        return (ya.reshape(n, -1), yb.reshape(n, -1), g[..., :-1].reshape(n, -1),
                g[..., 1:].reshape(n, -1))
    sa = fa_s.sum(axis=-1)
    sb = fb_s.sum(axis=-1)
    if fis.accumulation != "bsum":
        return a, b, sa, sb
    cross = (sa - 1.0) * (sb - 1.0) < 0.0
    with np.errstate(all="ignore"):
        m = np.where(cross, a + (1.0 - sa) / (sb - sa) * h, b)
    ya = np.stack([a, m], axis=-1).reshape(n, -1)
    yb = np.stack([m, b], axis=-1).reshape(n, -1)
    fm = np.where(cross, 1.0, np.minimum(sb, 1.0))
    fa = np.stack([np.minimum(sa, 1.0), fm], axis=-1).reshape(n, -1)
    fb = np.stack([fm, np.minimum(sb, 1.0)], axis=-1).reshape(n, -1)
    return ya, yb, fa, fb


def _defuzzify(method: str, lo: float, hi: float, ya: NDArray, yb: NDArray, fa: NDArray,
               fb: NDArray) -> NDArray:
    """Defuzzify linear pieces (n, M); NaN where the area is zero."""
    h = np.maximum(yb - ya, 0.0)
    c = 0.5 * (lo + hi)
    ua, ub = ya - c, yb - c
    pa = 0.5 * h * (fa + fb)
    area = pa.sum(axis=1)
    ok = area > 0.0
    safe = np.where(ok, area, 1.0)
    if method == "centroid":
        mom = (h / 6.0 * (fa * (2.0 * ua + ub) + fb * (ua + 2.0 * ub))).sum(axis=1)
        y = c + mom / safe
    elif method == "bisector":
        cum = np.cumsum(pa, axis=1)
        half = 0.5 * area
        k = np.argmax(cum >= half[:, None] * (1.0 - 1e-15), axis=1)
        rows = np.arange(ya.shape[0])
        before = np.where(k > 0, cum[rows, np.maximum(k - 1, 0)], 0.0)
        r = np.maximum(half - before, 0.0)
        f0, f1, hk = fa[rows, k], fb[rows, k], h[rows, k]
        with np.errstate(all="ignore"):
            kq = np.where(hk > 0, (f1 - f0) / (2.0 * hk), 0.0)
            den = f0 + np.sqrt(np.maximum(f0 * f0 + 4.0 * kq * r, 0.0))
            s = np.where(den > 0, 2.0 * r / den, 0.0)
        y = ya[rows, k] + np.clip(s, 0.0, hk)
    else:
        live = h > 0
        fmax = np.where(live, np.maximum(fa, fb), 0.0).max(axis=1)
        thr = (fmax * (1.0 - _kernel.MAX_REL_TOL))[:, None]
        at_a = live & (fa >= thr)
        at_b = live & (fb >= thr)
        left = np.minimum(np.where(at_a, ya, np.inf).min(axis=1),
                          np.where(at_b, yb, np.inf).min(axis=1))
        right = np.maximum(np.where(at_a, ya, -np.inf).max(axis=1),
                           np.where(at_b, yb, -np.inf).max(axis=1))
        if method == "lm":
            y = left
        elif method == "rm":
            y = right
        else:
            plat = at_a & at_b
            plen = np.where(plat, h, 0.0).sum(axis=1)
            pm = np.where(plat, h * 0.5 * (ya + yb), 0.0).sum(axis=1)
            with np.errstate(all="ignore"):
                y = np.where(plen > 0, pm / np.where(plen > 0, plen, 1.0), 0.5 * (left + right))
    return np.where(ok, y, np.nan)
