"""The Mamdani fuzzy-inference system: :class:`FuzzySystem`, one rule block, evaluated by the
NumPy engine (:mod:`.engine`) or packed for the compiled kernel (:mod:`.compiled`).

The parts (variables, rules, operator names) are in :mod:`.model`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import check_choice, check_int
from ..errors import InputError
from .compiled import CompiledSystem, compile_system
from .engine import firing, output
from .model import (
    ACCUMULATIONS,
    ACTIVATIONS,
    AND_OPS,
    DEFAULT_SAMPLES,
    MAX_RULES,
    OR_OPS,
    OUT_OF_RANGE,
    InputVariable,
    OutputVariable,
    Rule,
    check_inputs,
    check_name,
    clauses,
)

__all__ = ["FuzzySystem"]


# Rows evaluated at once by the NumPy path, at most, and the target size of its largest
# temporary array (elements), which bounds its memory to a few tens of MB.
_CHUNK = 2048


_CHUNK_ELEMENTS = 1_000_000


@dataclass(frozen=True)
class FuzzySystem:
    """A Mamdani fuzzy-inference system with one rule block.

    Parameters
    ----------
    inputs : sequence of InputVariable
    outputs : sequence of OutputVariable
    rules : sequence of Rule
    and_op, or_op, activation, accumulation : str
        Operators; see the module docstring for the choices.
    name : str
        Name of the function block.
    out_of_range : str
        ``"clip"`` (default) clips inputs to their range, ``"error"`` raises InputError.
    samples : int
        Number of samples of each output range in the sampled mode, >= 11.

    Examples
    --------
    >>> from gncbench.fuzzy import Triangular
    >>> e = InputVariable("e", -1, 1, (("N", Triangular(-2, -1, 1)), ("P", Triangular(-1, 1, 2))))
    >>> u = OutputVariable("u", 0, 1, (("L", Triangular(-1, 0, 1)), ("H", Triangular(0, 1, 2))))
    >>> fis = FuzzySystem((e,), (u,), (Rule.conjunction({"e": "N"}, {"u": "L"}),
    ...                                 Rule.conjunction({"e": "P"}, {"u": "H"})))
    >>> round(float(fis.evaluate({"e": 0.0})["u"]), 12)
    0.5
    """

    inputs: tuple[InputVariable, ...]
    outputs: tuple[OutputVariable, ...]
    rules: tuple[Rule, ...]
    and_op: str = "min"
    or_op: str = "max"
    activation: str = "min"
    accumulation: str = "max"
    name: str = "fis"
    out_of_range: str = "clip"
    samples: int = DEFAULT_SAMPLES

    def __post_init__(self) -> None:
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "rules", tuple(self.rules))
        check_name("name", self.name)
        check_choice("and_op", self.and_op, AND_OPS)
        check_choice("or_op", self.or_op, OR_OPS)
        check_choice("activation", self.activation, ACTIVATIONS)
        check_choice("accumulation", self.accumulation, ACCUMULATIONS)
        check_choice("out_of_range", self.out_of_range, OUT_OF_RANGE)
        object.__setattr__(self, "samples", check_int("samples", self.samples, 11))
        if not self.inputs or not self.outputs:
            raise InputError("inputs/outputs", len(self.inputs), "at least one of each")
        names = [v.name for v in (*self.inputs, *self.outputs)]
        if len(set(names)) != len(names):
            raise InputError("variables", names, "distinct variable names")
        if not all(isinstance(v, InputVariable) for v in self.inputs):
            raise InputError("inputs", self.inputs, "InputVariable objects")
        if not all(isinstance(v, OutputVariable) for v in self.outputs):
            raise InputError("outputs", self.outputs, "OutputVariable objects")
        if len(self.rules) > MAX_RULES:
            raise InputError("rules", f"<{len(self.rules)} rules>", f"at most {MAX_RULES} rules",
                             "the evaluation's memory grows with the square of the rule count")
        ins = {v.name: v for v in self.inputs}
        outs = {v.name: v for v in self.outputs}
        for k, rule in enumerate(self.rules):
            if not isinstance(rule, Rule):
                raise InputError(f"rules[{k}]", rule, "a Rule")
            for c in clauses(rule.antecedent):
                if c.variable not in ins:
                    raise InputError(f"rules[{k}]", c.variable, "an input variable: "
                                     + ", ".join(ins))
                if c.term not in ins[c.variable].term_names:
                    raise InputError(f"rules[{k}]", f"{c.variable} IS {c.term}",
                                     f"a term of {c.variable}: "
                                     + ", ".join(ins[c.variable].term_names))
            for v, t in rule.consequents:
                if v not in outs:
                    raise InputError(f"rules[{k}]", v, "an output variable: " + ", ".join(outs))
                if t not in outs[v].term_names:
                    raise InputError(f"rules[{k}]", f"{v} IS {t}",
                                     f"a term of {v}: " + ", ".join(outs[v].term_names))

    # ------------------------------------------------------------------ evaluation
    def _prepare(self, inputs: Mapping[str, ArrayLike]) -> tuple[list[NDArray], tuple[int, ...]]:
        if not isinstance(inputs, Mapping):
            raise InputError("inputs", type(inputs).__name__, "a mapping {input name: value}")
        unknown = set(inputs) - {v.name for v in self.inputs}
        if unknown:
            raise InputError("inputs", sorted(unknown), "input variables: "
                             + ", ".join(v.name for v in self.inputs))
        arrays = []
        for var in self.inputs:
            if var.name not in inputs:
                raise InputError(var.name, None, "a value (missing input)")
            try:
                x = np.asarray(inputs[var.name], dtype=float)
            except (TypeError, ValueError):
                raise InputError(var.name, inputs[var.name], "real numbers") from None
            arrays.append(x)
        try:
            arrays = list(np.broadcast_arrays(*arrays))
        except ValueError:
            raise InputError("inputs", [a.shape for a in arrays], "broadcastable shapes") from None
        shape = arrays[0].shape
        out = []
        for var, x in zip(self.inputs, arrays, strict=True):
            x = x.ravel()
            check_inputs(var, x, self.out_of_range)
            out.append(np.clip(x, var.lo, var.hi))
        return out, shape

    def firing(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """Degrees of fulfilment of the rules, weights included, shape ``(*batch, n_rules)``.

        Parameters
        ----------
        inputs : mapping of str to array_like
            Value(s) of every input variable (its unit), broadcast together.

        Returns
        -------
        ndarray, shape (*batch, n_rules)
            Degree of fulfilment of each rule, times its weight, in [0, 1] (dimensionless).
        """
        xs, shape = self._prepare(inputs)
        return firing(self, xs).reshape((*shape, len(self.rules)))

    def evaluate(
        self, inputs: Mapping[str, ArrayLike], *, sampled: bool | None = None
    ) -> dict[str, NDArray[np.float64]]:
        """Crisp outputs for crisp inputs (vectorised; inputs broadcast together).

        Parameters
        ----------
        inputs : mapping of str to array_like
            Value(s) of every input variable (its unit).
        sampled : bool, optional
            Force the sampled mode (True) or the exact mode (False, piecewise-linear outputs
            only). Default: exact when the output's terms are all piecewise linear.

        Returns
        -------
        dict of str to ndarray
            One array per output variable, of the broadcast input shape (its unit).

        Raises
        ------
        InputError
            Missing, unknown or NaN input; input outside its range under ``"error"``; no rule
            fires and the output has no default.
        """
        xs, shape = self._prepare(inputs)
        n = xs[0].size
        result = {v.name: np.empty(n) for v in self.outputs}
        step = self._chunk_rows()
        for s in range(0, max(n, 1), step):
            chunk = [x[s:s + step] for x in xs]
            if chunk[0].size == 0:
                break
            fire = firing(self, chunk)
            for o, var in enumerate(self.outputs):
                exact = var.is_piecewise_linear if sampled is None else not sampled
                if exact and not var.is_piecewise_linear:
                    raise InputError("sampled", sampled, "True or None for a Gaussian output")
                y = output(self, o, fire, exact)
                bad = np.isnan(y)
                if bad.any():
                    if var.default is None:
                        k = s + int(np.flatnonzero(bad)[0])
                        raise InputError(
                            "inputs", {v.name: float(x[k]) for v, x in zip(self.inputs, xs,
                                                                          strict=True)},
                            f"a point where a rule for {var.name} fires",
                            f"{var.name} has no DEFAULT",
                        )
                    y[bad] = var.default
                result[var.name][s:s + step] = y
        return {k: v.reshape(shape) for k, v in result.items()}

    def _chunk_rows(self) -> int:
        """Rows per NumPy chunk, so that the largest temporary holds about _CHUNK_ELEMENTS."""
        per_row = 1
        for var in self.outputs:
            nsets = sum(1 for r in self.rules for v, _ in r.consequents if v == var.name)
            if self.accumulation == "max":
                nsets = min(nsets, len(var.terms))
            npts = max((len(mf.breakpoints) for _, mf in var.terms
                        if mf.breakpoints is not None), default=1)
            k = 2 + len(var.terms) * npts + nsets * npts
            if not var.is_piecewise_linear:
                k = self.samples
            sub = nsets * (nsets - 1) // 2 + 2 if self.accumulation == "max" else 2
            per_row = max(per_row, k * max(nsets, 1) * sub)
        return int(min(_CHUNK, max(1, _CHUNK_ELEMENTS // per_row)))

    def compile(self) -> CompiledSystem:
        """Pack the system for the compiled kernel; see :func:`compile_system`.

        Returns
        -------
        CompiledSystem
            The packed system.
        """
        return compile_system(self)
