"""Flutter suppression of NASA Langley's benchmark wing (BACT on the PAPA mount).

The plant part: flight conditions and design points (:mod:`.conditions`), wing data and named
assumptions (:mod:`.wing`), doublet-lattice forces (:mod:`.dlm`, build time only; tables in
:mod:`.aero_tables`), their rational approximation (:mod:`.rfa`), the state-space plant
(:mod:`.plant`), the open-loop flutter boundary (:mod:`.boundary`), the direct p-k check
(:mod:`.pk`), the calibration of the one fitted factor (:mod:`.calibration`) and the classical
references the model is checked against (:mod:`.aerodynamics`).
"""

from .aerodynamics import theodorsen
from .boundary import FlutterPoint, RootLocus, flutter_boundaries, flutter_boundary, root_locus
from .conditions import DESIGN_POINTS, MEDIA, DesignPoints, FlightCondition, Medium, get_medium
from .plant import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    STATE_UNITS,
    PlantMatrices,
    plant,
    plant_matrices,
)
from .wing import DEFAULT_WING, AeroModel, PublishedWingData, Wing, WingAssumptions

__all__ = [
    "DEFAULT_WING",
    "DESIGN_POINTS",
    "INPUT_NAMES",
    "MEDIA",
    "OUTPUT_NAMES",
    "STATE_NAMES",
    "STATE_UNITS",
    "AeroModel",
    "DesignPoints",
    "FlightCondition",
    "FlutterPoint",
    "Medium",
    "PlantMatrices",
    "PublishedWingData",
    "RootLocus",
    "Wing",
    "WingAssumptions",
    "flutter_boundaries",
    "flutter_boundary",
    "get_medium",
    "plant",
    "plant_matrices",
    "root_locus",
    "theodorsen",
]
