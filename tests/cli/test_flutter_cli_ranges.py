"""Physical ranges of the flutter command-line inputs."""

from __future__ import annotations

import pytest

from gncbench import InputError
from gncbench.flutter.model.conditions import Q_PSF_MAX, SPEED_OF_SOUND_RANGE_FTPS, FlightCondition


def _one_line_exit_2(status, err):
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gncbench: error: "), err
    assert "Traceback" not in err


@pytest.mark.parametrize("a", ["1e-300", "1e300", "0.001", "99", "2001", "inf", "nan"])
@pytest.mark.parametrize("command", [("boundary", "--mach", "0.5"),
                                     ("plant", "--mach", "0.5", "--q-psf", "100")])
def test_speed_of_sound_out_of_range_is_exit_2(run_cli, a, command):
    status, out, err = run_cli("flutter", *command, "--speed-of-sound", a)
    _one_line_exit_2(status, err)
    assert "--speed-of-sound" in err and out == ""


@pytest.mark.parametrize("q", ["1e300", "10001", "0", "-5"])
def test_dynamic_pressure_out_of_range_is_exit_2(run_cli, q):
    status, out, err = run_cli("flutter", "plant", "--mach", "0.5", "--q-psf", q)
    _one_line_exit_2(status, err)
    assert "--q-psf" in err and out == ""


def test_every_mach_is_checked_before_any_boundary(run_cli):
    status, _, err = run_cli("flutter", "boundary", "--mach", "0.5", "0.95")
    _one_line_exit_2(status, err)
    assert "--mach" in err


def test_flight_condition_ranges():
    lo, hi = SPEED_OF_SOUND_RANGE_FTPS
    assert FlightCondition(0.5, Q_PSF_MAX, speed_of_sound_ftps=lo).density > 0
    FlightCondition(0.5, 100.0, "r12")
    FlightCondition(0.5, 100.0, speed_of_sound_ftps=hi)
    for a in (lo * 0.99, hi * 1.01):
        with pytest.raises(InputError, match="speed_of_sound_ftps"):
            FlightCondition(0.5, 100.0, speed_of_sound_ftps=a)
    with pytest.raises(InputError, match="q_psf"):
        FlightCondition(0.5, Q_PSF_MAX * 1.01)
