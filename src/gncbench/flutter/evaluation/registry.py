"""The controllers by name: builders of :class:`~gncbench.flutter.controllers.law.ControllerLaw`.

:func:`build_controller` looks a name up in :data:`CONTROLLER_BUILDERS` and calls its builder
with the :class:`~gncbench.flutter.controllers.law.BuildOptions`. The fixed controllers (``lqg``,
``reduced``) are designed at the maximum dynamic pressure point; ``lqg-scheduled`` is redesigned
at every condition it is asked about; ``fuzzy`` is the shipped fuzzy gain-scheduled controller
(:func:`gncbench.flutter.evaluation.fuzzy_sweep.build_fuzzy_law`). A new law is added by
registering its builder here; the CLI's ``--controller`` choices are the keys.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from gncbench._validate import check_int
from gncbench.errors import InputError
from gncbench.flutter.controllers.law import (
    BuildOptions,
    ControllerLaw,
    PlantFn,
    condition_key,
    default_plant_fn,
    siso,
)
from gncbench.flutter.controllers.lqg import LinearController, LqgWeights, design_lqg
from gncbench.flutter.controllers.reduced import balanced_reduction
from gncbench.flutter.model.conditions import DESIGN_POINTS

if TYPE_CHECKING:  # python-control imports matplotlib; imported in the functions
    import control

__all__ = [
    "CONTROLLER_BUILDERS",
    "CONTROLLER_NAMES",
    "REDUCED_DEFAULT_ORDER",
    "build_controller",
]

REDUCED_DEFAULT_ORDER: int = 6
"""The note's reduced controller order."""


def _fixed_law(name: str, ctrl: LinearController, diagnostics: dict[str, Any]) -> ControllerLaw:
    sys = ctrl.system
    return ControllerLaw(name=name, order=ctrl.order, linear_at=lambda _c, _p: sys,
                         controller=ctrl, diagnostics=diagnostics)


def _check_order_fixed(name: str, order: int | None, n: int) -> None:
    if order is not None and order != n:
        raise InputError("order", order, f"{n} for controller {name!r}",
                         "only the reduced controller takes an order")


def _build_open_loop(opt: BuildOptions) -> ControllerLaw:
    _check_order_fixed("open-loop", opt.order, 0)
    return ControllerLaw(name="open-loop", order=0, linear_at=lambda _c, _p: None)


def _max_q_design(opt: BuildOptions) -> LinearController:
    plant = siso(opt.plant_fn(opt.design_condition))
    return design_lqg(plant, opt.weights, name="lqg",
                      design_point=condition_key(opt.design_condition)).controller


def _build_lqg(opt: BuildOptions) -> ControllerLaw:
    ctrl = _max_q_design(opt)
    _check_order_fixed("lqg", opt.order, ctrl.order)
    return _fixed_law("lqg", ctrl, dict(ctrl.diagnostics))


def _build_lqg_scheduled(opt: BuildOptions) -> ControllerLaw:
    n = int(opt.plant_fn(opt.design_condition).nstates)
    _check_order_fixed("lqg-scheduled", opt.order, n)
    weights = opt.weights

    def at(cond: Any, plant: control.StateSpace) -> control.StateSpace:
        return design_lqg(plant, weights, name="lqg-scheduled",
                          design_point=condition_key(cond)).controller.system

    return ControllerLaw(name="lqg-scheduled", order=n, linear_at=at)


def _build_reduced(opt: BuildOptions) -> ControllerLaw:
    full = _max_q_design(opt)
    order = REDUCED_DEFAULT_ORDER if opt.order is None else opt.order
    red = balanced_reduction(full, order, name="reduced")
    return _fixed_law("reduced", red.controller, dict(red.controller.diagnostics))


def _build_fuzzy(opt: BuildOptions) -> ControllerLaw:
    # Imported lazily: the fuzzy controller needs the Mamdani engine (gncbench.fuzzy).
    from gncbench.flutter.evaluation.fuzzy_sweep import build_fuzzy_law

    return build_fuzzy_law(opt)


def _build_fuzzy_envelope(opt: BuildOptions) -> ControllerLaw:
    from gncbench.flutter.evaluation.fuzzy_sweep import build_fuzzy_law

    return build_fuzzy_law(opt, design="envelope")


CONTROLLER_BUILDERS: Mapping[str, Callable[[BuildOptions], ControllerLaw]] = MappingProxyType({
    "open-loop": _build_open_loop,
    "lqg": _build_lqg,
    "lqg-scheduled": _build_lqg_scheduled,
    "reduced": _build_reduced,
    "fuzzy": _build_fuzzy,
    "fuzzy-envelope": _build_fuzzy_envelope,
})
"""Controller name -> builder. The CLI's ``--controller`` choices are these keys."""

CONTROLLER_NAMES: tuple[str, ...] = tuple(CONTROLLER_BUILDERS)


def build_controller(
    name: str,
    *,
    order: int | None = None,
    plant_fn: PlantFn | None = None,
    design_condition: Any = None,
    weights: LqgWeights | None = None,
    fcl: Any = None,
) -> ControllerLaw:
    """Build a controller law by name.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLER_NAMES`.
    order : int, optional
        Order of the reduced controller (default 6); for the others, must equal their order.
    plant_fn : callable, optional
        Plant factory (default :func:`gncbench.flutter.model.plant.plant`).
    design_condition : object, optional
        Design point of the fixed controllers (default Mach 0.77, 225 psf).
    weights : LqgWeights, optional
        LQG weights (default the note's Eq. 8 read on ft and rad,
        :func:`~gncbench.flutter.controllers.lqg.nominal_note_weights`).
    fcl : FuzzySystem or path, optional
        Controller ``"fuzzy"`` only: your own Kfuzz system (a parsed system or an FCL file)
        in place of the shipped one, checked against Eq. (9) by
        :func:`gncbench.flutter.controllers.fuzzy.tuning.kfuzz_system`.

    Returns
    -------
    ControllerLaw

    Raises
    ------
    InputError
        Unknown ``name``, ``order`` out of range, bad weights, ``fcl`` with another controller
        than ``"fuzzy"``, or an ``fcl`` that does not fit Eq. (9).
    """
    if name not in CONTROLLER_BUILDERS:
        raise InputError("controller", name, "one of " + ", ".join(CONTROLLER_NAMES))
    if fcl is not None and name not in ("fuzzy", "fuzzy-envelope"):
        raise InputError("fcl", str(fcl), "only with controller 'fuzzy' or 'fuzzy-envelope'")
    if order is not None:
        order = check_int("order", order, 1 if name != "open-loop" else 0)
    pf = default_plant_fn() if plant_fn is None else plant_fn
    dc = DESIGN_POINTS.max_q_point if design_condition is None else design_condition
    return CONTROLLER_BUILDERS[name](BuildOptions(pf, dc, order, weights, fcl))
