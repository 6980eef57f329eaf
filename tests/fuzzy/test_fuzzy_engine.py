"""The Mamdani engine against an independent brute-force reference, simpful and scikit-fuzzy,
plus invariants (hypothesis) and the input policy."""

from __future__ import annotations

import math
import threading
import zlib

import numpy as np
import pytest
from fuzzy_reference_impl import random_spec, reference, to_system, trap
from hypothesis import given
from hypothesis import strategies as st

from gncbench.errors import InputError
from gncbench.flutter.controllers.fuzzy.rules import Table1Parameters, table1_system
from gncbench.fuzzy import (
    FuzzySystem,
    Gaussian,
    InputVariable,
    OutputVariable,
    Rule,
    Trapezoidal,
    Triangular,
)
from gncbench.fuzzy import _kernel as kernel

# Tolerances, relative to the output range: the reference integrates a 100 001-point grid with
# the trapezoidal rule (error O(h^2) ~ 1e-10 for centroid and bisector); the grid locates maxima
# to within about two grid steps h = 1e-5 of the range (the mean of a sampled plateau moves by up
# to ~2h; checked: these differences shrink 100-fold on a 100x finer grid).
TOL_INTEGRAL = 1e-7
TOL_MAXIMUM = 5e-5


def _inputs(spec, rng, n):
    return np.column_stack([rng.uniform(lo - 0.2, hi + 0.2, n) for lo, hi, _ in spec["inputs"]])


@pytest.mark.slow
@pytest.mark.parametrize("accumulation", ["max", "bsum", "sum", "nsum"])
@pytest.mark.parametrize("activation", ["min", "prod"])
@pytest.mark.parametrize("method", ["centroid", "bisector", "mom", "lm", "rm"])
def test_random_systems_match_brute_force(accumulation, activation, method):
    rng = np.random.default_rng(zlib.crc32(f"{accumulation}{activation}{method}".encode()))
    for _ in range(6):
        spec = random_spec(rng, accumulation=accumulation, activation=activation, method=method)
        fis = to_system(spec, default=-99.0)
        x = _inputs(spec, rng, 8)
        got = fis.evaluate({f"x{i}": x[:, i] for i in range(x.shape[1])})["y"]
        lo, hi, _ = spec["output"]
        tol = (TOL_INTEGRAL if method in ("centroid", "bisector") else TOL_MAXIMUM) * (hi - lo)
        for k in range(len(x)):
            ref = reference(spec, x[k])
            if math.isnan(ref):
                assert got[k] == -99.0
            else:
                assert abs(got[k] - ref) <= tol, (spec, x[k], got[k], ref)


@pytest.mark.parametrize("accumulation", ["max", "bsum", "sum"])
@pytest.mark.parametrize("method", ["centroid", "bisector", "mom", "lm", "rm"])
def test_kernel_equals_numpy_path(accumulation, method):
    rng = np.random.default_rng(7)
    n = 400
    for _ in range(3):
        spec = random_spec(rng, accumulation=accumulation, method=method, disjunctions=True)
        fis = to_system(spec, default=0.123)
        cs = fis.compile()
        x = _inputs(spec, rng, n)
        a = fis.evaluate({f"x{i}": x[:, i] for i in range(x.shape[1])})["y"]
        b = cs.batch(x)[:, 0]
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
        raw = np.empty((n, 1))
        kernel.eval_batch(np.ascontiguousarray(x), cs.idata, cs.fdata, raw)  # always the kernel
        np.testing.assert_allclose(raw[:, 0], a, rtol=0, atol=1e-12)
        np.testing.assert_allclose(cs(*x[0])[0], a[0], rtol=0, atol=1e-12)


