"""Verification of the doublet-lattice aerodynamics (PanelAero) of the BACT wing.

Checks, in order: the PanelAero pitfalls that :mod:`gncbench.flutter.model.dlm` works around, the
steady limit against PanelAero's vortex lattice, Helmbold's formula and the spec's independent
values, Theodorsen's two-dimensional theory, the rational approximation against the direct
(p-k) flutter solution, mesh convergence of the flutter pressure, regeneration of the shipped
table, and the user-geometry build / cache path.

PanelAero is imported directly (it is a test dependency): a missing PanelAero must fail.
"""

from __future__ import annotations

import cmath
import copy
import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import panelaero.DLM  # noqa: F401  (a missing PanelAero must fail, not skip)
import pytest

from gncbench.errors import InputError
from gncbench.flutter.analysis.boundary import flutter_boundary
from gncbench.flutter.analysis.calibration import load_flutter_data
from gncbench.flutter.analysis.pk import pk_flutter, table_at_mach
from gncbench.flutter.model import aero_tables, dlm
from gncbench.flutter.model.aero_tables import (
    AeroTable,
    build_table,
    load_table,
    shipped_table,
    table_for,
)
from gncbench.flutter.model.aerodynamics import lift_curve_slope, prandtl_glauert_beta, theodorsen
from gncbench.flutter.model.geometry import Mesh, PlanformGeometry
from gncbench.flutter.model.rfa import DEFAULT_LAGS, roger_fit
from gncbench.flutter.model.wing import DEFAULT_WING

GEOM = DEFAULT_WING.geometry()
COARSE = Mesh(6, 7)  # 84 boxes on the full span: the pitfall checks need no accuracy
ALL_IGNORE = {"divide": "ignore", "over": "ignore", "under": "ignore", "invalid": "ignore"}


def _direct_full_span(geom: PlanformGeometry, mesh: Mesh, mach: float, k_arg: float,
                      k_red: float) -> tuple[np.ndarray, dict, np.ndarray]:
    """Q by hand: PanelAero's full-span ``DLM.calc_Qjj(grid, M, k_arg)``, folded (half of the
    full-span virtual work), normalwash at reduced frequency ``k_red``. Returns (Q, grid, cp)."""
    dlm_mod, _ = dlm._panelaero()
    grid = dlm.aero_grid(geom, mesh)
    z_l, z_j, dzdx = dlm.mode_shapes(geom, grid)
    w = -(dzdx + 1j * (k_red / geom.semichord) * z_j)
    with np.errstate(all="ignore"):
        qjj = dlm_mod.calc_Qjj(copy.deepcopy(grid), mach, k_arg)
    cp = qjj @ w
    return 0.5 * (z_l * grid["A"][:, None]).T @ cp, grid, cp


# --------------------------------------------------------------------------------------------
# 1. PanelAero pitfalls
# --------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_dlm_import_leaves_numpy_error_state_unchanged(subprocess_env):
    """(a) ``dlm._panelaero()`` restores NumPy's floating-point error state; a bare
    ``import panelaero.DLM`` does not (it calls ``np.seterr(all="ignore")``), so the first
    check would catch a regression. Each in a fresh interpreter: an earlier import in the test
    process would hide the effect. Exact comparison of the error-state dicts (no tolerance)."""
    wrapped = (
        "import json, sys, numpy as np; e0 = np.geterr();"
        "from gncbench.flutter.model.dlm import _panelaero; _panelaero();"
        "print(json.dumps([e0, np.geterr(), 'panelaero.DLM' in sys.modules]))"
    )
    bare = ("import json, numpy as np; e0 = np.geterr(); import panelaero.DLM;"
            "print(json.dumps([e0, np.geterr()]))")
    out = {}
    for name, code in (("wrapped", wrapped), ("bare", bare)):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=subprocess_env, timeout=120, check=False)
        assert r.returncode == 0, r.stderr
        out[name] = json.loads(r.stdout.strip().splitlines()[-1])
    e0, e1, imported = out["wrapped"]
    assert e0 != ALL_IGNORE  # NumPy's default warns: the check below is not vacuous
    assert imported  # PanelAero really was imported by _panelaero()
    assert e1 == e0
    b0, b1 = out["bare"]
    assert b0 == e0
    assert b1 == ALL_IGNORE  # the pitfall exists: a bare import silences NumPy process-wide


