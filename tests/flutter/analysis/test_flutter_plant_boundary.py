"""Open-loop flutter boundary of the doublet-lattice plant: fidelity to the measured points,
independent frequency-domain re-solution, stability on either side, calibration of the section
factor and its exact scaling, sensitivity to the unpublished structure, R-12, divergence.

(The rational approximation against the direct p-k solution on the table is tested in
``test_flutter_dlm.py``.)
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import fsolve

from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter.analysis.boundary import (
    flutter_boundaries,
    flutter_boundary,
    max_real_eigenvalue,
    root_locus,
)
from gncbench.flutter.analysis.calibration import (
    calibrate_section_factor,
    compare_with_data,
    load_flutter_data,
    with_section_factor,
)
from gncbench.flutter.model.conditions import DESIGN_POINTS, FlightCondition
from gncbench.flutter.model.plant import STATE_NAMES, aero_coefficients, plant, rational_fit
from gncbench.flutter.model.wing import DEFAULT_WING, PUBLISHED, SECTION_FACTOR
from gncbench.units import FT, PSF

DATA = load_flutter_data()


def _with(wing=DEFAULT_WING, **assumptions):
    return dataclasses.replace(
        wing, assumptions=dataclasses.replace(wing.assumptions, **assumptions))


def test_flutter_plant_fidelity_every_measured_point_within_5_percent():
    rows = compare_with_data()
    assert len(rows) == len(DATA) == 5
    # Measured: q within -4.9 % (Mach 0.82) .. +2.2 %, frequency within 1.2 %.
    for r in rows:
        assert abs(r["q_error"]) < 0.05, r
        assert abs(r["f_error"]) < 0.05, r
        assert r["q_error"] == pytest.approx(r["q_model_psf"] / r["q_measured_psf"] - 1,
                                             rel=1e-12)


def _det_residual(x, mach, a_mps, wing):
    """Flutter determinant of the docstring's equations in the frequency domain (flap held):
    det[M s^2 + C s + K - q Q(p)] at s = i omega, Q the Roger approximation, p = s b / V.
    Independent of the state-space realisation (lag states, apparent mass inversion)."""
    q_psf, omega = x
    d, s = wing.data, wing.assumptions
    kh, kt = wing.stiffnesses()
    v = mach * a_mps
    c = aero_coefficients(mach, wing)
    p = 1j * omega * (d.chord / 2) / v
    qm = c[0] + c[1] * p + c[2] * p**2
    for j, g in enumerate(rational_fit(wing).poles):
        qm = qm + c[3 + j] * p / (p + g)
    ms = np.array([[d.mass, s.static_unbalance], [s.static_unbalance, d.inertia_pitch]])
    cs = np.diag([2 * s.damping_ratio_plunge * math.sqrt(kh * d.mass),
                  2 * s.damping_ratio_pitch * math.sqrt(kt * d.inertia_pitch)])
    dyn = ms * (1j * omega) ** 2 + cs * 1j * omega + np.diag([kh, kt]) - q_psf * PSF * qm[:2, :2]
    det = np.linalg.det(dyn) / (kh * kt)
    return [det.real, det.imag]


@pytest.mark.parametrize("p", DATA, ids=lambda p: f"M{p.mach}")
def test_flutter_plant_boundary_equals_frequency_domain_root(p):
    fp = flutter_boundary(p.mach, speed_of_sound_ftps=p.speed_of_sound_ftps)
    a = p.speed_of_sound_ftps * FT
    x0 = [fp.q_psf * 1.05, 2 * math.pi * fp.freq_hz * 0.97]
    sol, _, ier, msg = fsolve(_det_residual, x0, args=(p.mach, a, DEFAULT_WING),
                              full_output=True, xtol=1e-12)
    assert ier == 1, msg
    assert sol[0] == pytest.approx(fp.q_psf, rel=1e-6)
    assert sol[1] / (2 * math.pi) == pytest.approx(fp.freq_hz, rel=1e-6)


@pytest.mark.parametrize("p", DATA, ids=lambda p: f"M{p.mach}")
def test_flutter_plant_stable_below_unstable_above(p):
    fp = flutter_boundary(p.mach, speed_of_sound_ftps=p.speed_of_sound_ftps)
    assert fp.kind == "flutter"
    g = max_real_eigenvalue(p.mach, [0.98 * fp.q_psf, 1.02 * fp.q_psf], p.speed_of_sound_ftps)
    assert g[0] < 0 < g[1]
    # No earlier crossing on a grid ten times finer than the bracketing grid.
    fine = np.geomspace(1.0, fp.q_psf * 0.999, 600)
    assert np.all(max_real_eigenvalue(p.mach, fine, p.speed_of_sound_ftps) < 0)


def test_flutter_plant_design_points_stability_agrees_with_boundary():
    fps = flutter_boundaries(DESIGN_POINTS.machs, speed_of_sound_ftps=1100.0)
    qf = {fp.mach: fp.q_psf for fp in fps}
    unstable = 0
    for fc in DESIGN_POINTS:
        stable = bool(np.all(np.linalg.eigvals(plant(fc).A).real < 0))
        assert stable == (fc.q_psf < qf[fc.mach]), fc
        unstable += not stable
    # The grid straddles the boundary (flutter at 142-151 psf): both kinds of point exist.
    assert 0 < unstable < len(DESIGN_POINTS)


@settings(max_examples=20, deadline=None)
@given(st.floats(0.3, 0.85), st.sampled_from(["air", "r12"]))
@pytest.mark.slow
def test_flutter_plant_boundary_is_physical_everywhere(mach, medium):
    # Flutter is the pitch mode softened by the aerodynamic stiffness coalescing with plunge:
    # its frequency lies between the uncoupled plunge and pitch frequencies; the pressure stays
    # within a factor two of the measured air boundary (132-160 psf; model 117-153 psf).
    fp = flutter_boundary(mach, medium=medium)
    assert fp.kind == "flutter"
    assert PUBLISHED.freq_plunge_uncoupled_hz < fp.freq_hz < PUBLISHED.freq_pitch_uncoupled_hz
    assert 65 < fp.q_psf < 320
    assert fp.density_slugft3 == pytest.approx(2 * fp.q_psf / fp.velocity_ftps**2, rel=1e-9)
    assert fp.velocity_ftps == pytest.approx(mach * fp.speed_of_sound_ftps, rel=1e-12)


def test_flutter_plant_boundary_diagnostics_and_errors():
    fp = flutter_boundary(0.6)
    lo, hi = fp.diagnostics["bracket_psf"]
    assert lo < fp.q_psf < hi
    assert hi / lo == pytest.approx(1.15, rel=0.01)
    assert abs(fp.diagnostics["residual"]) < 1e-6
    assert fp.reduced_frequency == pytest.approx(
        2 * math.pi * fp.freq_hz * (PUBLISHED.chord / 2) / (fp.velocity_ftps * FT), rel=1e-9)
    with pytest.raises(InputError, match="mach"):
        flutter_boundary(0.9)
    with pytest.raises(InputError, match="speed_of_sound_ftps"):
        flutter_boundary(0.6, speed_of_sound_ftps=-1.0)
    with pytest.raises(InputError, match="medium"):
        flutter_boundary(0.6, medium="water")
    with pytest.raises(InputError, match="q_max_psf"):
        flutter_boundary(0.6, q_max_psf=0.5)
    with pytest.raises(ConvergenceError, match="no open-loop instability") as exc:
        flutter_boundary(0.6, q_max_psf=50.0)
    assert exc.value.diagnostics["max_real_eig_at_qmax"] < 0


def test_flutter_plant_root_locus():
    q = np.linspace(1, 250, 60)
    rl = root_locus(0.77, q)
    assert rl.eigenvalues.shape == (60, len(STATE_NAMES))
    assert np.all(np.diff(rl.eigenvalues.imag, axis=1) >= 0)  # sorted by imaginary part
    qf = flutter_boundary(0.77).q_psf
    unstable = rl.eigenvalues.real.max(axis=1) > 0
    np.testing.assert_array_equal(unstable, q > qf)
    # At the lowest q the upper-half-plane aeroelastic roots sit at the structural frequencies
    # (the actuator pair is at 25 Hz, the lag roots are real).
    ev = rl.eigenvalues[0]
    w = np.sort(ev[(ev.imag > 1) & (ev.imag < 60)].imag) / (2 * math.pi)
    assert w == pytest.approx([PUBLISHED.freq_plunge_uncoupled_hz,
                               PUBLISHED.freq_pitch_uncoupled_hz], rel=0.01)
    with pytest.raises(InputError):
        root_locus(0.77, [-1.0])


def test_flutter_plant_r12_differs_from_air_at_same_mach():
    # Same Mach, slower and denser heavy gas: about 2.2 times the reduced frequency, and a
    # lower flutter pressure: measured 5.5 % (Mach 0.5) to 2.6 % (Mach 0.77) below air.
    for mach in DESIGN_POINTS.machs:
        air, r12 = flutter_boundary(mach), flutter_boundary(mach, medium="r12")
        assert r12.reduced_frequency > 2 * air.reduced_frequency
        assert -0.06 < r12.q_psf / air.q_psf - 1 < -0.02, mach


def test_flutter_plant_calibration_reproduces_section_factor():
    res = calibrate_section_factor(DEFAULT_WING)
    assert res.section_factor == pytest.approx(SECTION_FACTOR, rel=1e-4)
    # Closed form: kappa = sum r^2 / sum r, r the uncalibrated model / measured ratios.
    r = np.array(res.uncalibrated_q_errors) + 1.0
    assert res.section_factor == pytest.approx(np.sum(r**2) / np.sum(r), rel=1e-12)
    # Leave-one-out errors (each point predicted by the factor of the other four), reported:
    # measured -0.8, +1.7, +2.0, +2.8, -6.0 %.
    loo = np.array(res.leave_one_out_q_errors)
    assert loo.shape == (5,)
    assert np.all(np.abs(loo) < 0.08)
    # Leaving a point out can only make its prediction worse than the full fit's.
    err = np.array([c["q_error"] for c in res.comparison])
    assert np.all(np.abs(loo) >= np.abs(err) - 1e-9)
    assert res.rms_q_error == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-12)
    assert res.max_abs_q_error < 0.05
    with pytest.raises(InputError, match="data"):
        calibrate_section_factor(data=DATA[:1])


@pytest.mark.parametrize("kappa", [0.8, 1.2, 1.5])
def test_flutter_plant_flutter_pressure_scales_exactly_with_section_factor(kappa):
    # At fixed Mach and speed of sound every aerodynamic force is proportional to kappa q:
    # q_f(kappa) = q_f(1) / kappa, same frequency.
    base = with_section_factor(DEFAULT_WING, 1.0)
    for p in (DATA[0], DATA[-1]):
        f1 = flutter_boundary(p.mach, speed_of_sound_ftps=p.speed_of_sound_ftps, wing=base)
        fk = flutter_boundary(p.mach, speed_of_sound_ftps=p.speed_of_sound_ftps,
                              wing=with_section_factor(base, kappa))
        assert fk.q_psf == pytest.approx(f1.q_psf / kappa, rel=1e-6)
        assert fk.freq_hz == pytest.approx(f1.freq_hz, rel=1e-6)


def test_flutter_plant_stiffness_source_raises_flutter_pressure():
    # Stiffnesses from the measured wind-off frequencies (+0.7 % plunge, +2.4 % pitch) raise
    # the flutter pressure at every measured point: measured +3.5 % to +3.6 %.
    nominal = compare_with_data()
    measured = compare_with_data(_with(stiffness_source="measured-frequencies"))
    for a, b in zip(nominal, measured, strict=True):
        assert 0.03 < b["q_model_psf"] / a["q_model_psf"] - 1 < 0.07, a["mach"]


def test_flutter_plant_structural_damping_sensitivity():
    # The unpublished damping ratio over its plausible range 0.001-0.002 (nominal 0.0015)
    # moves the flutter pressure by less than +-4 % (measured -3.2 % .. +2.9 %), and more
    # damping always raises it.
    nominal = compare_with_data()
    low = compare_with_data(_with(damping_ratio_plunge=0.001, damping_ratio_pitch=0.001))
    high = compare_with_data(_with(damping_ratio_plunge=0.002, damping_ratio_pitch=0.002))
    for n, lo, hi in zip(nominal, low, high, strict=True):
        d_lo = lo["q_model_psf"] / n["q_model_psf"] - 1
        d_hi = hi["q_model_psf"] / n["q_model_psf"] - 1
        assert -0.04 < d_lo < 0 < d_hi < 0.04, n["mach"]


def test_flutter_plant_divergence_pressure_is_analytic():
    # Very slow heavy gas (R-12 at Mach 0.05, k ~ 1): the pitch mode is damped by the air and
    # the first instability is static divergence, where K_s - q A0 is singular; A0 has no
    # plunge column, so q_div = K_theta / A0[theta, theta], a real root crossing zero.
    fp = flutter_boundary(0.05, medium="r12")
    assert fp.kind == "divergence" and fp.freq_hz == 0.0
    a0 = aero_coefficients(0.05)[0]
    q_div = DEFAULT_WING.stiffnesses()[1] / a0[1, 1] / PSF
    assert fp.q_psf == pytest.approx(q_div, rel=1e-6)


@settings(max_examples=25, deadline=None)
@given(st.floats(0.3, 0.85), st.floats(20.0, 400.0), st.sampled_from(["air", "r12"]))
@pytest.mark.slow
def test_flutter_plant_stability_iff_below_boundary_property(mach, q, medium):
    fp = flutter_boundary(mach, medium=medium)
    if abs(q / fp.q_psf - 1) < 1e-6:
        return
    sys = plant(FlightCondition(mach, q, medium))
    stable = bool(np.all(np.linalg.eigvals(sys.A).real < 0))
    assert stable == (q < fp.q_psf)