@pytest.mark.slow
def test_kernel_pure_python_equals_compiled(subprocess_env):
    """The kernel's Python semantics (``NUMBA_DISABLE_JIT``) give the compiled numbers."""
    import json
    import subprocess
    import sys

    code = (
        "import json, numpy as np\n"
        "from gncbench.flutter.controllers.fuzzy.rules import table1_compiled\n"
        "x = np.random.default_rng(3).uniform(-1, 1, (20, 2)) * [0.04, 0.8]\n"
        "print(json.dumps(table1_compiled().batch(x)[:, 0].tolist()))\n"
    )
    env = dict(subprocess_env, NUMBA_DISABLE_JIT="1")
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True, timeout=120)
    pure = np.array(json.loads(res.stdout))
    x = np.random.default_rng(3).uniform(-1, 1, (20, 2)) * [0.04, 0.8]
    np.testing.assert_allclose(pure, table1_system().compile().batch(x)[:, 0], rtol=0, atol=1e-14)


def _simpful_table1(p: Table1Parameters):
    import simpful  # in the test extra
    fs = simpful.FuzzySystem(show_banner=False)
    names = ("N", "NS", "Z", "PS", "P")
    for var, s, lg, mx in (("x2hat", p.x2_small, p.x2_large, p.x2_max),
                           ("x4hat", p.x4_small, p.x4_large, p.x4_max)):
        sets = [
            simpful.TrapezoidFuzzySet(-3 * mx, -2 * mx, -lg, -s, term="N"),
            simpful.TriangleFuzzySet(-lg, -s, 0.0, term="NS"),
            simpful.TriangleFuzzySet(-s, 0.0, s, term="Z"),
            simpful.TriangleFuzzySet(0.0, s, lg, term="PS"),
            simpful.TrapezoidFuzzySet(s, lg, 2 * mx, 3 * mx, term="P"),
        ]
        fs.add_linguistic_variable(var, simpful.LinguisticVariable(sets, universe_of_discourse=[
            -mx, mx]))
    k = p.k_centres
    feet = (2 * k[0] - k[1], *k, 2 * k[4] - k[3])
    out = [simpful.TriangleFuzzySet(feet[i], feet[i + 1], feet[i + 2], term=t)
           for i, t in enumerate(("VS", "S", "M", "L", "XL"))]
    fs.add_linguistic_variable("kfuzz", simpful.LinguisticVariable(
        out, universe_of_discourse=[k[0], k[4]]))
    table = {"P": "VS S M S VS", "PS": "VS M L M VS", "Z": "M L XL L M",
             "NS": "VS M L M VS", "N": "VS S M S VS"}
    rules = [f"IF (x2hat IS {a}) AND (x4hat IS {b}) THEN (kfuzz IS {t})"
             for b, row in table.items() for a, t in zip(names, row.split(), strict=True)]
    fs.add_rules(rules)
    return fs


@pytest.mark.slow
def test_table1_against_simpful_bounded_sum():
    """simpful with a bounded-sum aggregation samples the universe (Riemann sum, error O(h))."""
    p = Table1Parameters()
    fs = _simpful_table1(p)
    fis = table1_system(p)
    sub = 4001
    h = (p.k_centres[-1] - p.k_centres[0]) / (sub - 1)
    rng = np.random.default_rng(11)
    x = rng.uniform(-1, 1, (12, 2)) * [p.x2_large * 1.2, p.x4_large * 1.2]
    ours = fis.evaluate({"x2hat": x[:, 0], "x4hat": x[:, 1]})["kfuzz"]
    for k in range(len(x)):
        fs.set_variable("x2hat", float(x[k, 0]))
        fs.set_variable("x4hat", float(x[k, 1]))
        ref = fs.Mamdani_inference(["kfuzz"], subdivisions=sub,
                                   aggregation_function=lambda v: min(1.0, sum(v)))["kfuzz"]
        assert abs(ours[k] - ref) <= 2 * h, (x[k], ours[k], ref)


