"""The ``gncbench tether`` command group: ``solve``, ``map``, ``law`` and ``seed``.

Inputs are validated before anything is computed or written; ``--out`` folders are created
only after a successful solve, and every file goes through :mod:`gncbench._io` (atomic).
"""

from __future__ import annotations

import argparse
import io
import math
import re
import sys
from pathlib import Path
from types import MappingProxyType, ModuleType
from typing import Any

from .._blas import BLAS_THREADS
from .._validate import check_int, check_range
from ..errors import ConvergenceError, InputError
from .output import emit

# The solver, NumPy and the output helpers are imported by the commands that use them, so
# that the parser (and ``gncbench tether --help``) loads none of them.

__all__ = ["configure"]

_FORMULATIONS = MappingProxyType({"note": "note", "fixed-duration": "fixed_duration"})
_SOLVE_FILES = ("trajectory.csv", "trajectory.json", "phase_plane.png", "orbital_plane.png",
                "histories.png")
_MAP_FILES = ("design_map.json", "design_map.png")
_OPTIONS = MappingProxyType({"l0": "--l0", "lf": "--lf", "orbits": "--orbits"})


def _problem_checks(build: Any, *args: Any) -> Any:
    """Run an API constructor (its checks), naming the CLI options in its errors."""
    try:
        return build(*args)
    except InputError as exc:
        if exc.parameter in _OPTIONS:
            allowed = re.sub(r"\b(l0|lf|orbits)\b", lambda m: _OPTIONS[m.group()], exc.allowed)
            raise exc.renamed(_OPTIONS[exc.parameter], allowed) from None
        raise


