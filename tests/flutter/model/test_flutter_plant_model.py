"""The state-space plant (doublet-lattice forces, Roger approximation): names, units,
structural limit, actuator, sensors, gust input, static gains, divergence, realisation.

The lag states' representation is an implementation choice of :mod:`gncbench.flutter.model.plant`;
the tests check it through representation-free properties (eigenvalues, transfer functions,
steady states) against the equations of the module docstring, written out here from the Roger
coefficients :func:`~gncbench.flutter.model.plant.aero_coefficients`.
"""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest

from gncbench.errors import InputError
from gncbench.flutter.model.conditions import DESIGN_POINTS, FlightCondition
from gncbench.flutter.model.plant import (
    INPUT_NAMES,
    INPUT_UNITS,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    SENSORS,
    STATE_NAMES,
    STATE_UNITS,
    aero_coefficients,
    plant,
    plant_matrices,
    rational_fit,
    state_names,
    state_units,
)
from gncbench.flutter.model.wing import (
    DEFAULT_WING,
    PUBLISHED,
    AeroModel,
    PublishedWingData,
    WingAssumptions,
)
from gncbench.units import FT, LBF, PSF, SLUG, SLUG_FT2


def _with(wing=DEFAULT_WING, **assumptions):
    return dataclasses.replace(
        wing, assumptions=dataclasses.replace(wing.assumptions, **assumptions))


UNDAMPED = _with(damping_ratio_plunge=0.0, damping_ratio_pitch=0.0)
N_LAGS = DEFAULT_WING.aero.n_lags
N_STATES = len(STATE_NAMES)
I_HD, I_TD = STATE_NAMES.index("hdot"), STATE_NAMES.index("thetadot")
I_D, I_DD = STATE_NAMES.index("delta"), STATE_NAMES.index("deltadot")


# --- the frequency-domain equations of the module docstring, from the Roger coefficients ---

def _roger_q(mach, s, v, wing=DEFAULT_WING):
    """Q(p) = A0 + A1 p + A2 p^2 + sum A_(l+2) p / (p + gamma_l), p = s b / V (3 x 3)."""
    c = aero_coefficients(mach, wing)
    gam = rational_fit(wing).poles
    p = s * (wing.data.chord / 2) / v
    out = c[0] + c[1] * p + c[2] * p**2
    for j, g in enumerate(gam):
        out = out + c[3 + j] * p / (p + g)
    return out


def _structure(wing=DEFAULT_WING):
    d, a = wing.data, wing.assumptions
    kh, kt = wing.stiffnesses()
    m = np.array([[d.mass, a.static_unbalance], [a.static_unbalance, d.inertia_pitch]])
    c = np.diag([2 * a.damping_ratio_plunge * math.sqrt(kh * d.mass),
                 2 * a.damping_ratio_pitch * math.sqrt(kt * d.inertia_pitch)])
    return m, c, np.diag([kh, kt])


def _freq_domain(mach, q_pa, v, s, wing=DEFAULT_WING):
    """[h, theta] per delta_cmd and per w_gust at the Laplace variable s (hand derivation)."""
    m, c, k = _structure(wing)
    qm = _roger_q(mach, s, v, wing)
    dyn = m * s**2 + c * s + k - q_pa * qm[:2, :2]
    a = wing.assumptions
    wa, za = a.actuator_natural_frequency, a.actuator_damping_ratio
    act = wa**2 / (s**2 + 2 * za * wa * s + wa**2)
    per_delta = np.linalg.solve(dyn, q_pa * qm[:2, 2]) * act
    # Gust w = plunge rate hdot in the A1 and lag terms: force q (Q - A0 - A2 p^2)[:, h] / s.
    co = aero_coefficients(mach, wing)
    p = s * (wing.data.chord / 2) / v
    f_gust = q_pa * (qm[:2, 0] - co[0, :2, 0] - co[2, :2, 0] * p**2) / s
    per_gust = np.linalg.solve(dyn, f_gust)
    return per_delta, per_gust


def _tf(pm, s, rows):
    x = np.linalg.solve(s * np.eye(pm.A.shape[0]) - pm.A, pm.B)
    return pm.C[rows] @ x + pm.D[rows]


# --- tests ---

