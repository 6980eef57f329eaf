"""Export linear controllers as python-control objects and MATLAB ``.mat`` files.

The ``.mat`` layout is one struct per controller with fields ``A, B, C, D`` (the controller
``u = K(s) y``: input the accelerometer in m/s^2, output the commanded deflection in rad),
``name``, ``order``, ``design_mach``, ``design_q_psf``, ``input``, ``output`` and
``sign_convention``; MATLAB users rebuild it with ``ss(K.A, K.B, K.C, K.D)``. Written by
:func:`scipy.io.savemat` through :func:`gncbench._io.atomic_path`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.io

from gncbench._io import atomic_path
from gncbench.errors import InputError
from gncbench.flutter._control import python_control
from gncbench.flutter.controllers.lqg import LinearController

if TYPE_CHECKING:  # python-control imports matplotlib; imported in the functions
    import control

__all__ = ["SIGN_CONVENTION", "controller_struct", "load_mat", "save_mat", "to_statespace"]

SIGN_CONVENTION = "u = K(s) y (positive feedback of the accelerometer); loop L = -K P"
"""Sign convention stated in every export."""


def to_statespace(controller: LinearController) -> control.StateSpace:
    """A named copy of the controller as a python-control ``StateSpace``.

    Parameters
    ----------
    controller : LinearController

    Returns
    -------
    control.StateSpace
        Input ``accel`` (m/s^2), output ``delta_cmd`` (rad).
    """
    control = python_control()
    s = controller.system
    return control.ss(s.A, s.B, s.C, s.D, inputs=["accel"], outputs=["delta_cmd"],
                      states=list(s.state_labels), name=controller.name)


def _field_name(name: str) -> str:
    f = re.sub(r"\W", "_", name)
    return f if f and f[0].isalpha() else f"K_{f}"


def controller_struct(controller: LinearController) -> dict[str, Any]:
    """The ``.mat`` struct of one controller (a dict of arrays and strings).

    Parameters
    ----------
    controller : LinearController
        The controller: input ``accel`` (m/s^2), output ``delta_cmd`` (rad).

    Returns
    -------
    dict of str to object
        ``A``, ``B``, ``C``, ``D`` (SI), ``name``, ``order``, ``design_mach`` and
        ``design_q_psf`` (NaN without a design point), ``input``, ``output`` and
        ``sign_convention``.
    """
    s = controller.system
    mach, q = controller.design_point or (np.nan, np.nan)
    return {
        "A": np.asarray(s.A, float), "B": np.asarray(s.B, float),
        "C": np.asarray(s.C, float), "D": np.asarray(s.D, float),
        "name": controller.name, "order": controller.order,
        "design_mach": float(mach), "design_q_psf": float(q),
        "input": "accel [m/s^2]", "output": "delta_cmd [rad]",
        "sign_convention": SIGN_CONVENTION,
    }


def save_mat(controllers: LinearController | Iterable[LinearController],
             path: str | os.PathLike[str]) -> Path:
    """Write controllers to a MATLAB ``.mat`` file atomically.

    Parameters
    ----------
    controllers : LinearController or iterable of them
        Stored under their names (non-identifier characters replaced by ``_``).
    path : str or path-like
        Target file; its folder must exist.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        If the folder does not exist or nothing is given.
    """
    items = [controllers] if isinstance(controllers, LinearController) else list(controllers)
    if not items:
        raise InputError("controllers", items, "at least one LinearController")
    target = Path(path)
    if not target.parent.is_dir():
        raise InputError("path", os.fspath(target), "a file in an existing folder")
    data = {_field_name(c.name): controller_struct(c) for c in items}
    with atomic_path(target) as tmp:
        scipy.io.savemat(tmp, data, appendmat=False, oned_as="column")
    return target


def load_mat(path: str | os.PathLike[str]) -> dict[str, control.StateSpace]:
    """Read a file written by :func:`save_mat` back as ``{name: StateSpace}``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.mat`` file.

    Returns
    -------
    dict of str to control.StateSpace
        Each stored controller, by its name in the file (input ``accel`` (m/s^2), output
        ``delta_cmd`` (rad)).
    """
    control = python_control()
    raw = scipy.io.loadmat(path, squeeze_me=False, struct_as_record=True)
    out = {}
    for key, val in raw.items():
        if key.startswith("__"):
            continue
        rec = val[0, 0]
        out[key] = control.ss(rec["A"], rec["B"], rec["C"], rec["D"])
    return out