def test_dlm_vlm_modifies_grid_in_place_and_package_copies(monkeypatch):
    """(b) ``VLM.calc_Ajj`` divides the x coordinates of the grid it is given by
    ``beta = sqrt(1 - M^2)`` in place (shown at M 0.6, beta 0.8: to 1e-12 relative); the
    package's ``generalized_forces`` and ``steady_lift`` leave the grid they build untouched
    (recorded through a wrapped ``aero_grid``, exact equality with a fresh grid) and give
    bit-identical results when called twice. Mach 0.6 so that beta != 1 (at Mach 0 the
    in-place division is a no-op and the check could not fail). Also: the unsteady call leaves
    NumPy's error state unchanged (exact)."""
    _, vlm = dlm._panelaero()
    mach, beta = 0.6, 0.8
    grid = dlm.aero_grid(GEOM, COARSE)
    fresh = dlm.aero_grid(GEOM, COARSE)
    vlm.calc_Ajj(aerogrid=grid, Ma=mach)
    for key in ("offset_j", "offset_P1", "offset_P3"):
        np.testing.assert_allclose(grid[key][:, 0], fresh[key][:, 0] / beta, rtol=1e-12)
        assert not np.allclose(grid[key][:, 0], fresh[key][:, 0])  # really moved

    built: list[dict] = []
    real_grid = dlm.aero_grid

    def recording_grid(*args, **kwargs):
        g = real_grid(*args, **kwargs)
        built.append(g)
        return g

    monkeypatch.setattr(dlm, "aero_grid", recording_grid)
    before = np.geterr()
    q1 = dlm.generalized_forces(GEOM, [0.0, mach], [0.0, 0.2], COARSE)
    assert np.geterr() == before
    q2 = dlm.generalized_forces(GEOM, [0.0, mach], [0.0, 0.2], COARSE)
    s1 = dlm.steady_lift(GEOM, mach, COARSE)
    s2 = dlm.steady_lift(GEOM, mach, COARSE)
    assert len(built) == 4
    for g in built:
        for key, value in fresh.items():
            if isinstance(value, np.ndarray):
                np.testing.assert_array_equal(g[key], value, err_msg=key)
    np.testing.assert_array_equal(q1, q2)
    assert s1 == s2


@pytest.fixture(scope="module")
def coarse_m07_k01():
    """Mach 0.7, k 0.1 on the coarse mesh: the package's Q, the hand-folded full-span Q."""
    mach, k = 0.7, 0.1
    q_pkg = dlm.generalized_forces(GEOM, [mach], [k], COARSE)[0, 0]
    q_full, grid, _ = _direct_full_span(GEOM, COARSE, mach, k / GEOM.semichord, k)
    return mach, k, q_pkg, q_full, grid