def test_flutter_plant_names_dimensions_units():
    fc = DESIGN_POINTS.max_q_point
    sys = plant(fc)
    assert isinstance(sys, control.StateSpace)
    nl = rational_fit().poles.size
    assert nl == N_LAGS == 5
    assert state_names(nl) == STATE_NAMES and state_units(nl) == STATE_UNITS
    assert sys.state_labels == list(STATE_NAMES)
    assert len(set(STATE_NAMES)) == N_STATES == len(STATE_UNITS)
    # Structure first, actuator last, the lag states of lag 1..n in between, in lag order.
    assert STATE_NAMES[:4] == ("h", "theta", "hdot", "thetadot")
    assert STATE_NAMES[-2:] == ("delta", "deltadot")
    assert STATE_UNITS[:4] == ("m", "rad", "m/s", "rad/s")
    assert STATE_UNITS[-2:] == ("rad", "rad/s")
    lags = STATE_NAMES[4:-2]
    per_lag = len(lags) // nl
    assert per_lag >= 1 and len(lags) == per_lag * nl
    for j in range(nl):
        assert all(n.startswith(f"lag{j + 1}_") for n in lags[j * per_lag:(j + 1) * per_lag])
    assert sys.input_labels == ["delta_cmd"] and sys.output_labels == ["accel"]
    assert INPUT_UNITS == ("rad", "m/s")
    units = dict(zip(OUTPUT_NAMES, OUTPUT_UNITS, strict=True))
    assert all(units[s] == "m/s^2" for s in SENSORS)
    full = plant(fc, outputs=OUTPUT_NAMES, gust=True)
    assert full.input_labels == list(INPUT_NAMES)
    assert (full.nstates, full.ninputs, full.noutputs) == (N_STATES, 2, len(OUTPUT_NAMES))
    # State outputs are the states themselves, with the unit of the state.
    eye = np.eye(N_STATES)
    for name in ("h", "theta", "hdot", "thetadot", "delta", "deltadot"):
        row = full.output_labels.index(name)
        np.testing.assert_array_equal(full.C[row], eye[STATE_NAMES.index(name)])
        np.testing.assert_array_equal(full.D[row], 0.0)
        assert units[name] == STATE_UNITS[STATE_NAMES.index(name)]
    # Kinematics: h, theta and delta rows are pure integrators of their rates.
    np.testing.assert_array_equal(full.A[0], eye[I_HD])
    np.testing.assert_array_equal(full.A[1], eye[I_TD])
    np.testing.assert_array_equal(full.A[I_D], eye[I_DD])
    np.testing.assert_array_equal(full.B[[0, 1, I_D]], 0.0)
    # Name of the python-control system encodes the condition.
    assert sys.name == "bact_M0p77_q225"


def test_flutter_plant_bad_input():
    with pytest.raises(InputError, match="outputs"):
        plant(DESIGN_POINTS[0], outputs=("alpha",))
    with pytest.raises(InputError, match="outputs"):
        plant(DESIGN_POINTS[0], outputs=())
    with pytest.raises(InputError, match="condition"):
        plant((0.5, 100))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="mach"):
        plant(FlightCondition(0.9, 100))
    with pytest.raises(InputError, match="q_psf"):
        FlightCondition(0.5, -1.0)
    with pytest.raises(InputError, match="mach"):  # outside the aerodynamic table
        aero_coefficients(0.95)


