"""The parts of a Mamdani fuzzy-inference system: variables, rules and operator names.

A :class:`FuzzySystem` holds input and output variables (each with a range and named
membership functions), weighted rules and the operators of one rule block, with the IEC
61131-7 names:

=============== ============================================================================
AND             ``"min"``, ``"prod"``, ``"bdif"`` (bounded difference, max(0, a + b - 1))
OR              ``"max"``, ``"bsum"`` (bounded sum, min(1, a + b)), ``"asum"`` (probabilistic
                sum, a + b - a b)
activation      ``"min"`` (clip), ``"prod"`` (scale)
accumulation    ``"max"``, ``"bsum"`` (bounded sum), ``"nsum"`` (normalised sum: the sum
                divided by max(1, its supremum)), ``"sum"`` (plain, unbounded)
defuzzification ``"centroid"``, ``"bisector"``, ``"mom"`` (mean of maximum), ``"lm"``/``"rm"``
                (left-/rightmost maximum)
=============== ============================================================================

Accumulation acts on the activated set of every rule (IEC 61131-7): with ``"bsum"`` two rules
that conclude the same term add up, unlike ``"max"``.

Input policy. An input outside its variable's range is clipped to the range
(``out_of_range="clip"``, the default, as fuzzylite and jFuzzyLogic do) or rejected
(``"error"``); a NaN input is always an :class:`InputError`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import check_choice
from ..errors import InputError
from .membership import MembershipFunction

__all__ = [
    "ACCUMULATIONS",
    "ACTIVATIONS",
    "AND_OPS",
    "DEFAULT_SAMPLES",
    "DEFUZZIFIERS",
    "MAX_RULES",
    "OR_OPS",
    "OUT_OF_RANGE",
    "Antecedent",
    "Clause",
    "Connective",
    "InputVariable",
    "OutputVariable",
    "Rule",
    "SystemDefinition",
    "Variable",
    "check_inputs",
    "check_name",
    "clauses",
]


AND_OPS: tuple[str, ...] = ("min", "prod", "bdif")


OR_OPS: tuple[str, ...] = ("max", "bsum", "asum")


ACTIVATIONS: tuple[str, ...] = ("min", "prod")


ACCUMULATIONS: tuple[str, ...] = ("max", "bsum", "nsum", "sum")


DEFUZZIFIERS: tuple[str, ...] = ("centroid", "bisector", "mom", "lm", "rm")


OUT_OF_RANGE: tuple[str, ...] = ("clip", "error")


# Default number of samples of the output range in the sampled mode (Gaussian output sets).
DEFAULT_SAMPLES = 2001

MAX_RULES: int = 1000
"""Largest number of rules of one system. The exact evaluation (NumPy engine and compiled
kernel) holds every activated set at every breakpoint, so its memory grows with the square of
the rule count (with sum accumulation every rule is its own activated set)."""


def check_name(parameter: str, name: object) -> str:
    """Return ``name`` if it is an identifier, else raise InputError naming ``parameter``.

    Parameters
    ----------
    parameter : str
        Parameter name used in the error message.
    name : object
        The value to check.

    Returns
    -------
    str
        ``name``.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise InputError(parameter, name, "an identifier (letters, digits, underscore)")
    return name


