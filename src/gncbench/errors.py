"""Error types of gncbench.

A small hierarchy so that callers can catch a gncbench error specifically or as the built-in
type it derives from (as python-control does): an :class:`InputError` is a ``ValueError``, a
:class:`ConvergenceError` is a ``RuntimeError``.
"""

from __future__ import annotations

from typing import Any

__all__ = ["ConvergenceError", "GncbenchError", "InputError", "InputTypeError"]


class GncbenchError(Exception):
    """Base class of every error raised deliberately by gncbench."""


class InputError(GncbenchError, ValueError):
    """A user-supplied value is outside its allowed range.

    Parameters
    ----------
    parameter : str
        Name of the offending parameter, as the caller spelled it (API keyword or CLI option).
    value : object
        The value that was given.
    allowed : str
        Human-readable description of the allowed values, e.g. ``"> 0"`` or ``"0.0 < M < 0.9"``.
    reason : str, optional
        Extra explanation appended to the message.

    Examples
    --------
    >>> err = InputError("lf", 1.0, "> 0 and != l0")
    >>> str(err)
    'lf = 1.0 is out of range: allowed > 0 and != l0'
    """

    def __init__(self, parameter: str, value: Any, allowed: str, reason: str = "") -> None:
        self.parameter = parameter
        self.value = value
        self.allowed = allowed
        self.reason = reason
        msg = self._message()
        if reason:
            msg += f" ({reason})"
        super().__init__(msg)

    def _message(self) -> str:
        return f"{self.parameter} = {self.value!r} is out of range: allowed {self.allowed}"

    def renamed(self, parameter: str, allowed: str | None = None) -> InputError:
        """The same error naming ``parameter`` (a CLI option, a TOML key) instead.

        Parameters
        ----------
        parameter : str
            The name to give (e.g. ``"--mach"`` for the API's ``mach``).
        allowed : str, optional
            The allowed values in the new name's terms; default this error's.

        Returns
        -------
        InputError
            An :class:`InputTypeError` if this is one (the message keeps saying which type
            was expected), else an :class:`InputError`.

        Examples
        --------
        >>> str(InputError("mach", 2.0, "mach <= 0.85").renamed("--mach", "--mach <= 0.85"))
        '--mach = 2.0 is out of range: allowed --mach <= 0.85'
        """
        kind = InputTypeError if isinstance(self, InputTypeError) else InputError
        return kind(parameter, self.value, self.allowed if allowed is None else allowed,
                    self.reason)


class InputTypeError(InputError, TypeError):
    """A user-supplied value has the wrong type; the message names the type expected.

    An :class:`InputError` (so the CLI's exit status 2 and every ``except InputError`` still
    apply) and a ``TypeError``.

    Parameters
    ----------
    parameter : str
        Name of the offending parameter, as the caller spelled it (API keyword or CLI option).
    value : object
        The value that was given.
    allowed : str
        The type expected, e.g. ``"a real number"`` or ``"a FlightCondition"``.
    reason : str, optional
        Extra explanation appended to the message.

    Examples
    --------
    >>> str(InputTypeError("condition", (0.5, 100), "a FlightCondition"))
    'condition = (0.5, 100) has type tuple: expected a FlightCondition'
    """

    def _message(self) -> str:
        return (f"{self.parameter} = {self.value!r} has type {type(self.value).__name__}: "
                f"expected {self.allowed}")


class ConvergenceError(GncbenchError, RuntimeError):
    """A numerical solve did not converge; the partial result is never returned as a result.

    Parameters
    ----------
    message : str
        What failed, in one line.
    diagnostics : dict, optional
        Solver diagnostics (status, residuals, iterations, ...), JSON-serialisable.
    """

    def __init__(self, message: str, diagnostics: dict[str, Any] | None = None) -> None:
        self.message = message
        self.diagnostics: dict[str, Any] = dict(diagnostics or {})
        super().__init__(message)