@pytest.mark.parametrize(
    ("source", "kh", "kt", "f_rounded"),
    [
        pytest.param("published", 2659 * LBF / FT, 2897 * LBF * FT, (3.348, 5.138),
                     id="published"),
        pytest.param("measured-frequencies", 6.01 * SLUG * (2 * math.pi * 3.36) ** 2,
                     2.78 * SLUG_FT2 * (2 * math.pi * 5.20) ** 2, (3.36, 5.20),
                     id="measured-frequencies"),
    ],
)
def test_flutter_plant_structural_only_limit(source, kh, kt, f_rounded):
    # No air (q = 0): the structural eigenvalues are those of the springs and masses alone.
    wing = _with(stiffness_source=source)
    assert wing.stiffnesses() == pytest.approx((kh, kt), rel=1e-12)
    m, ia = 6.01 * SLUG, 2.78 * SLUG_FT2
    fh, ft = math.sqrt(kh / m) / (2 * math.pi), math.sqrt(kt / ia) / (2 * math.pi)
    assert (fh, ft) == pytest.approx(f_rounded, abs=5e-4)
    pm = plant_matrices(0.5, 0.0, 340.0, _with(wing, damping_ratio_plunge=0.0,
                                                   damping_ratio_pitch=0.0))
    ev = np.linalg.eigvals(pm.A[:4, :4])
    f = np.sort(np.abs(ev.imag))[::2] / (2 * math.pi)
    assert f == pytest.approx([fh, ft], rel=1e-12)
    assert np.abs(ev.real).max() < 1e-12 * np.abs(ev).max()
    # Both sources within 2 % of the measured wind-off frequencies.
    assert f[0] == pytest.approx(PUBLISHED.freq_plunge_measured_hz, rel=0.02)
    assert f[1] == pytest.approx(PUBLISHED.freq_pitch_measured_hz, rel=0.02)
    # With the assumed structural damping (0.0015) the natural frequencies are unchanged.
    pm = plant_matrices(0.5, 0.0, 340.0, wing)
    ev = np.linalg.eigvals(pm.A[:4, :4])
    assert np.sort(np.abs(ev))[::2] / (2 * math.pi) == pytest.approx([fh, ft], rel=1e-12)
    assert -ev.real / np.abs(ev) == pytest.approx([0.0015] * 4, rel=1e-9)
    # The full plant at q = 0 is block triangular: structure, the lag poles -gamma_l V / b
    # (each once per lag state), and the actuator; nothing else.
    a = wing.assumptions
    wa, za = a.actuator_natural_frequency, a.actuator_damping_ratio
    per_lag = (N_STATES - 6) // N_LAGS
    lag = np.repeat(-pm.poles * 340.0 * 0.5 / (PUBLISHED.chord / 2), per_lag)
    act = wa * (-za + np.array([1j, -1j]) * math.sqrt(1 - za**2))
    expected = np.concatenate([ev, lag, act])
    got = np.linalg.eigvals(pm.A)
    assert got.size == expected.size
    for e in expected:
        assert np.min(np.abs(got - e)) < 1e-8 * abs(e), e


def test_flutter_plant_actuator_poles_and_gain():
    a = DEFAULT_WING.assumptions
    wa = 2 * math.pi * a.actuator_natural_frequency_hz
    target = -a.actuator_damping_ratio * wa + 1j * wa * math.sqrt(1 - a.actuator_damping_ratio**2)
    for fc in (DESIGN_POINTS[3], DESIGN_POINTS.max_q_point):
        ev = np.linalg.eigvals(plant(fc).A)
        # The actuator is not driven by the structure: its poles are exact at any q.
        assert np.min(np.abs(ev - target)) < 1e-8 * wa
        sys = plant(fc, outputs=("delta", "deltadot"))
        g = np.asarray(control.dcgain(sys)).ravel()
        assert g == pytest.approx([1.0, 0.0], abs=1e-12)
        # Second-order response at the actuator's own natural frequency: |G| = 1 / (2 zeta).
        resp = sys(1j * wa)
        assert abs(complex(np.asarray(resp)[0, 0])) == pytest.approx(
            1 / (2 * a.actuator_damping_ratio), rel=1e-9)


@pytest.mark.parametrize(("mach", "q_psf", "a_ftps"),
                         [(0.5, 100.0, 1100.0), (0.77, 225.0, 1100.0), (0.55, 140.0, 500.0)])
def test_flutter_plant_transfer_functions_equal_frequency_domain_equations(mach, q_psf, a_ftps):
    # The state-space realisation (whatever its lag states) reproduces the docstring's
    # equations: [M s^2 + C s + K - q Q(p)] xi = q Q_delta(p) delta, delta = actuator(s) cmd,
    # and a gust w enters as hdot = w in the A1 and lag terms of the plunge column.
    a = a_ftps * FT
    v = mach * a
    pm = plant_matrices(mach, q_psf * PSF, a)
    rows = [OUTPUT_NAMES.index("h"), OUTPUT_NAMES.index("theta")]
    for w in (0.5, 2 * math.pi * 3.0, 2 * math.pi * 4.5, 2 * math.pi * 12.0, 300.0):
        s = 1j * w
        g = _tf(pm, s, rows)
        per_delta, per_gust = _freq_domain(mach, q_psf * PSF, v, s)
        np.testing.assert_allclose(g[:, 0], per_delta, rtol=1e-8)
        np.testing.assert_allclose(g[:, 1], per_gust, rtol=1e-8)


