"""The rule base of Table 1 of the flutter note, with parametrised membership functions.

The flutter note (controller 3) schedules the gain ``Kfuzz`` of Eq. (9) (:mod:`.controller`) with a
two-input Mamdani system, built here on the generic engine :mod:`gncbench.fuzzy`: inputs
``x2hat`` (pitch estimate, rad) and ``x4hat`` (pitch-rate estimate, rad/s) with terms N, NS, Z,
PS, P; output ``kfuzz`` (dimensionless) with terms VS, S, M, L, XL; 25 rules; min AND, min
implication, bounded-sum aggregation and centre-of-area defuzzification.

Assumptions, each named once here:

* :data:`TABLE1` -- the printed table is garbled by the scan; its readable cells fit a table
  symmetric in both inputs with XL at (Z, Z) and VS at the corners, which is what is used (the
  reconstruction on the spec page).
* :data:`CENTRE_OF_AREA_IS_CENTROID` -- "centre of area" is read as the centroid (the common
  usage in fuzzy-control texts, and MATLAB's ``centroid``). IEC 61131-7 calls the bisector of
  area "COA"; the FCL export therefore writes ``METHOD : COG``.
* The membership functions were "obtained after a tuning process" the note does not give; they
  are parameters here (:class:`Table1Parameters`), to be tuned by the controller. The input
  terms form a symmetric Ruspini partition (memberships sum to 1 everywhere): shoulders N and P
  that saturate at +-``large``, triangles NS, Z, PS peaking at -``small``, 0, +``small``. The
  output terms are triangles peaking at the five ``k_centres`` with feet at the neighbouring
  centres (the end terms mirrored), integrated over ``[k_centres[0], k_centres[-1]]``.
* The default parameter values are placeholders of the right order of magnitude for a 1 degree
  pitch disturbance of a 5 Hz mode (see the constants below), not tuned values.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gncbench.errors import InputError
from gncbench.fuzzy import (
    CompiledSystem,
    FuzzySystem,
    InputVariable,
    OutputVariable,
    PiecewiseLinear,
    Rule,
    Triangular,
)

__all__ = [
    "CENTRE_OF_AREA_IS_CENTROID",
    "INPUT_TERMS",
    "OUTPUT_TERMS",
    "TABLE1",
    "Table1Parameters",
    "table1_compiled",
    "table1_system",
]

INPUT_TERMS: tuple[str, ...] = ("N", "NS", "Z", "PS", "P")
OUTPUT_TERMS: tuple[str, ...] = ("VS", "S", "M", "L", "XL")

# Table 1 as reconstructed on the spec page: TABLE1[x4hat term][x2hat term] -> kfuzz term.
TABLE1: Mapping[str, Mapping[str, str]] = MappingProxyType({
    "P": MappingProxyType(dict(zip(INPUT_TERMS, ("VS", "S", "M", "S", "VS"), strict=True))),
    "PS": MappingProxyType(dict(zip(INPUT_TERMS, ("VS", "M", "L", "M", "VS"), strict=True))),
    "Z": MappingProxyType(dict(zip(INPUT_TERMS, ("M", "L", "XL", "L", "M"), strict=True))),
    "NS": MappingProxyType(dict(zip(INPUT_TERMS, ("VS", "M", "L", "M", "VS"), strict=True))),
    "N": MappingProxyType(dict(zip(INPUT_TERMS, ("VS", "S", "M", "S", "VS"), strict=True))),
})

CENTRE_OF_AREA_IS_CENTROID = True
"""The note's "centre of area" defuzzification is taken as the centroid (see module doc)."""

# Placeholder scales (not tuned): 1 deg of pitch, and 1 deg at about 5 Hz in pitch rate.
_X2_SCALE = math.radians(1.0)  # rad
_X4_SCALE = 2.0 * math.pi * 5.0 * math.radians(1.0)  # rad/s


