"""Symbolic derivations (sympy) of the note's Eqs. (1), (5), (6) and (8)-(10), checked
against the code and against the print.

The code's right-hand side, Jacobian, Hamiltonian and its gradient are compared with the
derivation at random points; the printed equations are compared too, and the two known
misprints (Eq. 8 p_l and Eq. 10b) are asserted to be misprints, so that the documentation of
them cannot go stale.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from gncbench.tether import dynamics, hamiltonian

q, p, l, pq, pp, pl, pt = sp.symbols("q p l p_q p_p p_l p_t", real=True)  # noqa: E741
qd, pd, ld, lam1, lam2 = sp.symbols("qd pd ld lambda1 lambda2", real=True)
STATE = (q, p, l, sp.Symbol("tstar"), pq, pp, pl)

pytestmark = pytest.mark.slow  # symbolic derivations: seconds each


@pytest.fixture(scope="module")
def derived():
    """H* and the canonical equations, derived by the note's procedure from (5)-(7)."""
    # Eq. (7): vakonomic Lagrangian, constraint (5) with p = q'
    lstar = (sp.Rational(1, 2) * (ld**2 / l + l * qd**2) + lam1 * (qd - p)
             + lam2 * (pd + (ld / l) * qd + 3 * l**2 * sp.sin(q) * sp.cos(q) + 2 * ld))
    # Eq. (8): momenta
    mom = {"pq": sp.diff(lstar, qd), "pp": sp.diff(lstar, pd), "pl": sp.diff(lstar, ld)}
    # invert the momenta for the multipliers and the control l', on the constraint q' = p
    sol = sp.solve([sp.Eq(pq, mom["pq"]), sp.Eq(pp, mom["pp"]), sp.Eq(pl, mom["pl"])],
                   [lam1, lam2, ld], dict=True)[0]
    sol = {k: sp.simplify(v.subs(qd, p)) for k, v in sol.items()}
    # Eq. (9): H* = p_q q' + p_p p' + p_l l' - L*, with q' = p; p' must drop out
    h = (pq * qd + pp * pd + pl * ld - lstar).subs(qd, p).subs(sol)
    h = sp.simplify(sp.expand(h))
    assert sp.diff(h, pd) == 0
    h_t = h + pt * l  # costate of t* with t*' = l (fixed-duration optimum)
    rhs = [sp.diff(h_t, pq), sp.diff(h_t, pp), sp.diff(h_t, pl), l,
           -sp.diff(h_t, q), -sp.diff(h_t, p), -sp.diff(h_t, l)]
    return {"mom": mom, "sol": sol, "H": h_t, "rhs": rhs}