def test_flutter_plant_accelerometer_kinematics():
    # accel rows = hddot + x_a thetaddot, x_a the sensor's distance aft of the pitch axis;
    # positive down like h (a nose-up pitch moves points aft of the axis down).
    fc = DESIGN_POINTS[7]
    pm = plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound)
    rng = np.random.default_rng(1)
    x = rng.normal(size=N_STATES)
    u = rng.normal(size=2)
    xdot = pm.A @ x + pm.B @ u
    y = pm.C @ x + pm.D @ u
    positions = {}
    for i, (name, frac) in enumerate(SENSORS.items()):
        xf = DEFAULT_WING.assumptions.accelerometer_chord_fraction if frac is None else frac
        xa = (xf - PUBLISHED.pitch_axis_fraction) * PUBLISHED.chord
        positions[name] = xa
        assert OUTPUT_NAMES[i] == name
        assert y[i] == pytest.approx(xdot[I_HD] + xa * xdot[I_TD], rel=1e-12, abs=1e-12)
    assert positions["accel_le"] == pytest.approx(-PUBLISHED.chord / 2, rel=1e-15)
    assert positions["accel_3c4"] == pytest.approx(PUBLISHED.chord / 4, rel=1e-15)
    # The feedback accelerometer is the trailing-edge one by default.
    np.testing.assert_array_equal(pm.C[0], pm.C[OUTPUT_NAMES.index("accel_te")])
    # Frequency domain: accel(i w) = -w^2 (h + x_a theta)(i w) for both inputs.
    rows = [OUTPUT_NAMES.index(n) for n in ("h", "theta")]
    for w in (2 * math.pi * 2.0, 2 * math.pi * 4.3, 2 * math.pi * 20.0):
        g = _tf(pm, 1j * w, list(range(len(SENSORS))) + rows)
        for i, name in enumerate(SENSORS):
            np.testing.assert_allclose(
                g[i], -(w**2) * (g[-2] + positions[name] * g[-1]), rtol=1e-9)
    # Time domain: simulate, differentiate h + x_a theta twice numerically.
    t = np.linspace(0, 0.5, 5001)
    full = plant(fc, outputs=("accel_le", "h", "theta"))
    resp = control.forced_response(full, t, 0.01 * np.sin(2 * np.pi * 4 * t))
    z = resp.outputs[1] + positions["accel_le"] * resp.outputs[2]
    zdd = np.gradient(np.gradient(z, t), t)
    np.testing.assert_allclose(zdd[50:-50], resp.outputs[0][50:-50], atol=2e-3 * np.ptp(zdd))


def test_flutter_plant_gust_equivalent_to_plunge_velocity():
    # An upward gust w is aerodynamically a downward plunge rate hdot = w in the A1 and lag
    # terms. So, with no structural damping (which acts on hdot, not on the gust), the gust
    # column of B is the hdot column of A without its kinematic entry d(h)/dt = hdot.
    pm = plant_matrices(0.7, 150 * PSF, 335.0, UNDAMPED)
    col = pm.A[:, I_HD].copy()
    assert col[0] == 1.0
    col[0] = 0.0
    np.testing.assert_allclose(pm.B[:, 1], col, rtol=1e-12, atol=1e-14 * np.abs(col).max())
    # With damping the two differ by the damping force only: M_tot^-1 [c_h, 0], M_tot the
    # structural plus apparent mass, M_s - q A2 (b/V)^2.
    pm = plant_matrices(0.7, 150 * PSF, 335.0)
    m, c, _ = _structure()
    a2 = aero_coefficients(0.7)[2, :2, :2]
    mtot = m - 150 * PSF * a2 * ((PUBLISHED.chord / 2) / (0.7 * 335.0)) ** 2
    diff = pm.A[:, I_HD] - pm.B[:, 1]
    np.testing.assert_allclose(diff[2:4], np.linalg.solve(mtot, -c[:, 0]), rtol=1e-10)
    assert diff[0] == 1.0
    np.testing.assert_allclose(diff[4:], 0.0, atol=1e-14 * np.abs(pm.B[:, 1]).max())


