"""``gncbench flutter tune-fuzzy``: tune the fuzzy controller (max-q or envelope design).

``--design max-q`` reruns the max-q design (tuned at Mach 0.77, 225 psf only),
``--design envelope --min-influence R`` the envelope design with the Kfuzz influence
``R >= R``; ``--frontier`` runs the envelope design for every required influence of
:data:`~gncbench.flutter.controllers.fuzzy.design.FRONTIER_INFLUENCES` and each of
``--seeds``. ``--out FILE`` writes the JSON document atomically (a design's FCL goes beside it,
same name with ``.fcl``): the shipped ``gncbench/data/fuzzy_*.json`` files are these
documents. A progress bar (tqdm) goes to standard error. Everything is checked before any work
starts: bad input exits with status 2 and one line. The numerical modules are imported only
when the command runs, so ``--help`` stays light.
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from typing import Any

from .._blas import BLAS_THREADS
from ..errors import InputError

__all__ = ["add_commands"]

_DESIGNS = ("max-q", "envelope")


def add_commands(cmds: argparse._SubParsersAction) -> None:
    """Add ``tune-fuzzy`` to the ``flutter`` command group.

    Parameters
    ----------
    cmds : argparse._SubParsersAction
        The sub-command collection of the ``flutter`` command group.
    """
    p = cmds.add_parser(
        "tune-fuzzy",
        help="tune the fuzzy controller (max-q or envelope design; the envelope frontier)",
        description="Seeded differential evolution then Nelder-Mead on the Eq. (9) constants "
        "and the Kfuzz range; membership functions scaled to the estimates' range at max q. "
        "max-q: largest disk margin at Mach 0.77, 225 psf under the stated constraints; "
        "envelope: smallest worst frozen-gain real part over the 24 points with a required "
        "Kfuzz influence (docs/flutter_fuzzy.md).",
    )
    p.add_argument("--design", choices=_DESIGNS, default="max-q",
                   help="which design (default max-q)")
    p.add_argument("--min-influence", type=float, default=None, metavar="R",
                   help="envelope design: required Kfuzz influence R >= 1 (default 2)")
    p.add_argument("--seed", type=int, default=1, help="seed of the search (default 1)")
    p.add_argument("--frontier", action="store_true",
                   help="run the envelope frontier (every required influence x --seeds)")
    p.add_argument("--seeds", default="1,2,3", metavar="S1,S2,...",
                   help="seeds of the frontier (default 1,2,3)")
    p.add_argument("--popsize", type=int, default=None, metavar="N",
                   help="differential evolution population multiplier (>= 2)")
    p.add_argument("--maxiter", type=int, default=None, metavar="N",
                   help="differential evolution generations (>= 1)")
    p.add_argument("--nm-maxiter", type=int, default=None, metavar="N",
                   help="Nelder-Mead iterations after it (>= 0)")
    p.add_argument("--out", default=None, metavar="FILE",
                   help="write the JSON document to FILE (and the FCL beside it)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=_tune, blas_threads=BLAS_THREADS)


def _seeds(value: str) -> list[int]:
    try:
        seeds = [int(s) for s in value.split(",") if s.strip()]
    except ValueError:
        raise InputError("--seeds", value, "comma-separated integers >= 0") from None
    if not seeds or any(s < 0 for s in seeds) or len(set(seeds)) != len(seeds):
        raise InputError("--seeds", value, "comma-separated distinct integers >= 0")
    return seeds


def _command(args: argparse.Namespace) -> str:
    parts = ["gncbench", "flutter", "tune-fuzzy"]
    if args.frontier:
        parts += ["--frontier", "--seeds", args.seeds]
    else:
        parts += ["--design", args.design, "--seed", str(args.seed)]
        if args.design == "envelope":
            parts += ["--min-influence", repr(args.r_min)]
    for opt in ("popsize", "maxiter", "nm_maxiter"):
        v = getattr(args, opt)
        if v is not None:
            parts += ["--" + opt.replace("_", "-"), str(v)]
    if args.out is not None:
        parts += ["--out", args.out]
    return shlex.join(parts)


def _check(args: argparse.Namespace) -> None:
    if args.min_influence is not None:
        r = args.min_influence
        if not (math.isfinite(r) and r >= 1.0):
            raise InputError("--min-influence", r, "a finite number >= 1")
        if args.design != "envelope" or args.frontier:
            raise InputError("--min-influence", r, "only with --design envelope",
                             "the max-q design has its own fixed influence bound")
    args.r_min = 2.0 if args.min_influence is None else float(args.min_influence)
    if args.seed < 0:
        raise InputError("--seed", args.seed, "an integer >= 0")
    args.seed_list = _seeds(args.seeds) if args.frontier else [args.seed]
    for opt, lo in (("popsize", 2), ("maxiter", 1), ("nm_maxiter", 0)):
        v = getattr(args, opt)
        if v is not None and v < lo:
            raise InputError("--" + opt.replace("_", "-"), v, f"an integer >= {lo}")
    if args.out is not None:
        from .._io import check_output_file  # NumPy: imported by the command, not its parser

        check_output_file(args.out, "--out")


def _budget(args: argparse.Namespace, default: Any) -> Any:
    from ..flutter.controllers.fuzzy.design import DesignBudget

    kw = {k: getattr(args, k) for k in ("popsize", "maxiter", "nm_maxiter")
          if getattr(args, k) is not None}
    return DesignBudget(**{**default.__dict__, **kw})


def _tune(args: argparse.Namespace) -> int:
    _check(args)
    from tqdm import tqdm

    from .._io import write_json
    from ..flutter.controllers.fuzzy import design as fd
    from ..flutter.controllers.fuzzy.tuning import design_document, write_design
    from .output import emit

    command = _command(args)
    if args.frontier:
        budget = _budget(args, fd.FRONTIER_BUDGET)
        total = budget.evaluations * len(fd.FRONTIER_INFLUENCES) * len(args.seed_list)
        with tqdm(total=total, desc="frontier", unit="eval", file=sys.stderr,
                  disable=args.no_progress) as bar:
            doc = fd.run_frontier(fd.FRONTIER_INFLUENCES, args.seed_list, budget,
                                  progress=bar.update)
        doc["command"] = command
        if args.out is not None:
            write_json(args.out, doc)
        emit(args, doc, fd.frontier_text(doc))
        return 0
    default = fd.MAXQ_BUDGET if args.design == "max-q" else fd.ENVELOPE_BUDGET
    budget = _budget(args, default)
    with tqdm(total=budget.evaluations, desc=f"tune {args.design}", unit="eval",
              file=sys.stderr, disable=args.no_progress) as bar:
        if args.design == "max-q":
            res = fd.tune_maxq(args.seed, budget, progress=bar.update)
        else:
            res = fd.tune_envelope(args.r_min, args.seed, budget, progress=bar.update)
    ver = fd.verify_design(res.gains, res.params)
    doc = design_document(res.design, res.gains, res.params,
                          {**res.record, "vector": list(res.vector)}, ver, command,
                          (fd.OBSERVER_SPEED, fd.OBSERVER_DAMPING))
    if args.out is not None:
        write_design(doc, args.out)
    emit(args, doc, fd.design_text(doc))
    return 0
