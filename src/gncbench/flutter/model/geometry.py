"""The planform of the wall-mounted wing and the box counts of its panel mesh.

Run-time data: the wing model (:mod:`.wing`) and the aerodynamic tables (:mod:`.aero_tables`)
key on these. The doublet-lattice computation that uses them is :mod:`.dlm` (build time only).
"""

from __future__ import annotations

from dataclasses import dataclass

from gncbench._validate import check_int, check_positive, check_range
from gncbench.errors import InputError

__all__ = ["DEFAULT_MESH", "Mesh", "PlanformGeometry"]


@dataclass(frozen=True)
class PlanformGeometry:
    """A rectangular wall-mounted wing with a trailing-edge control surface (SI).

    Attributes
    ----------
    chord : float
        Chord, m.
    span : float
        Span from the wall to the tip, m.
    pitch_axis_fraction : float
        Pitch axis, fraction of chord from the leading edge (-).
    hinge_fraction : float
        Hinge line of the control surface, fraction of chord from the leading edge (-).
    flap_span_start, flap_span_end : float
        Inboard and outboard edges of the control surface, fractions of the span from the
        wall (-), ``0 <= start < end <= 1``.
    """

    chord: float
    span: float
    pitch_axis_fraction: float
    hinge_fraction: float
    flap_span_start: float
    flap_span_end: float

    def __post_init__(self) -> None:
        check_positive("chord", self.chord)
        check_positive("span", self.span)
        check_range("pitch_axis_fraction", self.pitch_axis_fraction, 0.0, 1.0)
        check_range("hinge_fraction", self.hinge_fraction, 0.0, 1.0, lo_open=True, hi_open=True)
        check_range("flap_span_start", self.flap_span_start, 0.0, 1.0, hi_open=True)
        check_range("flap_span_end", self.flap_span_end, 0.0, 1.0, lo_open=True)
        if self.flap_span_end <= self.flap_span_start:
            raise InputError("flap_span_end", self.flap_span_end,
                             f"> flap_span_start = {self.flap_span_start:g}")

    @property
    def semichord(self) -> float:
        """Reference length of the reduced frequency, ``b = c / 2``, m."""
        return 0.5 * self.chord

    def key(self) -> tuple[float, ...]:
        """The numbers that define the aerodynamic table (cache key).

        Returns
        -------
        tuple of float
            ``(chord, span, pitch_axis_fraction, hinge_fraction, flap_span_start,
            flap_span_end)`` [chord and span: m; the fractions: -].
        """
        return (self.chord, self.span, self.pitch_axis_fraction, self.hinge_fraction,
                self.flap_span_start, self.flap_span_end)


@dataclass(frozen=True)
class Mesh:
    """Box counts of the doublet-lattice mesh on the wall-mounted half.

    Boxes are uniform within each chordwise segment (ahead of and behind the hinge line) and
    each spanwise segment (inboard of, on, and outboard of the control surface); the counts
    are shared out over the segments by length (largest remainder, at least one box each),
    so that the hinge line and the control-surface edges are box boundaries.

    Attributes
    ----------
    n_chord : int
        Chordwise boxes (>= 2).
    n_span : int
        Spanwise boxes on the half span (>= 3).
    """

    n_chord: int = 12
    n_span: int = 14

    def __post_init__(self) -> None:
        check_int("n_chord", self.n_chord, 2, 200)
        check_int("n_span", self.n_span, 3, 400)


DEFAULT_MESH = Mesh()
"""12 chordwise x 14 spanwise boxes on the half span (the shipped tables; convergence in
``docs/flutter_plant.md``)."""