@dataclass(frozen=True)
class Variable:
    name: str
    lo: float
    hi: float
    terms: tuple[tuple[str, MembershipFunction], ...]

    def __post_init__(self) -> None:
        check_name("name", self.name)
        lo, hi = float(self.lo), float(self.hi)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError(f"{self.name}.range", (self.lo, self.hi), "finite lo < hi")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        terms = tuple((t[0], t[1]) for t in self.terms)
        if not terms:
            raise InputError(f"{self.name}.terms", self.terms, "at least one term")
        seen: set[str] = set()
        for tname, mf in terms:
            check_name(f"{self.name}.terms", tname)
            if tname in seen:
                raise InputError(f"{self.name}.terms", tname, "distinct term names")
            seen.add(tname)
            if not callable(mf) or not hasattr(mf, "is_piecewise_linear"):
                raise InputError(f"{self.name}.{tname}", mf, "a membership function")
        object.__setattr__(self, "terms", terms)

    @property
    def term_names(self) -> tuple[str, ...]:
        """Names of the terms, in order."""
        return tuple(t for t, _ in self.terms)

    def term(self, name: str) -> MembershipFunction:
        """The membership function of term ``name``.

        Parameters
        ----------
        name : str
            Name of the term.

        Returns
        -------
        MembershipFunction
            The membership function of that term.
        """
        for t, mf in self.terms:
            if t == name:
                return mf
        raise InputError(f"{self.name} term", name, "one of " + ", ".join(self.term_names))


@dataclass(frozen=True)
class InputVariable(Variable):
    """An input (linguistic) variable.

    Parameters
    ----------
    name : str
        Identifier.
    lo, hi : float
        Range (the variable's unit); inputs outside it are clipped or rejected, see
        :class:`FuzzySystem` ``out_of_range``.
    terms : sequence of (str, membership function)
        Named terms.
    """


@dataclass(frozen=True)
class OutputVariable(Variable):
    """An output variable.

    Parameters
    ----------
    name : str
        Identifier.
    lo, hi : float
        Range of integration of the aggregated set (the variable's unit).
    terms : sequence of (str, membership function)
        Named terms.
    method : str
        Defuzzification, one of :data:`DEFUZZIFIERS`.
    default : float or None
        Output when no rule fires (IEC 61131-7 DEFAULT); None makes that case an error.
    """

    method: str = "centroid"
    default: float | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        check_choice(f"{self.name}.method", self.method, DEFUZZIFIERS)
        if self.default is not None:
            d = float(self.default)
            if not math.isfinite(d):
                raise InputError(f"{self.name}.default", self.default, "a finite number")
            object.__setattr__(self, "default", d)

    @property
    def is_piecewise_linear(self) -> bool:
        """True when every term is piecewise linear (exact defuzzification)."""
        return all(mf.is_piecewise_linear for _, mf in self.terms)


@dataclass(frozen=True)
class Clause:
    """``variable IS [NOT] term``."""

    variable: str
    term: str
    negated: bool = False


@dataclass(frozen=True)
class Connective:
    """``op`` (``"and"`` or ``"or"``) of two or more sub-antecedents."""

    op: Literal["and", "or"]
    items: tuple[Clause | Connective, ...]

    def __post_init__(self) -> None:
        check_choice("op", self.op, ("and", "or"))
        if len(self.items) < 2:
            raise InputError("items", self.items, "two or more sub-antecedents")


Antecedent = Clause | Connective


@dataclass(frozen=True)
class Rule:
    """``IF antecedent THEN out1 IS t1, ... WITH weight``.

    Parameters
    ----------
    antecedent : Clause or Connective
        The condition.
    consequents : sequence of (str, str)
        ``(output variable, term)`` pairs.
    weight : float
        Multiplies the degree of fulfilment (IEC 61131-7 ``WITH``), 0 <= weight <= 1.
    """

    antecedent: Antecedent
    consequents: tuple[tuple[str, str], ...]
    weight: float = 1.0

    def __post_init__(self) -> None:
        cons = tuple((c[0], c[1]) for c in self.consequents)
        if not cons:
            raise InputError("consequents", self.consequents, "at least one (output, term)")
        object.__setattr__(self, "consequents", cons)
        w = float(self.weight)
        if not 0.0 <= w <= 1.0:
            raise InputError("weight", self.weight, "0 <= weight <= 1")
        object.__setattr__(self, "weight", w)

    @classmethod
    def conjunction(
        cls, conditions: Mapping[str, str], then: Mapping[str, str], weight: float = 1.0
    ) -> Rule:
        """Rule ``IF v1 IS t1 AND v2 IS t2 ... THEN ...`` from ``{variable: term}`` maps.

        Parameters
        ----------
        conditions : mapping of str to str
            ``{input variable: term}`` of the clauses, joined by AND.
        then : mapping of str to str
            ``{output variable: term}`` of the consequents.
        weight : float
            Rule weight, 0 <= weight <= 1 (dimensionless).

        Returns
        -------
        Rule
            The rule: one clause, or an AND of the clauses in the order of ``conditions``.

        Examples
        --------
        >>> r = Rule.conjunction({"e": "Z", "de": "N"}, {"u": "S"})
        >>> r.consequents
        (('u', 'S'),)
        """
        clauses = tuple(Clause(v, t) for v, t in conditions.items())
        if not clauses:
            raise InputError("conditions", conditions, "at least one variable: term")
        ant: Antecedent = clauses[0] if len(clauses) == 1 else Connective("and", clauses)
        return cls(ant, tuple(then.items()), weight)


