"""The compiled path: a :class:`FuzzySystem` packed into flat arrays for the Numba kernel
(:mod:`gncbench.fuzzy._kernel`), with scalar and (multi-threaded) batch evaluation.

Three evaluation paths give the same numbers (tested to 1e-12): :meth:`FuzzySystem.evaluate`
(NumPy, vectorised over a batch, any rule structure, both modes), and the packed kernel of
:func:`compile_system` (scalar :meth:`CompiledSystem.eval2`, batch :meth:`CompiledSystem.batch`,
and the raw :func:`gncbench.fuzzy.eval_point` for compiled simulation loops).

Hand-written because no Python library does what is needed: scikit-fuzzy has no bounded-sum
accumulation, pyfuzzylite 8 requires NumPy < 2, and they all sample the output universe and
cost milliseconds per evaluation.
"""

from __future__ import annotations

import contextlib
import itertools
import math
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._blas import available_cpus
from .._validate import check_int
from ..errors import InputError
from . import _kernel
from .membership import Gaussian
from .model import (
    ACCUMULATIONS,
    ACTIVATIONS,
    AND_OPS,
    DEFUZZIFIERS,
    OR_OPS,
    OUT_OF_RANGE,
    Antecedent,
    Clause,
    Rule,
    SystemDefinition,
    check_inputs,
)

__all__ = ["PARALLEL_MIN_ROWS", "CompiledSystem", "compile_system"]


