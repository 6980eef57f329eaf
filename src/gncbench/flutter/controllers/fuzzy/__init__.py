"""The fuzzy-logic gain-scheduled controller of Eq. (9).

The controller and its gains (:mod:`.controller`), the 25-rule system of Table 1
(:mod:`.rules`), the Luenberger observer (:mod:`.observer`), the frozen-gain loop family
(:mod:`.loop`), the nonlinear simulation kernel (:mod:`.simulate`), the shipped tuning
(:mod:`.tuning`), the design search that produces it (:mod:`.design`) and the export
(:mod:`.export`).
"""
