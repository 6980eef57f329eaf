"""Errors name the option or the TOML key and its file; ranges agree with their messages
(issue 16, item 15)."""

from __future__ import annotations

import pytest


def _one_line_exit_2(status: int, err: str) -> str:
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gncbench: error: "), err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize(("table", "line", "key", "allowed"), [
    ("data", "mass = true", "mass", "a number"),
    ("data", "mass = false", "mass", "a number"),
    ("data", 'chord = "0.5"', "chord", "a number"),
    ("aero", "n_lags = true", "n_lags", "an integer"),
    ("assumptions", "flap_span_end = 2.0", "flap_span_end", "flap_span_end <= 1"),
    ("data", "mass = -1.0", "mass", "> 0"),
])
def test_wing_file_errors_name_the_file_table_and_key(run_cli, tmp_path, table, line, key,
                                                      allowed):
    w = tmp_path / "my wing.toml"
    w.write_text(f"[{table}]\n{line}\n")
    status, out, err = run_cli("flutter", "boundary", "--mach", "0.5", "--wing", str(w))
    msg = _one_line_exit_2(status, err)
    assert f"{w} [{table}] {key} = " in msg and allowed in msg
    assert out == ""


def test_wing_mapping_refuses_bool_through_the_api():
    from gncbench.errors import InputError
    from gncbench.flutter.model.wing_file import wing_from_mapping

    with pytest.raises(InputError) as exc:
        wing_from_mapping({"data": {"mass": True}})
    assert exc.value.parameter == "wing file [data] mass"
    assert wing_from_mapping({"data": {"mass": 90}}).data.mass == 90.0  # an int is a number


@pytest.mark.parametrize(("argv", "named"), [
    (("--mesh", "1", "14"), "--mesh NC = 1"),
    (("--mesh", "12", "0"), "--mesh NS = 0"),
    (("--flap-span", "0.5", "2"), "--flap-span END = 2.0"),
    (("--flap-span", "-0.1", "0.5"), "--flap-span START = -0.1"),
])
def test_build_aero_errors_name_the_option(run_cli, tmp_path, argv, named):
    status, _out, err = run_cli("flutter", "build-aero", "--coarse", "--no-progress", "--out",
                               str(tmp_path / "t.npz"), *argv)
    msg = _one_line_exit_2(status, err)
    assert msg.startswith(f"gncbench: error: {named} is out of range"), msg
    for internal in ("n_chord", "n_span", "flap_span_start", "flap_span_end"):
        assert internal not in msg


