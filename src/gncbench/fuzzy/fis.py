"""Export a :class:`FuzzySystem` as a MATLAB Fuzzy Logic Toolbox ``.fis`` file.

The ``.fis`` format has no bounded sum. MATLAB's ``AggMethod='sum'`` is the plain, unbounded
sum of the activated sets. A ``"bsum"`` system is therefore exported with ``'sum'`` and a
comment saying so: MATLAB's result differs from gncbench's wherever the sum of the activated
sets exceeds 1 (for Table 1 with Ruspini input partitions this happens where two rules that
fire strongly conclude overlapping output terms). ``"nsum"`` and ``"sum"`` export exactly as
``'sum'`` (a constant factor does not move a centroid, bisector or maximum).

Mapping: AND min/prod -> ``'min'``/``'prod'``; OR max/asum -> ``'max'``/``'probor'``;
activation -> ``ImpMethod``; defuzzification centroid/bisector/mom/lm/rm ->
``'centroid'``/``'bisector'``/``'mom'``/``'som'``/``'lom'``. Membership functions: triangles
``trimf``, trapezoids and shoulders ``trapmf``, Gaussians ``gaussmf`` ([sigma mean]). BDIF and
BSUM as AND/OR operators, and general point lists, have no MATLAB equivalent and raise
:class:`InputError`.

Comment lines start with ``%``, which the toolbox's reader skips. Hand-written: the format is a
plain INI-like text; no Python package writes it for NumPy 2.
"""

from __future__ import annotations

import os
from pathlib import Path
from types import MappingProxyType

from .._io import atomic_write
from ..errors import InputError
from .membership import Gaussian, MembershipFunction
from .model import Clause, Connective, Rule, Variable
from .system import FuzzySystem

__all__ = ["to_fis", "write_fis"]

_AND = MappingProxyType({"min": "min", "prod": "prod"})
_OR = MappingProxyType({"max": "max", "asum": "probor"})
_AGG = MappingProxyType({"max": "max", "bsum": "sum", "nsum": "sum", "sum": "sum"})
_DEFUZZ = MappingProxyType({"centroid": "centroid", "bisector": "bisector", "mom": "mom",
                            "lm": "som", "rm": "lom"})


def _g(x: float) -> str:
    return repr(float(x))


def _mf(var: Variable, name: str, mf: MembershipFunction) -> str:
    if isinstance(mf, Gaussian):
        return f"'{name}':'gaussmf',[{_g(mf.sigma)} {_g(mf.mean)}]"
    pts = mf.breakpoints
    xs = [p[0] for p in pts]
    ms = [p[1] for p in pts]
    width = var.hi - var.lo
    left, right = min(var.lo, xs[0]) - width, max(var.hi, xs[-1]) + width
    if ms == [0.0, 1.0, 0.0]:
        return f"'{name}':'trimf',[{_g(xs[0])} {_g(xs[1])} {_g(xs[2])}]"
    if ms == [0.0, 1.0, 1.0, 0.0]:
        return f"'{name}':'trapmf',[{' '.join(_g(x) for x in xs)}]"
    if ms == [1.0, 0.0]:  # left shoulder: 1 up to xs[0], constant extension to the left
        return f"'{name}':'trapmf',[{_g(left)} {_g(left)} {_g(xs[0])} {_g(xs[1])}]"
    if ms == [0.0, 1.0]:
        return f"'{name}':'trapmf',[{_g(xs[0])} {_g(xs[1])} {_g(right)} {_g(right)}]"
    raise InputError(f"{var.name}.{name}", pts, "a triangle, trapezoid, shoulder or Gaussian "
                     "(the .fis format has no general point-list membership function)")


def _rule_line(fis: FuzzySystem, k: int, rule: Rule) -> str:
    ant = rule.antecedent
    items = (ant,) if isinstance(ant, Clause) else ant.items
    if not all(isinstance(c, Clause) for c in items):
        raise InputError(f"rules[{k}]", rule, "flat rules (the .fis format has no nesting)")
    conn = 1 if isinstance(ant, Clause) or (isinstance(ant, Connective) and ant.op == "and") else 2
    idx = []
    for var in fis.inputs:
        cl = [c for c in items if isinstance(c, Clause) and c.variable == var.name]
        if len(cl) > 1:
            raise InputError(f"rules[{k}]", rule, "each input at most once per rule (.fis)")
        if not cl:
            idx.append("0")
        else:
            i = var.term_names.index(cl[0].term) + 1
            idx.append(str(-i if cl[0].negated else i))
    outs = []
    for var in fis.outputs:
        t = [t for v, t in rule.consequents if v == var.name]
        outs.append(str(var.term_names.index(t[0]) + 1) if t else "0")
    return f"{' '.join(idx)}, {' '.join(outs)} ({_g(rule.weight)}) : {conn}"


