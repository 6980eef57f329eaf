"""The per-sample records of the 1000-sample robustness runs of docs/flutter_robustness.md,
stored compactly, and their summary by the library's own reduction.

The three runs of the page's "Results on this model" (``gncbench flutter robustness --samples
1000 --seed 1 ...``: the default controllers, the linear ones with ``lqg-scheduled``, and the
linear ones conditioned on the flutter data) take about a minute each. Their sweep results
files (``--results FILE``: one record per sample, ``perturbation``, ``draws`` and
``max_real_eig`` per controller and point) are stored in :data:`RECORDS` as two record sets:

* ``unconditioned``: the samples of the first two runs, which are the same wings (common random
  numbers): the 10 parameter errors (float64), the draws, and the largest closed-loop real
  eigenvalue (1/s) of ``open-loop``, ``lqg``, ``reduced``, ``fuzzy`` and ``lqg-scheduled`` at
  the 24 points (float32: 7 significant digits, every stability verdict kept; the writer
  checks both, and that the two runs' records of their common controllers are equal bit for
  bit);
* ``conditioned``: the same for the third run (four controllers; its draws vary).

The tests (``tests/test_docs_robustness_records.py``) recompute a few samples from scratch on
the command's code path and compare them with the stored records, and reduce the stored
records with :func:`gncbench.flutter.studies.robustness.summarise` (the reduction the
command's JSON document comes from) to check the page's tables in context.

Regenerate (about 3 min on 2 cores; the three results files are kept in FOLDER)::

    PYTHONPATH=src python tests/robustness_records.py FOLDER
"""

from __future__ import annotations

import dataclasses
import json
import shlex
import subprocess
import sys
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RECORDS = ROOT / "tests" / "data" / "robustness_seed1_1000.npz"
"""The stored record sets (NumPy ``.npz``, under 1 MB)."""

_BASE = "gncbench flutter robustness --samples 1000 --seed 1"
_LINEAR = "--controllers open-loop,lqg,lqg-scheduled,reduced"
COMMANDS: dict[str, str] = {
    "default": f"{_BASE} --no-progress --json",
    "linear": f"{_BASE} {_LINEAR} --no-progress --json",
    "conditioned": f"{_BASE} {_LINEAR} --match-flutter-data --no-progress --json",
}
"""The page's commands, by run (docs/flutter_robustness.md, "Results on this model")."""

RECORD_SET: dict[str, str] = {"default": "unconditioned", "linear": "unconditioned",
                              "conditioned": "conditioned"}
"""The record set that holds each run's samples."""


@dataclasses.dataclass(frozen=True)
class RecordSet:
    """The stored samples of one or more runs of the same wings.

    Attributes
    ----------
    controllers : tuple of str
        The columns of ``max_real_eig``.
    params : tuple of str
        The columns of ``perturbation`` (the uncertainty model's names).
    perturbation : ndarray, shape (samples, params)
        Each sample's parameter errors (relative ones as fractions; float64).
    draws : ndarray, shape (samples,)
        Draws made for each sample (1 without a flutter-data filter).
    max_real_eig : ndarray, shape (samples, controllers, points)
        Largest closed-loop real eigenvalue, 1/s (float32).
    """

    controllers: tuple[str, ...]
    params: tuple[str, ...]
    perturbation: np.ndarray
    draws: np.ndarray
    max_real_eig: np.ndarray

    def value(self, i: int, controllers: tuple[str, ...]) -> dict[str, Any]:
        """Sample ``i``'s record as the case function returns it (JSON form), for
        ``controllers``."""
        cols = [self.controllers.index(c) for c in controllers]
        return {"perturbation": {n: float(x) for n, x in zip(self.params, self.perturbation[i],
                                                             strict=True)},
                "draws": int(self.draws[i]),
                "max_real_eig": {c: [float(x) for x in self.max_real_eig[i, k]]
                                 for c, k in zip(controllers, cols, strict=True)}}