_GAP_FCL = """FUNCTION_BLOCK gap
VAR_INPUT
    e : REAL;
END_VAR
VAR_OUTPUT
    u : REAL;
END_VAR
FUZZIFY e
    RANGE := (-1.0 .. 1.0);
    TERM low := (-1, 1) (-0.5, 0);
END_FUZZIFY
DEFUZZIFY u
    RANGE := (0.0 .. 1.0);
    TERM one := (0.5, 0) (1, 1);
    METHOD : COG;
END_DEFUZZIFY
RULEBLOCK r
    AND : MIN;
    RULE 1 : IF e IS low THEN u IS one;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def test_no_rule_fires_names_the_inputs_and_the_row(run_cli, tmp_path):
    fcl = tmp_path / "gap.fcl"
    fcl.write_text(_GAP_FCL)
    csv = tmp_path / "in.csv"
    csv.write_text("e\n-0.9\n0.5\n")
    status, out, err = run_cli("fuzzy", "eval", str(fcl), "--csv", str(csv))
    msg = _one_line_exit_2(status, err)
    assert "x = 'no rule fires'" not in msg
    assert f"{csv}:3" in msg and "e = 0.5" in msg and "no rule fires" in msg
    assert out == ""


@pytest.mark.slow
def test_compiled_system_names_the_inputs_where_no_rule_fires():
    import numpy as np

    from gncbench.errors import InputError
    from gncbench.fuzzy import compile_system, parse_fcl

    cs = compile_system(parse_fcl(_GAP_FCL))
    for call in (lambda: cs(0.5), lambda: cs.batch(np.array([[-0.9], [0.5]]), workers=1),
                 lambda: cs.batch(np.array([[-0.9], [0.5]]), workers=2)):
        with pytest.raises(InputError) as exc:
            call()
        assert exc.value.parameter == "inputs" and exc.value.value == {"e": 0.5}
        assert "no rule fires" not in str(exc.value.value)


@pytest.mark.parametrize("mach", ["0.01", "0", "0.9"])
def test_diagnostics_mach_range_is_the_boundary_range(run_cli, mach):
    from gncbench.flutter.model.conditions import MACH_MAX, MACH_MIN

    for cmd in ("diagnostics", "boundary"):
        status, _, err = run_cli("flutter", cmd, "--mach", mach)
        msg = _one_line_exit_2(status, err)
        assert f"allowed {MACH_MIN:g} <= --mach <= {MACH_MAX:g}" in msg, msg


# -- the ratio bound: the message says <= 1000, and 1000 is accepted


@pytest.mark.parametrize(("l0", "lf"), [("1e-6", "1e-3"), ("1e-3", "1e-6"), ("1", "1000"),
                                        ("0.3", "300"), ("7e-4", "0.7")])
def test_ratio_of_exactly_1000_is_accepted(run_cli, l0, lf):
    status, _, err = run_cli("tether", "law", "--l0", l0, "--lf", lf, "--orbits", "1",
                             "--json")
    assert status == 0, err


@pytest.mark.parametrize(("l0", "lf"), [("1e-6", "1.000001e-3"), ("1.000001e-3", "1e-6")])
def test_ratio_beyond_1000_is_refused_as_the_message_says(run_cli, l0, lf):
    status, _, err = run_cli("tether", "law", "--l0", l0, "--lf", lf)
    msg = _one_line_exit_2(status, err)
    assert "0.001 <= --lf/--l0 <= 1000" in msg


# -- robustness --out: the reason (errno text) and the path


def test_robustness_out_in_missing_folder_gives_the_reason(run_cli, tmp_path):
    target = tmp_path / "nowhere" / "r.json"
    status, _, err = run_cli("flutter", "robustness", "--out", str(target), "--samples", "1")
    msg = _one_line_exit_2(status, err)
    assert f"{tmp_path / 'nowhere'}: No such file or directory" in msg


def test_robustness_out_under_a_file_gives_the_reason(run_cli, tmp_path):
    (tmp_path / "f").write_text("x")
    status, _, err = run_cli("flutter", "robustness", "--out", str(tmp_path / "f" / "r.json"),
                             "--samples", "1")
    msg = _one_line_exit_2(status, err)
    assert f"{tmp_path / 'f'}: Not a directory" in msg


@pytest.mark.parametrize(("read_only", "reason"), [(True, "Read-only file system"),
                                                   (False, "Permission denied")])
def test_robustness_out_in_read_only_folder_gives_the_reason(run_cli, tmp_path, monkeypatch,
                                                             read_only, reason):
    # Root writes into a chmod 555 folder, so the refusal of access(2) is simulated; the
    # read-only mount is simulated by its statvfs flag.
    import os
    from types import SimpleNamespace

    import gncbench.cli.flutter_robustness as cli

    folder = tmp_path / "ro"
    folder.mkdir()
    real_access, real_statvfs = os.access, os.statvfs
    monkeypatch.setattr(cli.os, "access",
                        lambda p, m: False if str(p) == str(folder) else real_access(p, m))
    monkeypatch.setattr(cli.os, "statvfs", lambda p: SimpleNamespace(
        f_flag=os.ST_RDONLY if read_only else 0) if str(p) == str(folder) else real_statvfs(p))
    status, _, err = run_cli("flutter", "robustness", "--out", str(folder / "r.json"),
                             "--samples", "1")
    msg = _one_line_exit_2(status, err)
    assert f"{folder}: {reason}" in msg and "--out" in msg
