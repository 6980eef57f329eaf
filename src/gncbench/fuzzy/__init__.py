"""A Mamdani fuzzy-inference engine with exact centroids and IEC 61131-7 FCL interchange.

See ``docs/fuzzy.md``. The public API:

* membership functions: :class:`Triangular`, :class:`Trapezoidal`, :class:`Gaussian`,
  :class:`PiecewiseLinear`;
* systems: :class:`InputVariable`, :class:`OutputVariable`, :class:`Rule` (:class:`Clause`,
  :class:`Connective`), :class:`FuzzySystem` (NumPy, batches, exact or sampled);
* the compiled path: :func:`compile_system` -> :class:`CompiledSystem`, and the raw kernels
  :func:`eval_point`, :func:`eval_point_ws`, :func:`eval_point2`, :func:`eval_point2_ws`,
  :func:`eval_batch`, :func:`make_workspace` (Numba-compiled), and :func:`jit`, the one JIT
  decorator of the package;
* interchange: :func:`parse_fcl`, :func:`read_fcl`, :func:`to_fcl`, :func:`write_fcl`
  (IEC 61131-7 FCL), :func:`to_fis`, :func:`write_fis` (MATLAB).

The flutter note's Table 1 rule base is built on it in
:mod:`gncbench.flutter.controllers.fuzzy.rules`.
"""

from ._kernel import (
    eval_batch,
    eval_point,
    eval_point2,
    eval_point2_ws,
    eval_point_ws,
    jit,
    make_workspace,
)
from .compiled import CompiledSystem, compile_system
from .fcl import FCLError, parse_fcl, read_fcl, to_fcl, write_fcl
from .fis import to_fis, write_fis
from .membership import Gaussian, MembershipFunction, PiecewiseLinear, Trapezoidal, Triangular
from .model import (
    ACCUMULATIONS,
    ACTIVATIONS,
    AND_OPS,
    DEFUZZIFIERS,
    MAX_RULES,
    OR_OPS,
    Clause,
    Connective,
    InputVariable,
    OutputVariable,
    Rule,
)
from .system import FuzzySystem

__all__ = [
    "ACCUMULATIONS",
    "ACTIVATIONS",
    "AND_OPS",
    "DEFUZZIFIERS",
    "MAX_RULES",
    "OR_OPS",
    "Clause",
    "CompiledSystem",
    "Connective",
    "FCLError",
    "FuzzySystem",
    "Gaussian",
    "InputVariable",
    "MembershipFunction",
    "OutputVariable",
    "PiecewiseLinear",
    "Rule",
    "Trapezoidal",
    "Triangular",
    "compile_system",
    "eval_batch",
    "eval_point",
    "eval_point2",
    "eval_point2_ws",
    "eval_point_ws",
    "jit",
    "make_workspace",
    "parse_fcl",
    "read_fcl",
    "to_fcl",
    "to_fis",
    "write_fcl",
    "write_fis",
]