@pytest.mark.slow
def test_table1_against_scikit_fuzzy_max():
    """scikit-fuzzy (max aggregation only) on a 20 001-point universe; error O(h^2)."""
    import skfuzzy as fuzz  # in the test extra
    p = Table1Parameters()
    fis = table1_system(p)
    fis_max = FuzzySystem(fis.inputs, fis.outputs, fis.rules, accumulation="max")
    k = p.k_centres
    y = np.linspace(k[0], k[4], 20001)
    feet = (2 * k[0] - k[1], *k, 2 * k[4] - k[3])
    out = [fuzz.trimf(y, [feet[i], feet[i + 1], feet[i + 2]]) for i in range(5)]
    rng = np.random.default_rng(5)
    x = rng.uniform(-1, 1, (20, 2)) * [p.x2_large * 1.2, p.x4_large * 1.2]
    ours = fis_max.evaluate({"x2hat": x[:, 0], "x4hat": x[:, 1]})["kfuzz"]
    fire = fis.firing({"x2hat": x[:, 0], "x4hat": x[:, 1]})
    terms = ("VS", "S", "M", "L", "XL")
    for n in range(len(x)):
        agg = np.zeros_like(y)
        for r, rule in enumerate(fis.rules):
            agg = np.fmax(agg, np.fmin(fire[n, r], out[terms.index(rule.consequents[0][1])]))
        ref = fuzz.defuzz(y, agg, "centroid")
        assert abs(ours[n] - ref) <= 1e-6, (x[n], ours[n], ref)


def test_table1_firing_independent():
    """Table 1 degrees of fulfilment from the trapezoid formula (independent of the engine)."""
    p = Table1Parameters()
    fis = table1_system(p)
    x2, x4 = 0.3 * p.x2_small, -1.4 * p.x4_small
    big = 10.0
    def mfs(x, s, lg):
        return {"N": float(trap(x, -big, -big + 1e-9, -lg, -s)),
                "NS": float(trap(x, -lg, -s, -s, 0)),
                "Z": float(trap(x, -s, 0, 0, s)), "PS": float(trap(x, 0, s, s, lg)),
                "P": float(trap(x, s, lg, big - 1e-9, big))}
    m2, m4 = mfs(x2, p.x2_small, p.x2_large), mfs(x4, p.x4_small, p.x4_large)
    fire = fis.firing({"x2hat": x2, "x4hat": x4})
    for r, rule in enumerate(fis.rules):
        a, b = rule.antecedent.items
        assert fire[r] == pytest.approx(min(m2[a.term], m4[b.term]), abs=1e-12)


def test_table1_known_values():
    p = Table1Parameters()
    fis = table1_system(p)
    # at the origin only Z,Z -> XL fires (weight 1): half a triangle on [0.75, 1]
    assert fis.evaluate({"x2hat": 0.0, "x4hat": 0.0})["kfuzz"] == pytest.approx(0.75 + 0.25 * 2 / 3,
                                                                                abs=1e-14)
    # far corner: only N,N -> VS: half triangle on [0, 0.25], centroid 0.25/3
    y = fis.evaluate({"x2hat": -p.x2_max, "x4hat": -p.x4_max})["kfuzz"]
    assert y == pytest.approx(0.25 / 3, abs=1e-14)
    # x2 at the NS/Z crossing (both 0.5), x4 = 0: rules (NS,Z)->L and (Z,Z)->XL at 0.5 each.
    # Bounded sum of L and XL clipped at 0.5: plateau 0.5 on [0.625, 1]; rising 0.5..0.625.
    y = fis.evaluate({"x2hat": -0.5 * p.x2_small, "x4hat": 0.0})["kfuzz"]
    # area/moment by hand: triangle L clipped (0.5 up to 0.875) + XL clipped; closed form:
    g = np.linspace(0, 1, 2_000_001)
    f = np.minimum(1, np.minimum(0.5, trap(g, 0.5, 0.75, 0.75, 1.0))
                   + np.minimum(0.5, trap(g, 0.75, 1.0, 1.0, 1.25)))
    ref = np.trapezoid(f * g, g) / np.trapezoid(f, g)
    assert y == pytest.approx(ref, abs=1e-10)


