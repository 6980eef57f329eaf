"""Flutter-suppression controllers: full-order LQG, reduced order, fuzzy gain scheduling.

The linear controllers: :mod:`.lqg` (full-order LQG designs), :mod:`.reduced` (balanced
reduction), :mod:`.export_linear` (``.mat`` interchange); their names are re-exported here.

The law of the controllers and the constants of the experiments they are judged by:
:mod:`.law`; the units the Eq. (8) weights are read on: :mod:`.note_units`. The fuzzy
gain-scheduled controller of Eq. (9) is the subpackage :mod:`.fuzzy` (imported from its
modules, so that this package does not load Numba for the linear controllers).
"""

from gncbench.flutter.controllers.export_linear import load_mat, save_mat, to_statespace
from gncbench.flutter.controllers.lqg import (
    NOTE_WEIGHTS_SCALARS,
    LinearController,
    LqgDesign,
    LqgWeights,
    assemble_lqg_controller,
    check_weights,
    design_lqg,
    design_lqg_schedule,
    kalman_gain,
    lqr_gain,
    nominal_note_weights,
    note_weights,
    weights_in_si,
)
from gncbench.flutter.controllers.note_units import NOTE_UNITS, UNIT_SYSTEMS, UnitSystem
from gncbench.flutter.controllers.reduced import (
    ReducedController,
    StableUnstableSplit,
    balanced_reduction,
    smallest_stabilising_order,
    stable_unstable_split,
)

__all__ = [
    "NOTE_UNITS",
    "NOTE_WEIGHTS_SCALARS",
    "UNIT_SYSTEMS",
    "LinearController",
    "LqgDesign",
    "LqgWeights",
    "ReducedController",
    "StableUnstableSplit",
    "UnitSystem",
    "assemble_lqg_controller",
    "balanced_reduction",
    "check_weights",
    "design_lqg",
    "design_lqg_schedule",
    "kalman_gain",
    "load_mat",
    "lqr_gain",
    "nominal_note_weights",
    "note_weights",
    "save_mat",
    "smallest_stabilising_order",
    "stable_unstable_split",
    "to_statespace",
    "weights_in_si",
]
