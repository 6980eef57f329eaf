"""The shipped fuzzy flutter designs, read from package data, and the Kfuzz system checks.

Two designs of Eq. (9) (:mod:`.design` states their objectives and constraints and
runs the searches): ``"max-q"``, the note's design tuned at Mach 0.77, 225 psf only, and
``"envelope"``, the same structure tuned for frozen-gain stability at all 24 design points
with a required Kfuzz influence. Each is shipped once, as package data:
``gncbench/data/fuzzy_maxq.json`` and ``fuzzy_envelope.json`` (gains, membership parameters,
the search record, the checked constraints and the command that regenerates the file) with
the FCL of the Kfuzz system beside each (``fuzzy_maxq.fcl``, ``fuzzy_envelope.fcl``);
``fuzzy_frontier.json`` holds the envelope frontier. :func:`shipped_design` reads them;
``gncbench flutter tune-fuzzy`` (:mod:`gncbench.cli.flutter_tune`) writes them.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from gncbench._io import atomic_write, dumps_json
from gncbench.errors import InputError
from gncbench.flutter.controllers.fuzzy.controller import Eq9Gains, FuzzyController, KfuzzSurface
from gncbench.flutter.controllers.fuzzy.observer import Observer, design_observer
from gncbench.flutter.controllers.fuzzy.rules import Table1Parameters, table1_system
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant
from gncbench.fuzzy import FuzzySystem, read_fcl, to_fcl

if TYPE_CHECKING:  # python-control imports matplotlib; imported lazily in the functions
    import control

__all__ = [
    "DESIGNS",
    "DESIGN_FILES",
    "KFUZZ_INPUTS",
    "KFUZZ_OUTPUT",
    "REQUIRED_DECAY_RATE",
    "RHO_U",
    "TUNED",
    "TunedFuzzy",
    "build_fuzzy_controller",
    "design_document",
    "kfuzz_surface",
    "kfuzz_system",
    "load_design",
    "shipped_design",
    "tuned_controller",
    "tuned_fcl",
    "write_design",
    "write_tuned_fcl",
]

REQUIRED_DECAY_RATE: float = 0.05
"""Decay rate the max-q design requires of every frozen-gain closed loop and of its
compensator at max q (1/s; :data:`.design.COMPENSATOR_MARGIN`)."""
RHO_U: float = 0.01
"""Not used by the shipped designs (an earlier effort weight, -); kept for the report section
that prints it."""

DESIGNS: tuple[str, ...] = ("max-q", "envelope")
"""Names of the shipped fuzzy designs: the note's max-q design and the envelope design."""
DESIGN_FILES: Mapping[str, str] = MappingProxyType(
    {"max-q": "fuzzy_maxq", "envelope": "fuzzy_envelope"})
"""Stem of each design's files in ``gncbench/data`` (``.json`` and ``.fcl``)."""


@dataclass(frozen=True)
class TunedFuzzy:
    """Tuned parameters of the fuzzy controller.

    Attributes
    ----------
    gains : Eq9Gains
    params : Table1Parameters
        Membership functions.
    record : dict
        The search record and the checked constraints (the JSON file's ``record`` and
        ``verification``), the ``command`` that regenerates it and the ``design`` name.
    observer_rule : tuple of float
        ``(speed_factor, min_damping)`` of the observer pole rule
        (:func:`.observer.design_observer`, -).
    """

    gains: Eq9Gains
    params: Table1Parameters
    record: dict[str, Any]
    observer_rule: tuple[float, float] = (2.0, 0.5)


def design_document(design: str, gains: Eq9Gains, params: Table1Parameters,
                    record: dict[str, Any], verification: dict[str, Any],
                    command: str, observer_rule: tuple[float, float]) -> dict[str, Any]:
    """The JSON document of a design (the format of the shipped files).

    Parameters
    ----------
    design : {"max-q", "envelope"}
    gains : Eq9Gains
        K1 (1/s), K2 (1/s^2), K3 (s^2), K4 (-).
    params : Table1Parameters
        Membership functions (rad, rad/s, -).
    record : dict
        The search record.
    verification : dict
        The checked constraints (:func:`.design.verify_design`).
    command : str
        The command that regenerates the document.
    observer_rule : tuple of float
        ``(speed_factor, min_damping)`` of the observer pole rule (-).

    Returns
    -------
    dict of str to object
        ``design``, ``gains`` and ``membership`` (keys with their units: ``k1_per_s``,
        ``x2_small_rad``, ...), ``observer`` (the pole rule), ``record``,
        ``verification`` and ``command``.
    """
    if design not in DESIGNS:
        raise InputError("design", design, "one of " + ", ".join(DESIGNS))
    q = params
    return {
        "design": design,
        "gains": {"k1_per_s": gains.k1, "k2_per_s2": gains.k2, "k3_s2": gains.k3,
                  "k4": gains.k4},
        "membership": {"x2_small_rad": q.x2_small, "x2_large_rad": q.x2_large,
                       "x2_max_rad": q.x2_max, "x4_small_rad_s": q.x4_small,
                       "x4_large_rad_s": q.x4_large, "x4_max_rad_s": q.x4_max,
                       "k_centres": list(q.k_centres)},
        "observer": {"speed_factor": float(observer_rule[0]),
                     "min_damping": float(observer_rule[1])},
        "record": record, "verification": verification, "command": command,
    }


