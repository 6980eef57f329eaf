"""FCL read/write (round trip, errors with line and column), MATLAB .fis export."""

from __future__ import annotations

from importlib import resources

import numpy as np
import pytest
from fuzzy_reference_impl import random_spec, to_system
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import InputError
from gncbench.flutter.controllers.fuzzy.rules import table1_system
from gncbench.fuzzy import (
    FCLError,
    FuzzySystem,
    Gaussian,
    InputVariable,
    OutputVariable,
    Rule,
    Triangular,
    parse_fcl,
    read_fcl,
    to_fcl,
    to_fis,
    write_fcl,
    write_fis,
)

GOOD = """\
FUNCTION_BLOCK tipper  (* comment *)
VAR_INPUT
    service : REAL;
    food : REAL;
END_VAR
VAR_OUTPUT
    tip : REAL;
END_VAR
FUZZIFY service
    TERM poor := (0, 1) (4, 0) ;
    TERM good := (1, 0) (4, 1) (6, 1) (9, 0);
    TERM excellent := (6, 0) (9, 1);
    RANGE := (0 .. 10);
END_FUZZIFY
FUZZIFY food
    TERM rancid := (0, 1) (1, 1) (3, 0) ;
    TERM delicious := (7, 0) (9, 1);
END_FUZZIFY
DEFUZZIFY tip
    TERM cheap := (0, 0) (5, 1) (10, 0);
    TERM average := (10, 0) (15, 1) (20, 0);
    TERM generous := (20, 0) (25, 1) (30, 0);
    METHOD : COG;
    DEFAULT := 0;
    RANGE := (0 .. 30);
END_DEFUZZIFY
RULEBLOCK No1
    AND : MIN;
    ACT : MIN;
    ACCU : BSUM;
    RULE 1 : IF service IS poor OR food IS rancid THEN tip IS cheap;
    RULE 2 : IF service IS good THEN tip IS average;
    // a jFuzzyLogic-style comment
    RULE 3 : IF service IS excellent AND food IS delicious THEN tip IS generous WITH 0.75;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def test_parse_tipper():
    fis = parse_fcl(GOOD)
    assert fis.name == "tipper"
    assert fis.accumulation == "bsum" and fis.or_op == "max"  # OR defaults to AND's dual
    assert [v.name for v in fis.inputs] == ["service", "food"]
    assert (fis.inputs[1].lo, fis.inputs[1].hi) == (0.0, 9.0)  # span of the points
    assert fis.rules[2].weight == 0.75
    # service 2 (poor 0.5, good 1/3), food 2 (rancid 0.5): cheap 0.5, average 1/3
    y = float(fis.evaluate({"service": 2.0, "food": 2.0})["tip"])
    g = np.linspace(0, 30, 300_001)
    f = np.minimum(1, np.minimum(0.5, np.interp(g, [0, 5, 10], [0, 1, 0]))
                   + np.minimum(1 / 3, np.interp(g, [10, 15, 20], [0, 1, 0], left=0, right=0)))
    assert y == pytest.approx(np.trapezoid(f * g, g) / np.trapezoid(f, g), abs=1e-8)


def test_example_data_file_parses_and_evaluates():
    path = resources.files("gncbench") / "data" / "fuzzy_example.fcl"
    fis = read_fcl(str(path))
    assert fis.name == "damping_gain"
    y = float(fis.evaluate({"e": 0.0, "de": 0.0})["gain"])
    assert y == pytest.approx(0.5 + 0.5 * 2 / 3, abs=1e-14)  # only rule 1: HIGH shoulder


def test_table1_round_trip(tmp_path):
    fis = table1_system()
    path = write_fcl(fis, tmp_path / "t1.fcl")
    back = read_fcl(path)
    assert back.rules == fis.rules
    assert (back.and_op, back.activation, back.accumulation) == ("min", "min", "bsum")
    x = np.random.default_rng(0).uniform(-1, 1, (50, 2)) * [0.04, 0.7]
    xs = {"x2hat": x[:, 0], "x4hat": x[:, 1]}
    np.testing.assert_array_equal(back.evaluate(xs)["kfuzz"], fis.evaluate(xs)["kfuzz"])


@given(seed=st.integers(0, 2**31 - 1))
@pytest.mark.slow
def test_random_round_trip_same_outputs(seed):
    rng = np.random.default_rng(seed)
    spec = random_spec(rng, method=str(rng.choice(["centroid", "bisector", "mom", "lm", "rm"])))
    fis = to_system(spec, default=float(rng.uniform(-1, 1)))
    back = parse_fcl(to_fcl(fis))
    assert to_fcl(back) == to_fcl(fis)
    x = rng.uniform(-2, 2, (10, len(fis.inputs)))
    xs = {v.name: x[:, i] for i, v in enumerate(fis.inputs)}
    np.testing.assert_array_equal(back.evaluate(xs)["y"], fis.evaluate(xs)["y"])


def test_gaussian_round_trip():
    v = InputVariable("x", -1, 1, (("N", Gaussian(-1, 0.5)), ("P", Gaussian(1, 0.5))))
    out = OutputVariable("y", -1, 1, (("N", Triangular(-2, -1, 0)), ("P", Gaussian(1, 0.3))))
    fis = FuzzySystem((v,), (out,), (Rule.conjunction({"x": "N"}, {"y": "N"}),
                                     Rule.conjunction({"x": "P"}, {"y": "P"})))
    back = parse_fcl(to_fcl(fis))
    assert back.inputs[0].terms == fis.inputs[0].terms
    assert float(back.evaluate({"x": 0.3})["y"]) == float(fis.evaluate({"x": 0.3})["y"])


def _err(text: str) -> FCLError:
    with pytest.raises(FCLError) as info:
        parse_fcl(text, source="t.fcl")
    return info.value


def _pos(text: str, needle: str, nth: int = 0) -> tuple[int, int]:
    k = -1
    for _ in range(nth + 1):
        k = text.index(needle, k + 1)
    line = text.count("\n", 0, k) + 1
    return line, k - (text.rfind("\n", 0, k) + 1) + 1


@pytest.mark.parametrize(
    ("old", "new", "needle", "fragment"),
    [
        ("tip IS average;", "tip IS averag;", "averag;", "unknown term 'averag'"),
        ("IF service IS good", "IF servce IS good", "servce", "unknown input variable"),
        ("THEN tip IS cheap", "THEN tips IS cheap", "tips", "unknown output variable"),
        ("food IS delicious THEN", "food IS tasty THEN", "tasty", "unknown term 'tasty'"),
        ("(4, 1) (6, 1)", "(4, 1) (3, 1)", "(4, 1) (3, 1)", "non-decreasing"),
        ("METHOD : COG;", "METHOD : COG", "DEFAULT", "expected ';'"),
        ("ACCU : BSUM;", "ACCU : BIGSUM;", "BIGSUM", "unknown ACCU operator"),
        ("METHOD : COG;", "METHOD : COGS;", "COGS", "COGS"),
        ("DEFAULT := 0;", "DEFAULT := NC;", "NC;", "NC is not supported"),
        ("RANGE := (0 .. 30);", "RANGE := (30 .. 0);", "30 .. 0", "lo < hi"),
        ("WITH 0.75", "WITH 1.5", "1.5", "weight"),
        ("RULE 2 :", "RULE 1 :", "1 : IF service IS good", "defined twice"),
        ("tip : REAL;", "tip : INT;", "INT", "expected REAL"),
        ("TERM cheap := (0, 0)", "TERM cheap := 3", "3 (5", "singleton"),
        ("(* comment *)", "(* comment", "(* comment", "unterminated comment"),
        ("    TERM rancid", "    TERM @rancid", "@", "unexpected character"),
    ],
)
def test_errors_have_line_and_column(old, new, needle, fragment):
    assert old in GOOD
    text = GOOD.replace(old, new, 1)
    e = _err(text)
    assert fragment in e.message
    if needle == "1 : IF service IS good":
        line, col = _pos(text, needle)
    elif needle == "(4, 1) (3, 1)":
        line, col = _pos(text, "(1, 0) (4, 1)")  # reported at the term's first point
    else:
        line, col = _pos(text, needle)
    assert (e.line, e.col) == (line, col), (str(e), line, col)
    assert str(e).startswith(f"t.fcl:{line}:{col}: ")
    assert isinstance(e, InputError)


def test_structural_errors():
    assert "missing END_FUNCTION_BLOCK" in _err(GOOD.replace("END_FUNCTION_BLOCK", "")).message
    block = ("FUZZIFY food\n    TERM rancid := (0, 1) (1, 1) (3, 0) ;\n"
             "    TERM delicious := (7, 0) (9, 1);\nEND_FUZZIFY\n")
    assert block in GOOD
    e = _err(GOOD.replace(block, ""))
    assert "no FUZZIFY block for 'food' before the RULEBLOCK" in e.message
    e = _err(GOOD.replace("FUZZIFY food", "FUZZIFY food2"))
    assert "not a VAR_INPUT" in e.message
    e = _err(GOOD + "FUNCTION_BLOCK again\nEND_FUNCTION_BLOCK\n")
    assert "one function block" in e.message
    e = _err(GOOD.replace("END_RULEBLOCK", "END_RULEBLOCK\nRULEBLOCK two\nRULE 1 : IF food IS "
                          "rancid THEN tip IS cheap;\nEND_RULEBLOCK"))
    assert "only one RULEBLOCK" in e.message
    with pytest.raises(InputError, match="readable"):
        read_fcl("/nonexistent/x.fcl")
    # blocks out of order: the rule block must follow the (de)fuzzification blocks
    start, end = GOOD.index("RULEBLOCK"), GOOD.index("END_RULEBLOCK") + len("END_RULEBLOCK\n")
    moved = GOOD[:start] + GOOD[end:]
    moved = moved.replace("FUZZIFY service", GOOD[start:end] + "FUZZIFY service", 1)
    e = _err(moved)
    assert "no FUZZIFY block for 'service' before the RULEBLOCK" in e.message
    assert e.line == moved[:moved.index("service IS poor")].count("\n") + 1


def test_points_out_of_order_in_api():
    from gncbench.fuzzy import PiecewiseLinear, Trapezoidal
    with pytest.raises(InputError, match="non-decreasing"):
        Triangular(0.0, 2.0, 1.0)
    with pytest.raises(InputError, match="non-decreasing"):
        Trapezoidal(0.0, 1.0, 3.0, 2.0)
    with pytest.raises(InputError, match="non-decreasing"):
        PiecewiseLinear(((0.0, 0.0), (2.0, 1.0), (1.0, 0.0)))
    with pytest.raises(InputError, match="mu"):
        PiecewiseLinear(((0.0, 0.0), (1.0, 1.5)))
    with pytest.raises(InputError, match="sigma"):
        Gaussian(0.0, 0.0)
    with pytest.raises(InputError, match="finite"):
        Triangular(0.0, float("nan"), 1.0)


@given(pts=st.lists(st.floats(-10, 10), min_size=3, max_size=3))
def test_triangle_validation_property(pts):
    a, b, c = pts
    if a <= b <= c:
        f = Triangular(a, b, c)
        x = np.linspace(-11, 11, 101)
        m = f(x)
        assert np.all((m >= 0) & (m <= 1))
    else:
        with pytest.raises(InputError):
            Triangular(a, b, c)


def test_a_segment_of_subnormal_width_keeps_its_membership_in_range():
    """``np.interp`` forms the slope first, which overflows to inf on a segment narrower than
    1/DBL_MAX (found by the property test above): there the membership is the kernel's
    formula, (x - a) / (b - a) on the rising edge."""
    a, b = -2.2250738585e-313, 2.225073858507203e-309
    f = Triangular(a, b, 1.0)
    assert float(f(0.0)) == pytest.approx((0.0 - a) / (b - a), rel=1e-12)  # 1.0e-4
    m = f(np.linspace(-11, 11, 101))
    assert np.all((m >= 0) & (m <= 1))
    assert np.isnan(f(np.nan))


def test_membership_values():
    from gncbench.fuzzy import PiecewiseLinear, Trapezoidal
    assert float(Triangular(0, 1, 3)(2.0)) == 0.5
    assert float(Triangular(0, 0, 1)(0.0)) == 1.0  # vertical edge: the larger value
    assert float(Trapezoidal(0, 1, 2, 4)(3.0)) == 0.5
    shoulder = PiecewiseLinear(((1.0, 1.0), (2.0, 0.0)))
    np.testing.assert_allclose(shoulder([-5.0, 1.5, 9.0]), [1.0, 0.5, 0.0])
    assert float(Gaussian(1.0, 2.0)(3.0)) == pytest.approx(np.exp(-0.5), abs=1e-15)


def test_fis_export(tmp_path):
    text = to_fis(table1_system())
    assert "AggMethod='sum'" in text and "UNBOUNDED" in text
    assert "NumRules=25" in text and "DefuzzMethod='centroid'" in text
    assert "MF3='Z':'trimf'," in text
    lines = text.split("[Rules]\n")[1].strip().splitlines()
    assert len(lines) == 25
    # rule (x2 N, x4 P) -> VS, the first rule of table1_system
    assert lines[0] == "1 5, 1 (1.0) : 1"
    p = write_fis(table1_system(), tmp_path / "t.fis")
    assert p.read_text() == text
    fis = parse_fcl(GOOD)
    with pytest.raises(InputError, match="point-list"):
        to_fis(fis)  # 'rancid' (0,1)(1,1)(3,0) is not a .fis shape
    bad = FuzzySystem(fis.inputs, fis.outputs, fis.rules, and_op="bdif")
    with pytest.raises(InputError, match="and_op"):
        to_fis(bad)


def test_policy_is_a_reader_option():
    strict = parse_fcl(GOOD, out_of_range="error")
    assert strict.out_of_range == "error" and parse_fcl(GOOD).out_of_range == "clip"
    with pytest.raises(InputError, match="service"):
        strict.evaluate({"service": 11.0, "food": 2.0})
    with pytest.raises(InputError, match="out_of_range"):
        parse_fcl(GOOD, out_of_range="wrap")