@pytest.mark.slow
def test_bounded_sum_cap_creates_breakpoints():
    """Two overlapping output sets whose sum exceeds 1: the cap at 1 is integrated exactly."""
    v = InputVariable("x", 0, 1, (("A", Triangular(-1, 0, 2)), ("B", Triangular(-1, 1, 2))))
    out = OutputVariable("y", 0, 1, (("L", Triangular(-0.2, 0.3, 0.8)),
                                     ("H", Triangular(0.1, 0.6, 1.1))))
    fis = FuzzySystem((v,), (out,), (Rule.conjunction({"x": "A"}, {"y": "L"}),
                                     Rule.conjunction({"x": "B"}, {"y": "H"})),
                      accumulation="bsum")
    x = 0.45
    wa, wb = 1 - x / 2, (x + 1) / 2
    g = np.linspace(0, 1, 4_000_001)
    f = np.minimum(1, np.minimum(wa, trap(g, -0.2, 0.3, 0.3, 0.8))
                   + np.minimum(wb, trap(g, 0.1, 0.6, 0.6, 1.1)))
    assert f.max() == 1.0  # the cap is active
    ref = np.trapezoid(f * g, g) / np.trapezoid(f, g)
    assert float(fis.evaluate({"x": x})["y"]) == pytest.approx(ref, abs=1e-11)
    assert float(fis.compile()(x)[0]) == pytest.approx(ref, abs=1e-11)


# ----------------------------------------------------------------- hypothesis properties
@given(seed=st.integers(0, 2**31 - 1), u=st.lists(st.floats(-1.5, 1.5), min_size=3,
                                                   max_size=3))
def test_output_inside_output_range(seed, u):
    spec = random_spec(np.random.default_rng(seed))
    fis = to_system(spec, default=spec["output"][0])
    x = {f"x{i}": u[i] * 2 for i in range(len(spec["inputs"]))}
    y = float(fis.evaluate(x)["y"])
    lo, hi, _ = spec["output"]
    assert lo - 1e-12 <= y <= hi + 1e-12


@given(seed=st.integers(0, 2**31 - 1), a=st.floats(-1, 1), b=st.floats(-1, 1))
def test_swap_symmetric_rule_base_gives_symmetric_output(seed, a, b):
    """Identical input variables and rules R(s, t) = R(t, s): f(a, b) = f(b, a)."""
    rng = np.random.default_rng(seed)
    spec = random_spec(rng, n_in=1)
    lo, hi, terms = spec["inputs"][0]
    nt, no = len(terms), len(spec["output"][2])
    table = rng.integers(0, no, (nt, nt))
    table = np.triu(table) + np.triu(table, 1).T
    sys1 = to_system(spec)
    var = sys1.inputs[0]
    v0 = InputVariable("x0", var.lo, var.hi, var.terms)
    v1 = InputVariable("x1", var.lo, var.hi, var.terms)
    rules = tuple(Rule.conjunction({"x0": f"T{i}", "x1": f"T{j}"}, {"y": f"T{table[i, j]}"})
                  for i in range(nt) for j in range(nt))
    o = sys1.outputs[0]
    out = OutputVariable("y", o.lo, o.hi, o.terms, default=0.0)
    fis = FuzzySystem((v0, v1), (out,), rules, accumulation=spec["accumulation"],
                      activation=spec["activation"])
    pa, pb = lo + (a + 1) / 2 * (hi - lo), lo + (b + 1) / 2 * (hi - lo)
    y = fis.evaluate({"x0": np.array([pa, pb]), "x1": np.array([pb, pa])})["y"]
    assert y[0] == pytest.approx(y[1], abs=1e-12)


@given(seed=st.integers(0, 2**31 - 1), perm_seed=st.integers(0, 2**31 - 1))
def test_permuting_rules_changes_nothing(seed, perm_seed):
    spec = random_spec(np.random.default_rng(seed))
    fis = to_system(spec, default=0.0)
    perm = np.random.default_rng(perm_seed).permutation(len(fis.rules))
    fis2 = FuzzySystem(fis.inputs, fis.outputs, tuple(fis.rules[k] for k in perm),
                       and_op=fis.and_op, or_op=fis.or_op, activation=fis.activation,
                       accumulation=fis.accumulation)
    x = _inputs(spec, np.random.default_rng(seed + 1), 16)
    xs = {f"x{i}": x[:, i] for i in range(x.shape[1])}
    np.testing.assert_allclose(fis2.evaluate(xs)["y"], fis.evaluate(xs)["y"], rtol=0, atol=1e-12)


