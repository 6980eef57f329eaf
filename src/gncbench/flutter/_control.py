"""python-control, imported on first use, and the errors its solvers raise.

python-control imports matplotlib (about half a second), so :mod:`gncbench.flutter` does not
import it when it is imported: a function that needs it calls :func:`python_control`, the one
place of that import (annotations import it under ``TYPE_CHECKING``).
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["control_errors", "python_control"]


def python_control() -> ModuleType:
    """The :mod:`control` package (python-control), imported on the first call.

    Returns
    -------
    module
        ``control``.
    """
    return importlib.import_module("control")


def control_errors() -> tuple[type[Exception], ...]:
    """The exceptions by which python-control's solvers report a failed solve.

    ``ValueError`` (SciPy's ``LinAlgError`` for a Riccati equation without a stabilising
    solution, python-control's ``ControlDimension``, SLICOT's ``SlycotParameterError``),
    ``ArithmeticError`` (``SlycotArithmeticError``) and SLICOT's ``SlycotError``. Not
    ``TypeError`` (python-control's ``ControlArgument``) and not any other exception: those are
    programming errors and propagate.

    Returns
    -------
    tuple of type
        The exception classes, for an ``except`` clause.
    """
    slycot_exceptions = importlib.import_module("slycot.exceptions")
    return (ValueError, ArithmeticError, slycot_exceptions.SlycotError)
