"""Report section "flutter_robustness": Monte Carlo robustness of the flutter controllers.

Runs :func:`gncbench.flutter.studies.robustness.run_robustness` on the sweep engine, locally (serial
for the quick setting, local processes otherwise). Every number printed is read from the
section's ``results`` (written to ``results.json``).
"""

from __future__ import annotations

import html
from typing import Any

from ..flutter.studies.robustness import (
    STABILITY_CRITERION,
    FlutterDataFilter,
    UncertaintyModel,
    run_robustness,
)
from ._format import num as _num
from .build import ReportContext, Section, html_table
from .figures_flutter_robustness import fig_p_stable

__all__ = ["CONDITIONED_CONTROLLERS", "FULL_SAMPLES", "QUICK_SAMPLES", "REPORT_SEED", "build"]

QUICK_SAMPLES: int = 16
"""Samples in the quick (test) setting: enough to exercise every part of the section."""
FULL_SAMPLES: int = 250
"""Samples in the full setting: Wilson 95 % half-width at most 6.2 % (at P = 0.5), and the
section stays under 40 s on the 2-core build machine (about 55 ms a sample with the fuzzy
controller's 41 frozen-gain systems at 24 points)."""
CONDITIONED_SAMPLES: tuple[int, int] = (8, 150)
"""Samples (quick, full) of the study conditioned on the measured flutter data."""
CONDITIONED_CONTROLLERS: tuple[str, ...] = ("open-loop", "lqg", "reduced", "lqg-scheduled")
"""Controllers of the conditioned study (the linear ones: it must stay cheap)."""
REPORT_SEED: int = 20261213
"""Seed of the report's study (fixed: the report is reproducible)."""


def _assumptions(model: UncertaintyModel) -> list[str]:
    out = [f"Robustness study: stability criterion: {STABILITY_CRITERION}; controllers "
           "designed once on the nominal plant; each sample one uniform draw of every "
           "parameter error below, shared by all controllers and design points (common "
           "random numbers)."]
    for name, r in model.ranges().items():
        what = "relative error" if r.kind == "relative" else f"error ({r.unit})"
        out.append(f"Robustness: {name} {what} uniform in [{r.low:g}, {r.high:g}]: "
                   f"{r.reason}.")
    return out


def _range_positions(pert: dict[str, float], model: UncertaintyModel) -> dict[str, float]:
    """Position of each error in its range: -1 at the low end, +1 at the high end."""
    rng = model.ranges()
    pos = {}
    for n, v in pert.items():
        r = rng[n]
        half = 0.5 * (r.high - r.low)
        pos[n] = 0.0 if half == 0 else (v - 0.5 * (r.high + r.low)) / half
    return pos


def _drivers(w: dict[str, Any], k: int = 3) -> str:
    pert, pos = w["perturbation"], w["range_position"]
    top = sorted(pos, key=lambda n: -abs(pos[n]))[:k]
    return "; ".join(f"{n} {pert[n]:+.3g} ({pos[n]:+.2f})" for n in top)


