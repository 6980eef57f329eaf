"""A value of the wrong type says which type was expected (issue 17)."""

from __future__ import annotations

import pytest

from gncbench._validate import check_finite, check_int, check_positive, check_range
from gncbench.errors import InputError, InputTypeError


@pytest.mark.parametrize(("check", "value", "message"), [
    (check_positive, "abc", "x = 'abc' has type str: expected a real number"),
    (check_finite, None, "x = None has type NoneType: expected a real number"),
    (check_range, [1.0], "x = [1.0] has type list: expected a real number"),
    (check_int, "three", "x = 'three' has type str: expected an integer"),
    (check_int, True, "x = True has type bool: expected an integer"),
    (check_int, 2.5, "x = 2.5 has type float: expected an integer"),
])
def test_validate_type_errors_name_the_type_expected(check, value, message):
    with pytest.raises(InputTypeError) as exc:
        check("x", value)
    assert str(exc.value) == message
    assert isinstance(exc.value, InputError) and isinstance(exc.value, TypeError)


@pytest.mark.parametrize(("check", "value"), [(check_positive, -1.0), (check_int, 0),
                                              (check_range, float("nan"))])
def test_range_errors_stay_range_errors(check, value):
    with pytest.raises(InputError) as exc:
        check("x", value, 1) if check is check_int else check("x", value)
    assert not isinstance(exc.value, InputTypeError) and "is out of range" in str(exc.value)


def test_plant_of_a_tuple_says_a_flight_condition_was_expected():
    from gncbench.flutter.model.plant import plant

    with pytest.raises(InputTypeError) as exc:
        plant((0.5, 100))
    assert str(exc.value) == ("condition = (0.5, 100) has type tuple: expected a "
                              "FlightCondition")


def test_renamed_keeps_the_kind_and_the_reason():
    err = InputTypeError("mach", "x", "a real number", "why").renamed("--mach")
    assert type(err) is InputTypeError
    assert str(err) == "--mach = 'x' has type str: expected a real number (why)"
    err = InputError("mach", 2.0, "mach <= 0.85").renamed("--mach", "--mach <= 0.85")
    assert type(err) is InputError and str(err) == ("--mach = 2.0 is out of range: allowed "
                                                     "--mach <= 0.85")


def test_cli_type_errors_name_the_option_and_the_type(run_cli, tmp_path):
    w = tmp_path / "w.toml"
    w.write_text('[data]\nchord = "0.5"\n')
    status, out, err = run_cli("flutter", "boundary", "--mach", "0.5", "--wing", str(w))
    assert status == 2 and out == ""
    assert err == (f"gncbench: error: {w} [data] chord = '0.5' has type str: expected a "
                   "number\n")
