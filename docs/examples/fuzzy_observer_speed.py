"""Why the fuzzy designs use the observer speed factor 1.5 (docs/flutter_fuzzy.md, "Observer").

A seeded uniform sample of the design box (``fuzzy_design.BOUNDS``) at the max-q point: how many
designs give a stable loop at five frozen gains, and how many of those also have a stable
compensator, with the observer rule's speed factor 2 and with 1.5. The loop's poles at the
design point do not depend on the observer (separation), the compensator's do.

    PYTHONPATH=src python docs/examples/fuzzy_observer_speed.py     # about a minute
"""

import dataclasses

import numpy as np

from gncbench.flutter.controllers.fuzzy import design as fd
from gncbench.flutter.controllers.fuzzy.observer import design_observer

base = fd.design_problem(False)
rng = np.random.default_rng(0)
lo = np.array([b[0] for b in fd.BOUNDS])
hi = np.array([b[1] for b in fd.BOUNDS])
samples = [lo + (hi - lo) * rng.random(5) for _ in range(1500)]
for speed in (2.0, 1.5):
    obs = design_observer(base.design_plant, speed_factor=speed, min_damping=0.5)
    prob = dataclasses.replace(base, observer=obs, parts=(fd.loop_parts(obs, base.design_plant),))
    n_loop = n_both = 0
    for v in samples:
        g, k = fd.gains_from_vector(v)
        m = fd.maxq_measures(prob, g, k, 5, peak=False)
        if m["closed_loop_abscissa"] < 0:
            n_loop += 1
            n_both += m["compensator_abscissa"] < 0
    print(f"speed factor {speed}: {n_loop} of {len(samples)} stable loops, "
          f"{n_both} of them with a stable compensator")
