"""Report section "flutter_fuzzy_design": the two fuzzy designs and the envelope frontier.

Reads the shipped design files (``gncbench/data/fuzzy_maxq.json``, ``fuzzy_envelope.json``,
``fuzzy_frontier.json``, written by ``gncbench flutter tune-fuzzy``); it recomputes nothing,
so the report shows what is shipped. Every number printed is read from the section's
``results``.
"""

from __future__ import annotations

import html
import json
from importlib import resources
from typing import Any

from .build import ReportContext, Section, html_table
from .figures_flutter_fuzzy_design import fig_frontier

__all__ = ["build"]


def _load(name: str) -> dict[str, Any]:
    return json.loads(resources.files("gncbench").joinpath(f"data/{name}.json")
                      .read_text(encoding="utf-8"))


def _design_rows(maxq: dict[str, Any], env: dict[str, Any]) -> list[list[str]]:
    def row(label: str, fn: Any) -> list[str]:
        return [label, fn(maxq), fn(env)]

    v = "verification"
    return [
        row("K1 (1/s), K2 (1/s^2)", lambda d: f"{d['gains']['k1_per_s']:.4g}, "
            f"{d['gains']['k2_per_s2']:.4g}"),
        row("K3 (s^2), K4", lambda d: f"{d['gains']['k3_s2']:.4g}, {d['gains']['k4']:g}"),
        row("Kfuzz range", lambda d: f"[{d[v]['k_range'][0]:.3f}, {d[v]['k_range'][1]:g}]"),
        row("influence R at 23.45 rad/s", lambda d: f"{d[v]['influence']:.3f}"),
        row("max q: smallest disk margin (41 gains)",
            lambda d: f"{d[v]['disk_margin_min_41_gains']:.3f}"),
        row("max q: largest closed-loop real part (401 gains, 1/s)",
            lambda d: f"{d[v]['maxq_closed_loop_abscissa']:+.3f}"),
        row("compensator: largest real part (401 gains, 1/s)",
            lambda d: f"{d[v]['compensator_abscissa']:+.3f}"),
        row("peak command after 1 deg, 1 ms / 0.5 ms step (deg)",
            lambda d: f"{d[v]['peak_command_deg_dt']:.2f} / "
            f"{d[v]['peak_command_deg_half_dt']:.2f}"),
        row("fastest |lambda| h at h = 1 ms", lambda d: f"{d[v]['rk4_h_lambda']:.2f}"),
        row("saturated fraction x2hat, x4hat: disturbance",
            lambda d: f"{d[v]['disturbance_saturation_x2hat']:.3f}, "
            f"{d[v]['disturbance_saturation_x4hat']:.3f}"),
        row("saturated fraction x2hat, x4hat: turbulence",
            lambda d: f"{d[v]['turbulence_saturation_x2hat']:.3f}, "
            f"{d[v]['turbulence_saturation_x4hat']:.3f}"),
        row("Kfuzz met: disturbance / turbulence",
            lambda d: f"{d[v]['disturbance_kfuzz_range'][0]:.3f}-"
            f"{d[v]['disturbance_kfuzz_range'][1]:.3f} / "
            f"{d[v]['turbulence_kfuzz_range'][0]:.3f}-{d[v]['turbulence_kfuzz_range'][1]:.3f}"),
        row("24 points: frozen-gain stable (401 gains)", lambda d: f"{d[v]['stable_points']}/24"),
        row("24 points: worst real part (1/s)", lambda d: f"{d[v]['envelope_worst_real']:+.3f}"),
        row("search: seed, evaluations", lambda d: f"{d['record']['seed']}, "
            f"{d['record']['evaluations']}"),
    ]


def build(ctx: ReportContext) -> Section:
    """Build the section (reads the shipped files; about a second).

    Parameters
    ----------
    ctx : ReportContext
        Output folder and progress hook.

    Returns
    -------
    Section
        The ``flutter_fuzzy_design`` section: its HTML, figure, results and claims.
    """
    ctx.progress("fuzzy design files")
    maxq, env, front = _load("fuzzy_maxq"), _load("fuzzy_envelope"), _load("fuzzy_frontier")
    fig = ctx.save_figure(
        fig_frontier(front), "flutter_fuzzy_frontier",
        "Envelope design of the fuzzy controller: best worst-case frozen-gain real part over "
        "the 24 points and the whole Kfuzz range against the required influence R_min of "
        "Kfuzz (left), and the convergence of each seeded search (right).")
    sh = front["shipped"]
    rows = [[f"{r['r_min']:g}", f"{r['worst_real_dense']:+.4f}",
             f"{r['stable_points_dense']}/24", f"{r['influence']:.3f}",
             f"{r['compensator_abscissa']:+.3f}",
             ", ".join(f"{x['seed']}: {x['worst_real_search']:+.3f}" for x in r["runs"]),
             str(sum(x["evaluations"] for x in r["runs"]))] for r in front["rows"]]
    b = front["budget"]
    body = (
        "<p>Two designs of Eq. (9), the observer on the max-q plant for both. The max-q design "
        "(<code>--controller fuzzy</code>, the note's) is tuned at Mach 0.77, 225 psf only: "
        "largest smallest disk margin over the Kfuzz range subject to a stable compensator, a "
        "stable loop, Kfuzz influence R of at least 2, the RK4 step bound and the peak "
        "command. The envelope design (<code>--controller fuzzy-envelope</code>, beyond the "
        "note) minimises the worst frozen-gain real part over the 24 points subject to R of "
        "at least R_min. Commands: <code>" + html.escape(maxq["command"]) + "</code>, <code>"
        + html.escape(env["command"]) + "</code>.</p>"
        + html_table(["quantity", "max-q design", "envelope design"],
                     _design_rows(maxq, env))
        + "<p>Frontier (<code>" + html.escape(front["command"]) + "</code>; differential "
        f"evolution popsize {b['popsize']}, {b['maxiter']} generations, then "
        f"{b['nm_maxiter']} Nelder-Mead iterations per run; {front['search_gains']} frozen "
        f"gains per point in the search, {front['dense_gains']} in the check):</p>"
        + html_table(["R_min", "worst real part, best seed (1/s, dense)", "stable",
                      "R", "compensator (1/s)", "per seed (search grid)", "evaluations"], rows)
        + ("<p>Shipped envelope design: the largest R_min whose best design is stable at "
           f"24/24 with its worst real part below zero by at least {front['envelope_margin']:g} "
           "1/s: "
           f"R_min = {sh['r_min']:g}, seed {sh['seed']}.</p>" if sh else
           "<p>No frontier point is stable at 24/24 with the stated margin.</p>")
    )
    return Section(
        key="flutter_fuzzy_design", title="Flutter: the fuzzy controller's two designs",
        html=body, figures=[fig],
        results={"max_q": maxq, "envelope": env, "frontier": front,
                 # the numbers the tables print that the files hold only as parts
                 "disk_margin_gains": 41,
                 "frontier_evaluations": [sum(x["evaluations"] for x in r["runs"])
                                          for r in front["rows"]]},
        assumptions=[
            "Fuzzy designs: observer pole rule with speed factor 1.5 instead of 2, since with "
            "2 the compensator is unstable at every closed-loop-stable sample tried.",
            "Fuzzy designs: membership P saturation at the peak of each estimate in the 1 deg "
            "disturbance response at max q, PS peak at 0.3 of it; K4 = 0.85 of the note kept.",
        ],
    )
