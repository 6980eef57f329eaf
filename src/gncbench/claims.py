"""A claim of one of the notes, judged: the one type the studies return and the report shows.

The studies (:mod:`gncbench.flutter.studies.linear`, :mod:`gncbench.flutter.studies.fuzzy`) and
the report sections judge a claim with a stated, fixed criterion and return a :class:`Claim`;
the report (:mod:`gncbench.report.build`) collects them into its claims table and
``results.json``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

__all__ = ["Claim", "Verdict"]

Verdict = Literal["holds", "fails", "partly", "not checked"]
"""A claim's verdict (the report's "How to read this report" says what each means)."""


@dataclass(frozen=True)
class Claim:
    """A claim of one of the notes, with its measured verdict and the evidence.

    Attributes
    ----------
    note : str
        Source of the claim, as the note and its section, e.g. ``"Flutter note, Sec. V
        (Conclusions)"`` or ``"Tether note, Sec. IV, Eq. (6)"``; a check of the model that is
        not a claim of the notes starts with ``"Model check"`` and names its data.
    claim : str
        The claim, in one sentence.
    verdict : {"holds", "partly", "fails", "not checked"}
        See :data:`gncbench.report.build.VERDICT_MEANINGS`.
    evidence : str
        The numbers behind the verdict and the criterion applied, in words.
    numbers : dict
        The same numbers, machine readable (empty when the evidence says it all).
    """

    note: str
    claim: str
    verdict: Verdict
    evidence: str
    numbers: dict[str, Any] = field(default_factory=dict)