def _from_document(doc: dict[str, Any], where: str) -> TunedFuzzy:
    try:
        g, m = doc["gains"], doc["membership"]
        gains = Eq9Gains(k1=g["k1_per_s"], k2=g["k2_per_s2"], k3=g["k3_s2"], k4=g["k4"])
        params = Table1Parameters(
            x2_small=m["x2_small_rad"], x2_large=m["x2_large_rad"], x2_max=m["x2_max_rad"],
            x4_small=m["x4_small_rad_s"], x4_large=m["x4_large_rad_s"],
            x4_max=m["x4_max_rad_s"], k_centres=tuple(m["k_centres"]))
        record = {**doc["record"], "verification": doc["verification"],
                  "command": doc["command"], "design": doc["design"]}
        rule = (float(doc["observer"]["speed_factor"]), float(doc["observer"]["min_damping"]))
    except (KeyError, TypeError) as exc:
        raise InputError("design file", where, "a fuzzy design JSON document",
                         f"missing or malformed {exc}") from None
    return TunedFuzzy(gains, params, record, rule)


def load_design(path: str | os.PathLike[str]) -> TunedFuzzy:
    """Read a design JSON document (as written by :func:`write_design`).

    Parameters
    ----------
    path : path
        The JSON file.

    Returns
    -------
    TunedFuzzy
        The design the document holds (checked).
    """
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError("design file", os.fspath(path), "a readable JSON file",
                         str(exc)) from None
    return _from_document(doc, os.fspath(path))


@functools.cache
def _shipped(design: str) -> TunedFuzzy:
    name = f"data/{DESIGN_FILES[design]}.json"
    doc = json.loads(resources.files("gncbench").joinpath(name).read_text(encoding="utf-8"))
    return _from_document(doc, name)


def shipped_design(design: str = "max-q") -> TunedFuzzy:
    """The shipped tuned parameters of one fuzzy design (read from package data).

    Parameters
    ----------
    design : {"max-q", "envelope"}
        ``"max-q"``: the note's design, tuned at Mach 0.77, 225 psf; ``"envelope"``: the same
        structure tuned for frozen-gain stability at all 24 design points.

    Returns
    -------
    TunedFuzzy
    """
    if design not in DESIGNS:
        raise InputError("design", design, "one of " + ", ".join(DESIGNS))
    return _shipped(design)


TUNED: TunedFuzzy = shipped_design("max-q")
"""The max-q design (``gncbench/data/fuzzy_maxq.json``)."""


KFUZZ_INPUTS: tuple[str, str] = ("x2hat", "x4hat")
"""Input variables of a Kfuzz system (Eq. 9): pitch estimate (rad), pitch-rate estimate
(rad/s)."""
KFUZZ_OUTPUT: str = "kfuzz"
"""Output variable of a Kfuzz system (Eq. 9), dimensionless."""
X2HAT_UNIVERSE_MAX_RAD: float = math.pi / 2
"""Largest accepted ``|x2hat|`` universe bound (rad): a pitch beyond 90 deg is outside the model,
and a wider universe is most likely written in degrees."""

_KFUZZ_ALLOWED = ("a Mamdani system for Eq. (9): inputs x2hat (rad) and x4hat (rad/s), "
                  "one output kfuzz (-)")

FclSource = FuzzySystem | str | os.PathLike[str]
"""What :func:`kfuzz_system` takes: a parsed system or the path of an FCL file."""


