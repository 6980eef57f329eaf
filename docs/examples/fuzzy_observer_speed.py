"""Why the fuzzy designs use the observer speed factor 1.5 (docs/flutter_fuzzy.md, "Observer").

A seeded uniform sample of the design box (``fuzzy_design.BOUNDS``) at the max-q point: how many
designs give a stable loop at five frozen gains, and how many of those also have a stable
compensator, with the observer rule's speed factor 2 and with 1.5. The loop's poles at the
design point do not depend on the observer (separation), the compensator's do.

    PYTHONPATH=src python docs/examples/fuzzy_observer_speed.py [--out FILE]

``--out FILE`` also writes the sample's classification (per speed factor, the indices of the
samples with a stable loop and of those with a stable compensator too) as JSON; the docs test
reads ``tests/data/fuzzy_observer_speed.json``, written by
``PYTHONPATH=src python docs/examples/fuzzy_observer_speed.py --out
tests/data/fuzzy_observer_speed.json`` from the repository root.
"""

import argparse
import dataclasses
import shlex

import numpy as np

from gncbench._io import write_json
from gncbench.flutter.controllers.fuzzy import design as fd
from gncbench.flutter.controllers.fuzzy.observer import design_observer

SAMPLES = 1500
SEED = 0
SPEED_FACTORS = (2.0, 1.5)
FROZEN_GAINS = 5


def samples(n=SAMPLES, seed=SEED):
    """The seeded uniform sample of the design box (design vectors ``v``)."""
    rng = np.random.default_rng(seed)
    lo = np.array([b[0] for b in fd.BOUNDS])
    hi = np.array([b[1] for b in fd.BOUNDS])
    return [lo + (hi - lo) * rng.random(len(fd.BOUNDS)) for _ in range(n)]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", help="also write the classification to this JSON file")
    args = parser.parse_args(argv)
    base = fd.design_problem(False)
    vs = samples()
    doc = {"samples": len(vs), "seed": SEED, "frozen_gains": FROZEN_GAINS, "speed_factors": {}}
    for speed in SPEED_FACTORS:
        obs = design_observer(base.design_plant, speed_factor=speed,
                              min_damping=fd.OBSERVER_DAMPING)
        prob = dataclasses.replace(base, observer=obs,
                                   parts=(fd.loop_parts(obs, base.design_plant),))
        loop, both = [], []
        for i, v in enumerate(vs):
            g, k = fd.gains_from_vector(v)
            m = fd.envelope_measures(prob, g, k, FROZEN_GAINS)
            if m["worst_real"] < 0:
                loop.append(i)
                if m["compensator_abscissa"] < 0:
                    both.append(i)
        print(f"speed factor {speed}: {len(loop)} of {len(vs)} stable loops, "
              f"{len(both)} of them with a stable compensator")
        doc["speed_factors"][repr(speed)] = {"stable_loop": loop, "stable_compensator": both}
    if args.out is not None:
        cmd = ["python", "docs/examples/fuzzy_observer_speed.py", "--out", args.out]
        doc["command"] = "PYTHONPATH=src " + shlex.join(cmd)
        write_json(args.out, doc)


if __name__ == "__main__":
    main()