def test_dlm_full_span_fold_and_xz_symmetry_error(coarse_m07_k01):
    """(c) ``generalized_forces`` is the full-span fold: equal to PanelAero's
    ``DLM.calc_Qjj(grid, M, k/b)`` on the full-span grid folded by hand with the modes of
    ``mode_shapes`` to 1e-10 (relative to the largest entry; same arithmetic, round-off only).
    PanelAero's ``xz_symmetry=True`` on the half-span grid is wrong for unsteady flow: its
    lift due to pitch ``Q[h, theta]`` differs from the full-span fold by 23.6 % on this 6x7
    mesh (27.4 % on the default 12x14 mesh), asserted > 5 %; in the steady case (k = 0, vortex
    lattice only) the two agree (1e-10), which shows that the half grid itself is right and the
    error is in the unsteady symmetric kernel."""
    mach, k, q_pkg, q_full, grid = coarse_m07_k01
    scale = np.abs(q_full).max()
    assert np.abs(q_pkg - q_full).max() <= 1e-10 * scale

    dlm_mod, _ = dlm._panelaero()
    n = grid["n"]
    half = {key: (v[n // 2:].copy() if isinstance(v, np.ndarray) else v)
            for key, v in grid.items()}
    half["n"] = n // 2
    assert np.all(half["y0"] >= 0.0)
    z_l, z_j, dzdx = dlm.mode_shapes(GEOM, half)
    b = GEOM.semichord

    def half_fold(kk: float) -> np.ndarray:
        with np.errstate(all="ignore"):
            qs = dlm_mod.calc_Qjjs(copy.deepcopy(half), [mach], [kk / b], xz_symmetry=True)[0, 0]
        w = -(dzdx + 1j * (kk / b) * z_j)
        return (z_l * half["A"][:, None]).T @ (qs @ w)

    q_sym = half_fold(k)
    rel_ht = abs(q_sym[0, 1] - q_full[0, 1]) / abs(q_full[0, 1])
    assert rel_ht > 0.05, rel_ht
    q0_sym = half_fold(0.0)
    q0 = dlm.generalized_forces(GEOM, [mach], [0.0], COARSE)[0, 0]
    assert np.abs(q0_sym - q0).max() <= 1e-10 * np.abs(q0).max()


def test_dlm_reduced_frequency_convention(coarse_m07_k01):
    """(d) PanelAero's ``k`` is ``omega / U`` per metre: passing the reduced frequency
    ``k_red = omega b / U`` itself (instead of ``k_red / b``) gives a different answer. Here
    (coarse mesh, Mach 0.7, k_red 0.1) the pitch moment due to pitch ``Q[theta, theta]``
    changes by 12 % (asserted > 5 %) and its imaginary part, the aerodynamic pitch damping
    that sets the flutter point, from -0.0289 to -0.0100 m^3, by 65 % (asserted > 20 %). Which
    one is physical is decided by Theodorsen's theory
    (``test_dlm_plunge_lift_matches_theodorsen``)."""
    mach, k, q_pkg, _, _ = coarse_m07_k01
    q_wrong, _, _ = _direct_full_span(GEOM, COARSE, mach, k, k)
    rel = abs(q_wrong[1, 1] - q_pkg[1, 1]) / abs(q_pkg[1, 1])
    rel_damping = abs(q_wrong[1, 1].imag - q_pkg[1, 1].imag) / abs(q_pkg[1, 1].imag)
    assert rel > 0.05, rel
    assert rel_damping > 0.2, rel_damping


# --------------------------------------------------------------------------------------------
# 2. Steady limit
# --------------------------------------------------------------------------------------------

SPEC_STEADY = {  # Mach: (CL_alpha /rad, x_ac / c, CL_delta /rad), the spec's cross-check
    0.0: (3.702, 0.233, 0.742),
    0.3: (3.801, 0.232, 0.765),
    0.61: (4.191, 0.227, 0.856),
    0.82: (4.844, 0.216, 1.024),
}


def _steady_from_q(q0: np.ndarray, geom: PlanformGeometry) -> tuple[float, float, float]:
    """CL_alpha, x_ac/c, CL_delta from a steady Q (h positive down: lift = -F_h)."""
    c, s = geom.chord, geom.span
    cla = -q0[0, 1].real / (c * s)
    # F_theta (nose up) = -L (x_ac - x_p) = Q[h, theta] theta q (x_ac - x_p).
    xac = geom.pitch_axis_fraction + q0[1, 1].real / q0[0, 1].real / c
    cld = -q0[0, 2].real / (c * s)
    return cla, xac, cld


@pytest.mark.slow
def test_dlm_steady_limit_against_vlm_and_spec():
    """At k = 0 the shipped table's plunge column is exactly 0 and every entry real (a steady
    plunge displacement makes no normalwash). ``CL_alpha = -Q[h, theta] / (c s)`` (h positive
    down, lift = -F_h) and ``x_ac``, ``CL_delta`` from ``generalized_forces`` at k = 0 equal
    PanelAero's own vortex-lattice route (``steady_lift``, ``VLM.calc_Qjj``) to 1e-8 relative
    (same linear system solved two ways: round-off). Against the spec's independent cross-check
    (12x14 mesh): CL_alpha 3.7019/3.8013/4.1910/4.8441 (spec 3.702/3.801/4.191/4.844), x_ac/c
    0.2326/0.2316/0.2271/0.2164 (spec 0.233/0.232/0.227/0.216), within 1 %; CL_delta
    0.7452/0.7679/0.8596/1.0275 (spec 0.742/0.765/0.856/1.024, +0.35 to +0.44 %), within 2 %
    (the flap's load converges more slowly with the mesh)."""
    table = shipped_table()
    assert np.all(table.q[:, 0, :, 0] == 0.0)
    assert np.all(table.q[:, 0].imag == 0.0)
    assert np.all(table.q[:, 0, :2, 1].real != 0.0)  # pitch column is not trivially zero

    machs = list(SPEC_STEADY)
    q0 = dlm.generalized_forces(GEOM, machs, [0.0])[:, 0]
    for i, m in enumerate(machs):
        cla, xac, cld = _steady_from_q(q0[i], GEOM)
        vlm = dlm.steady_lift(GEOM, m)
        assert cla == pytest.approx(vlm["cl_alpha"], rel=1e-8)
        assert xac == pytest.approx(vlm["x_ac"], rel=1e-8)
        assert cld == pytest.approx(vlm["cl_delta"], rel=1e-8)
        spec_cla, spec_xac, spec_cld = SPEC_STEADY[m]
        assert cla == pytest.approx(spec_cla, rel=0.01), m
        assert xac == pytest.approx(spec_xac, rel=0.01), m
        assert cld == pytest.approx(spec_cld, rel=0.02), m
    # The table is the same computation: its Mach 0 and 0.3 steady entries agree (1e-10).
    for m in (0.0, 0.3):
        im = int(np.flatnonzero(np.isclose(table.machs, m))[0])
        np.testing.assert_allclose(table.q[im, 0].real, q0[machs.index(m)].real, rtol=1e-10,
                                   atol=1e-12 * np.abs(q0).max())


def test_dlm_steady_lift_slope_against_helmbold():
    """The shipped table's CL_alpha against Helmbold's formula with Prandtl-Glauert,
    ``2 pi A / (2 + sqrt(A^2 beta^2 + 4))``, for the effective aspect ratio of a wall-mounted
    wing (reflection plane): A = 2 s / c = 4 (the free wing of span 2 s). Measured: VLM
    3.702/3.801/4.171/4.754 against Helmbold 3.883/3.984/4.353/4.905 at Mach 0/0.3/0.6/0.8,
    i.e. -4.7/-4.6/-4.2/-3.1 %; within 5 % (Helmbold's formula is an engineering fit, a few %
    above lifting-surface theory at low aspect ratio). Note: A = 8 (the "2 * 2 * span/chord"
    of the task brief) would give 4.906 at Mach 0, 25 % off: it counts the reflection twice."""
    table = shipped_table()
    c, s = GEOM.chord, GEOM.span
    aspect = 2.0 * s / c
    assert aspect == pytest.approx(4.0)
    for m in (0.0, 0.3, 0.6, 0.8):
        im = int(np.flatnonzero(np.isclose(table.machs, m))[0])
        cla = -table.q[im, 0, 0, 1].real / (c * s)
        beta = float(prandtl_glauert_beta(m))
        helmbold = 2.0 * math.pi * aspect / (2.0 + math.sqrt(aspect**2 * beta**2 + 4.0))
        assert float(lift_curve_slope(m, aspect)) == pytest.approx(helmbold, rel=1e-12)
        assert cla == pytest.approx(helmbold, rel=0.05), (m, cla, helmbold)
        assert cla < helmbold  # the fit lies above the lattice at every Mach: sign of the gap


# --------------------------------------------------------------------------------------------
# 3. Theodorsen
# --------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_dlm_plunge_lift_matches_theodorsen():
    """Plunge of a high-aspect-ratio wing at Mach 0 against Theodorsen's 2-D theory.

    Wing: chord 1 m, wall-mounted span 20 m (the free wing of span 40 m, aspect ratio 40),
    mesh 4 chordwise x 40 spanwise boxes (boxes 0.25 c long, 0.5 c wide; 320 boxes; 6x40
    gives the same to 0.5 %). Time dependence exp(+i omega t),
    h positive down, ``h = h0 exp(i omega t)``. Theodorsen's lift (up) per unit span is
    ``L = pi rho b^2 hddot + 2 pi rho V b C(k) hdot``, so per dynamic pressure and unit h:
    ``L / (q h) = -2 pi k^2 + 4 pi i k C(k)``, and ``Q_hh = -s L / (q h)`` for the wing.

    * The lift per unit span of the strip at the wall (20 chords from the tip: 3-D effects
      of order 1 %) agrees within 3 % in magnitude and 1.5 deg in phase. Measured (k 0.1, 0.3,
      0.5): magnitude ratio 1.007/1.012/1.013, phase +0.63/+0.58/+0.45 deg; the excess is the
      spanwise discretisation (6x20 with boxes 1 c wide: 1.009/1.032/1.050).
    * The whole-wing ``Q_hh`` (tip loss included) agrees within 4 % / 2.5 deg (measured
      0.974/0.994/0.999, +1.5/+1.4/+1.1 deg), and its magnitude ratio lies below the root
      strip's at every k (lift is lost towards the tip).
    * Passing PanelAero the reduced frequency itself (``k_red``, not ``k_red / b``) misses
      Theodorsen at k 0.3 by more than 10 % (measured: magnitude ratio 1.184, phase
      -5.1 deg, ``|ratio - 1|`` 0.21), so the package's ``k / b`` is the physical one.
    """
    geom = PlanformGeometry(1.0, 20.0, 0.5, 0.75, 0.35, 0.65)
    mesh = Mesh(4, 40)
    b = geom.semichord
    for k in (0.1, 0.3, 0.5):
        q, grid, cp = _direct_full_span(geom, mesh, 0.0, k / b, k)
        ym = 0.5 * (grid["y0"] + grid["y1"])
        root = np.isclose(ym, ym[ym > 0].min())
        assert root.sum() == mesh.n_chord
        width = float((grid["y1"] - grid["y0"])[root][0])
        lift_root = (grid["A"][root] * cp[root, 0]).sum() / width  # up, per q per m of h
        theo = -2.0 * math.pi * k**2 + 4j * math.pi * k * theodorsen(k)
        r_root = lift_root / theo
        r_wing = q[0, 0] / (-geom.span * theo)
        assert abs(r_root) == pytest.approx(1.0, abs=0.03), (k, r_root)
        assert abs(math.degrees(cmath.phase(r_root))) < 1.5, (k, r_root)
        assert abs(r_wing) == pytest.approx(1.0, abs=0.04), (k, r_wing)
        assert abs(math.degrees(cmath.phase(r_wing))) < 2.5, (k, r_wing)
        assert abs(r_wing) < abs(r_root)
    k = 0.3
    _, grid, cp = _direct_full_span(geom, mesh, 0.0, k, k)  # the wrong convention
    ym = 0.5 * (grid["y0"] + grid["y1"])
    root = np.isclose(ym, ym[ym > 0].min())
    width = float((grid["y1"] - grid["y0"])[root][0])
    lift_wrong = (grid["A"][root] * cp[root, 0]).sum() / width
    theo = -2.0 * math.pi * k**2 + 4j * math.pi * k * theodorsen(k)
    assert abs(lift_wrong / theo - 1.0) > 0.10


# --------------------------------------------------------------------------------------------
# 4. Rational approximation against the direct flutter solution
# --------------------------------------------------------------------------------------------


def test_dlm_state_space_flutter_matches_pk():
    """At the five measured Mach numbers and speeds of sound, the state-space flutter point
    (Roger fit, default lags) agrees with the p-k solution on the table itself: q within 1 %,
    frequency within 0.5 % (the fit error is < 1 % of each entry's peak). Measured: q
    130.87/139.56/146.94/150.20/152.04 psf (state space) against 130.84/139.42/146.67/150.17/
    151.92 psf (p-k), +0.02/+0.10/+0.18/+0.02/+0.08 %; frequencies within 0.05 %."""
    data = load_flutter_data()
    assert [(p.mach, p.speed_of_sound_ftps) for p in data] == [
        (0.30, 1127.2), (0.45, 1129.5), (0.61, 1108.8), (0.71, 1106.6), (0.82, 1111.6)]
    for p in data:
        ss = flutter_boundary(p.mach, speed_of_sound_ftps=p.speed_of_sound_ftps)
        pk = pk_flutter(p.mach, p.speed_of_sound_ftps)
        assert ss.kind == "flutter"
        assert ss.q_psf == pytest.approx(pk.q_psf, rel=0.01), p.mach
        assert ss.freq_hz == pytest.approx(pk.freq_hz, rel=0.005), p.mach


def _fit_error_at(fit, table: AeroTable, mach: float) -> float:
    """Worst relative error over rows h, theta of the fit at ``mach`` against the table
    interpolated to ``mach`` (the definition of ``RogerFit.errors``)."""
    k = table.reduced_frequencies
    q = table_at_mach(table, mach)(k)
    dev = np.abs(fit.evaluate(mach, k) - q).max(axis=0)
    peak = np.abs(q).max(axis=0)
    return float((dev / np.where(peak > 0, peak, 1.0))[:2].max())


def test_dlm_roger_fit_error():
    """Roger fit of the shipped table: with the default lag count (5) the error is below 1 %
    of each entry's peak at every table Mach number (all <= 0.85; measured worst 0.945 % at
    Mach 0.85, 0.48 % at 0.8); at the design Mach 0.77 (between table entries, fit and table
    both interpolated in Mach) it falls monotonically from 1 lag to the default (measured
    11.96 / 1.84 / 0.82 / 0.56 / 0.31 %). The evaluated error at the table Mach numbers
    reproduces ``errors`` (1e-9), so the helper measures the same quantity."""
    table = shipped_table()
    fit = roger_fit(table, DEFAULT_LAGS)
    assert DEFAULT_LAGS == DEFAULT_WING.aero.n_lags
    assert np.all(table.machs <= 0.85)
    assert fit.errors.max() < 0.01, fit.errors
    for i in (0, 5, 10):
        assert _fit_error_at(fit, table, float(table.machs[i])) == pytest.approx(
            fit.errors[i], rel=1e-9)
    errs = [_fit_error_at(roger_fit(table, n), table, 0.77) for n in range(1, DEFAULT_LAGS + 1)]
    assert np.all(np.diff(errs) < 0.0), errs
    assert errs[-1] < 0.01 < errs[0], errs


# --------------------------------------------------------------------------------------------
# 5. Mesh convergence
# --------------------------------------------------------------------------------------------

MESH_K = [0.0, 0.02, 0.04, 0.06, 0.08, 0.1]


@pytest.mark.slow
def test_dlm_mesh_convergence_of_flutter_pressure():
    """p-k flutter pressure at Mach 0.3, a = 1110 ft/s, section factor 1, on tables of the
    meshes 8x14, 12x14, 12x20 (k 0-0.1, bracketing the flutter k 0.057). Measured 137.78 /
    139.30 / 140.13 psf against the spec's cross-check 138.3 / 139.4 / 140.3 psf (-0.38 /
    -0.07 / -0.12 %), asserted within 0.5 %; 12x14 -> 12x20 changes q by +0.59 %, asserted
    below 1 % (and positive: q rises monotonically with refinement). Single-Mach tables:
    ``pk.table_at_mach`` uses the only Mach entry. The 12x14 point uses the shipped table (same
    geometry and mesh; its regeneration is checked to 1e-10 in
    ``test_dlm_shipped_table_regenerates``), which saves one 5-point build: with its denser k
    grid and Mach spline it gives 139.2978 psf against 139.2981 psf from a 12x14 build on the
    k grid above (2e-6 relative, measured)."""
    wing = dataclasses.replace(DEFAULT_WING,
                               aero=dataclasses.replace(DEFAULT_WING.aero, section_factor=1.0))
    spec = {(8, 14): 138.3, (12, 14): 139.4, (12, 20): 140.3}
    q = {}
    for nc, ns in spec:
        if (nc, ns) == (12, 14):  # the shipped table (run time: one build fewer)
            tab = shipped_table()
            assert (tab.geometry, tab.mesh) == (GEOM, Mesh(12, 14))
        else:
            tab = build_table(GEOM, Mesh(nc, ns), machs=[0.3], reduced_frequencies=MESH_K,
                              progress=False)
            assert tab.machs.size == 1
        p = pk_flutter(0.3, 1110.0, wing, table=tab)
        assert MESH_K[1] < p.reduced_frequency < MESH_K[-1]
        q[nc, ns] = p.q_psf
    for key, ref in spec.items():
        assert q[key] == pytest.approx(ref, rel=0.005), (key, q[key])
    change = q[12, 20] / q[12, 14] - 1.0
    assert 0.0 < change < 0.01, change
    assert q[8, 14] < q[12, 14]


# --------------------------------------------------------------------------------------------
# 6. Regeneration of the shipped table
# --------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_dlm_shipped_table_regenerates():
    """``build_table`` on the shipped geometry and mesh reproduces the shipped entries at
    Mach 0.5 and 0.7, k 0, 0.06, 0.3, to 1e-10 relative per entry (same code, same library:
    only round-off may differ; the plunge column at k = 0 is exactly 0 in both)."""
    ship = shipped_table()
    machs, ks = [0.5, 0.7], [0.0, 0.06, 0.3]
    im = [int(np.flatnonzero(np.isclose(ship.machs, m))[0]) for m in machs]
    ik = [int(np.flatnonzero(np.isclose(ship.reduced_frequencies, k))[0]) for k in ks]
    new = build_table(ship.geometry, ship.mesh, machs=machs, reduced_frequencies=ks,
                      progress=False)
    ref = ship.q[np.ix_(im, ik)]
    assert np.all(np.abs(ref[:, 1:]) > 0)  # unsteady entries are all non-zero
    np.testing.assert_allclose(new.q, ref, rtol=1e-10, atol=0.0)
    assert new.source == ship.source


# --------------------------------------------------------------------------------------------
# 7. The user-geometry path
# --------------------------------------------------------------------------------------------

OTHER = PlanformGeometry(0.3, 0.7, 0.4, 0.7, 0.3, 0.6)
TINY_MESH = Mesh(4, 4)


def test_dlm_build_save_load_round_trip(tmp_path):
    """A small ``build_table`` (PanelAero, 4x4 mesh) saved and read back is the same table:
    arrays bit-identical, geometry, mesh and source equal; the steady plunge column is 0."""
    tab = build_table(OTHER, TINY_MESH, machs=[0.0, 0.5], reduced_frequencies=[0.0, 0.1],
                      progress=False)
    assert tab.q.shape == (2, 2, 3, 3)
    assert np.all(tab.q[:, 0, :, 0] == 0.0)
    assert np.all(np.abs(tab.q[:, 1, :2, :2]) > 0)
    back = load_table(tab.save(tmp_path / "t.npz"))
    np.testing.assert_array_equal(back.q, tab.q)
    np.testing.assert_array_equal(back.machs, tab.machs)
    np.testing.assert_array_equal(back.reduced_frequencies, tab.reduced_frequencies)
    assert (back.geometry, back.mesh, back.source) == (tab.geometry, tab.mesh, tab.source)


def test_dlm_table_for_builds_once_and_caches(tmp_path, monkeypatch):
    """``table_for`` on a user geometry: the first call builds (PanelAero, through
    ``build_table``, here wrapped to a 2 x 2 grid to be fast) and writes one file to
    ``$GNCBENCH_CACHE_DIR``; after ``cache_clear`` a second call loads that file without
    building (``build_table`` patched to raise) and returns the same numbers; a second
    geometry and a second mesh each get their own file (key = geometry and mesh); the shipped
    geometry returns the shipped table without building."""
    real_build = aero_tables.build_table
    calls: list[tuple[PlanformGeometry, Mesh]] = []

    def tiny_build(geometry, mesh=dlm.DEFAULT_MESH, *args, progress=True, **kwargs):
        calls.append((geometry, mesh))
        return real_build(geometry, mesh, machs=[0.0, 0.5], reduced_frequencies=[0.0, 0.1],
                          progress=False)

    def no_build(*args, **kwargs):
        raise AssertionError("build_table called although the table is cached")

    cache = tmp_path / "cache"
    monkeypatch.setenv("GNCBENCH_CACHE_DIR", str(cache))
    assert aero_tables.cache_dir() == cache
    table_for.cache_clear()
    try:
        monkeypatch.setattr(aero_tables, "build_table", tiny_build)
        first = table_for(OTHER, TINY_MESH, progress=False)
        assert calls == [(OTHER, TINY_MESH)]
        files = sorted(cache.glob("*.npz"))
        assert len(files) == 1

        table_for.cache_clear()
        monkeypatch.setattr(aero_tables, "build_table", no_build)
        second = table_for(OTHER, TINY_MESH, progress=False)
        assert second is not first  # really read from the file, not the in-memory cache
        np.testing.assert_array_equal(second.q, first.q)
        assert (second.geometry, second.mesh) == (OTHER, TINY_MESH)
        assert table_for(GEOM) is shipped_table()  # shipped: neither build nor cache file

        monkeypatch.setattr(aero_tables, "build_table", tiny_build)
        other2 = dataclasses.replace(OTHER, span=0.8)
        table_for(other2, TINY_MESH, progress=False)
        table_for(OTHER, Mesh(4, 5), progress=False)
        assert calls[1:] == [(other2, TINY_MESH), (OTHER, Mesh(4, 5))]
        assert len(sorted(cache.glob("*.npz"))) == 3
    finally:
        table_for.cache_clear()


@pytest.mark.slow
def test_dlm_process_pool_gives_the_serial_forces(monkeypatch):
    """``workers=2`` (a spawn pool over tasks of one Mach number and up to ``K_CHUNK``
    reduced frequencies) gives the forces of the serial build bit for bit, on a small mesh
    with more reduced frequencies than one task holds; the progress counts every point once."""
    ks = [0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4]
    assert len(ks) > dlm.K_CHUNK
    machs = [0.0, 0.5]
    done: list[list[int]] = [[], []]
    serial = dlm.generalized_forces(OTHER, machs, ks, TINY_MESH, progress=done[0].append)
    pooled = dlm.generalized_forces(OTHER, machs, ks, TINY_MESH, progress=done[1].append,
                                    workers=2)
    np.testing.assert_array_equal(pooled, serial)
    assert np.all(np.abs(serial[:, 1:, :2, :2]) > 0)  # every unsteady point was computed
    assert sorted(done[0]) == sorted(done[1]) == [len(ks) - dlm.K_CHUNK] * 2 + [dlm.K_CHUNK] * 2
    with pytest.raises(InputError, match="workers"):
        dlm.generalized_forces(OTHER, machs, ks, TINY_MESH, workers=0)


def test_dlm_chunked_build_equals_one_matrix_per_mach():
    """The tasks recompute the vortex-lattice matrix per chunk of reduced frequencies: the
    forces equal those of single-frequency builds (one matrix per point), exactly."""
    ks = [0.0, 0.1, 0.2, 0.3, 0.4, 0.45, 0.5]
    assert len(ks) > dlm.K_CHUNK
    whole = dlm.generalized_forces(OTHER, [0.6], ks, TINY_MESH)
    for ik, k in enumerate(ks):
        np.testing.assert_array_equal(whole[0, ik],
                                      dlm.generalized_forces(OTHER, [0.6], [k], TINY_MESH)[0, 0])