def _float(text: str) -> float:
    """argparse type: a float, with bad text reported by argparse (exit 2)."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def configure(grp: argparse.ArgumentParser) -> None:
    """Add the ``tether`` commands (``solve``, ``map``, ``law``, ``seed``) to the group's parser.

    Parameters
    ----------
    grp : argparse.ArgumentParser
        The ``tether`` parser of the top-level ``gncbench`` parser.
    """
    cmds = grp.add_subparsers(dest="tether_command", metavar="COMMAND")
    cmds.required = True

    p = cmds.add_parser("solve", help="solve one deployment (lf > l0) or retrieval (lf < l0)")
    p.add_argument("--l0", type=_float, required=True, help="initial length (any unit L)")
    p.add_argument("--lf", type=_float, required=True, help="final length (same unit)")
    p.add_argument("--orbits", type=_float, default=1.0, help="duration in orbits (%(default)s)")
    p.add_argument("--tol", type=_float, default=1e-8,
                   help="relative residual tolerance, 1e-10..1e-3 (%(default)s)")
    p.add_argument("--formulation", choices=sorted(_FORMULATIONS), default="note",
                   help="the note's problem or the true fixed-duration optimum (%(default)s)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--out", help="folder for trajectory.csv, trajectory.json and figures")
    p.set_defaults(func=_solve, blas_threads=BLAS_THREADS)

    m = cmds.add_parser("map", help="design map over length ratio and duration (deployment)")
    m.add_argument("--ratio-min", type=_float, default=2.0)
    m.add_argument("--ratio-max", type=_float, default=20.0)
    m.add_argument("--orbits-min", type=_float, default=0.5)
    m.add_argument("--orbits-max", type=_float, default=3.0)
    m.add_argument("--n", type=int, default=10, help="grid points per axis (%(default)s)")
    m.add_argument("--tol", type=_float, default=1e-8)
    m.add_argument("--json", action="store_true")
    m.add_argument("--out", help="folder for design_map.json and its figure")
    m.set_defaults(func=_map, blas_threads=BLAS_THREADS)

    w = cmds.add_parser("law", help="simulate the Rupp-type tension law on Eqs. (1)")
    w.add_argument("--l0", type=_float, required=True)
    w.add_argument("--lf", type=_float, required=True)
    w.add_argument("--orbits", type=_float, default=1.0)
    w.add_argument("--json", action="store_true")
    w.set_defaults(func=_law, blas_threads=BLAS_THREADS)

    s = cmds.add_parser("seed", help="regenerate the packaged initial guess (tether_seed.csv)",
                        description="Solve the note's deployment geodesic (ratio 10, one orbit) "
                        "from a straight-line guess and write it as the packaged initial guess "
                        "of later solves (docs/tether.md).")
    s.add_argument("--out", default=None, metavar="FILE",
                   help="output CSV (default: the package's shipped tether_seed.csv)")
    s.set_defaults(func=_seed, blas_threads=BLAS_THREADS)


def _solve(args: argparse.Namespace) -> int:
    from .._io import check_output_dir
    from ..tether.geodesic import solve_geodesic
    from ..tether.problem import GeodesicProblem
    from ..tether.validate import resimulate

    _problem_checks(GeodesicProblem, args.l0, args.lf, args.orbits)  # before any work
    check_range("--tol", args.tol, 1e-10, 1e-3)
    if args.out is not None:  # the targets are checked before the solve, written after it
        check_output_dir(args.out, _SOLVE_FILES)
    res = solve_geodesic(args.l0, args.lf, args.orbits, tol=args.tol,
                         formulation=_FORMULATIONS[args.formulation])  # type: ignore[arg-type]
    sim = resimulate(res)
    summary = res.summary()
    summary.update({
        "resim_theta_end_deg": math.degrees(sim.theta_end),
        "resim_theta_rate_end": sim.theta_dot_end,
        "resim_J": sim.J,
        "resim_s_end": sim.s_end,
    })
    if args.out is not None:
        summary["out"] = str(Path(args.out))
        _write_solution(Path(args.out), res, summary)
    text = (
        f"{res.problem.kind} l0={res.problem.l0:g} -> lf={res.problem.lf:g} in "
        f"{res.problem.orbits:g} orbit(s) ({summary['formulation']}): converged\n"
        f"  tau_f = {res.tau_f:.10g}   t*_f = {res.t_f:.10g}   J = {res.J:.10g}\n"
        f"  peak libration = {summary['max_abs_theta_deg']:.4f} deg   "
        f"tension T/(m Omega^2 l_ref) in [{res.tension_min:.5g}, {res.tension_max:.5g}]"
        + ("   NEGATIVE TENSION" if res.negative_tension else "") + "\n"
        f"  end impulses of T/(m Omega l_ref) (l_dot jumps from/to rest): start "
        f"{res.impulse_initial:.5g}, end {res.impulse_final:.5g}"
        + ("   (a negative impulse is a PUSH)" if res.impulsive_push else "") + "\n"
        f"  re-simulated Eq. (1b): theta(t_f) = {summary['resim_theta_end_deg']:.3e} deg, "
        f"theta_dot(t_f) = {sim.theta_dot_end:.3e}\n"
        f"  nodes = {res.diagnostics.nodes} (degree {res.diagnostics.nodes - 1}, guess "
        f"{res.diagnostics.guess}), solve time = {res.diagnostics.seconds * 1e3:.1f} ms"
    )
    emit(args, summary, text)
    return 0


def _figures() -> ModuleType:
    """The tether figures module (matplotlib is imported only when a command writes a figure;
    the figures are drawn on :class:`matplotlib.figure.Figure`, whatever the backend)."""
    from ..report import figures_tether

    return figures_tether


def _write_solution(out: Path, res: Any, summary: dict[str, Any]) -> None:
    """Write the solution files into ``out``, all of them or none (a failed or interrupted
    write leaves the folder as it was, and no folder it created)."""
    import numpy as np

    from .._io import atomic_paths, atomic_write, created_dir, write_json

    cols = {"tau": res.tau, "t_star": res.t_star, "q_rad": res.q, "q_prime": res.p,
            "l": res.length, "l_dot": res.l_dot, "l_ddot": res.l_ddot, "theta_dot": res.theta_dot,
            "tension": res.tension, "p_q": res.p_q, "p_p": res.p_p, "p_l": res.p_l}
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack(list(cols.values())), delimiter=",", fmt="%.12g",
               header=",".join(cols), comments="")
    figs = _figures()
    with created_dir(out) as folder, atomic_paths([folder / n for n in _SOLVE_FILES]) as tmps:
        tmp = dict(zip(_SOLVE_FILES, tmps, strict=True))
        atomic_write(tmp["trajectory.csv"], buf.getvalue())
        write_json(tmp["trajectory.json"], {"summary": summary, "trajectory": cols})
        for name, fig in (("phase_plane", figs.phase_plane([res])),
                          ("orbital_plane", figs.orbital_plane([res])),
                          ("histories", figs.histories([res]))):
            figs.save(fig, tmp[f"{name}.png"])


def _map(args: argparse.Namespace) -> int:
    import numpy as np

    from .._io import atomic_paths, check_output_dir, created_dir, write_json
    from ..tether.design_maps import design_map

    n = check_int("--n", args.n, 1, 40)
    r0 = check_range("--ratio-min", args.ratio_min, 1.0, 1000.0, lo_open=True)
    r1 = check_range("--ratio-max", args.ratio_max, r0, 1000.0)
    o0 = check_range("--orbits-min", args.orbits_min, 0.05, 20.0)
    o1 = check_range("--orbits-max", args.orbits_max, o0, 20.0)
    check_range("--tol", args.tol, 1e-10, 1e-3)
    if args.out is not None:  # before the whole map is computed
        check_output_dir(args.out, _MAP_FILES)
    dm = design_map(np.linspace(r0, r1, n), np.linspace(o0, o1, n), tol=args.tol,
                    progress=lambda d, t: print(f"\rmap {d}/{t}", end="", file=sys.stderr))
    print(file=sys.stderr)
    n_ok, n_all = int(dm.converged.sum()), int(dm.converged.size)
    if n_ok == 0:  # a map of NaN is no result: nothing is written
        raise ConvergenceError(f"design map: none of the {n_all} points converged",
                               {"ratios": dm.ratios, "orbits": dm.orbits, "tol": dm.tol})
    doc = {"ratios": dm.ratios, "orbits": dm.orbits, "J": dm.J,
           "max_abs_theta_deg": dm.max_abs_theta_deg, "tension_min": dm.tension_min,
           "negative_tension": dm.negative_tension, "converged": dm.converged,
           "impulse_initial": dm.impulse_initial, "impulsive_push": dm.impulsive_push,
           "tau_f": dm.tau_f, "nodes": dm.nodes, "seconds": dm.seconds, "tol": dm.tol,
           "n_converged": n_ok, "n_points": n_all}
    if args.out is not None:  # both files or neither (also when interrupted)
        figs = _figures()
        with (created_dir(args.out) as out,
              atomic_paths([out / n for n in _MAP_FILES]) as (tmp_json, tmp_png)):
            write_json(tmp_json, doc)
            figs.save(figs.design_map_figure(dm), tmp_png)
    text = (f"design map {n}x{n}: {n_ok}/{n_all} converged, "
            f"{int(dm.negative_tension.sum())} with negative tension, {dm.seconds:.2f} s")
    if n_ok < n_all:
        text += (f"\n  PARTIAL: {n_all - n_ok} of {n_all} points did not converge (NaN in the "
                 "JSON, blank in the figure)")
    emit(args, doc, text)
    return 0


def _law(args: argparse.Namespace) -> int:
    from ..tether.laws import TensionLaw, simulate_law

    law = _problem_checks(TensionLaw, args.l0, args.lf, args.orbits)
    res = simulate_law(law)
    doc: dict[str, Any] = {k: getattr(res, k) for k in (
        "theta_end_deg", "theta_dot_end", "length_error", "max_abs_theta_deg", "tension_min",
        "tension_max", "J")}
    doc["feasible"] = res.feasible
    text = "\n".join(f"{k} = {v:.6g}" for k, v in doc.items() if k != "feasible")
    if not res.feasible:  # a result about the law (exit 0), stated in the text and the JSON
        text += (f"\nINFEASIBLE: the law commands a negative tension (minimum "
                 f"{res.tension_min:.6g}): a tether cannot push, so this profile cannot be "
                 "flown with this law")
    emit(args, doc, text)
    return 0


def _seed(args: argparse.Namespace) -> int:
    from importlib import resources

    from .._io import atomic_write, check_output_file
    from ..tether import compute_seed_text
    from ..tether.guesses import SEED_FILE

    if args.out is None:
        target = Path(str(resources.files("gncbench").joinpath("data", SEED_FILE)))
    else:  # before the solve, not after it
        target = check_output_file(args.out, "--out")
    atomic_write(target, compute_seed_text())
    print(f"wrote {target}", file=sys.stderr)
    return 0
