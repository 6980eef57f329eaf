"""Controllers judged at the design points.

The controllers by name (:mod:`.registry`), the evaluation of any
:class:`~gncbench.flutter.controllers.law.ControllerLaw` at the 24 points (:mod:`.evaluate`), the
closed-loop flutter boundary (:mod:`.closed_loop_boundary`), the nonlinear sweep of the fuzzy
controller (:mod:`.fuzzy_sweep`) and its design checks (:mod:`.fuzzy_diagnostics`).
"""
