"""Classical references kept in :mod:`gncbench.flutter.model.aerodynamics` (Theodorsen's function,
Prandtl-Glauert, Helmbold): their own values and limits. (How the doublet-lattice forces
compare with them is tested in ``test_flutter_dlm.py``.)"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from gncbench.errors import InputError
from gncbench.flutter.model.aerodynamics import lift_curve_slope, prandtl_glauert_beta, theodorsen


def test_flutter_plant_theodorsen_against_bessel_k_form_and_tables():
    k = np.linspace(1e-3, 3.0, 400)
    # Independent form: C(k) = K1(ik) / (K0(ik) + K1(ik)) (modified Bessel functions).
    ik = 1j * k
    alt = special.kv(1, ik) / (special.kv(0, ik) + special.kv(1, ik))
    np.testing.assert_allclose(theodorsen(k), alt, rtol=1e-12, atol=1e-14)
    # Tabulated values (Bisplinghoff, Ashley and Halfman's table of F and G), 4 digits.
    for kk, f, g in [(0.1, 0.8319, -0.1723), (0.5, 0.5979, -0.1507), (1.0, 0.5394, -0.1003)]:
        c = theodorsen(kk)
        assert c.real == pytest.approx(f, abs=6e-5)
        assert c.imag == pytest.approx(g, abs=6e-5)
    # Limits: quasi-steady C(0) = 1, C -> 1/2 as k -> infinity; scalar in, scalar out.
    assert theodorsen(0.0) == 1.0
    assert isinstance(theodorsen(0.1), complex)
    assert theodorsen(1e4) == pytest.approx(0.5, abs=1e-4)
    assert theodorsen(np.zeros((2, 3))).shape == (2, 3)
    with pytest.raises(ValueError):
        theodorsen(-0.1)
    with pytest.raises(ValueError):
        theodorsen(math.nan)


def test_flutter_plant_helmbold_and_prandtl_glauert_limits():
    assert float(prandtl_glauert_beta(0.6)) == pytest.approx(0.8, rel=1e-15)
    with pytest.raises(ValueError):
        prandtl_glauert_beta(1.0)
    # Two-dimensional: the Prandtl-Glauert section slope 2 pi kappa / beta.
    assert lift_curve_slope(0.0) == pytest.approx(2 * math.pi, rel=1e-15)
    assert lift_curve_slope(0.6) == pytest.approx(2 * math.pi / 0.8, rel=1e-15)
    assert lift_curve_slope(0.6, section_efficiency=0.9) == pytest.approx(
        2 * math.pi * 0.9 / 0.8, rel=1e-15)
    # Finite span: the docstring value, the 2-D limit for a very long wing, the slender-wing
    # limit pi A / 2 for a very short one.
    assert float(lift_curve_slope(0.0, 4.0)) == pytest.approx(
        2 * math.pi * 4 / (2 + math.sqrt(20)), rel=1e-15)
    assert float(lift_curve_slope(0.0, 1e6)) == pytest.approx(2 * math.pi, rel=1e-5)
    assert float(lift_curve_slope(0.0, 0.01)) == pytest.approx(math.pi * 0.01 / 2, rel=1e-4)
    # Compressibility raises the slope, less for a short wing than in 2-D.
    r4 = float(lift_curve_slope(0.7, 4.0) / lift_curve_slope(0.0, 4.0))
    assert 1.0 < r4 < 1 / math.sqrt(1 - 0.7**2)
    with pytest.raises(InputError, match="aspect_ratio"):
        lift_curve_slope(0.3, -1.0)
    with pytest.raises(InputError, match="section_efficiency"):
        lift_curve_slope(0.3, 4.0, 0.0)