# ---------------------------------------------------------------------- compiled path
@dataclass(frozen=True)
class CompiledSystem:
    """A :class:`FuzzySystem` packed into two flat arrays for the compiled kernel.

    Attributes
    ----------
    system : SystemDefinition
        The source system.
    idata : ndarray of int64
        Dimensions, operator codes, offsets, rule structure.
    fdata : ndarray of float64
        Ranges, membership-function points, weights, defaults.

    Notes
    -----
    Inside a Numba-compiled loop call ``gncbench.fuzzy.eval_point(x, idata, fdata, out)`` or,
    for two inputs and one output, ``gncbench.fuzzy.eval_point2(x0, x1, idata, fdata)``.
    The kernel clips or rejects inputs by the system's policy and raises InputError for NaN
    (with a fixed message: Numba exceptions carry compile-time constants only); the Python
    methods below check first and name the offending variable.
    """

    system: SystemDefinition
    idata: NDArray[np.int64]
    fdata: NDArray[np.float64]

    @contextlib.contextmanager
    def _named(self, rows: NDArray[np.float64]) -> Iterator[None]:
        """Turn the kernel's fixed-text error (no rule fires, no DEFAULT) into the system's
        own, which names the inputs and their values (the NumPy path finds the row)."""
        try:
            yield
        except InputError as exc:
            if exc.value != _kernel.NO_RULE_FIRES:
                raise
            self.system.evaluate({v.name: rows[:, i]
                                  for i, v in enumerate(self.system.inputs)})
            raise  # not reached: the NumPy path raises the same case, with the names

    def eval2(self, x0: float, x1: float) -> float:
        """First output of a two-input system at ``(x0, x1)`` (scalar fast path).

        Parameters
        ----------
        x0, x1 : float
            Values of the first and second input (their variables' units).

        Returns
        -------
        float
            Crisp value of the first output variable [its variable's unit].
        """
        if len(self.system.inputs) != 2:
            raise InputError("inputs", len(self.system.inputs), "a two-input system for eval2")
        a, b = float(x0), float(x1)
        policy = self.system.out_of_range
        for var, x in zip(self.system.inputs, (a, b), strict=True):
            if math.isnan(x) or (policy == "error" and not var.lo <= x <= var.hi):
                check_inputs(var, np.array([x]), policy)
        with self._named(np.array([[a, b]])):
            return float(_kernel.eval_point2(a, b, self.idata, self.fdata))

    def __call__(self, *x: float) -> NDArray[np.float64]:
        """Outputs at one input vector (inputs in the system's order).

        Parameters
        ----------
        *x : float
            One value per input variable, in the system's order (each in its variable's unit).

        Returns
        -------
        ndarray, shape (n_outputs,)
            Crisp value of each output variable, in the system's output order [unit of each
            output variable]; an output where no rule fires takes its DEFAULT.
        """
        xs = np.array(x, dtype=float).reshape(-1)
        if xs.size != len(self.system.inputs):
            raise InputError("x", x, f"{len(self.system.inputs)} input values")
        for var, xi in zip(self.system.inputs, xs, strict=True):
            check_inputs(var, np.array([xi]), self.system.out_of_range)
        out = np.empty(len(self.system.outputs))
        with self._named(xs[None, :]):
            _kernel.eval_point(xs, self.idata, self.fdata, out)
        return out

    def batch(self, x: ArrayLike, *, workers: int | None = None) -> NDArray[np.float64]:
        """Outputs at each row of ``x`` (n, n_inputs); returns (n, n_outputs).

        Uses the compiled kernel (equal to :meth:`FuzzySystem.evaluate` to 1e-12).

        Parameters
        ----------
        x : array_like, shape (n, n_inputs)
            Input rows, in the system's input order.
        workers : int, optional
            Threads for a large batch (1 to 256). The compiled kernel releases the GIL, so
            contiguous chunks of rows run in parallel; every row is evaluated by the same
            code as in the serial path, so the result is identical bit for bit. Default: the
            CPUs available to this process, for batches of at least
            :data:`PARALLEL_MIN_ROWS` rows (serial below).

        Returns
        -------
        ndarray, shape (n, n_outputs)
            Crisp outputs of each row, columns in the system's output order [unit of each output
            variable].
        """
        if workers is not None:
            workers = check_int("workers", workers, 1, 256)
        xs = np.ascontiguousarray(np.asarray(x, dtype=float))
        if xs.ndim != 2 or xs.shape[1] != len(self.system.inputs):
            raise InputError("x", xs.shape, f"shape (n, {len(self.system.inputs)})")
        for i, var in enumerate(self.system.inputs):
            check_inputs(var, xs[:, i], self.system.out_of_range)
        out = np.empty((xs.shape[0], len(self.system.outputs)))
        n = xs.shape[0]
        if workers is None:
            workers = available_cpus() if n >= PARALLEL_MIN_ROWS else 1
        workers = max(1, min(workers, n))
        if workers == 1:
            with self._named(xs):
                _kernel.eval_batch(xs, self.idata, self.fdata, out)
            return out
        bounds = [n * i // workers for i in range(workers + 1)]
        with self._named(xs), ThreadPoolExecutor(max_workers=workers) as pool:
            # row slices of C-contiguous arrays are contiguous views: each thread writes its own
            list(pool.map(lambda i: _kernel.eval_batch(
                xs[bounds[i]:bounds[i + 1]], self.idata, self.fdata,
                out[bounds[i]:bounds[i + 1]]), range(workers)))
        return out


PARALLEL_MIN_ROWS: int = 50_000
"""Batches of at least this many rows are split over threads by default (below, the thread
start-up costs more than it saves)."""


def _flat_rule(rule: Rule) -> tuple[int, dict[str, Clause]]:
    ant = rule.antecedent
    if isinstance(ant, Clause):
        items: tuple[Antecedent, ...] = (ant,)
        conn = 0
    else:
        items = ant.items
        conn = 0 if ant.op == "and" else 1
    by_var: dict[str, Clause] = {}
    for it in items:
        if not isinstance(it, Clause) or it.variable in by_var:
            raise InputError("rules", rule, "flat rules (one AND or OR of clauses, each input "
                             "at most once) for the compiled kernel; use FuzzySystem.evaluate")
        by_var[it.variable] = it
    return conn, by_var


def compile_system(fis: SystemDefinition) -> CompiledSystem:
    """Pack ``fis`` into the flat arrays of the compiled kernel.

    The kernel handles every operator and defuzzifier, piecewise-linear and Gaussian input
    terms, piecewise-linear output terms (exact centroid), and flat rules (a single AND or a
    single OR of clauses, each input at most once, NOT allowed).

    Parameters
    ----------
    fis : SystemDefinition
        The system to pack.

    Returns
    -------
    CompiledSystem
        The packed system (it keeps ``fis`` for messages and the fallbacks).

    Raises
    ------
    InputError
        A Gaussian output term or a nested rule (use :meth:`FuzzySystem.evaluate`).
    """
    for var in fis.outputs:
        if not var.is_piecewise_linear:
            raise InputError(f"{var.name}.terms", "Gaussian", "piecewise-linear output terms "
                             "for the compiled kernel; use FuzzySystem.evaluate (sampled)")
    nin, nout, nr = len(fis.inputs), len(fis.outputs), len(fis.rules)
    tmax = max(len(v.terms) for v in (*fis.inputs, *fis.outputs))
    pmax = 1
    for v in (*fis.inputs, *fis.outputs):
        for _, mf in v.terms:
            if mf.breakpoints is not None:
                pmax = max(pmax, len(mf.breakpoints))
    f: dict[int, NDArray] = {}
    i: dict[int, NDArray] = {}
    k = _kernel
    f[k.F_INLO] = np.array([v.lo for v in fis.inputs])
    f[k.F_INHI] = np.array([v.hi for v in fis.inputs])
    inpx = np.zeros((nin, tmax, pmax))
    inpy = np.zeros((nin, tmax, pmax))
    ingm = np.zeros((nin, tmax))
    ings = np.ones((nin, tmax))
    inkind = np.zeros((nin, tmax), dtype=np.int64)
    innp = np.zeros((nin, tmax), dtype=np.int64)
    for a, var in enumerate(fis.inputs):
        for t, (_, mf) in enumerate(var.terms):
            if isinstance(mf, Gaussian):
                inkind[a, t] = k.KIND_GAUSS
                ingm[a, t], ings[a, t] = mf.mean, mf.sigma
            else:
                bp = mf.breakpoints
                innp[a, t] = len(bp)
                inpx[a, t, :len(bp)] = [p[0] for p in bp]
                inpy[a, t, :len(bp)] = [p[1] for p in bp]
    f[k.F_INPX], f[k.F_INPY], f[k.F_INGM], f[k.F_INGS] = inpx, inpy, ingm, ings
    i[k.I_INNT] = np.array([len(v.terms) for v in fis.inputs])
    i[k.I_INKIND], i[k.I_INNP] = inkind, innp
    ant = -np.ones((nr, nin), dtype=np.int64)
    neg = np.zeros((nr, nin), dtype=np.int64)
    conn = np.zeros(nr, dtype=np.int64)
    cons = -np.ones((nr, nout), dtype=np.int64)
    for r, rule in enumerate(fis.rules):
        conn[r], by_var = _flat_rule(rule)
        for a, var in enumerate(fis.inputs):
            if var.name in by_var:
                c = by_var[var.name]
                ant[r, a] = var.term_names.index(c.term)
                neg[r, a] = int(c.negated)
        for o, var in enumerate(fis.outputs):
            for v, t in rule.consequents:
                if v == var.name:
                    if cons[r, o] >= 0:
                        raise InputError("rules", rule, "one term per output per rule")
                    cons[r, o] = var.term_names.index(t)
    f[k.F_RW] = np.array([r.weight for r in fis.rules])
    i[k.I_ANT], i[k.I_NEG], i[k.I_CONN], i[k.I_CONS] = ant, neg, conn, cons
    f[k.F_OUTLO] = np.array([v.lo for v in fis.outputs])
    f[k.F_OUTHI] = np.array([v.hi for v in fis.outputs])
    opx = np.zeros((nout, tmax, pmax))
    opy = np.zeros((nout, tmax, pmax))
    onp = np.zeros((nout, tmax), dtype=np.int64)
    for o, var in enumerate(fis.outputs):
        for t, (_, mf) in enumerate(var.terms):
            bp = mf.breakpoints
            onp[o, t] = len(bp)
            opx[o, t, :len(bp)] = [p[0] for p in bp]
            opy[o, t, :len(bp)] = [p[1] for p in bp]
    f[k.F_OUTPX], f[k.F_OUTPY] = opx, opy
    f[k.F_OUTDEF] = np.array([np.nan if v.default is None else v.default for v in fis.outputs])
    i[k.I_OUTNT] = np.array([len(v.terms) for v in fis.outputs])
    i[k.I_OUTNP] = onp
    i[k.I_OUTMETH] = np.array([DEFUZZIFIERS.index(v.method) for v in fis.outputs])

    header = np.zeros(k.HEADER, dtype=np.int64)
    header[k.H_NIN], header[k.H_NOUT], header[k.H_NR] = nin, nout, nr
    header[k.H_TMAX], header[k.H_P] = tmax, pmax
    header[k.H_AND] = AND_OPS.index(fis.and_op)
    header[k.H_OR] = OR_OPS.index(fis.or_op)
    header[k.H_ACT] = ACTIVATIONS.index(fis.activation)
    header[k.H_ACCU] = ACCUMULATIONS.index(fis.accumulation)
    header[k.H_POLICY] = OUT_OF_RANGE.index(fis.out_of_range)
    header[k.H_CONT] = int(all(
        all(x1 > x0 for (x0, _), (x1, _) in itertools.pairwise(mf.breakpoints))
        for v in fis.outputs for _, mf in v.terms
    ))
    fparts, off = [], 0
    for key in sorted(f):
        header[key] = off
        arr = np.asarray(f[key], dtype=float).ravel()
        fparts.append(arr)
        off += arr.size
    iparts, ioff = [header], k.HEADER
    for key in sorted(i):
        header[key] = ioff
        arr = np.asarray(i[key], dtype=np.int64).ravel()
        iparts.append(arr)
        ioff += arr.size
    fdata = np.concatenate(fparts) if fparts else np.zeros(0)
    idata = np.concatenate(iparts)
    return CompiledSystem(fis, idata, fdata)