@cache
def load() -> dict[str, Any]:
    """The stored record sets (``RecordSet`` by name) and the runs' metadata (``runs``)."""
    with np.load(RECORDS, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        sets = {name: RecordSet(tuple(m["controllers"]), tuple(m["params"]),
                                z[f"{name}_perturbation"], z[f"{name}_draws"],
                                z[f"{name}_max_real_eig"])
                for name, m in meta["sets"].items()}
    return {"sets": sets, "runs": meta["runs"]}


def run_options(run: str) -> dict[str, Any]:
    """The study of a run as its command line gives it (the command's own parser):
    ``samples``, ``seed``, ``controllers`` (None: the default), ``tolerance`` (None:
    unconditioned), ``worst``."""
    from gncbench.cli.main import build_parser

    args = build_parser().parse_args(shlex.split(COMMANDS[run])[1:])
    names = None if args.controllers is None else tuple(args.controllers.split(","))
    return {"samples": args.samples, "seed": args.seed, "controllers": names,
            "tolerance": args.match_flutter_data, "worst": args.worst}


@cache
def setup(run: str) -> Any:
    """The run's study as its command prepares it, ``prepare_study(controllers,
    data_filter=...)``: the default run's by that call; the others from its designs (the
    same nominal design of each controller) with ``lqg-scheduled`` designed by the same
    call and the filter added, which is what ``prepare_study`` builds for them (the digest,
    a SHA-256 of the whole study, shows it: the tests compare it with the run's)."""
    from gncbench.flutter.studies.robustness import FlutterDataFilter, prepare_study

    o = run_options(run)
    if run == "default":
        assert o["controllers"] is None and o["tolerance"] is None
        return prepare_study(None)
    base = setup("default")
    have = {c.name: c for c in base.controllers}
    for n in o["controllers"]:
        if n not in have:
            have[n] = _designed(n)
    f = None if o["tolerance"] is None else FlutterDataFilter(tolerance=o["tolerance"])
    return dataclasses.replace(base, controllers=tuple(have[n] for n in o["controllers"]),
                               data_filter=f, measured=())


@cache
def _designed(name: str) -> Any:
    """One controller's nominal systems, as ``prepare_study([name])`` designs them."""
    from gncbench.flutter.studies.robustness import prepare_study

    return prepare_study([name]).controllers[0]


def outcomes(run: str) -> list[Any]:
    """The stored samples of ``run`` as the sweep's outcomes, in sample order."""
    from gncbench.sweep import CaseOutcome

    rs = load()["sets"][RECORD_SET[run]]
    names = setup(run).controller_names
    return [CaseOutcome(i, True, rs.value(i, names)) for i in range(rs.draws.size)]


@cache
def summary(run: str) -> str:
    """The JSON document of ``run``'s command (``--json``) reduced from the stored records by
    :func:`gncbench.flutter.studies.robustness.summarise` (``seconds`` and ``sweep`` left
    empty: they are the run's provenance)."""
    from gncbench._io import dumps_json
    from gncbench.flutter.studies.robustness import Perturbation, evaluate_perturbation, summarise

    st = setup(run)
    o = run_options(run)
    res = summarise(st, outcomes(run), nominal=evaluate_perturbation(st, Perturbation()),
                    samples=o["samples"], seed=o["seed"], n_worst=o["worst"])
    return dumps_json(res.to_json())


def recompute(run: str, i: int) -> dict[str, Any]:
    """Sample ``i`` of ``run`` from scratch: the command's case function on the sweep
    engine's per-case path (``case_rng(seed, i)``), as a record of the stored precision."""
    from functools import partial

    from gncbench.flutter.studies.robustness import evaluate_sample
    from gncbench.sweep.outcome import run_case

    o = run_options(run)
    out = run_case(partial(evaluate_sample, setup(run)), i, o["seed"], i)
    assert out.ok, out.error
    v = out.value
    v["max_real_eig"] = {c: [float(np.float32(x)) for x in vals]
                         for c, vals in v["max_real_eig"].items()}
    return v


# ----------------------------------------------------------------------------- the writer

def _read(path: Path) -> tuple[dict[str, Any], list[Any]]:
    from gncbench.sweep.store import read_results

    st = read_results(path)
    return st.header, [st.outcomes[i] for i in sorted(st.outcomes)]


def _columns(outs: list[Any], controllers: tuple[str, ...]) -> dict[str, np.ndarray]:
    params = tuple(outs[0].value["perturbation"])
    assert all(tuple(o.value["perturbation"]) == params for o in outs)
    return {"params": params, "perturbation": np.array([[o.value["perturbation"][p] for p in params]
                                      for o in outs], dtype=np.float64),
            "draws": np.array([o.value["draws"] for o in outs], dtype=np.int32),
            "max_real_eig": np.array([[o.value["max_real_eig"][c] for c in controllers]
                                      for o in outs], dtype=np.float64)}


def write(folder: Path) -> None:
    """Run the three commands with ``--results`` in ``folder`` and store their records in
    :data:`RECORDS` (checks: every sample valid, the two unconditioned runs equal on their
    common controllers, float32 keeping every verdict)."""
    from gncbench.flutter.stability import is_stable

    folder.mkdir(parents=True, exist_ok=True)
    runs: dict[str, Any] = {}
    data: dict[str, dict[str, np.ndarray]] = {}
    for run, line in COMMANDS.items():
        res = folder / f"{run}.jsonl"
        if not res.exists():
            with open(folder / f"{run}.json", "w") as fh:
                subprocess.run([sys.executable, "-m", *shlex.split(line)[:1],
                                *shlex.split(line)[1:], "--results", str(res)],
                               stdout=fh, check=True)
        header, outs = _read(res)
        doc = json.loads((folder / f"{run}.json").read_text())
        assert len(outs) == 1000 and all(o.ok for o in outs) and doc["n_failed"] == 0
        runs[run] = {"command": line, "fingerprint": header["fingerprint"],
                     "setup_digest": doc["diagnostics"]["setup_digest"]}
        data[run] = _columns(outs, tuple(doc["controllers"]))
        data[run]["controllers"] = tuple(doc["controllers"])  # type: ignore[assignment]
    d, li = data["default"], data["linear"]
    for k in ("perturbation", "draws"):
        assert np.array_equal(d[k], li[k])
    assert d["params"] == li["params"] == data["conditioned"]["params"]
    for c in set(d["controllers"]) & set(li["controllers"]):
        assert np.array_equal(d["max_real_eig"][:, d["controllers"].index(c)],
                              li["max_real_eig"][:, li["controllers"].index(c)]), c
    extra = [c for c in li["controllers"] if c not in d["controllers"]]
    sets = {
        "unconditioned": {
            "controllers": (*d["controllers"], *extra), "perturbation": d["perturbation"],
            "draws": d["draws"],
            "max_real_eig": np.concatenate(
                [d["max_real_eig"], li["max_real_eig"][:, [li["controllers"].index(c)
                                                           for c in extra]]], axis=1)},
        "conditioned": data["conditioned"],
    }
    arrays: dict[str, np.ndarray] = {}
    for name, s in sets.items():
        eig32 = s["max_real_eig"].astype(np.float32)
        assert np.array_equal(is_stable(s["max_real_eig"][..., None], axis=-1),
                              is_stable(eig32.astype(np.float64)[..., None], axis=-1)), name
        arrays[f"{name}_perturbation"] = s["perturbation"]
        arrays[f"{name}_draws"] = s["draws"]
        arrays[f"{name}_max_real_eig"] = eig32
    meta = {"runs": runs, "sets": {n: {"controllers": list(s["controllers"]),
                                       "params": list(data["default"]["params"])}
                                   for n, s in sets.items()}}
    RECORDS.parent.mkdir(parents=True, exist_ok=True)
    tmp = RECORDS.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, meta=np.array(json.dumps(meta)), **arrays)
    tmp.replace(RECORDS)


if __name__ == "__main__":
    write(Path(sys.argv[1]))
