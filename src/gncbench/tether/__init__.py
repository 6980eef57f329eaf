"""Tethered subsatellite deployment and retrieval along a geodesic of a Riemann metric.

Reproduces and extends "Optimal Trajectory Analysis for Deployment/Retrieval of Tethered
Subsatellite Using Metric" (AIAA JGCD engineering note): the planar space pendulum
(:mod:`~gncbench.tether.dynamics`), the canonical equations derived from the vakonomic
Lagrangian (:mod:`~gncbench.tether.hamiltonian`), the boundary-value problem with the duration
met exactly (:mod:`~gncbench.tether.problem`), its solution and the fixed-duration optimum
(:mod:`~gncbench.tether.geodesic`, with :mod:`~gncbench.tether.guesses` and
:mod:`~gncbench.tether.results`), the design map (:mod:`~gncbench.tether.design_maps`), an
independent real-time re-simulation (:mod:`~gncbench.tether.validate`) and a classical tension
law for comparison (:mod:`~gncbench.tether.laws`); :func:`compute_seed_text` is the packaged
initial guess (``gncbench tether seed`` writes it). The collocation solver behind them:
:mod:`~gncbench.tether._chebyshev` (basis), :mod:`~gncbench.tether._elimination` and
:mod:`~gncbench.tether._newton`. Guide: ``docs/tether.md``.

The Hamilton function itself is ``gncbench.tether.hamiltonian.hamiltonian`` (not re-exported
here, so that the name ``gncbench.tether.hamiltonian`` stays the module).
"""

from ._seed import compute_seed_text
from .design_maps import DesignMap, design_map
from .dynamics import (
    GRAVITY_GRADIENT,
    ORBIT,
    control_u,
    full_rhs,
    libration_rhs,
    orbital_plane_xy,
    performance_integrand,
    tension,
    transformed_libration_rhs,
)
from .geodesic import deployment, fixed_duration_optimum, retrieval, solve_geodesic, with_tol
from .hamiltonian import (
    STATE_NAMES,
    canonical_jacobian,
    canonical_rhs,
    control_rate,
    hamiltonian_gradient,
    length_acceleration,
)
from .laws import LawResult, TensionLaw, simulate_law
from .problem import DEFAULT_TOL, GeodesicProblem
from .results import GeodesicResult, SolveDiagnostics
from .validate import Resimulation, resimulate

__all__ = [
    "DEFAULT_TOL",
    "GRAVITY_GRADIENT",
    "ORBIT",
    "STATE_NAMES",
    "DesignMap",
    "GeodesicProblem",
    "GeodesicResult",
    "LawResult",
    "Resimulation",
    "SolveDiagnostics",
    "TensionLaw",
    "canonical_jacobian",
    "canonical_rhs",
    "compute_seed_text",
    "control_rate",
    "control_u",
    "deployment",
    "design_map",
    "fixed_duration_optimum",
    "full_rhs",
    "hamiltonian_gradient",
    "length_acceleration",
    "libration_rhs",
    "orbital_plane_xy",
    "performance_integrand",
    "resimulate",
    "retrieval",
    "simulate_law",
    "solve_geodesic",
    "tension",
    "transformed_libration_rhs",
    "with_tol",
]