# ----------------------------------------------------------------- sampled mode
def test_sampled_mode_error_is_second_order():
    """Sampled mode on a piecewise-linear system: error ~ C h^2 (C stated in docs/fuzzy.md)."""
    fis = table1_system()
    rng = np.random.default_rng(2)
    x = rng.uniform(-1, 1, (200, 2)) * [0.012, 0.2]
    xs = {"x2hat": x[:, 0], "x4hat": x[:, 1]}
    exact = fis.evaluate(xs)["kfuzz"]
    errs = []
    for n in (101, 201, 401, 801):
        f = FuzzySystem(fis.inputs, fis.outputs, fis.rules, accumulation="bsum", samples=n)
        errs.append(np.abs(f.evaluate(xs, sampled=True)["kfuzz"] - exact).max())
    errs = np.array(errs)
    h = 1.0 / (np.array([101, 201, 401, 801]) - 1)
    # measured: err / h^2 = 2.2 .. 2.4 on this range-1 system (docs/fuzzy.md states 2.5)
    assert np.all(errs <= 2.5 * h**2)
    assert errs[-1] < errs[0] / 8  # at least second order over three halvings (expect 64)


@pytest.mark.slow
def test_gaussian_output_sampled_converges():
    v = InputVariable("x", -1, 1, (("N", Gaussian(-1, 0.6)), ("P", Gaussian(1, 0.6))))
    out = OutputVariable("y", -2, 2, (("N", Gaussian(-1, 0.5)), ("P", Gaussian(1, 0.5))))
    rules = (Rule.conjunction({"x": "N"}, {"y": "N"}), Rule.conjunction({"x": "P"}, {"y": "P"}))
    fine = FuzzySystem((v,), (out,), rules, accumulation="bsum", samples=400_001)
    coarse = FuzzySystem((v,), (out,), rules, accumulation="bsum")
    x = np.linspace(-1, 1, 9)
    y_f = fine.evaluate({"x": x})["y"]
    y_c = coarse.evaluate({"x": x})["y"]
    h = 4.0 / (coarse.samples - 1)
    err = np.abs(y_c - y_f).max()
    assert err <= 2.5 * h**2 / 4, err  # the bound of docs/fuzzy.md, range 4
    np.testing.assert_allclose(y_f[::-1], -y_f, atol=1e-12)  # odd symmetry
    with pytest.raises(InputError, match="sampled"):
        coarse.evaluate({"x": 0.0}, sampled=False)
    with pytest.raises(InputError, match="piecewise-linear output"):
        coarse.compile()


# ----------------------------------------------------------------- bad input and policy
def test_nan_input_is_an_error_everywhere():
    fis = table1_system()
    cs = fis.compile()
    with pytest.raises(InputError, match="x2hat"):
        fis.evaluate({"x2hat": [0.0, math.nan], "x4hat": 0.0})
    with pytest.raises(InputError, match="x4hat"):
        cs.eval2(0.0, math.nan)
    with pytest.raises(InputError):
        cs.batch([[0.0, 0.0], [math.nan, 0.0]])
    out = np.empty(1)
    with pytest.raises(InputError, match="NaN"):  # the raw kernel too, never a number
        kernel.eval_point(np.array([math.nan, 0.0]), cs.idata, cs.fdata, out)


