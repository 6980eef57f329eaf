"""The notes' claims checked end to end, and the studies beyond them.

The linear claims (:mod:`.linear`), the fuzzy claims (:mod:`.fuzzy`), the sensitivity of the
linear verdicts to the units the weights are read on (:mod:`.sensitivity`) and the Monte Carlo
robustness study (:mod:`.robustness`). Claims are judged here only; the report renders them.
"""
