"""Flutter-suppression controllers: full-order LQG, reduced order, fuzzy gain scheduling.

The linear controllers: :mod:`.lqg` (full-order LQG designs), :mod:`.reduced` (balanced
reduction), :mod:`.export_linear` (``.mat`` interchange); their names are re-exported here.

The fuzzy gain-scheduled controller of Eq. (9), one module per concern (imported from the
modules, so that this package does not load Numba for the linear controllers):

* :mod:`.observer` -- the Luenberger observer of pitch and pitch rate;
* :mod:`.fuzzy_rules` -- the Table 1 rule base of ``Kfuzz``;
* :mod:`.fuzzy` -- the law of Eq. (9): its constants, the ``Kfuzz`` surfaces, the frozen-gain
  linear controller;
* :mod:`.fuzzy_loop` -- its closed loop with a plant, affine in the scheduled coefficients;
* :mod:`.fuzzy_simulate` -- the compiled RK4 simulation of the nonlinear closed loop;
* :mod:`.fuzzy_design` -- the max-q and envelope designs: objectives, constraints, searches;
* :mod:`.fuzzy_tuning` -- the shipped designs (package data) and the Kfuzz system checks;
* :mod:`.fuzzy_evaluate` -- the sweep over the design points and the evaluation hooks.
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