@pytest.mark.slow
def test_out_of_range_policy_clip_and_error():
    p = Table1Parameters()
    clip = table1_system(p)
    strict = table1_system(p, out_of_range="error")
    far = 5 * p.x2_max
    assert clip.evaluate({"x2hat": far, "x4hat": 0.0})["kfuzz"] == \
        clip.evaluate({"x2hat": p.x2_max, "x4hat": 0.0})["kfuzz"]
    assert clip.compile().eval2(far, 0.0) == pytest.approx(
        float(clip.evaluate({"x2hat": p.x2_max, "x4hat": 0.0})["kfuzz"]), abs=1e-14)
    with pytest.raises(InputError, match="x2hat"):
        strict.evaluate({"x2hat": far, "x4hat": 0.0})
    with pytest.raises(InputError, match="x2hat"):
        strict.compile().eval2(far, 0.0)
    with pytest.raises(InputError):
        kernel.eval_point(np.array([far, 0.0]), strict.compile().idata, strict.compile().fdata,
                          np.empty(1))
    assert float(strict.evaluate({"x2hat": p.x2_max, "x4hat": 0.0})["kfuzz"]) > 0


def test_no_rule_fires():
    v = InputVariable("x", 0, 2, (("A", Triangular(0, 0.5, 1)),))
    out = OutputVariable("y", 0, 1, (("L", Triangular(0, 0.5, 1)),))
    r = (Rule.conjunction({"x": "A"}, {"y": "L"}),)
    with pytest.raises(InputError, match="DEFAULT"):
        FuzzySystem((v,), (out,), r).evaluate({"x": 1.5})
    with pytest.raises(InputError, match="y has no DEFAULT"):
        FuzzySystem((v,), (out,), r).compile()(1.5)
    out_d = OutputVariable("y", 0, 1, out.terms, default=0.25)
    fis = FuzzySystem((v,), (out_d,), r)
    assert float(fis.evaluate({"x": 1.5})["y"]) == 0.25
    assert fis.compile()(1.5)[0] == 0.25


def test_construction_errors():
    v = InputVariable("x", 0, 1, (("A", Triangular(0, 0.5, 1)),))
    out = OutputVariable("y", 0, 1, (("L", Triangular(0, 0.5, 1)),))
    with pytest.raises(InputError, match="term of x"):
        FuzzySystem((v,), (out,), (Rule.conjunction({"x": "B"}, {"y": "L"}),))
    with pytest.raises(InputError, match="input variable"):
        FuzzySystem((v,), (out,), (Rule.conjunction({"z": "A"}, {"y": "L"}),))
    with pytest.raises(InputError, match="term of y"):
        FuzzySystem((v,), (out,), (Rule.conjunction({"x": "A"}, {"y": "Q"}),))
    with pytest.raises(InputError, match="accumulation"):
        FuzzySystem((v,), (out,), (Rule.conjunction({"x": "A"}, {"y": "L"}),),
                    accumulation="bounded")
    with pytest.raises(InputError, match="weight"):
        Rule.conjunction({"x": "A"}, {"y": "L"}, weight=1.5)
    with pytest.raises(InputError, match="range"):
        InputVariable("x", 1, 0, v.terms)
    fis = FuzzySystem((v,), (out,), (Rule.conjunction({"x": "A"}, {"y": "L"}),))
    with pytest.raises(InputError, match="missing"):
        fis.evaluate({})
    with pytest.raises(InputError, match="input variables"):
        fis.evaluate({"x": 0.5, "q": 1.0})


def test_batch_shapes_broadcast():
    fis = table1_system()
    y = fis.evaluate({"x2hat": np.zeros((3, 4)), "x4hat": 0.01})["kfuzz"]
    assert y.shape == (3, 4)
    cs = fis.compile()
    with pytest.raises(InputError, match="shape"):
        cs.batch(np.zeros((3, 3)))


@pytest.mark.slow
def test_threaded_batch_equals_serial_bit_for_bit():
    cs = table1_system().compile()
    lo = np.array([v.lo for v in cs.system.inputs])
    hi = np.array([v.hi for v in cs.system.inputs])
    x = lo + (hi - lo) * np.random.default_rng(7).random((60_001, 2))
    serial = cs.batch(x, workers=1)
    for workers in (2, 3, None):
        assert np.array_equal(cs.batch(x, workers=workers), serial)
    # and the rows agree with the exact Python engine
    ref = cs.system.evaluate({"x2hat": x[:500, 0], "x4hat": x[:500, 1]})["kfuzz"]
    np.testing.assert_allclose(serial[:500, 0], ref, rtol=0, atol=1e-12)
    for bad in (0, 257, 1.5):
        with pytest.raises(InputError, match="workers"):
            cs.batch(x[:3], workers=bad)


