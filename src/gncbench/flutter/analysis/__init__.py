"""Linear-systems analysis of the plant and of a closed loop.

Open-loop flutter boundary and root locus (:mod:`.boundary`), the direct p-k check (:mod:`.pk`),
the calibration of the one fitted factor (:mod:`.calibration`), the plant diagnostics
(:mod:`.diagnostics`), the closed-loop interconnection and its responses (:mod:`.simulate`), the
plant-input margins (:mod:`.margins`) and the exact frozen-gain stability test of a rank-one
gain family (:mod:`.frozen_gain`). Controller designs use these tools, so they sit below the
controllers.
"""