def kfuzz_system(fcl: FclSource, *, parameter: str = "fcl") -> FuzzySystem:
    """Check (and, for a path, read) a user Kfuzz system for the Eq. (9) controller.

    Parameters
    ----------
    fcl : FuzzySystem or path
        A parsed system (:func:`gncbench.fuzzy.read_fcl`, :func:`.rules.table1_system`)
        or an IEC 61131-7 FCL file.
    parameter : str
        Name used in error messages (the CLI passes ``"--fcl"``).

    Returns
    -------
    FuzzySystem
        The system with its inputs in the order ``x2hat, x4hat`` (the file may declare them in
        either order).

    Raises
    ------
    InputError
        Unreadable file, FCL syntax error (``file:line:col: message``), or a system that does
        not fit Eq. (9): inputs other than exactly :data:`KFUZZ_INPUTS`, outputs other than
        exactly :data:`KFUZZ_OUTPUT`, an input universe that does not contain 0 (the
        equilibrium), an ``x2hat`` universe wider than +-:data:`X2HAT_UNIVERSE_MAX_RAD` (rad,
        not degrees), an output universe not within ``0 <= k_min < k_max``, or an
        ``out_of_range`` policy other than ``"clip"`` (the estimates leave the universes in
        transients; the engine clips them).

    Examples
    --------
    >>> from gncbench.flutter.controllers.fuzzy.rules import table1_system
    >>> kfuzz_system(table1_system(TUNED.params)).outputs[0].name
    'kfuzz'
    """
    if isinstance(fcl, FuzzySystem):
        fis = fcl
        shown: Any = f"<FuzzySystem {fis.name}>"
    elif isinstance(fcl, str | os.PathLike):
        shown = os.fspath(fcl)
        try:
            fis = read_fcl(fcl)
        except InputError as exc:
            if exc.parameter == "FILE":
                raise InputError(parameter, shown, exc.allowed, exc.reason) from None
            raise
    else:
        raise InputError(parameter, fcl, "a FuzzySystem or the path of an FCL file")

    def bad(why: str) -> InputError:
        return InputError(parameter, shown, _KFUZZ_ALLOWED, why)

    names = [v.name for v in fis.inputs]
    if sorted(names) != sorted(KFUZZ_INPUTS):
        raise bad("its inputs are " + (", ".join(names) or "none"))
    outs = [v.name for v in fis.outputs]
    if outs != [KFUZZ_OUTPUT]:
        raise bad("its outputs are " + ", ".join(outs))
    by_name = {v.name: v for v in fis.inputs}
    inputs = tuple(by_name[n] for n in KFUZZ_INPUTS)
    for v, unit in zip(inputs, ("rad", "rad/s"), strict=True):
        if not v.lo < 0.0 < v.hi:
            raise bad(f"the {v.name} universe [{v.lo:g}, {v.hi:g}] {unit} does not contain 0")
    x2 = inputs[0]
    if max(-x2.lo, x2.hi) > X2HAT_UNIVERSE_MAX_RAD:
        raise bad(f"the x2hat universe [{x2.lo:g}, {x2.hi:g}] is wider than "
                  f"+-{X2HAT_UNIVERSE_MAX_RAD:.4g} rad (degrees instead of rad?)")
    k = fis.outputs[0]
    if not 0.0 <= k.lo < k.hi:
        raise bad(f"the kfuzz universe [{k.lo:g}, {k.hi:g}] is not within 0 <= k_min < k_max")
    if fis.out_of_range != "clip":
        raise bad(f"out_of_range = {fis.out_of_range!r}; the controller needs 'clip'")
    if inputs != fis.inputs:
        fis = dataclasses.replace(fis, inputs=inputs)
    return fis


def tuned_controller(design_plant: control.StateSpace | None = None, *,
                     fcl: FclSource | None = None, design: str = "max-q") -> FuzzyController:
    """The shipped fuzzy controller (:func:`shipped_design`), observer at the max-q plant by
    the design's observer rule (:attr:`TunedFuzzy.observer_rule`).

    Parameters
    ----------
    design_plant : StateSpace, optional
        Plant the observer is designed on (default the max-q design point).
    fcl : FuzzySystem or path, optional
        Your own Kfuzz system (checked by :func:`kfuzz_system`) in place of the shipped Table 1
        system; K1-K4 stay the shipped :data:`TUNED` gains (an FCL file does not carry them)
        and the frozen-gain analysis covers the whole output universe of ``fcl``. The shipped
        system written to FCL gives the shipped controller exactly.
    design : {"max-q", "envelope"}
        Which shipped design (:data:`DESIGNS`).

    Returns
    -------
    FuzzyController
        The controller of the shipped design (with ``fcl``, its Kfuzz system replaced).
    """
    tuned = shipped_design(design)
    dp = _design_plant() if design_plant is None else design_plant
    obs = design_observer(dp, speed_factor=tuned.observer_rule[0],
                          min_damping=tuned.observer_rule[1])
    if fcl is None:
        return build_fuzzy_controller(tuned.gains, tuned.params, dp, obs)
    fis = kfuzz_system(fcl)
    surface = KfuzzSurface.from_system(fis)
    return FuzzyController(observer=obs, gains=tuned.gains, kfuzz=surface,
                           k_range=surface.k_range, diagnostics={"fis": fis})