def test_batch_really_runs_in_threads_and_reports_their_errors(monkeypatch):
    from gncbench.fuzzy import compiled

    cs = table1_system().compile()
    seen = set()
    real = kernel.eval_batch
    barrier = threading.Barrier(3, timeout=10)  # passes only if three chunks run at once

    def spy(xs, idata, fdata, out):
        seen.add(threading.get_ident())
        barrier.wait()
        real(xs, idata, fdata, out)

    monkeypatch.setattr(compiled._kernel, "eval_batch", spy)
    cs.batch(np.zeros((10, 2)), workers=3)
    assert len(seen) == 3
    monkeypatch.setattr(compiled._kernel, "eval_batch", real)
    # an error inside a worker thread reaches the caller (no rule fires: the output is undefined)
    fis = FuzzySystem((InputVariable("a", 0, 1, (("L", Triangular(0, 0.1, 0.2)),)),),
                      (OutputVariable("y", 0, 1, (("A", Triangular(0, 0.5, 1)),)),),
                      (Rule.conjunction({"a": "L"}, {"y": "A"}),))
    with pytest.raises(InputError):
        fis.compile().batch(np.full((4, 1), 0.9), workers=2)


def test_two_input_fast_path_on_a_two_output_system():
    """``eval_point2`` keeps a slot per output (no write past its workspace)."""
    v = [InputVariable(n, -1, 1, (("N", Triangular(-2, -1, 1)), ("P", Triangular(-1, 1, 2))))
         for n in ("a", "b")]
    outs = tuple(OutputVariable(n, 0, 1, (("L", Triangular(-1, 0, 1)),
                                          ("H", Triangular(0, 1, 2)))) for n in ("y", "z"))
    rules = (Rule.conjunction({"a": "P"}, {"y": "H", "z": "L"}),
             Rule.conjunction({"b": "N"}, {"y": "L", "z": "H"}))
    cs = FuzzySystem(tuple(v), outs, rules).compile()
    for a, b in ((0.3, -0.2), (-0.9, 0.8), (1.0, -1.0)):
        assert cs.eval2(a, b) == pytest.approx(cs(a, b)[0], abs=1e-14)
        fws, iws = kernel.make_workspace(cs.idata)
        fws[:] = 7.0
        assert kernel.eval_point2_ws(a, b, cs.idata, cs.fdata, fws, iws) == pytest.approx(
            cs(a, b)[0], abs=1e-14)


def test_parameter_vector_round_trip():
    p = Table1Parameters(x2_small=0.01, x2_large=0.02, x2_max=0.05)
    assert Table1Parameters.from_vector(p.to_vector()) == p


def test_kernel_gaussian_inputs_and_or_not():
    v = InputVariable("x", -1, 1, (("N", Gaussian(-1, 0.6)), ("P", Gaussian(1, 0.6))))
    w = InputVariable("z", 0, 1, (("L", Triangular(-1, 0, 1)), ("H", Triangular(0, 1, 2))))
    out = OutputVariable("y", 0, 1, (("A", Triangular(-0.5, 0, 0.5)),
                                     ("B", Triangular(0.2, 0.6, 1.0)),
                                     ("C", Triangular(0.5, 1, 1.5))), method="bisector")
    from gncbench.fuzzy import Clause, Connective
    rules = (Rule(Connective("or", (Clause("x", "N"), Clause("z", "H", True))), (("y", "A"),)),
             Rule(Connective("and", (Clause("x", "P"), Clause("z", "L"))), (("y", "B"),), 0.7),
             Rule(Clause("z", "H"), (("y", "C"),)))
    for or_op in ("max", "bsum", "asum"):
        fis = FuzzySystem((v, w), (out,), rules, or_op=or_op, and_op="prod",
                          accumulation="bsum")
        x = np.random.default_rng(1).uniform([-1, 0], [1, 1], (50, 2))
        a = fis.evaluate({"x": x[:, 0], "z": x[:, 1]})["y"]
        np.testing.assert_allclose(fis.compile().batch(x)[:, 0], a, rtol=0, atol=1e-12)


