"""A user's wing from TOML, the diagnostics and the sensitivity table of the plant."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from gncbench.errors import InputError
from gncbench.flutter.analysis.boundary import flutter_boundary
from gncbench.flutter.analysis.diagnostics import control_derivatives, flutter_mode_residue
from gncbench.flutter.model.aero_tables import SHIPPED_VARIANTS, build_table, table_for
from gncbench.flutter.model.conditions import DESIGN_POINTS, FlightCondition
from gncbench.flutter.model.dlm import steady_lift
from gncbench.flutter.model.plant import OUTPUT_NAMES, plant_matrices
from gncbench.flutter.model.wing import DEFAULT_WING, SECTION_FACTOR
from gncbench.flutter.model.wing_file import load_wing, wing_from_mapping


def test_wing_file_overrides_only_the_given_keys(tmp_path):
    f = tmp_path / "w.toml"
    f.write_text("\ufeff[data]\nmass = 100.0\n[assumptions]\ndamping_ratio_pitch = 0.002\n"
                 "[aero]\nn_lags = 4\n", encoding="utf-8")  # a byte-order mark is accepted
    w = load_wing(f)
    assert w.data.mass == 100.0 and w.assumptions.damping_ratio_pitch == 0.002
    assert w.aero.n_lags == 4
    assert w.data.chord == DEFAULT_WING.data.chord
    assert w.geometry() == DEFAULT_WING.geometry()  # same table, no doublet lattice needed


@pytest.mark.parametrize(("doc", "param"), [
    ({"structure": {}}, "wing file"),
    ({"data": {"chrod": 1.0}}, "wing file [data] key"),
    ({"data": {"mass": -1.0}}, "wing file [data] mass"),
    ({"assumptions": {"flap_span_start": 0.7, "flap_span_end": 0.6}},
     "wing file [assumptions] flap_span_end"),
])
def test_wing_file_bad_input(doc, param):
    with pytest.raises(InputError) as exc:
        wing_from_mapping(doc)
    assert exc.value.parameter == param


def test_wing_file_unreadable_and_invalid(tmp_path):
    with pytest.raises(InputError):
        load_wing(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[data\nmass = 1", encoding="utf-8")
    with pytest.raises(InputError):
        load_wing(bad)


def test_cli_wing_option_changes_the_boundary(run_cli, tmp_path):
    """A heavier wing on the same mount flutters at another pressure; the CLI reads the file."""
    f = tmp_path / "heavy.toml"
    f.write_text("[data]\ninertia_pitch = 4.5\n", encoding="utf-8")
    status, out, err = run_cli("flutter", "boundary", "--mach", "0.5", "--json",
                               "--wing", str(f))
    assert status == 0, err
    q_file = json.loads(out)[0]["flutter_q_psf"]
    w = dataclasses.replace(DEFAULT_WING, data=dataclasses.replace(DEFAULT_WING.data,
                                                                   inertia_pitch=4.5))
    assert q_file == pytest.approx(flutter_boundary(0.5, wing=w).q_psf, rel=1e-12)
    assert abs(q_file / flutter_boundary(0.5).q_psf - 1.0) > 0.01
    status, out, err = run_cli("flutter", "boundary", "--mach", "0.5", "--wing",
                               str(tmp_path / "nope.toml"))
    assert status == 2 and out == "" and err.count("\n") == 1


@pytest.mark.slow
def test_control_derivatives_equal_the_vortex_lattice_times_kappa():
    """Independent route: PanelAero's VLM on the same grid (steady_lift), times kappa."""
    for m in (0.0, 0.6):
        d = control_derivatives([m])[0]
        v = steady_lift(DEFAULT_WING.geometry(), m)
        assert d.cl_alpha == pytest.approx(SECTION_FACTOR * v["cl_alpha"], rel=1e-6)
        assert d.cl_delta == pytest.approx(SECTION_FACTOR * v["cl_delta"], rel=1e-6)
        assert d.cm_delta == pytest.approx(SECTION_FACTOR * v["cm_delta"], rel=1e-5,
                                           abs=1e-8)
        assert d.x_ac == pytest.approx(v["x_ac"], abs=1e-6)


@pytest.mark.parametrize(("mach", "q"), [(0.77, 225.0), (0.5, 175.0)])
def test_residue_is_the_limit_of_the_transfer_function_at_the_pole(mach, q):
    """res = lim (s - lambda) G(s): evaluated on a small circle around the pole."""
    fc = DESIGN_POINTS.lookup(mach, q)
    r = flutter_mode_residue(fc)
    pm = plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound)
    row = OUTPUT_NAMES.index("accel")
    n = pm.A.shape[0]

    def g(s: complex) -> complex:
        return complex(pm.C[row] @ np.linalg.solve(s * np.eye(n) - pm.A, pm.B[:, 0])
                       + pm.D[row, 0])

    eps = 1e-6 * abs(r.pole)
    num = np.mean([eps * np.exp(1j * t) * g(r.pole + eps * np.exp(1j * t))
                   for t in np.linspace(0, 2 * np.pi, 16, endpoint=False)])
    assert abs(num - r.magnitude * np.exp(1j * np.radians(r.phase_deg))) < 1e-4 * r.magnitude
    # the pole is the flutter pair: unstable above the boundary, near 4 Hz
    assert 3.5 < r.pole.imag / (2 * np.pi) < 5.0
    assert (r.pole.real > 0) == (q > flutter_boundary(mach, speed_of_sound_ftps=1100.0).q_psf)


def test_residue_bad_sensor():
    with pytest.raises(InputError):
        flutter_mode_residue(FlightCondition(0.5, 100.0), output="nose")


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SHIPPED_VARIANTS))
def test_shipped_flap_variant_tables_regenerate(name):
    """Each shipped flap-span variant is the doublet lattice of its stated span (two points)."""
    start, end = SHIPPED_VARIANTS[name]
    w = dataclasses.replace(DEFAULT_WING, assumptions=dataclasses.replace(
        DEFAULT_WING.assumptions, flap_span_start=start, flap_span_end=end))
    ship = table_for(w.geometry())
    assert ship.geometry == w.geometry()
    i, k = int(np.searchsorted(ship.machs, 0.6)), [0.0, 0.1]
    new = build_table(w.geometry(), ship.mesh, machs=[ship.machs[i]], reduced_frequencies=k,
                      progress=False)
    j = [int(np.searchsorted(ship.reduced_frequencies, x)) for x in k]
    np.testing.assert_allclose(new.q[0], ship.q[i, j], rtol=1e-10, atol=1e-12)


@pytest.mark.slow
def test_sensitivity_nominal_row_equals_the_evaluation():
    """The nominal variant's counts are those of `gncbench flutter evaluate` (another path:
    the registry, the evaluation module), and a unit variant changes only the design."""
    from gncbench.flutter.evaluation.evaluate import evaluate_controller
    from gncbench.flutter.evaluation.registry import build_controller
    from gncbench.flutter.studies.sensitivity import Variant, default_variants, run_variants

    nominal = default_variants()[0]
    (r,) = run_variants((nominal,))
    for name, count in (("lqg", r.lqg_stable), ("reduced", r.reduced_stable)):
        ev = evaluate_controller(build_controller(name), margins=False, turbulence_sim=False)
        assert count == sum(p.stable for p in ev.points)
    with pytest.raises(InputError):
        Variant("bad", units="furlongs")
    with pytest.raises(InputError):
        Variant("bad", sensor="nose")