def test_flutter_plant_steady_gust_is_an_angle_of_attack():
    # A constant upward gust w is a steady angle of attack w / V: the static deflection it
    # causes equals that of a pitch angle w / V held on the aerodynamics, (K - q A0) x =
    # q A0[:, theta] w / V. Not exact (the gust path goes through A1 and the lags, fitted at
    # k > 0): measured 0.07 %. A wrong gust sign would miss by 200 %.
    fc = FlightCondition(0.5, 100.0)
    sys = plant(fc, outputs=("h", "theta"), gust=True)
    g = np.asarray(control.dcgain(sys))[:, 1]
    a0 = aero_coefficients(fc.mach)[0]
    k = np.diag(DEFAULT_WING.stiffnesses())
    x = np.linalg.solve(k - fc.q_pa * a0[:2, :2], fc.q_pa * a0[:2, 1] / fc.velocity)
    np.testing.assert_allclose(g, x, rtol=0.01)
    assert g[0] < 0  # the wing is lifted (h positive down)


def test_flutter_plant_batched_matrices_equal_scalar():
    q = np.array([50.0, 150.0, 250.0]) * PSF
    batch = plant_matrices(0.6, q, 335.0)
    assert batch.A.shape == (3, N_STATES, N_STATES)
    assert batch.B.shape == (3, N_STATES, 2)
    assert batch.C.shape == (3, len(OUTPUT_NAMES), N_STATES)
    assert batch.D.shape == (3, len(OUTPUT_NAMES), 2)
    for i, qi in enumerate(q):
        one = plant_matrices(0.6, qi, 335.0)
        for name in ("A", "B", "C", "D"):
            np.testing.assert_allclose(getattr(batch, name)[i], getattr(one, name),
                                       rtol=1e-13, atol=1e-13, err_msg=name)
    # The python-control wrapper carries the same matrices.
    fc = FlightCondition(0.6, 150.0, speed_of_sound_ftps=335.0 / FT)
    sys = plant(fc, outputs=OUTPUT_NAMES, gust=True)
    np.testing.assert_allclose(sys.A, batch.A[1], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sys.B, batch.B[1], rtol=1e-12, atol=1e-12)


def test_flutter_plant_static_gains_match_hand_solution():
    # Steady response to a constant command: all rates and lag states zero, delta = delta_cmd
    # (unit actuator gain), so K_s [h, theta] = q (A0[:, :2] [h, theta] + A0[:, delta] delta).
    for mach, q_psf in ((0.5, 100.0), (0.77, 175.0)):
        fc = FlightCondition(mach, q_psf)
        sys = plant(fc, outputs=("h", "theta", "delta"))
        g = np.asarray(control.dcgain(sys)).ravel()
        a0 = aero_coefficients(mach)[0]
        k = np.diag(DEFAULT_WING.stiffnesses())
        h, theta = np.linalg.solve(k - fc.q_pa * a0[:2, :2], fc.q_pa * a0[:2, 2])
        assert g[2] == pytest.approx(1.0, rel=1e-12)
        assert g[1] == pytest.approx(theta, rel=1e-9)
        assert g[0] == pytest.approx(h, rel=1e-9)
        # A trailing-edge-down flap lifts the wing (h positive down).
        assert g[0] < 0


def test_flutter_plant_steady_force_signs():
    # Sign conventions of the steady forces (h down, theta nose up, delta TE down): plunge
    # displacement makes no steady force; nose-up pitch and TE-down flap lift the wing (force on
    # h negative); the aerodynamic centre lies ahead of the mid-chord pitch axis (nose-up
    # moment per theta), at about 0.23 c.
    for mach in (0.3, 0.5, 0.77):
        a0 = aero_coefficients(mach)[0]
        assert np.abs(a0[:2, 0]).max() < 1e-12 * np.abs(a0).max()
        assert a0[0, 1] < 0 and a0[0, 2] < 0 and a0[1, 1] > 0
        x_ac = PUBLISHED.pitch_axis_fraction - a0[1, 1] / (-a0[0, 1] * PUBLISHED.chord)
        assert 0.20 < x_ac < 0.25