def test_two_outputs_kernel_and_numpy_agree_with_single_output_systems():
    v = InputVariable("x", 0, 1, (("L", Triangular(-1, 0, 1)), ("H", Triangular(0, 1, 2))))
    y1 = OutputVariable("y1", 0, 1, (("A", Triangular(-1, 0, 1)), ("B", Triangular(0, 1, 2))))
    y2 = OutputVariable("y2", -1, 1, (("C", Triangular(-2, -1, 0.5)),
                                      ("D", Triangular(-0.5, 1, 2))), method="mom")
    both = FuzzySystem((v,), (y1, y2), (Rule.conjunction({"x": "L"}, {"y1": "A", "y2": "D"}),
                                        Rule.conjunction({"x": "H"}, {"y1": "B"}),
                                        Rule.conjunction({"x": "H"}, {"y2": "C"}, 0.5)),
                       accumulation="bsum")
    one = FuzzySystem((v,), (y1,), (Rule.conjunction({"x": "L"}, {"y1": "A"}),
                                    Rule.conjunction({"x": "H"}, {"y1": "B"})),
                      accumulation="bsum")
    two = FuzzySystem((v,), (y2,), (Rule.conjunction({"x": "L"}, {"y2": "D"}),
                                    Rule.conjunction({"x": "H"}, {"y2": "C"}, 0.5)),
                      accumulation="bsum")
    x = np.linspace(0, 1, 11)
    r = both.evaluate({"x": x})
    np.testing.assert_array_equal(r["y1"], one.evaluate({"x": x})["y1"])
    np.testing.assert_array_equal(r["y2"], two.evaluate({"x": x})["y2"])
    k = both.compile().batch(x[:, None])
    np.testing.assert_allclose(k, np.column_stack([r["y1"], r["y2"]]), rtol=0, atol=1e-12)


@pytest.mark.parametrize("accumulation", ["max", "bsum"])
@pytest.mark.slow
def test_vertical_edges_in_output_terms(accumulation):
    """Output terms with vertical edges (a == b) take the interior-evaluation path."""
    v = InputVariable("x", 0, 1, (("L", Triangular(-1, 0, 1)), ("H", Triangular(0, 1, 2))))
    out = OutputVariable("y", 0, 1, (("A", Triangular(0, 0, 0.6)), ("B", Triangular(0.3, 1, 1)),
                                     ("C", Trapezoidal(0.4, 0.4, 0.7, 0.7))), method="centroid")
    fis = FuzzySystem((v,), (out,), (Rule.conjunction({"x": "L"}, {"y": "A"}),
                                     Rule.conjunction({"x": "H"}, {"y": "B"}),
                                     Rule.conjunction({"x": "H"}, {"y": "C"}, 0.8)),
                      accumulation=accumulation)
    x = np.linspace(0, 1, 7)
    got = fis.evaluate({"x": x})["y"]
    np.testing.assert_allclose(fis.compile().batch(x[:, None])[:, 0], got, rtol=0, atol=1e-12)
    g = np.linspace(0, 1, 1_000_001)
    for k, xk in enumerate(x):
        wl, wh = 1 - xk, xk
        a = np.minimum(wl, np.where(g <= 0.6, 1 - g / 0.6, 0.0))
        b = np.minimum(wh, np.clip((g - 0.3) / 0.7, 0, 1))
        c = np.minimum(0.8 * wh, ((g >= 0.4) & (g <= 0.7)).astype(float))
        f = np.maximum(np.maximum(a, b), c) if accumulation == "max" else np.minimum(1, a + b + c)
        ref = np.trapezoid(f * g, g) / np.trapezoid(f, g)
        assert got[k] == pytest.approx(ref, abs=2e-6), (xk, got[k], ref)