@dataclass(frozen=True)
class Table1Parameters:
    """Membership-function parameters of the Table 1 system.

    Parameters
    ----------
    x2_small, x2_large, x2_max : float
        Peak of PS (and -NS), saturation of P (and -N), and range half-width of ``x2hat``
        (rad), 0 < small < large <= max.
    x4_small, x4_large, x4_max : float
        The same for ``x4hat`` (rad/s).
    k_centres : tuple of 5 floats
        Peaks of VS, S, M, L, XL (dimensionless, strictly increasing); the first and last are
        the ends of the output range.
    """

    x2_small: float = 0.25 * _X2_SCALE
    x2_large: float = 0.5 * _X2_SCALE
    x2_max: float = 2.0 * _X2_SCALE
    x4_small: float = 0.25 * _X4_SCALE
    x4_large: float = 0.5 * _X4_SCALE
    x4_max: float = 2.0 * _X4_SCALE
    k_centres: tuple[float, float, float, float, float] = (0.0, 0.25, 0.5, 0.75, 1.0)

    def __post_init__(self) -> None:
        for p in ("x2", "x4"):
            s, lg, mx = (float(getattr(self, f"{p}_{n}")) for n in ("small", "large", "max"))
            if not all(math.isfinite(v) for v in (s, lg, mx)) or not 0.0 < s < lg <= mx:
                raise InputError(f"{p}_small, {p}_large, {p}_max", (s, lg, mx),
                                 "finite 0 < small < large <= max")
            for n, v in zip(("small", "large", "max"), (s, lg, mx), strict=True):
                object.__setattr__(self, f"{p}_{n}", v)
        k = tuple(float(v) for v in self.k_centres)
        if len(k) != 5 or not all(math.isfinite(v) for v in k) or any(
            b <= a for a, b in itertools.pairwise(k)
        ):
            raise InputError("k_centres", self.k_centres, "5 finite, strictly increasing values")
        object.__setattr__(self, "k_centres", k)

    def to_vector(self) -> NDArray[np.float64]:
        """The 11 parameters as a vector (field order), e.g. for an optimiser.

        Returns
        -------
        ndarray, shape (11,)
            ``x2_small, x2_large, x2_max`` (rad), ``x4_small, x4_large, x4_max`` (rad/s), then
            the five ``k_centres`` (-).
        """
        return np.array([*(getattr(self, f.name) for f in fields(self)[:6]), *self.k_centres])

    @classmethod
    def from_vector(cls, v: ArrayLike) -> Table1Parameters:
        """Inverse of :meth:`to_vector` (validated).

        Parameters
        ----------
        v : array_like
            The parameters in the order of :meth:`to_vector` (their units there).

        Returns
        -------
        Table1Parameters
            The parameters (checked as in the constructor).
        """
        a = np.asarray(v, dtype=float).ravel()
        if a.size != 11:
            raise InputError("v", a.size, "11 values (see Table1Parameters.to_vector)")
        return cls(*(float(x) for x in a[:6]), k_centres=tuple(float(x) for x in a[6:]))  # type: ignore[arg-type]


def _input_variable(name: str, small: float, large: float, vmax: float) -> InputVariable:
    terms = (
        ("N", PiecewiseLinear(((-large, 1.0), (-small, 0.0)))),
        ("NS", Triangular(-large, -small, 0.0)),
        ("Z", Triangular(-small, 0.0, small)),
        ("PS", Triangular(0.0, small, large)),
        ("P", PiecewiseLinear(((small, 0.0), (large, 1.0)))),
    )
    return InputVariable(name, -vmax, vmax, terms)


def _output_variable(k: tuple[float, ...]) -> OutputVariable:
    feet = (2.0 * k[0] - k[1], *k, 2.0 * k[4] - k[3])
    terms = tuple(
        (OUTPUT_TERMS[i], Triangular(feet[i], feet[i + 1], feet[i + 2])) for i in range(5)
    )
    return OutputVariable("kfuzz", k[0], k[4], terms, method="centroid")


def table1_system(
    params: Table1Parameters | None = None, *, out_of_range: str = "clip"
) -> FuzzySystem:
    """The Table 1 Mamdani system (min AND, min activation, bounded sum, centroid).

    Parameters
    ----------
    params : Table1Parameters, optional
        Membership-function parameters; default :class:`Table1Parameters()` (placeholders).
    out_of_range : str
        ``"clip"`` (default) or ``"error"`` for inputs outside +-``x2_max``, +-``x4_max``.
        Clipping changes nothing beyond +-``large``, where the memberships are constant.

    Returns
    -------
    FuzzySystem
        Inputs ``x2hat`` (rad), ``x4hat`` (rad/s); output ``kfuzz`` (dimensionless).

    Examples
    --------
    >>> fis = table1_system()
    >>> round(float(fis.evaluate({"x2hat": 0.0, "x4hat": 0.0})["kfuzz"]), 12)
    0.916666666667
    """
    p = Table1Parameters() if params is None else params
    if not isinstance(p, Table1Parameters):
        raise InputError("params", p, "a Table1Parameters")
    x2 = _input_variable("x2hat", p.x2_small, p.x2_large, p.x2_max)
    x4 = _input_variable("x4hat", p.x4_small, p.x4_large, p.x4_max)
    rules = tuple(
        Rule.conjunction({"x2hat": t2, "x4hat": t4}, {"kfuzz": TABLE1[t4][t2]})
        for t4 in reversed(INPUT_TERMS)
        for t2 in INPUT_TERMS
    )
    return FuzzySystem(
        (x2, x4), (_output_variable(p.k_centres),), rules,
        and_op="min", or_op="max", activation="min", accumulation="bsum",
        name="table1", out_of_range=out_of_range,
    )


def table1_compiled(
    params: Table1Parameters | None = None, *, out_of_range: str = "clip"
) -> CompiledSystem:
    """:func:`table1_system` packed for the compiled kernel.

    Parameters
    ----------
    params : Table1Parameters, optional
        Membership-function parameters; default the note's.
    out_of_range : str
        Input policy, ``"clip"`` or ``"error"`` (see :class:`FuzzySystem`).

    Returns
    -------
    CompiledSystem
        The compiled Table 1 system.

    Examples
    --------
    >>> k = table1_compiled()
    >>> round(k.eval2(0.0, 0.0), 12)
    0.916666666667
    """
    return table1_system(params, out_of_range=out_of_range).compile()
