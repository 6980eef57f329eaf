"""gncbench: reproducible benchmarks of two AIAA JGCD engineering notes.

* Flutter suppression of NASA Langley's benchmark wing (``gncbench.flutter``), with a fuzzy
  inference engine of its own (``gncbench.fuzzy``).
* Geodesic deployment and retrieval of a tethered subsatellite (``gncbench.tether``).

Importing the package imports neither matplotlib nor Dask.
"""

from __future__ import annotations

from typing import Any

from .errors import ConvergenceError, GncbenchError, InputError

__all__ = ["ConvergenceError", "GncbenchError", "InputError", "__version__"]


def __getattr__(name: str) -> Any:
    """``__version__``, read from the installed metadata on first use (importing
    :mod:`importlib.metadata` costs more than the rest of ``import gncbench``).

    Parameters
    ----------
    name : str
        The attribute asked for.
    """
    if name != "__version__":
        raise AttributeError(f"module 'gncbench' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        value = version("gncbench")
    except PackageNotFoundError:  # running from a source tree that is not installed
        value = "0.0.0+unknown"
    globals()["__version__"] = value
    return value