def _summary(doc: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Per controller: nominally stable points, how many keep the lower Wilson bound of
    P(stable) >= 0.95, and the mean and lowest P(stable) over the nominally stable points
    (``None`` where there are none). Stored in ``results.json`` so the tables print from it."""
    out: dict[str, dict[str, Any]] = {}
    for name, c in doc["controllers"].items():
        nom = [p for p in c["points"] if p["nominal_stable"]]
        out[name] = {
            "nominally_stable_points": len(nom),
            "robust_points": sum(p["ci_low"] is not None and p["ci_low"] >= 0.95 for p in nom),
            "mean_p_stable_nominally_stable":
                sum(p["p_stable"] for p in nom) / len(nom) if nom else None,
            "min_p_stable_nominally_stable": min(p["p_stable"] for p in nom) if nom else None,
        }
    return out


def build(ctx: ReportContext) -> Section:
    """Build the "flutter_robustness" section: P(stable) tables, heat map, worst cases.

    Parameters
    ----------
    ctx : ReportContext
        Output folder, ``quick`` setting and progress hook.

    Returns
    -------
    Section
        The ``flutter_robustness`` section: its HTML, figure, results and claims.
    """
    ctx.progress("robustness study")
    samples = QUICK_SAMPLES if ctx.quick else FULL_SAMPLES
    scheduler = "serial" if ctx.quick else None
    model = UncertaintyModel()
    res = run_robustness(samples, seed=REPORT_SEED, model=model, scheduler=scheduler,
                         progress=False)
    doc = res.to_json()
    figures = [ctx.save_figure(
        fig_p_stable(doc), "flutter_robustness_p_stable",
        f"Probability of closed-loop stability under the stated parameter errors ({samples} "
        "samples, Wilson 95 % intervals) per controller at the 24 design points; hatched: "
        "unstable on the nominal plant.")]
    parts = [
        f"<p>{doc['samples']} Monte Carlo samples (seed {doc['seed']}, "
        f"{doc['n_failed']} failed). Each sample draws every parameter error once "
        "(uniform, ranges below) and applies it at all 24 points and to every controller; the "
        "controllers are designed once on the nominal plant. Criterion: "
        f"{html.escape(doc['criterion'])}. P(stable) with its Wilson {doc['confidence']:.0%} "
        "interval; "
        "* = unstable on the nominal plant.</p>"]
    rows = [[n, r["kind"], f"{r['low']:g}", f"{r['high']:g}", r["unit"], r["reason"]]
            for n, r in doc["uncertainty"].items()]
    parts.append("<h3>Parameter errors</h3>" + html_table(
        ["parameter", "kind", "low", "high", "unit", "reason"], rows))
    for name, c in doc["controllers"].items():
        pts = c["points"]
        qs = sorted({p["q_psf"] for p in pts})
        machs = sorted({p["mach"] for p in pts})
        rows = []
        for m in machs:
            row = [f"{m:.2f}"]
            for q in qs:
                p = next(x for x in pts if x["mach"] == m and x["q_psf"] == q)
                row.append(f"{_num(p['p_stable'])}{'' if p['nominal_stable'] else '*'} "
                           f"[{_num(p['ci_low'], '.2f')}, {_num(p['ci_high'], '.2f')}]")
            rows.append(row)
        n_nom = sum(p["nominal_stable"] for p in pts)
        n_rob = sum(p["ci_low"] is not None and p["ci_low"] >= 0.95 for p in pts)
        parts.append(f"<h3>{html.escape(name)}</h3><p>Stable on the nominal plant at {n_nom} of "
                     f"{len(pts)} points; lower confidence bound of P(stable) at least 0.95 at "
                     f"{n_rob}.</p>" + html_table(["Mach \\ q psf", *[f"{q:g}" for q in qs]],
                                                  rows))
    rows = []
    for name, c in doc["controllers"].items():
        for key, label in (("worst", "any point"),
                           ("worst_nominally_stable", "nominally stable points")):
            for w in c[key][:3]:
                # stored with the case, so that the printed positions are in results.json
                w["range_position"] = _range_positions(w["perturbation"], model)
                rows.append([name, label, w["sample"], f"{w['mach']:.2f}", f"{w['q_psf']:g}",
                             _num(w["max_real_eig"]), _num(w["nominal_max_real_eig"]),
                             _drivers(w)])
    parts.append("<h3>Worst cases</h3><p>The samples with the largest closed-loop real "
                 "eigenvalue (1/s), at any point and at the points the controller stabilises "
                 "on the nominal plant; the three largest errors of each draw with their "
                 "position in the range (-1 = low end, +1 = high end).</p>"
                 + html_table(["controller", "over", "sample", "Mach", "q psf", "max Re 1/s",
                               "nominal max Re 1/s", "largest errors"], rows))
    rows = []
    for name, c in doc["controllers"].items():
        sens = {k: v for k, v in c["sensitivity"].items() if v is not None}
        top = sorted(sens, key=lambda k: -abs(sens[k]))[:4]
        rows.append([name, "; ".join(f"{k} {sens[k]:+.2f}" for k in top) or "-"])
    parts.append("<h3>Which errors matter</h3><p>Spearman rank correlation between each "
                 "parameter error and the number of nominally stable points a sample "
                 "destabilises (positive: a larger error loses more points); the four largest "
                 "in magnitude.</p>" + html_table(["controller", "largest correlations"], rows))
    ctx.progress("robustness, conditioned on the flutter data")
    cond = run_robustness(CONDITIONED_SAMPLES[0 if ctx.quick else 1], seed=REPORT_SEED,
                          controllers=CONDITIONED_CONTROLLERS, model=model,
                          data_filter=FlutterDataFilter(), scheduler=scheduler,
                          progress=False).to_json()
    cond["summary"] = _summary(cond)
    rows = [[name, s["nominally_stable_points"], s["robust_points"],
             _num(s["mean_p_stable_nominally_stable"]), _num(s["min_p_stable_nominally_stable"])]
            for name, s in cond["summary"].items()]
    tol = cond["diagnostics"]["data_filter"]["tolerance"]
    parts.append(
        f"<h3>Conditioned on the measured flutter data</h3><p>{cond['samples']} samples "
        f"(seed {cond['seed']}) redrawn until the perturbed model reproduces every measured "
        f"open-loop flutter pressure within {tol:.0%} (acceptance "
        f"{_num(cond['diagnostics']['acceptance'], '.2f')}): wings consistent with the "
        "measurements.</p>" + html_table(
            ["controller", "nominally stable points", "of these with P(stable) lower bound "
             ">= 0.95", "mean P(stable) there", "lowest P(stable) there"], rows))
    results = {**doc, "figure": figures[0].relpath, "conditioned": cond}
    return Section(key="flutter_robustness",
                   title="Flutter suppression: robustness to parameter errors (Monte Carlo)",
                   html="\n".join(parts), figures=figures, results=results,
                   assumptions=_assumptions(model))
