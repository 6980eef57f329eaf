"""Stability margins at the plant input of ``L(s) = -K(s) P(s)``, from python-control.

The classical margins come from :func:`control.stability_margins` with ``returnall=True``,
which gives every phase crossover (``L(jw)`` real and negative, ``w = 0`` included) with its
gain margin ``1/|L(jw)|`` and every gain crossover (``|L(jw)| = 1``) with its phase margin. A
loop around an open-loop unstable plant is destabilised by lowering the gain as well as by
raising it, so both are reported: the upper gain margin is the smallest destabilising factor
above 1 and the lower one the largest below 1 (python-control's single-value summary gives only
the one nearer 1 on a log scale); the phase margin is the smallest in magnitude over the gain
crossovers.

The balanced disk margin (skew 0; Seiler, Packard and Gahinet, "An Introduction to Disk
Margins", IEEE Control Systems Magazine 40(5), 2020) is ``alpha = 1 / max_w |S(jw) - 1/2|``
with ``S = 1/(1+L)``: the H-infinity norm of ``S - 1/2``, with the frequency of its peak, from
:func:`control.linfnorm` (SLICOT ``AB13DD``, no frequency grid). :func:`control.disk_margins`
gives the same number from a grid, evaluated with a structured-singular-value routine at every
frequency; for a single loop the norm is exact and much cheaper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gncbench.flutter._control import python_control

if TYPE_CHECKING:  # python-control imports matplotlib; imported in the functions
    import control

__all__ = ["DISK_MARGIN_RTOL", "Margins", "loop_margins"]

DISK_MARGIN_RTOL: float = 1e-10
"""Relative accuracy of the H-infinity norm behind the disk margin (SLICOT ``AB13DD``)."""


@dataclass(frozen=True)
class Margins:
    """Stability margins at the plant input of ``L(s) = -K(s) P(s)``.

    Attributes
    ----------
    gain_margin_upper : float
        Smallest loop-gain factor > 1 that destabilises (inf if none).
    gain_margin_lower : float
        Largest loop-gain factor < 1 that destabilises (0 if none; > 0 for an open-loop
        unstable plant, which needs a minimum gain).
    phase_margin_deg : float
        Smallest phase change (deg) at a gain crossover that destabilises (inf if none).
    disk_margin : float
        Balanced disk margin alpha (skew 0).
    disk_gain_margin : tuple of float
        Gain factors ``((1 - a/2)/(1 + a/2), (1 + a/2)/(1 - a/2))`` tolerated simultaneously
        with the disk phase margin.
    disk_phase_margin_deg : float
        ``2 atan(alpha/2)`` (deg).
    phase_crossovers_rad_s, gain_crossovers_rad_s : tuple of float
        Frequencies (rad/s) of the Nyquist real-axis crossings with ``L`` negative (0 when
        ``L(0) < 0``) and of ``|L| = 1``, ascending.
    disk_peak_rad_s : float
        Frequency of the peak of ``|S - 1/2|`` (rad/s).
    """

    gain_margin_upper: float
    gain_margin_lower: float
    phase_margin_deg: float
    disk_margin: float
    disk_gain_margin: tuple[float, float]
    disk_phase_margin_deg: float
    phase_crossovers_rad_s: tuple[float, ...]
    gain_crossovers_rad_s: tuple[float, ...]
    disk_peak_rad_s: float

    @property
    def gain_margin_upper_db(self) -> float:
        """Upper gain margin in dB."""
        return 20 * math.log10(self.gain_margin_upper) if self.gain_margin_upper > 0 else -math.inf

    @property
    def gain_margin_lower_db(self) -> float:
        """Lower gain margin in dB (negative; -inf if none)."""
        return 20 * math.log10(self.gain_margin_lower) if self.gain_margin_lower > 0 else -math.inf


def _disk_margin(loop: control.StateSpace) -> tuple[float, float]:
    """``(alpha, w_peak)``: ``1 / ||S - 1/2||_inf`` and the frequency (rad/s) of the peak."""
    control = python_control()

    sensitivity = control.feedback(control.ss([], [], [], [[1.0]]), loop)  # 1 / (1 + L)
    peak, w_peak = control.linfnorm(sensitivity - 0.5, tol=DISK_MARGIN_RTOL)
    return 1.0 / float(peak), float(w_peak)


def loop_margins(plant: control.StateSpace, controller: control.StateSpace) -> Margins:
    """Gain, phase and disk margins of ``L = -K P`` broken at the plant input.

    Parameters
    ----------
    plant : control.StateSpace
        SISO plant ``delta_cmd -> y``.
    controller : control.StateSpace
        ``u = K(s) y``.

    Returns
    -------
    Margins
        Valid when the nominal closed loop is stable (the caller checks).

    Examples
    --------
    ``P = 1/(s + 1)`` with ``u = -2 y``: ``L = 2/(s + 1)``, crossover at ``sqrt(3)`` rad/s
    with 120 deg of phase margin, no destabilising gain.

    >>> import numpy as np, control
    >>> p = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    >>> k = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[-2.0]])
    >>> m = loop_margins(p, k)
    >>> round(m.phase_margin_deg, 6), round(m.gain_crossovers_rad_s[0] ** 2, 6)
    (120.0, 3.0)
    >>> m.gain_margin_upper, m.gain_margin_lower
    (inf, 0.0)
    """
    control = python_control()

    loop = -controller * plant
    # The polynomial method's stability-margin part (not used here) may overflow at high
    # order; the crossings it returns are unaffected.
    with np.errstate(over="ignore", invalid="ignore"):
        gm, pm, _sm, w_pc, w_gc, _w_sm = control.stability_margins(loop, returnall=True)
    gains = [float(g) for g in np.atleast_1d(gm)]
    phases = [abs(float(p)) for p in np.atleast_1d(pm)]
    alpha, w_peak = _disk_margin(loop)
    if alpha < 2.0:
        dgm = ((1 - alpha / 2) / (1 + alpha / 2), (1 + alpha / 2) / (1 - alpha / 2))
    else:
        dgm = ((1 - alpha / 2) / (1 + alpha / 2), math.inf)
    return Margins(
        gain_margin_upper=min((g for g in gains if g > 1.0), default=math.inf),
        gain_margin_lower=max((g for g in gains if g < 1.0), default=0.0),
        phase_margin_deg=min(phases, default=math.inf),
        disk_margin=alpha, disk_gain_margin=dgm,
        disk_phase_margin_deg=math.degrees(2 * math.atan(alpha / 2)),
        phase_crossovers_rad_s=tuple(float(x) for x in np.atleast_1d(w_pc)),
        gain_crossovers_rad_s=tuple(float(x) for x in np.atleast_1d(w_gc)),
        disk_peak_rad_s=w_peak,
    )
