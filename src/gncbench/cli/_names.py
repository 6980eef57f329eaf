"""Names and limits the flutter parsers print in their help, without importing the flutter
package (which loads NumPy, SciPy and python-control): ``gncbench flutter --help`` stays fast.

Each value is the library's own, copied; ``tests/cli/test_cli_help_fast.py`` checks that every
copy equals its source, so a change in the library fails the tests instead of the help text.
"""

from __future__ import annotations

__all__ = ["CONTROLLER_NAMES", "DEFAULT_N_WORST", "MEDIA_NAMES", "NOTE_CONTROLLERS",
           "Q_PSF_MAX", "SPEED_OF_SOUND_RANGE_FTPS"]

CONTROLLER_NAMES: tuple[str, ...] = ("open-loop", "lqg", "lqg-scheduled", "reduced", "fuzzy",
                                     "fuzzy-envelope")
"""``gncbench.flutter.evaluation.registry.CONTROLLER_NAMES``."""
NOTE_CONTROLLERS: tuple[str, ...] = ("lqg", "reduced", "fuzzy")
"""``gncbench.flutter.studies.robustness.NOTE_CONTROLLERS``."""
DEFAULT_N_WORST: int = 5
"""``gncbench.flutter.studies.robustness.DEFAULT_N_WORST`` [count]."""
MEDIA_NAMES: tuple[str, ...] = ("air", "r12")
"""The keys of ``gncbench.flutter.model.conditions.MEDIA``."""
SPEED_OF_SOUND_RANGE_FTPS: tuple[float, float] = (100.0, 2000.0)
"""``gncbench.flutter.model.conditions.SPEED_OF_SOUND_RANGE_FTPS`` [ft/s]."""
Q_PSF_MAX: float = 10000.0
"""``gncbench.flutter.model.conditions.Q_PSF_MAX`` [psf]."""
