"""Flutter suppression of NASA Langley's benchmark wing (BACT on the PAPA mount).

The plant part: flight conditions and design points (:mod:`.conditions`), wing data and named
assumptions (:mod:`.wing`), doublet-lattice forces (:mod:`.dlm`, build time only; tables in
:mod:`.aero_tables`), their rational approximation (:mod:`.rfa`), the state-space plant
(:mod:`.plant`), the open-loop flutter boundary (:mod:`.boundary`), the direct p-k check
(:mod:`.pk`), the calibration of the one fitted factor (:mod:`.calibration`) and the classical
references the model is checked against (:mod:`.aerodynamics`).

The control part: the controller protocol and the constants of the experiments every
controller is judged by (:mod:`.law`), the controllers by name (:mod:`.registry`, designs in
:mod:`.controllers`), the closed-loop interconnection and responses (:mod:`.simulate`), the
plant-input margins (:mod:`.margins`), the evaluation at the design points (:mod:`.evaluate`),
the closed-loop flutter boundary (:mod:`.closed_loop_boundary`) and the note's linear and fuzzy
claims checked end to end (:mod:`.linear_study`, :mod:`.fuzzy_study`).
"""

from .aerodynamics import theodorsen
from .boundary import FlutterPoint, RootLocus, flutter_boundaries, flutter_boundary, root_locus
from .closed_loop_boundary import BoundaryPoint, closed_loop_boundary
from .conditions import DESIGN_POINTS, MEDIA, DesignPoints, FlightCondition, Medium, get_medium
from .evaluate import Evaluation, PointResult, evaluate_controller
from .law import BuildOptions, ControllerLaw
from .margins import Margins, loop_margins
from .plant import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    STATE_UNITS,
    PlantMatrices,
    plant,
    plant_matrices,
)
from .registry import CONTROLLER_NAMES, build_controller
from .wing import DEFAULT_WING, AeroModel, PublishedWingData, Wing, WingAssumptions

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
