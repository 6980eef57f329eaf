"""The setup of the robustness study: the nominal controllers, the points, the uncertainty.

:class:`RobustnessSetup` is what every sample of the study needs
(:func:`gncbench.flutter.studies.robustness.study.prepare_study` builds it; the case function and
:func:`gncbench.flutter.studies.robustness.results.summarise` read it), with the nominal
controllers as stacked matrices per point (:class:`ControllerSystems`) and a digest that names
the study's computation in its results file.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gncbench._io import dumps_json
from gncbench.flutter.analysis.frozen_gain import RankOneController
from gncbench.flutter.model.conditions import FlightCondition
from gncbench.flutter.model.wing import Wing
from gncbench.flutter.studies.robustness.data_filter import (
    FlutterDataFilter,
    measured_flutter_points,
)
from gncbench.flutter.studies.robustness.uncertainty import UncertaintyModel

__all__ = ["STUDY_VERSION", "ControllerSystems", "RobustnessSetup"]

STUDY_VERSION: str = "4"
"""Version of the case function's computation; part of the results-file fingerprint, so a
results file of an older computation is never resumed by a newer one."""


@dataclass(frozen=True)
class ControllerSystems:
    """The nominal controller(s) of one law at every study point, as stacked matrices.

    Attributes
    ----------
    name : str
        Controller name (a key of ``registry.CONTROLLER_BUILDERS``).
    order : int
        Controller states.
    systems : tuple
        Per point: ``None`` (open loop) or ``(A, B, C, D)`` stacks of shapes ``(k, n, n)``,
        ``(k, n, 1)``, ``(k, 1, n)``, ``(k, 1, 1)`` over the ``k`` systems that decide
        stability (1 for a linear law, the frozen-gain grid for the fuzzy law).
    frozen : bool
        The law is judged on frozen-gain systems.
    rank_one : RankOneController or None
        For an Eq. (9) law: its rank-one form, judged by the exact frozen-gain test over the
        continuous gain interval instead of ``systems``.
    """

    name: str
    order: int
    systems: tuple[tuple[NDArray[np.float64], ...] | None, ...]
    frozen: bool
    rank_one: RankOneController | None = None


@dataclass(frozen=True)
class RobustnessSetup:
    """Everything a sample needs: the uncertainty, the points, the nominal controllers.

    Attributes
    ----------
    model : UncertaintyModel
    points : tuple of FlightCondition
    controllers : tuple of ControllerSystems
    wing : Wing
        Nominal parameter set (the one the controllers were designed on).
    data_filter : FlutterDataFilter or None
        Condition the draws on the measured flutter data (None: unconditioned).
    measured : tuple of (mach, speed_of_sound_ftps, q_psf)
        The measured flutter points the filter uses (empty without a filter; with a filter,
        an empty tuple means the packaged measured points).
    digest : str
        SHA-256 of the JSON form of all the above and :data:`STUDY_VERSION`; names the case
        function in the results file. Computed, never passed: a setup changed with
        :func:`dataclasses.replace` gets its own digest, so a results file of the old study
        is refused rather than resumed.
    """

    model: UncertaintyModel
    points: tuple[FlightCondition, ...]
    controllers: tuple[ControllerSystems, ...]
    wing: Wing
    data_filter: FlutterDataFilter | None = None
    measured: tuple[tuple[float, float, float], ...] = ()
    digest: str = field(init=False, default="")

    def __post_init__(self) -> None:
        if self.data_filter is not None and not self.measured:
            object.__setattr__(self, "measured", measured_flutter_points())
        object.__setattr__(self, "digest", "")
        # the setup itself, not to_jsonable(self): dumps_json converts it (once)
        object.__setattr__(self, "digest", _digest([STUDY_VERSION, self]))

    @property
    def controller_names(self) -> tuple[str, ...]:
        """Names of the controllers, in study order."""
        return tuple(c.name for c in self.controllers)


def _digest(obj: Any) -> str:
    return hashlib.sha256(dumps_json(obj, indent=None).encode("utf-8")).hexdigest()
