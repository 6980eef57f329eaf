"""Flutter suppression of NASA Langley's benchmark wing (BACT on the PAPA mount).

Five layers, each importing only those below it (the import contracts in ``pyproject.toml``):

- :mod:`.model`: flight conditions, wing data and named assumptions, the planform and mesh,
  doublet-lattice forces (build time only) and their tables, Roger's rational approximation and
  the state-space plant;
- :mod:`.analysis`: the open-loop flutter boundary, the direct p-k check, the calibration of the
  one fitted factor, plant diagnostics, the closed-loop interconnection and responses, the
  plant-input margins and the exact frozen-gain test;
- :mod:`.controllers`: the controller protocol and the constants of the experiments every
  controller is judged by (:mod:`.controllers.law`), LQG, the reduced-order controller and the
  fuzzy controller (:mod:`.controllers.fuzzy`);
- :mod:`.evaluation`: the controllers by name, the evaluation at the design points, the
  closed-loop boundary, the fuzzy sweep and its design checks;
- :mod:`.studies`: the notes' claims judged end to end, the sensitivity table and the robustness
  study.
"""

from gncbench.flutter.analysis.boundary import (
    FlutterPoint,
    RootLocus,
    flutter_boundaries,
    flutter_boundary,
    root_locus,
)
from gncbench.flutter.analysis.margins import Margins, loop_margins
from gncbench.flutter.controllers.law import BuildOptions, ControllerLaw
from gncbench.flutter.evaluation.closed_loop_boundary import BoundaryPoint, closed_loop_boundary
from gncbench.flutter.evaluation.evaluate import Evaluation, PointResult, evaluate_controller
from gncbench.flutter.evaluation.registry import CONTROLLER_NAMES, build_controller
from gncbench.flutter.model.aerodynamics import theodorsen
from gncbench.flutter.model.conditions import (
    DESIGN_POINTS,
    MEDIA,
    DesignPoints,
    FlightCondition,
    Medium,
    get_medium,
)
from gncbench.flutter.model.plant import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    STATE_UNITS,
    PlantMatrices,
    plant,
    plant_matrices,
)
from gncbench.flutter.model.wing import (
    DEFAULT_WING,
    AeroModel,
    PublishedWingData,
    Wing,
    WingAssumptions,
)

__all__ = [
    "CONTROLLER_NAMES",
    "DEFAULT_WING",
    "DESIGN_POINTS",
    "INPUT_NAMES",
    "MEDIA",
    "OUTPUT_NAMES",
    "STATE_NAMES",
    "STATE_UNITS",
    "AeroModel",
    "BoundaryPoint",
    "BuildOptions",
    "ControllerLaw",
    "DesignPoints",
    "Evaluation",
    "FlightCondition",
    "FlutterPoint",
    "Margins",
    "Medium",
    "PlantMatrices",
    "PointResult",
    "PublishedWingData",
    "RootLocus",
    "Wing",
    "WingAssumptions",
    "build_controller",
    "closed_loop_boundary",
    "evaluate_controller",
    "flutter_boundaries",
    "flutter_boundary",
    "get_medium",
    "loop_margins",
    "plant",
    "plant_matrices",
    "root_locus",
    "theodorsen",
]