def test_flutter_plant_aero_factors_act_as_documented():
    base = aero_coefficients(0.6)
    assert base == pytest.approx(
        rational_fit().at_mach(0.6) * DEFAULT_WING.aero.section_factor, rel=1e-14)

    def coef(**kw):
        return aero_coefficients(0.6, dataclasses.replace(
            DEFAULT_WING, aero=dataclasses.replace(DEFAULT_WING.aero, **kw)))

    np.testing.assert_allclose(coef(section_factor=1.0) * DEFAULT_WING.aero.section_factor,
                               base, rtol=1e-14)
    c = coef(flap_effectiveness=0.5)
    np.testing.assert_allclose(c[:, :, 2], 0.5 * base[:, :, 2], rtol=1e-14)
    np.testing.assert_array_equal(c[:, :, :2], base[:, :, :2])
    c = coef(lag_amplitude=0.5)
    np.testing.assert_array_equal(c[:3], base[:3])
    np.testing.assert_allclose(c[3:], 0.5 * base[3:], rtol=1e-14)
    # Lift moved aft by 0.1 c: the nose-up moment changes by F_h * 0.1 c, lift unchanged.
    c = coef(centre_shift=0.1)
    np.testing.assert_array_equal(c[:, 0], base[:, 0])
    np.testing.assert_allclose(c[:, 1], base[:, 1] + 0.1 * PUBLISHED.chord * base[:, 0],
                               rtol=1e-12, atol=1e-15)


def test_flutter_plant_divergence_pressure_from_steady_term():
    # A0 has no column for h (steady forces do not depend on plunge), so the static stiffness
    # K_s - q A0 becomes singular at q_div = K_theta / A0[theta, theta]: there one real
    # eigenvalue of the plant crosses zero (with zero frequency), whatever the lag states.
    mach, a = 0.5, 340.0
    a0 = aero_coefficients(mach)[0]
    q_div = DEFAULT_WING.stiffnesses()[1] / a0[1, 1]
    assert 400 < q_div / PSF < 600  # well above flutter (about 140 psf)
    near = []
    for f in (0.99, 1.0, 1.01):
        ev = np.linalg.eigvals(plant_matrices(mach, f * q_div, a).A)
        e = ev[np.argmin(np.abs(ev))]
        near.append(e)
    scale = 2 * math.pi * PUBLISHED.freq_plunge_uncoupled_hz
    assert all(abs(e.imag) < 1e-9 * scale for e in near)
    assert near[0].real < -1e-3 * scale
    assert abs(near[1]) < 1e-9 * scale
    assert near[2].real > 1e-3 * scale


def test_flutter_plant_wing_parameter_validation():
    with pytest.raises(InputError, match="damping_ratio_pitch"):
        WingAssumptions(damping_ratio_pitch=-0.01)
    with pytest.raises(InputError, match="flap_chord_fraction"):
        WingAssumptions(flap_chord_fraction=0.0)
    with pytest.raises(InputError, match="flap_span_end"):
        WingAssumptions(flap_span_start=0.6, flap_span_end=0.5)
    with pytest.raises(InputError, match="stiffness_source"):
        WingAssumptions(stiffness_source="guessed")
    with pytest.raises(InputError, match="actuator_damping_ratio"):
        WingAssumptions(actuator_damping_ratio=0.0)
    with pytest.raises(InputError, match="mass"):
        PublishedWingData(mass=0.0)
    with pytest.raises(InputError, match="pitch_axis_fraction"):
        PublishedWingData(pitch_axis_fraction=1.5)
    with pytest.raises(InputError, match="n_lags"):
        AeroModel(n_lags=13)
    with pytest.raises(InputError, match="section_factor"):
        AeroModel(section_factor=3.0)
    # The published data in SI and the uncoupled frequencies quoted in the docs.
    assert PUBLISHED.chord == pytest.approx(0.4064, rel=1e-12)
    assert PUBLISHED.span == pytest.approx(0.8128, rel=1e-12)
    assert PUBLISHED.freq_plunge_uncoupled_hz == pytest.approx(3.348, abs=5e-4)
    assert PUBLISHED.freq_pitch_uncoupled_hz == pytest.approx(5.138, abs=5e-4)
    assert set(WingAssumptions().descriptions()) >= {"static_unbalance", "stiffness_source"}
