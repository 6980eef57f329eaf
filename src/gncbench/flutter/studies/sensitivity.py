"""How the linear verdicts depend on the modelling choices: a sensitivity table.

For each variant of the plant or of the design (the units the note's Eq. (8) weights act on,
the feedback sensor, the lag count, the control-surface span and position, the structural
damping), the full-order LQG is designed at the maximum dynamic pressure point with the note's
weights (read on the nominal ft and rad unless the variant says otherwise,
:data:`~gncbench.flutter.controllers.note_units.NOTE_UNITS`) and reduced to six states as
``gncbench flutter evaluate --controller reduced`` does (balanced truncation of its stable
part), and both are evaluated on the variant's
own plant at the 24 design points (closed-loop eigenvalues). Nothing is tuned: the table shows
which verdicts are properties of the controllers and which are properties of a modelling
choice.

Hand-written: a loop over variants around the package's own design and evaluation functions.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from gncbench._validate import check_choice
from gncbench.flutter.analysis.simulate import closed_loop
from gncbench.flutter.controllers.lqg import design_lqg, nominal_note_weights
from gncbench.flutter.controllers.note_units import NOTE_UNITS, UNIT_SYSTEMS
from gncbench.flutter.controllers.reduced import balanced_reduction
from gncbench.flutter.model.aero_tables import SHIPPED_VARIANTS
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import OUTPUT_NAMES, plant
from gncbench.flutter.model.wing import DEFAULT_WING, Wing

__all__ = ["Variant", "VariantResult", "default_variants", "run_variants"]


@dataclass(frozen=True)
class Variant:
    """One variant of the model or the design.

    Attributes
    ----------
    name : str
        Label in the table.
    wing : Wing
        The plant's parameters.
    sensor : str
        Feedback output (:data:`gncbench.flutter.model.plant.OUTPUT_NAMES`).
    units : str
        Unit system of the Eq. (8) weights, a key of
        :data:`gncbench.flutter.controllers.note_units.UNIT_SYSTEMS` (default the nominal
        ft and rad; a sensor's output is scaled by its own unit, e.g. rad for ``theta``).
    """

    name: str
    wing: Wing = DEFAULT_WING
    sensor: str = "accel"
    units: str = NOTE_UNITS.label

    def __post_init__(self) -> None:
        check_choice("units", self.units, tuple(UNIT_SYSTEMS))
        check_choice("sensor", self.sensor, OUTPUT_NAMES)


@dataclass(frozen=True)
class VariantResult:
    """Stable design points of the two controllers for one variant.

    Attributes
    ----------
    name : str
        The variant.
    lqg_stable, reduced_stable : int
        Design points (of 24) with a stable closed loop.
    """

    name: str
    lqg_stable: int
    reduced_stable: int


def _with(wing: Wing, **assumptions: float) -> Wing:
    return dataclasses.replace(wing, assumptions=dataclasses.replace(wing.assumptions,
                                                                     **assumptions))


def default_variants() -> tuple[Variant, ...]:
    """The variants of the report's sensitivity table (the first is the nominal model).

    Returns
    -------
    tuple of Variant
        The nominal model, then the variants of the unit system of the Eq. (8) weights, the
        sensor, the number of lags, the control-surface span, the flap effectiveness and the
        structural damping.
    """
    w = DEFAULT_WING
    return (
        Variant(f"nominal (Eq. (8) weights on {NOTE_UNITS.label}; trailing-edge "
                "accelerometer; 5 lags)"),
        *(Variant(f"Eq. (8) weights on {u}", units=u) for u in list(UNIT_SYSTEMS)[1:]),
        Variant("sensor: leading-edge accelerometer", sensor="accel_le"),
        Variant("sensor: three-quarter-chord accelerometer", sensor="accel_3c4"),
        Variant("sensor: pitch angle", sensor="theta"),
        Variant("4 lags", wing=dataclasses.replace(w, aero=dataclasses.replace(w.aero,
                                                                               n_lags=4))),
        Variant("6 lags", wing=dataclasses.replace(w, aero=dataclasses.replace(w.aero,
                                                                               n_lags=6))),
        *(Variant(f"control surface at {a:g}-{b:g} of the span",
                  wing=_with(w, flap_span_start=a, flap_span_end=b))
          for a, b in SHIPPED_VARIANTS.values()),
        Variant("flap effectiveness -20 %", wing=dataclasses.replace(
            w, aero=dataclasses.replace(w.aero, flap_effectiveness=0.8))),
        Variant("structural damping 0.001", wing=_with(w, damping_ratio_plunge=0.001,
                                                        damping_ratio_pitch=0.001)),
        Variant("structural damping 0.002", wing=_with(w, damping_ratio_plunge=0.002,
                                                        damping_ratio_pitch=0.002)),
    )


def run_variants(variants: tuple[Variant, ...] | None = None) -> tuple[VariantResult, ...]:
    """Design and evaluate the max-q LQG and its 6th-order truncation for each variant.

    Parameters
    ----------
    variants : tuple of Variant, optional
        Default :func:`default_variants`.

    Returns
    -------
    tuple of VariantResult
    """
    out = []
    for v in variants or default_variants():
        p_mq = plant(DESIGN_POINTS.max_q_point, wing=v.wing, outputs=(v.sensor,))
        design = design_lqg(p_mq, nominal_note_weights(p_mq, UNIT_SYSTEMS[v.units]))
        red = balanced_reduction(design.controller, 6).controller
        counts = [0, 0]
        for fc in DESIGN_POINTS:
            p = plant(fc, wing=v.wing, outputs=(v.sensor,))
            for i, ctrl in enumerate((design.controller, red)):
                if closed_loop(p, ctrl.system).eigenvalues.real.max() < 0.0:
                    counts[i] += 1
        out.append(VariantResult(v.name, counts[0], counts[1]))
    return tuple(out)