def clauses(ant: Antecedent) -> list[Clause]:
    """The clauses of an antecedent, depth first.

    Parameters
    ----------
    ant : Clause or Connective
        The antecedent.

    Returns
    -------
    list of Clause
        The clauses, in the order they appear (depth first, left to right).
    """
    if isinstance(ant, Clause):
        return [ant]
    return [c for item in ant.items for c in clauses(item)]


def check_inputs(var: InputVariable, x: NDArray[np.float64], policy: str) -> None:
    """Raise InputError for NaN in ``x``, or for values outside the range under ``"error"``.

    Parameters
    ----------
    var : InputVariable
        The variable the values belong to.
    x : ndarray
        Values (the variable's unit).
    policy : str
        ``"clip"`` or ``"error"`` (see :class:`~gncbench.fuzzy.FuzzySystem`).
    """
    if np.isnan(x).any():
        raise InputError(var.name, float("nan"), "a real number, not NaN")
    if policy == "error":
        bad = (x < var.lo) | (x > var.hi)
        if bad.any():
            raise InputError(var.name, float(x[bad][0]), f"{var.lo:g} <= {var.name} <= "
                             f"{var.hi:g}", "input outside its RANGE, out_of_range='error'")


class SystemDefinition(Protocol):
    """What the NumPy engine and the compiler read of a fuzzy system.

    :class:`gncbench.fuzzy.FuzzySystem` is one. The engine (:mod:`gncbench.fuzzy.engine`) and
    the compiler (:mod:`gncbench.fuzzy.compiled`) are written against this description, so
    that they sit below the system that uses them.

    Attributes
    ----------
    inputs : tuple of InputVariable
    outputs : tuple of OutputVariable
    rules : tuple of Rule
    and_op, or_op, activation, accumulation : str
        Operators (:data:`AND_OPS`, :data:`OR_OPS`, :data:`ACTIVATIONS`,
        :data:`ACCUMULATIONS`).
    name : str
    out_of_range : str
        Input range policy (:data:`OUT_OF_RANGE`).
    samples : int
        Points of the sampled defuzzification (-).
    """

    inputs: tuple[InputVariable, ...]
    outputs: tuple[OutputVariable, ...]
    rules: tuple[Rule, ...]
    and_op: str
    or_op: str
    activation: str
    accumulation: str
    name: str
    out_of_range: str
    samples: int

    def evaluate(self, inputs: Mapping[str, ArrayLike], *, sampled: bool | None = None
                 ) -> dict[str, NDArray[np.float64]]:
        """Crisp outputs for crisp inputs.

        Parameters
        ----------
        inputs : mapping of str to array_like
            Value(s) of every input variable (its unit).
        sampled : bool, optional
            Force the sampled or the exact mode.

        Returns
        -------
        dict of str to ndarray
            One array per output variable (its unit).
        """
        ...
