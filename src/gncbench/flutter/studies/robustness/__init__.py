"""Monte Carlo robustness of the flutter-suppression controllers to parameter errors.

The controllers are designed **once, on the nominal plant** (as a real controller would be:
the tunnel model's true parameters are unknown to the designer) and evaluated on the
*perturbed* full-order plant at each design point. One Monte Carlo sample is one realisation
of every uncertain parameter (:class:`Perturbation`, drawn from :class:`UncertaintyModel`);
the same realisation is applied at all the design points and to every controller (common
random numbers: the controllers are compared on the same wings). The result is the probability
of closed-loop stability per controller per design point, with its Wilson score interval, and
the worst cases (the largest closed-loop real eigenvalue, with the draw that gave it).

Modules, in the order of the study:

* :mod:`.uncertainty`: the uncertain parameters, their ranges and reasons
  (:class:`ParameterRange`, :class:`UncertaintyModel`), one draw (:class:`Perturbation`,
  :func:`sample_perturbation`) and the perturbed wing and plant (:func:`perturbed_wing`,
  :func:`perturbed_plant_matrices`): every error is a parameter of
  :class:`gncbench.flutter.model.wing.Wing`, so the perturbed plant is the plant itself built with a
  perturbed wing (one plant interface);
* :mod:`.data_filter`: optionally (:class:`FlutterDataFilter`) the draws are conditioned on
  the measured open-loop flutter pressures: a draw is kept only if the perturbed model still
  reproduces them within a tolerance (:func:`matches_flutter_data`; rejection sampling from
  the same per-sample stream);
* :mod:`.study`: the nominal controllers (:func:`prepare_study`), one sample
  (:func:`evaluate_sample`, :func:`evaluate_perturbation`, the stability criterion) and the
  study on :func:`gncbench.sweep.run_sweep` (:func:`run_robustness`): serial, local processes
  or a Dask cluster, with the same numbers bit for bit for the same seed;
* :mod:`.results`: the reduction of the samples, one at a time as they arrive
  (:class:`RobustnessAccumulator`; :func:`summarise` for a list of them), to
  :class:`RobustnessResult`: :class:`PointEstimate` per controller and point,
  :class:`WorstCase` and the parameter sensitivity.

Hand-written rather than a generic uncertainty-quantification package (e.g. chaospy,
OpenTURNS): what is needed is a handful of uniform draws per sample from the sweep engine's
per-case stream, which those packages would not make reproducible across backends.
"""

from __future__ import annotations

from gncbench.flutter.studies.robustness.data_filter import (
    FlutterDataFilter,
    matches_flutter_data,
    measured_flutter_points,
)
from gncbench.flutter.studies.robustness.results import (
    DEFAULT_N_WORST,
    MAX_FAILURES_LISTED,
    SENSITIVITY_SAMPLES,
    STABILITY_CRITERION,
    PointEstimate,
    RobustnessAccumulator,
    RobustnessResult,
    WorstCase,
    summarise,
)
from gncbench.flutter.studies.robustness.study import (
    DEFAULT_CONTROLLERS,
    MAX_SAMPLES,
    NOTE_CONTROLLERS,
    STUDY_VERSION,
    ControllerSystems,
    RobustnessSetup,
    available_controllers,
    evaluate_perturbation,
    evaluate_sample,
    perturbed_closed_loops,
    perturbed_plants,
    prepare_study,
    run_robustness,
)
from gncbench.flutter.studies.robustness.uncertainty import (
    ParameterRange,
    Perturbation,
    UncertaintyModel,
    perturbed_plant_matrices,
    perturbed_wing,
    sample_perturbation,
)

__all__ = [
    "DEFAULT_CONTROLLERS",
    "DEFAULT_N_WORST",
    "MAX_FAILURES_LISTED",
    "MAX_SAMPLES",
    "NOTE_CONTROLLERS",
    "SENSITIVITY_SAMPLES",
    "STABILITY_CRITERION",
    "STUDY_VERSION",
    "ControllerSystems",
    "FlutterDataFilter",
    "ParameterRange",
    "Perturbation",
    "PointEstimate",
    "RobustnessAccumulator",
    "RobustnessResult",
    "RobustnessSetup",
    "UncertaintyModel",
    "WorstCase",
    "available_controllers",
    "evaluate_perturbation",
    "evaluate_sample",
    "matches_flutter_data",
    "measured_flutter_points",
    "perturbed_closed_loops",
    "perturbed_plant_matrices",
    "perturbed_plants",
    "perturbed_wing",
    "prepare_study",
    "run_robustness",
    "sample_perturbation",
    "summarise",
]
