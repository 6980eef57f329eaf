"""Flight conditions, test media and design points: values, units and input validation."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import InputError
from gncbench.flutter.analysis.calibration import load_flutter_data
from gncbench.flutter.model.conditions import (
    DESIGN_POINTS,
    MACH_MAX,
    MACH_MIN,
    Q_PSF_MAX,
    FlightCondition,
    get_medium,
)
from gncbench.units import FT, SLUG_PER_FT3


def test_flutter_plant_condition_reproduces_published_densities_and_speeds():
    # The data file lists density and speed measured in the tunnel; V = M a and rho = 2 q / V^2
    # must give them back to their printed precision (4 significant digits, q to 0.1 psf).
    for p in load_flutter_data():
        fc = FlightCondition(p.mach, p.q_psf, "air", p.speed_of_sound_ftps)
        assert fc.velocity_ftps == pytest.approx(p.mach * p.speed_of_sound_ftps, rel=1e-12)
        assert fc.density_slugft3 == pytest.approx(p.density_slugft3, rel=4e-3)
        assert fc.velocity == pytest.approx(fc.velocity_ftps * FT, rel=1e-12)
        assert fc.density == pytest.approx(fc.density_slugft3 * SLUG_PER_FT3, rel=1e-12)
        assert fc.beta == pytest.approx(math.sqrt(1 - p.mach**2))


def test_flutter_plant_media_defaults_and_sources():
    air, r12 = get_medium("air"), get_medium("r12")
    assert (air.gamma, air.speed_of_sound_ftps) == (1.4, 1100.0)
    assert r12.speed_of_sound_ftps == 500.0
    assert 1.1 < r12.gamma < 1.2
    assert "R-12" in r12.description
    fc = FlightCondition(0.5, 100.0, medium="r12")
    assert fc.speed_of_sound_ftps == 500.0
    # Same Mach and q: the heavy gas is slower, so denser by (1100/500)^2.
    ratio = fc.density / FlightCondition(0.5, 100.0).density
    assert ratio == pytest.approx((1100 / 500) ** 2, rel=1e-12)


def test_flutter_plant_design_points_grid():
    assert len(DESIGN_POINTS) == 24
    assert DESIGN_POINTS.machs == (0.5, 0.6, 0.7, 0.77)
    assert DESIGN_POINTS.q_values_psf == (100.0, 125.0, 150.0, 175.0, 200.0, 225.0)
    assert {p.medium for p in DESIGN_POINTS} == {"air"}
    assert {p.speed_of_sound_ftps for p in DESIGN_POINTS} == {1100.0}
    mq = DESIGN_POINTS.max_q_point
    assert (mq.mach, mq.q_psf) == (0.77, 225.0)
    p = DESIGN_POINTS.lookup(0.6, 175)
    assert (p.mach, p.q_psf) == (0.6, 175.0)
    assert DESIGN_POINTS[DESIGN_POINTS.index(0.6, 175)] is p
    assert next(iter(DESIGN_POINTS)) == DESIGN_POINTS[0]
    with pytest.raises(InputError, match="mach"):
        DESIGN_POINTS.lookup(0.65, 100)


@pytest.mark.parametrize(
    ("kwargs", "param", "text"),
    [
        ({"mach": 0.95, "q_psf": 100}, "mach", "subsonic"),
        ({"mach": 0.0, "q_psf": 100}, "mach", "not transonic"),
        ({"mach": 0.5, "q_psf": 0.0}, "q_psf", "0 < q_psf"),
        ({"mach": 0.5, "q_psf": -5.0}, "q_psf", "0 < q_psf"),
        ({"mach": 0.5, "q_psf": 1e300}, "q_psf", "q_psf <= 10000"),
        ({"mach": 0.5, "q_psf": 100, "speed_of_sound_ftps": 0.0}, "speed_of_sound_ftps",
         "100 <= speed_of_sound_ftps <= 2000"),
        ({"mach": 0.5, "q_psf": 100, "medium": "helium"}, "medium", "'air', 'r12'"),
        ({"mach": float("nan"), "q_psf": 100}, "mach", "NaN"),
    ],
)
def test_flutter_plant_condition_bad_input(kwargs, param, text):
    with pytest.raises(InputError, match=text) as exc:
        FlightCondition(**kwargs)
    assert exc.value.parameter == param


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-10, max_value=10))
def test_flutter_plant_condition_mach_validation_property(m):
    if MACH_MIN <= m <= MACH_MAX:
        assert FlightCondition(m, 100.0).mach == m
    else:
        with pytest.raises(InputError) as exc:
            FlightCondition(m, 100.0)
        assert exc.value.parameter == "mach"
        assert f"{MACH_MAX:g}" in str(exc.value)


@given(st.floats(allow_nan=False, min_value=-1e6, max_value=1e6))
def test_flutter_plant_condition_q_validation_property(q):
    if 0 < q <= Q_PSF_MAX:
        assert FlightCondition(0.5, q).q_psf == q
    else:
        with pytest.raises(InputError):
            FlightCondition(0.5, q)