def tuned_fcl(design: str = "max-q", tuned: TunedFuzzy | None = None) -> str:
    """A design's Kfuzz system as IEC 61131-7 FCL, with K1-K4 in a leading comment.

    Parameters
    ----------
    design : {"max-q", "envelope"}
        Which design (:data:`DESIGNS`).
    tuned : TunedFuzzy, optional
        Its parameters (default the shipped ones).

    Returns
    -------
    str
        An FCL comment (inputs, output, K1-K4, the regenerating command), then
        :func:`gncbench.fuzzy.to_fcl` of the Table 1 system.
    """
    t = shipped_design(design) if tuned is None else tuned
    g = t.gains
    head = (
        f"(* gncbench: Kfuzz of the fuzzy flutter controller, Eq. (9), {design} design.\n"
        "   Inputs: x2hat = pitch estimate (rad), x4hat = pitch-rate estimate (rad/s);\n"
        "   output: Kfuzz (-). Eq. (9) constants (SI): "
        f"K1 = {g.k1!r} 1/s, K2 = {g.k2!r} 1/s^2, K3 = {g.k3!r} s^2, K4 = {g.k4!r}.\n"
        f"   Regenerate: {t.record.get('command', '')} *)\n"
    )
    return head + to_fcl(table1_system(t.params))


def write_tuned_fcl(path: str, design: str = "max-q") -> Any:
    """Write :func:`tuned_fcl` to ``path`` atomically; return the path.

    Parameters
    ----------
    path : str
        Output FCL file.
    design : {"max-q", "envelope"}
        Which shipped design.

    Returns
    -------
    Path
        ``path``.
    """
    return atomic_write(path, tuned_fcl(design))


def write_design(doc: dict[str, Any], path: str | os.PathLike[str]) -> tuple[Path, Path]:
    """Write a design document (:func:`design_document`) and its FCL beside it, atomically.

    Parameters
    ----------
    doc : dict
        The document.
    path : path
        The JSON file; the FCL goes to the same path with the suffix ``.fcl``.

    Returns
    -------
    tuple of Path
        The JSON and the FCL file.
    """
    p = Path(path)
    tuned = _from_document(doc, os.fspath(p))
    fcl = atomic_write(p.with_suffix(".fcl"), tuned_fcl(doc["design"], tuned))
    return atomic_write(p, dumps_json(doc)), fcl


def kfuzz_surface(params: Table1Parameters) -> KfuzzSurface:
    """The Table 1 system with ``params``, compiled for the exact kernel.

    Parameters
    ----------
    params : Table1Parameters
        Membership functions (``x2hat`` in rad, ``x4hat`` in rad/s, ``Kfuzz`` -).

    Returns
    -------
    KfuzzSurface
        The compiled Table 1 system.
    """
    return KfuzzSurface.from_system(table1_system(params))


def build_fuzzy_controller(
    gains: Eq9Gains,
    params: Table1Parameters,
    design_plant: control.StateSpace,
    observer: Observer | None = None,
) -> FuzzyController:
    """Assemble the controller: observer at the design plant, Kfuzz from the exact compiled
    Table 1 system.

    Parameters
    ----------
    gains : Eq9Gains
        The Eq. (9) constants K1-K4 (1/s, 1/s^2, s^2, -).
    params : Table1Parameters
        Membership functions of the Table 1 Kfuzz system (``x2hat`` in rad, ``x4hat`` in
        rad/s, ``Kfuzz`` -).
    design_plant : control.StateSpace
        Plant at the design point: input 0 ``delta_cmd`` (rad), output 0 the accelerometer
        (m/s^2).
    observer : Observer, optional
        The Luenberger observer (default: designed on ``design_plant``).

    Returns
    -------
    FuzzyController
        The controller, its Kfuzz range the first and last Kfuzz centres of ``params``.
    """
    obs = design_observer(design_plant) if observer is None else observer
    surface = kfuzz_surface(params)
    k = params.k_centres
    return FuzzyController(observer=obs, gains=gains, kfuzz=surface, k_range=(k[0], k[-1]),
                           diagnostics={"fis": surface.system})


def _design_plant() -> control.StateSpace:
    return plant(DESIGN_POINTS.max_q_point)