def _random_points(n: int = 25, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    y = rng.uniform(-2.0, 2.0, size=(7, n))
    y[2] = rng.uniform(0.2, 12.0, size=n)  # l > 0
    return y


def _num(expr_list, y, p_t_val):
    f = sp.lambdify((*STATE, pt), expr_list, "numpy")
    out = f(*y, p_t_val)
    return np.array([np.broadcast_to(np.asarray(o, dtype=float), y.shape[1:]) for o in out])


def test_momenta_eq8_and_its_misprint(derived):
    mom = derived["mom"]
    assert sp.simplify(mom["pq"] - (l * qd + lam1 + lam2 * ld / l)) == 0  # as printed
    assert sp.simplify(mom["pp"] - lam2) == 0  # as printed
    printed_pl = ld / l + lam2 * qd / l + 2
    assert sp.simplify(mom["pl"] - (ld / l + lam2 * qd / l + 2 * lam2)) == 0  # derived
    assert sp.simplify(mom["pl"] - printed_pl) != 0  # the print has "+ 2", not "+ 2 lambda_2"


def test_control_is_eq10c(derived):
    # l' from the momenta equals Eq. (10c) as printed: -p_p p - 2 p_p l + p_l l
    assert sp.simplify(derived["sol"][ld] - (-pp * p - 2 * pp * l + pl * l)) == 0


@pytest.mark.parametrize("p_t_val", [0.0, -1.7])
def test_code_rhs_matches_derivation(derived, p_t_val):
    y = _random_points()
    ref = _num(derived["rhs"], y, p_t_val)
    np.testing.assert_allclose(hamiltonian.canonical_rhs(y, p_t_val), ref, rtol=1e-12,
                               atol=1e-12)


def test_code_jacobian_matches_derivation(derived):
    y = _random_points(seed=2)
    jac = sp.Matrix(derived["rhs"]).jacobian(sp.Matrix(STATE))
    ref = np.stack([_num(list(jac.row(i)), y, 0.3) for i in range(7)])
    np.testing.assert_allclose(hamiltonian.canonical_jacobian(y), ref, rtol=1e-11, atol=1e-11)


@pytest.mark.parametrize("p_t_val", [0.0, -1.7])
def test_combined_rhs_and_jacobian_match_the_separate_ones(p_t_val):
    # the Newton factorisation takes both from one call; the rate must be bitwise the one of
    # canonical_rhs (the residual uses that), the Jacobian equal to round-off
    y = _random_points(seed=4)
    f, jac = hamiltonian.canonical_rhs_and_jacobian(y, p_t_val)
    np.testing.assert_array_equal(f, hamiltonian.canonical_rhs(y, p_t_val))
    np.testing.assert_allclose(jac, hamiltonian.canonical_jacobian(y), rtol=1e-13, atol=1e-13)


def test_hamiltonian_and_gradient_match_derivation(derived):
    y = _random_points(seed=3)
    h = derived["H"]
    np.testing.assert_allclose(hamiltonian.hamiltonian(y, 0.4), _num([h], y, 0.4)[0],
                               rtol=1e-12, atol=1e-12)
    grad = [sp.diff(h, v) for v in STATE]
    np.testing.assert_allclose(hamiltonian.hamiltonian_gradient(y, 0.4), _num(grad, y, 0.4),
                               rtol=1e-12, atol=1e-12)


def test_length_acceleration_matches_derivation(derived):
    # l_dot = l'/l (Eq. 4); l_ddot = (d l_dot / dtau) / l along the canonical flow
    ldot = derived["sol"][ld] / l
    dldot = sum(sp.diff(ldot, v) * f for v, f in zip(STATE, derived["rhs"], strict=True))
    y = _random_points(seed=4)
    np.testing.assert_allclose(hamiltonian.length_acceleration(y, 0.2),
                               _num([dldot / l], y, 0.2)[0], rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(hamiltonian.control_rate(y), _num([ldot], y, 0.0)[0],
                               rtol=1e-12, atol=1e-12)


def test_printed_eq10_agrees_except_10b(derived):
    s2q, c2q = sp.sin(2 * q), sp.cos(2 * q)
    printed = {
        "10a": p,
        "10b": (-pl * p - sp.Rational(3, 2) * l**2 * s2q + pp / l * p**2 - 2 * pl
                + 4 * pp * p + 4 * pp * l),
        "10c": -pp * p - 2 * pp * l + pl * l,
        "10d": 3 * pp * l**2 * c2q,
        "10e": pl * pp - pp**2 / l * p - 2 * pp**2 + l * p - pq,
        "10f": (3 * pp * l * s2q + 2 * pp * pl - 2 * pp**2 - sp.Rational(1, 2) * pl**2
                + sp.Rational(1, 2) * p**2 + pp**2 * p**2 / (2 * l**2)),
    }
    rhs = [r.subs(pt, 0) for r in derived["rhs"]]
    index = {"10a": 0, "10b": 1, "10c": 2, "10d": 4, "10e": 5, "10f": 6}
    for key, expr in printed.items():
        diff = sp.simplify(sp.expand_trig(sp.expand(rhs[index[key]] - expr)))
        if key == "10b":
            # derived: "-2 l p_l" where the print has "-2 p_l"
            assert diff != 0
            assert sp.simplify(diff - (-2 * l * pl + 2 * pl)) == 0
        else:
            assert diff == 0, key


def test_eq1_from_hill_lagrangian():
    t = sp.Symbol("t")
    lt, th = sp.Function("l")(t), sp.Function("theta")(t)
    tens = sp.Symbol("T")
    x, y = lt * sp.cos(th), lt * sp.sin(th)
    xd, yd = sp.diff(x, t), sp.diff(y, t)
    lag = sp.Rational(1, 2) * (xd**2 + yd**2) + (x * yd - y * xd) + sp.Rational(3, 2) * x**2

    def euler_lagrange(coord):
        return sp.diff(sp.diff(lag, sp.diff(coord, t)), t) - sp.diff(lag, coord)

    ld1, ld2 = sp.diff(lt, t), sp.diff(lt, t, 2)
    thd1, thd2 = sp.diff(th, t), sp.diff(th, t, 2)
    # (1a): generalised force of the tension on l is -T
    eq1a = ld2 - lt * thd1**2 - 2 * lt * thd1 - 3 * lt * sp.cos(th) ** 2 + tens
    assert sp.simplify(euler_lagrange(lt) - (-tens) - eq1a) == 0
    # (1b) times l^2
    eq1b = thd2 + 2 * (ld1 / lt) * thd1 + 3 * sp.sin(th) * sp.cos(th) + 2 * ld1 / lt
    assert sp.simplify(euler_lagrange(th) - lt**2 * eq1b) == 0
    # the code's (1a), (1b) are these expressions
    vals = {lt: 2.3, ld1: 0.7, ld2: -0.4, th: 0.3, thd1: -0.2}
    tension_sym = sp.solve(eq1a, tens)[0]
    num = {k: v for k, v in vals.items()}
    assert float(dynamics.tension(2.3, -0.4, 0.3, -0.2)) == pytest.approx(
        float(tension_sym.subs(num)), rel=1e-13)
    thdd = sp.solve(eq1b, thd2)[0]
    assert float(dynamics.libration_rhs(0.3, -0.2, 2.3, 0.7)) == pytest.approx(
        float(thdd.subs(num)), rel=1e-13)


def test_eq5_and_eq6_from_time_transformation():
    tau = sp.Symbol("tau")
    qf, lf = sp.Function("q")(tau), sp.Function("l")(tau)
    # d/dt* = (1/l) d/dtau   (Eq. 4)
    thd = sp.diff(qf, tau) / lf
    thdd = sp.diff(thd, tau) / lf
    ldot = sp.diff(lf, tau) / lf
    eq1b = thdd + 2 * (ldot / lf) * thd + 3 * sp.sin(qf) * sp.cos(qf) + 2 * ldot / lf
    qp, qpp, lp = sp.diff(qf, tau), sp.diff(qf, tau, 2), sp.diff(lf, tau)
    eq5 = qpp + (lp / lf) * qp + 3 * lf**2 * sp.sin(qf) * sp.cos(qf) + 2 * lp
    assert sp.simplify(lf**2 * eq1b - eq5) == 0
    # Eq. (6): (l_dot^2 + l^2 theta_dot^2) dt* = (l'^2 / l + l q'^2) dtau
    assert sp.simplify((ldot**2 + lf**2 * thd**2) * lf - (lp**2 / lf + lf * qp**2)) == 0
    # the code's Eq. (5)
    got = dynamics.transformed_libration_rhs(0.2, 0.5, 3.0, -0.7)
    want = -(-0.7 / 3.0) * 0.5 - 3 * 9.0 * np.sin(0.2) * np.cos(0.2) + 1.4
    assert float(got) == pytest.approx(want, rel=1e-14)