def to_fis(fis: FuzzySystem) -> str:
    """The MATLAB ``.fis`` text of ``fis``.

    Parameters
    ----------
    fis : FuzzySystem
        The system to write.

    Returns
    -------
    str
        The ``.fis`` text: comment lines, then the ``[System]``, ``[Input1]``...,
        ``[Output1]``... and ``[Rules]`` sections.

    Raises
    ------
    InputError
        An operator or membership function the format cannot express (see module doc).

    Examples
    --------
    >>> from gncbench.fuzzy import InputVariable, OutputVariable, Rule, Triangular
    >>> e = InputVariable("e", -1, 1, (("N", Triangular(-2, -1, 1)), ("P", Triangular(-1, 1, 2))))
    >>> u = OutputVariable("u", 0, 1, (("L", Triangular(-1, 0, 1)), ("H", Triangular(0, 1, 2))))
    >>> fis = FuzzySystem((e,), (u,), (Rule.conjunction({"e": "N"}, {"u": "L"}),
    ...                                Rule.conjunction({"e": "P"}, {"u": "H"})),
    ...                   accumulation="bsum")
    >>> "AggMethod='sum'" in to_fis(fis)
    True
    """
    if fis.and_op not in _AND:
        raise InputError("and_op", fis.and_op, "min or prod for .fis export")
    if fis.or_op not in _OR:
        raise InputError("or_op", fis.or_op, "max or asum for .fis export")
    methods = {v.method for v in fis.outputs}
    if len(methods) != 1:
        raise InputError("method", sorted(methods), "one defuzzification method (.fis)")
    lines = [f"% Exported by gncbench from fuzzy system {fis.name!r}."]
    if fis.accumulation == "bsum":
        lines += [
            "% WARNING: gncbench uses BOUNDED-sum accumulation, min(1, sum). The .fis format has",
            "% no bounded sum; AggMethod='sum' below is MATLAB's UNBOUNDED sum, so MATLAB's",
            "% output differs wherever the activated sets add up to more than 1.",
        ]
    lines += [
        "[System]",
        f"Name='{fis.name}'",
        "Type='mamdani'",
        "Version=2.0",
        f"NumInputs={len(fis.inputs)}",
        f"NumOutputs={len(fis.outputs)}",
        f"NumRules={len(fis.rules)}",
        f"AndMethod='{_AND[fis.and_op]}'",
        f"OrMethod='{_OR[fis.or_op]}'",
        f"ImpMethod='{fis.activation}'",
        f"AggMethod='{_AGG[fis.accumulation]}'",
        f"DefuzzMethod='{_DEFUZZ[methods.pop()]}'",
        "",
    ]
    for kind, variables in (("Input", fis.inputs), ("Output", fis.outputs)):
        for n, var in enumerate(variables, start=1):
            lines += [f"[{kind}{n}]", f"Name='{var.name}'", f"Range=[{_g(var.lo)} {_g(var.hi)}]",
                      f"NumMFs={len(var.terms)}"]
            lines += [f"MF{m}={_mf(var, t, mf)}" for m, (t, mf) in enumerate(var.terms, 1)]
            lines.append("")
    lines.append("[Rules]")
    lines += [_rule_line(fis, k, r) for k, r in enumerate(fis.rules)]
    return "\n".join(lines) + "\n"


def write_fis(fis: FuzzySystem, path: str | os.PathLike[str]) -> Path:
    """Write :func:`to_fis` of ``fis`` to ``path`` atomically; return the path.

    Parameters
    ----------
    fis : FuzzySystem
        The system to write.
    path : str or path-like
        Destination file.

    Returns
    -------
    Path
        ``path``.
    """
    return atomic_write(path, to_fis(fis))
