"""Input checks used at the boundary of the public API.

Each check raises :class:`gncbench.errors.InputError` naming the parameter and the allowed
range, or its :class:`~gncbench.errors.InputTypeError` naming the type expected (a value that
is not a number where a number is expected); none uses ``assert`` (which ``python -O``
removes).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from .errors import InputError, InputTypeError

__all__ = ["check_choice", "check_finite", "check_int", "check_positive", "check_range"]


def _as_float(name: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputTypeError(name, value, "a real number") from None
    if math.isnan(x):
        raise InputError(name, value, "a real number, not NaN")
    return x


def check_finite(name: str, value: Any) -> float:
    """Return ``value`` as a float, or raise if it is not a finite real number.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : object
        Value to check (the parameter's unit).

    Returns
    -------
    float
        ``value`` as a float (same unit as ``value``).
    """
    x = _as_float(name, value)
    if not math.isfinite(x):
        raise InputError(name, value, "a finite real number")
    return x


def check_positive(name: str, value: Any) -> float:
    """Return ``value`` as a float, or raise if it is not finite and strictly positive.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : object
        Value to check (the parameter's unit).

    Returns
    -------
    float
        ``value`` as a float (same unit as ``value``).

    Examples
    --------
    >>> check_positive("l0", 2)
    2.0
    """
    x = check_finite(name, value)
    if x <= 0.0:
        raise InputError(name, value, "> 0")
    return x


def check_range(
    name: str,
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    reason: str = "",
) -> float:
    """Return ``value`` as a float, or raise if it lies outside ``[lo, hi]``.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : float
        Value to check (the parameter's unit).
    lo, hi : float, optional
        Bounds (same unit as ``value``); ``None`` means unbounded on that side.
    lo_open, hi_open : bool
        Make the corresponding bound exclusive.
    reason : str
        Extra explanation for the error message (e.g. why the range is what it is).

    Returns
    -------
    float
        ``value`` as a float (same unit as ``value``).
    """
    x = check_finite(name, value)
    left = "" if lo is None else f"{lo:g} {'<' if lo_open else '<='} "
    right = "" if hi is None else f" {'<' if hi_open else '<='} {hi:g}"
    allowed = f"{left}{name}{right}"
    if lo is not None and (x < lo or (lo_open and x == lo)):
        raise InputError(name, value, allowed, reason)
    if hi is not None and (x > hi or (hi_open and x == hi)):
        raise InputError(name, value, allowed, reason)
    return x


def check_int(name: str, value: Any, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as an int, or raise if it is not an integer within ``[lo, hi]``.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : object
        Value to check [count].
    lo, hi : int, optional
        Inclusive bounds; ``None`` means unbounded on that side.

    Returns
    -------
    int
        ``value`` as an int.
    """
    if isinstance(value, bool) or not float(value if _is_number(value) else math.nan).is_integer():
        raise InputTypeError(name, value, "an integer")
    n = int(value)
    if (lo is not None and n < lo) or (hi is not None and n > hi):
        lo_s = "" if lo is None else f"{lo} <= "
        hi_s = "" if hi is None else f" <= {hi}"
        raise InputError(name, value, f"an integer {lo_s}{name}{hi_s}")
    return n


def _is_number(value: Any) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def check_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices`` (case-sensitive), else raise.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : object
        Value to check.
    choices : iterable of str
        The allowed values.

    Returns
    -------
    str
        ``value``.
    """
    options = list(choices)
    if value not in options:
        raise InputError(name, value, "one of " + ", ".join(repr(c) for c in options))
    return str(value)
