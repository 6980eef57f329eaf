"""Export the fuzzy controller to a MATLAB ``.mat`` file, with its rule base as FCL beside it.

:func:`save_fuzzy_mat` writes two files, each atomically (:func:`gncbench._io.atomic_path`):

* ``FILE.fcl``: the Kfuzz system (IEC 61131-7 FCL, :func:`gncbench.fuzzy.to_fcl`; inputs
  ``x2hat`` in rad and ``x4hat`` in rad/s, output ``kfuzz``), K1-K4 and the design name in a
  leading comment; ``FILE`` must not itself end in ``.fcl``. It is published once the
  ``.mat`` file is complete and just before it, so a failed write leaves neither new file.
* ``FILE`` (``.mat``): one struct named after the controller (``fuzzy``, ``fuzzy_envelope``)
  with fields ``K1, K2, K3, K4`` (1/s, 1/s^2, s^2, -), ``kfuzz_range`` ``[k_min, k_max]``,
  ``observer`` (a struct ``A, B, C, D, L``: the design plant's matrices for the command input
  and the accelerometer, and the observer gain), ``fcl_file`` (the FCL file's name),
  ``design``, ``law`` (Eq. 9 in words), ``order``, ``design_mach``, ``design_q_psf``,
  ``input``, ``output`` and ``sign_convention``. With a frozen gain ``k`` also the struct
  ``<name>_frozen``: the frozen-gain controller ``u = K(s) y`` in exactly the layout of the
  linear controllers (:func:`.export_linear.controller_struct`: ``A, B, C, D``, ...) plus
  ``kfuzz``.

A MATLAB user rebuilds the controller from the observer (``xhat' = A xhat + B u + L (y - C xhat
- D u)``), Eq. (9) with ``x2hat = xhat(2)``, ``x4hat = xhat(4)``, and Kfuzz from the FCL
file (Fuzzy Logic Toolbox ``readfis`` reads FIS, not FCL; any IEC 61131-7 tool, or
:func:`gncbench.fuzzy.read_fcl`, reads it); :func:`load_fuzzy_mat` does the same in Python.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import scipy.io

from gncbench._io import atomic_path, atomic_write
from gncbench.errors import InputError
from gncbench.flutter._control import python_control
from gncbench.flutter.controllers.export_linear import SIGN_CONVENTION, controller_struct
from gncbench.flutter.controllers.fuzzy.controller import Eq9Gains, FuzzyController, KfuzzSurface
from gncbench.flutter.controllers.fuzzy.observer import Observer
from gncbench.flutter.controllers.fuzzy.tuning import kfuzz_system
from gncbench.flutter.controllers.lqg import LinearController
from gncbench.fuzzy import FuzzySystem, to_fcl

__all__ = [
    "EQ9_TEXT",
    "LoadedFuzzy",
    "fcl_path_for",
    "fuzzy_fcl_text",
    "fuzzy_struct",
    "load_fuzzy_mat",
    "save_fuzzy_mat",
]

EQ9_TEXT = ("u = -K3 x10dot; x9dot = x10; x10dot = K1 (x4hat - x10) Kfuzz^K4 "
            "+ K2 (x2hat - x9) Kfuzz; xhat' = A xhat + B u + L (y - C xhat - D u), "
            "x2hat = xhat(2) [rad], x4hat = xhat(4) [rad/s]; Kfuzz = kfuzz(x2hat, x4hat) of "
            "the FCL file, Kfuzz in kfuzz_range")
"""Eq. (9) and the observer, as the ``law`` field of the export states them."""


def fcl_path_for(path: str | os.PathLike[str]) -> Path:
    """The FCL file written beside the ``.mat`` file ``path`` (its suffix replaced by ``.fcl``).

    Parameters
    ----------
    path : str or path-like
        The ``.mat`` file; must not end in ``.fcl`` (the two files would be one).

    Returns
    -------
    Path
        ``path`` with the suffix ``.fcl``.
    """
    p = Path(path)
    if p.suffix.lower() == ".fcl":
        raise InputError("path", os.fspath(path), "a .mat file name (not ending in .fcl)",
                         "the FCL file is written beside it with the suffix .fcl")
    return p.with_suffix(".fcl")


def _field_name(name: str) -> str:
    f = "".join(c if c.isalnum() else "_" for c in name)
    return f if f and f[0].isalpha() else f"K_{f}"


def _check_k(ctrl: FuzzyController, k: float, parameter: str) -> float:
    lo, hi = ctrl.k_range
    kf = float(k)
    if not (math.isfinite(kf) and lo <= kf <= hi):
        raise InputError(parameter, k, f"a Kfuzz in the controller's range [{lo:g}, {hi:g}]")
    return kf


def fuzzy_fcl_text(ctrl: FuzzyController, *, design: str, name: str = "fuzzy") -> str:
    """The controller's Kfuzz system as FCL, with K1-K4 and the design in a leading comment.

    Parameters
    ----------
    ctrl : FuzzyController
        The controller; its ``kfuzz`` a :class:`.fuzzy.KfuzzSurface`.
    design : str
        Name of the design (``"max-q"``, ``"envelope"``).
    name : str
        Name of the controller.

    Returns
    -------
    str
        An FCL comment with the design, the inputs, the output and K1-K4, then
        :func:`gncbench.fuzzy.to_fcl` of the Kfuzz system.
    """
    fis = _system(ctrl)
    g = ctrl.gains
    head = (
        f"(* gncbench: Kfuzz of the fuzzy flutter controller {name!s} (design {design!s}),\n"
        "   Eq. (9) of the flutter note. Inputs: x2hat = pitch estimate (rad), x4hat =\n"
        "   pitch-rate estimate (rad/s); output: Kfuzz (-). Eq. (9) constants: "
        f"K1 = {g.k1!r} 1/s,\n   K2 = {g.k2!r} 1/s^2, K3 = {g.k3!r} s^2, K4 = {g.k4!r}. *)\n"
    )
    return head + to_fcl(fis)


def _system(ctrl: FuzzyController) -> FuzzySystem:
    fis = getattr(ctrl.kfuzz, "system", None)
    if not isinstance(fis, FuzzySystem):
        raise InputError("ctrl.kfuzz", type(ctrl.kfuzz).__name__,
                         "a KfuzzSurface (the export writes its Mamdani system as FCL)")
    return fis


def fuzzy_struct(ctrl: FuzzyController, *, design: str, name: str = "fuzzy",
                 fcl_file: str = "", design_point: tuple[float, float] | None = None
                 ) -> dict[str, Any]:
    """The ``.mat`` struct of the fuzzy controller (a dict of arrays and strings).

    Parameters
    ----------
    ctrl : FuzzyController
        The controller.
    design : str
        Name of the design.
    name : str
        Name of the controller.
    fcl_file : str
        Name of the FCL file with its Kfuzz system.
    design_point : tuple of float, optional
        ``(mach, q_psf)`` (-, psf) of the observer's design plant.

    Returns
    -------
    dict of str to object
        ``design``, ``name``, ``K1``-``K4``, ``kfuzz_range``, ``observer`` (its ``A``,
        ``B``, ``C``, ``D`` and ``L``), ``fcl_file``, ``law`` (Eq. 9 as text), ``order``,
        ``design_mach`` and ``design_q_psf`` (NaN without a design point), ``input``,
        ``output`` and ``sign_convention``.
    """
    obs, g = ctrl.observer, ctrl.gains
    mach, q = design_point or (math.nan, math.nan)
    frozen = LinearController(name=name, system=ctrl.frozen(ctrl.k_range[1]))
    io = controller_struct(frozen)
    return {
        "design": design, "name": name, "K1": g.k1, "K2": g.k2, "K3": g.k3, "K4": g.k4,
        "kfuzz_range": np.array(ctrl.k_range, float),
        "observer": {"A": np.asarray(obs.A, float), "B": np.asarray(obs.B, float),
                     "C": np.asarray(obs.C, float), "D": np.asarray(obs.D, float),
                     "L": np.asarray(obs.L, float)},
        "fcl_file": fcl_file, "law": EQ9_TEXT, "order": ctrl.order,
        "design_mach": float(mach), "design_q_psf": float(q),
        "input": io["input"], "output": io["output"], "sign_convention": SIGN_CONVENTION,
    }


def save_fuzzy_mat(ctrl: FuzzyController, path: str | os.PathLike[str], *, design: str,
                   name: str = "fuzzy", frozen_kfuzz: float | None = None,
                   design_point: tuple[float, float] | None = None) -> tuple[Path, Path]:
    """Write the controller to ``path`` (``.mat``) and its rule base beside it (``.fcl``).

    Parameters
    ----------
    ctrl : FuzzyController
        The controller; its ``kfuzz`` a :class:`.fuzzy.KfuzzSurface`.
    path : str or path-like
        The ``.mat`` file (its folder must exist; not ending in ``.fcl``).
    design : str
        Name of the design (``"max-q"``, ``"envelope"``).
    name : str
        Name of the controller (the struct's name, non-identifier characters as ``_``).
    frozen_kfuzz : float, optional
        Also store the frozen-gain linear controller at this Kfuzz (-), within
        ``ctrl.k_range``, as the struct ``<name>_frozen``.
    design_point : tuple of float, optional
        ``(mach, q_psf)`` (-, psf) of the observer's design plant.

    Returns
    -------
    tuple of Path
        The ``.mat`` and the ``.fcl`` files.

    Raises
    ------
    InputError
        A folder that does not exist, a ``path`` ending in ``.fcl``, a ``frozen_kfuzz``
        outside the range, or a controller without a Mamdani Kfuzz system.
    """
    target = Path(path)
    fcl = fcl_path_for(target)
    if not target.parent.is_dir():
        raise InputError("path", os.fspath(target), "a file in an existing folder")
    k = None if frozen_kfuzz is None else _check_k(ctrl, frozen_kfuzz, "frozen_kfuzz")
    text = fuzzy_fcl_text(ctrl, design=design, name=name)
    field = _field_name(name)
    data: dict[str, Any] = {field: fuzzy_struct(ctrl, design=design, name=name,
                                                fcl_file=fcl.name, design_point=design_point)}
    if k is not None:
        lin = LinearController(name=f"{name}_frozen", system=ctrl.frozen(k),
                               design_point=design_point)
        data[f"{field}_frozen"] = {**controller_struct(lin), "kfuzz": k}
    with atomic_path(target) as tmp:  # the .mat is complete before the FCL is published
        scipy.io.savemat(tmp, data, appendmat=False, oned_as="column")
        atomic_write(fcl, text)
    return target, fcl


@dataclass(frozen=True)
class LoadedFuzzy:
    """A fuzzy controller read back by :func:`load_fuzzy_mat`.

    Attributes
    ----------
    controller : FuzzyController
        Rebuilt from the observer matrices, K1-K4, the Kfuzz range and the FCL file.
    design : str
        The design's name.
    frozen : tuple of (float, control.StateSpace) or None
        ``(kfuzz, ss(A, B, C, D))`` of the ``<name>_frozen`` struct, if stored.
    """

    controller: FuzzyController
    design: str
    frozen: tuple[float, Any] | None = None


def _text(v: Any) -> str:
    a = np.asarray(v)
    return str(a.item()) if a.size == 1 else "".join(str(x) for x in a.ravel())


def load_fuzzy_mat(path: str | os.PathLike[str], name: str = "fuzzy") -> LoadedFuzzy:
    """Read a file written by :func:`save_fuzzy_mat` back into a controller.

    The FCL file is the one named in ``fcl_file``, in the folder of ``path``, read by
    :func:`gncbench.fuzzy.read_fcl` and checked against Eq. (9)
    (:func:`.tuning.kfuzz_system`).

    Parameters
    ----------
    path : str or path-like
        The ``.mat`` file.
    name : str
        Name of the controller (the struct's name).

    Returns
    -------
    LoadedFuzzy
    """
    control = python_control()

    raw = scipy.io.loadmat(path, squeeze_me=False, struct_as_record=True)
    field = _field_name(name)
    if field not in raw:
        raise InputError("name", name, "a controller stored in the file: " + ", ".join(
            k for k in raw if not k.startswith("__")))
    rec = raw[field][0, 0]
    ob = rec["observer"][0, 0]
    mats = {k: np.asarray(ob[k], float) for k in ("A", "B", "C", "D", "L")}
    obs = Observer(A=mats["A"], B=mats["B"], C=mats["C"], D=mats["D"], L=mats["L"],
                   poles=np.linalg.eigvals(mats["A"] - mats["L"] @ mats["C"]),
                   plant_poles=np.linalg.eigvals(mats["A"]))
    gains = Eq9Gains(*(float(np.asarray(rec[f"K{i}"]).item()) for i in range(1, 5)))
    k_range = tuple(float(x) for x in np.asarray(rec["kfuzz_range"], float).ravel())
    fis = kfuzz_system(Path(path).parent / _text(rec["fcl_file"]), parameter="fcl_file")
    ctrl = FuzzyController(observer=obs, gains=gains, kfuzz=KfuzzSurface.from_system(fis),
                           k_range=(k_range[0], k_range[1]), diagnostics={"fis": fis})
    frozen = None
    if f"{field}_frozen" in raw:
        fr = raw[f"{field}_frozen"][0, 0]
        frozen = (float(np.asarray(fr["kfuzz"]).item()),
                  control.ss(fr["A"], fr["B"], fr["C"], fr["D"]))
    return LoadedFuzzy(ctrl, _text(rec["design"]), frozen)
