"""Diagnostics of the plant that decide what a controller can do with it.

* :func:`control_derivatives` -- the steady control-surface derivatives against Mach: lift
  ``CL_delta`` and pitching moment about the pitch axis ``Cm_delta`` (nose up), with the wing's
  ``CL_alpha`` and aerodynamic centre, from the steady term ``A0`` of the rational
  approximation (the doublet-lattice table at ``k = 0``, times the section factor).
* :func:`flutter_mode_residue` -- the residue of the open-loop transfer function from the
  flap command to a sensor at the flutter-mode pole: its magnitude says how strongly the flap
  can act on, and the sensor see, the flutter mode; its phase, which way the feedback must
  turn. A residue that collapses or rotates across the design points is what stops one fixed
  controller from stabilising them all.

Hand-written: a few lines over SciPy's eigen-decomposition (left and right eigenvectors).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from gncbench._validate import check_choice
from gncbench.flutter.model.conditions import FlightCondition
from gncbench.flutter.model.plant import OUTPUT_NAMES, aero_coefficients, plant_matrices
from gncbench.flutter.model.wing import DEFAULT_WING, Wing

__all__ = ["ControlDerivatives", "ModeResidue", "control_derivatives", "flutter_mode_residue"]


@dataclass(frozen=True)
class ControlDerivatives:
    """Steady aerodynamic derivatives at one Mach number (on the planform area ``c s``).

    Attributes
    ----------
    mach : float
        Mach number (-).
    cl_alpha : float
        Lift-curve slope of the wing, 1/rad.
    x_ac : float
        Aerodynamic centre, fraction of chord from the leading edge (-).
    cl_delta : float
        Lift per control-surface deflection, 1/rad.
    cm_delta : float
        Pitching moment about the pitch axis per deflection, nose up, on ``q c^2 s``, 1/rad.
    """

    mach: float
    cl_alpha: float
    x_ac: float
    cl_delta: float
    cm_delta: float


def control_derivatives(machs: Iterable[float], wing: Wing = DEFAULT_WING
                        ) -> tuple[ControlDerivatives, ...]:
    """Steady derivatives of the model at each Mach number.

    Parameters
    ----------
    machs : iterable of float
        Mach numbers (-), within the table's range.
    wing : Wing
        Parameter set (its factors apply).

    Returns
    -------
    tuple of ControlDerivatives
    """
    d = wing.data
    cs = d.chord * d.span
    xp = d.pitch_axis_fraction
    out = []
    for m in machs:
        a0 = aero_coefficients(float(m), wing)[0]
        cla = -a0[0, 1] / cs  # lift = -F_h (h positive down)
        cma = a0[1, 1] / (cs * d.chord)
        out.append(ControlDerivatives(
            mach=float(m), cl_alpha=float(cla), x_ac=float(xp - cma / cla),
            cl_delta=float(-a0[0, 2] / cs), cm_delta=float(a0[1, 2] / (cs * d.chord))))
    return tuple(out)


@dataclass(frozen=True)
class ModeResidue:
    """The flutter mode and its residue from the flap command to one sensor.

    Attributes
    ----------
    mach, q_psf : float
        The condition (-, psf).
    pole : complex
        Flutter-mode eigenvalue (upper half plane), 1/s.
    magnitude : float
        ``|residue|`` of ``delta_cmd -> sensor``, in the sensor's SI unit per rad per s.
    phase_deg : float
        Its phase, deg.
    """

    mach: float
    q_psf: float
    pole: complex
    magnitude: float
    phase_deg: float


def flutter_mode_residue(condition: FlightCondition, output: str = "accel",
                         wing: Wing = DEFAULT_WING) -> ModeResidue:
    """Residue of the open loop at the flutter-mode pole.

    The flutter mode is the structural pair (frequency between the plunge and 1.5 times the
    pitch wind-off frequency) with the larger real part.

    Parameters
    ----------
    condition : FlightCondition
        Mach, dynamic pressure, medium.
    output : str
        Sensor, from :data:`gncbench.flutter.model.plant.OUTPUT_NAMES`.
    wing : Wing
        Parameter set.

    Returns
    -------
    ModeResidue
    """
    row = OUTPUT_NAMES.index(check_choice("output", output, OUTPUT_NAMES))
    pm = plant_matrices(condition.mach, condition.q_pa, condition.speed_of_sound, wing)
    ev, vl, vr = scipy.linalg.eig(pm.A, left=True, right=True)
    f_lo = 0.8 * wing.data.freq_plunge_measured_hz * 2 * math.pi
    f_hi = 1.5 * wing.data.freq_pitch_measured_hz * 2 * math.pi
    cand = np.nonzero((ev.imag > f_lo) & (ev.imag < f_hi))[0]
    i = int(cand[np.argmax(ev.real[cand])])
    v, w = vr[:, i], vl[:, i]
    res = (pm.C[row] @ v) * (w.conj() @ pm.B[:, 0]) / (w.conj() @ v)
    return ModeResidue(mach=condition.mach, q_psf=condition.q_psf, pole=complex(ev[i]),
                       magnitude=float(abs(res)), phase_deg=float(np.degrees(np.angle(res))))
