"""The exact frozen-gain test: the rank-one form against the assembled loops, the stable set
against known answers and dense gain grids (nominal plant, several designs, perturbed plants),
and the robustness study's fuzzy verdicts."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.optimize

import gncbench.flutter.analysis.frozen_gain as fg
from gncbench.errors import ConvergenceError, InputError
from gncbench.flutter.analysis.frozen_gain import (
    FrozenGainFamily,
    crossings,
    stable_everywhere,
    stable_set,
    worst_real_part,
)
from gncbench.flutter.analysis.simulate import closed_loop_matrices
from gncbench.flutter.controllers.fuzzy.controller import controller_matrices
from gncbench.flutter.controllers.fuzzy.loop import affine_closed_loop, rank_one_family
from gncbench.flutter.controllers.fuzzy.tuning import tuned_controller
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant
from gncbench.flutter.studies.robustness import (
    Perturbation,
    evaluate_perturbation,
    perturbed_closed_loops,
    perturbed_plants,
    prepare_study,
    sample_perturbation,
)
from gncbench.sweep import case_rng

GRID = 401


@pytest.fixture(scope="module")
def ctrl():
    return tuned_controller()


@pytest.fixture(scope="module")
def nominal(ctrl):
    """(point, plant matrices, family) at the 24 design points."""
    out = []
    for pt in DESIGN_POINTS:
        p = plant(pt, outputs=("accel",), gust=False)
        a, b, c, d = (np.asarray(getattr(p, m), float) for m in "ABCD")
        out.append((pt, (a, b[:, :1], c[:1], float(d[0, 0])),
                    rank_one_family(ctrl, a, b[:, :1], c[:1], float(d[0, 0]))))
    return out


def _grid_verdicts(fam: FrozenGainFamily, n: int = GRID) -> tuple[np.ndarray, np.ndarray]:
    ks = np.linspace(*fam.k_range, n)
    stack = fam.a0[None] + np.einsum("i,kj->kij", fam.c, np.stack([fam.r(k) for k in ks]))
    return ks, np.linalg.eigvals(stack).real.max(axis=1)


def _assert_agrees_with_grid(fam: FrozenGainFamily, n: int = GRID) -> object:
    st = stable_set(fam)
    ks, grid = _grid_verdicts(fam, n)
    exact = st.hurwitz_at(ks)
    # a grid gain within rounding of a crossing may fall either way
    near = np.zeros(ks.shape, bool)
    for kc, _ in st.crossings:
        near |= np.abs(ks - kc) <= 1e-9 * (fam.k_range[1] - fam.k_range[0])
    bad = (exact != (grid < 0.0)) & ~near
    assert not bad.any(), (ks[bad], grid[bad], st)
    assert st.stable_everywhere == bool((grid < 0.0).all())
    assert stable_everywhere(fam)[0] == st.stable_everywhere
    return st


# --------------------------------------------------------------------------- rank-one form


def test_rank_one_form_is_the_assembled_loop_to_rounding(ctrl, nominal):
    """A0 + c r(k)^T against closed_loop_matrices of the frozen controller and against the
    affine loop of fuzzy_loop, at gains across the range."""
    for pt, (a, b, c, d), fam in nominal[::5]:
        loop = affine_closed_loop(ctrl, plant(pt, outputs=("accel",), gust=False))
        n = loop.n_plant + loop.n_controller
        for k in np.linspace(*ctrl.k_range, 7):
            a2, a4 = ctrl.gains.coefficients(float(k))
            m = controller_matrices(ctrl.observer, ctrl.gains.k3, float(a2), float(a4))
            ref = closed_loop_matrices(a, b, c, d, *(x[None] for x in m))[0][0]
            scale = np.abs(ref).max()
            assert np.abs(fam.a(k) - ref).max() <= 1e-14 * scale
            assert np.abs(fam.a(k) - loop.a(float(k))[:n, :n]).max() <= 1e-13 * scale


def test_family_rejects_bad_input():
    a = -np.eye(2)
    with pytest.raises(InputError, match="k_range"):
        FrozenGainFamily(a, np.ones(2), np.ones(2), np.ones(2), 0.85, (1.0, 0.5))
    with pytest.raises(InputError, match="k4"):
        FrozenGainFamily(a, np.ones(2), np.ones(2), np.ones(2), 0.0, (0.1, 1.0))
    with pytest.raises(InputError, match="r1"):
        FrozenGainFamily(a, np.ones(2), np.ones(3), np.ones(2), 0.85, (0.1, 1.0))


# --------------------------------------------------------------------------- known answers


def _companion(p0, p1, q0, q1, k4, k_range, extra=None):
    """s^2 + (p1 - r_b(k)) s + (p0 - r_a(k)) with r(k) = k**k4 q1 + k q0 on [x, x']: the
    Hurwitz set is where both coefficients are > 0 (independent closed form)."""
    a0 = np.array([[0.0, 1.0], [-p0, -p1]])
    c = np.array([0.0, 1.0])
    fam = FrozenGainFamily(a0, c, np.asarray(q1, float), np.asarray(q0, float), k4, k_range)
    return fam


@pytest.mark.parametrize(("p0", "q1", "q0", "k4"), [
    # damping coefficient 2 - (6 k**0.5 - 3 k): zero at k = 0.179 and 2.488 -> stable,
    # unstable, stable bands; the crossings are at w > 0
    (1.0, (0.0, 6.0), (0.0, -3.0), 0.5),
    # stiffness coefficient 2.5 - (6 k**0.5 - 3 k): zero at k = 0.35 and 1.98, real crossings
    # (w = 0)
    (2.5, (6.0, 0.0), (-3.0, 0.0), 0.5),
    # both: bands from the two coefficients alternate
    (2.5, (6.0, 6.0), (-3.0, -3.0), 0.5),
    # an exponent above 1: damping 2 - (6 k - 3 k**1.6)
    (1.0, (0.0, -3.0), (0.0, 6.0), 1.6),
])
@pytest.mark.slow
def test_stable_set_of_a_second_order_family_is_the_closed_form(p0, q1, q0, k4):
    p1 = 2.0
    fam = _companion(p0, p1, q0, q1, k4, (0.05, 3.0))
    st = stable_set(fam)
    ks = np.linspace(0.05, 3.0, 4001)
    ra = ks**k4 * q1[0] + ks * q0[0]
    rb = ks**k4 * q1[1] + ks * q0[1]
    closed = (p0 - ra > 0) & (p1 - rb > 0)
    got = st.hurwitz_at(ks)
    changes = int(np.count_nonzero(np.diff(closed)))
    assert changes >= 2  # both verdicts occur, in alternating bands
    near = np.zeros(ks.shape, bool)
    for kc, _ in st.crossings:
        near |= np.abs(ks - kc) < 1e-8
    assert np.array_equal(got[~near], closed[~near])
    # every crossing is a root of one coefficient, at the frequency it implies
    for kc, w in st.crossings:
        a_k = p0 - (kc**k4 * q1[0] + kc * q0[0])
        b_k = p1 - (kc**k4 * q1[1] + kc * q0[1])
        if w == 0.0:
            assert abs(a_k) < 1e-9
        else:
            assert abs(b_k) < 1e-9 and w == pytest.approx(np.sqrt(a_k), rel=1e-7)


def _random_family(seed: int, n: int = 8) -> FrozenGainFamily:
    rng = np.random.default_rng(seed)
    a0 = rng.normal(size=(n, n)) - 2.5 * np.eye(n)
    return FrozenGainFamily(a0, rng.normal(size=n), rng.normal(size=n),
                            rng.normal(size=n), float(rng.uniform(0.5, 1.5)), (0.02, 3.0))


@pytest.mark.slow
def test_random_families_agree_with_a_dense_grid():
    """Families of order 8 with random entries (both verdicts occur inside the interval in
    several of them): the exact set agrees with a 2001-gain grid everywhere."""
    both = 0
    for seed in range(12):
        st = _assert_agrees_with_grid(_random_family(seed), 2001)
        both += {b[2] for b in st.bands} == {True, False}
    assert both >= 3


# --------------------------------------------------------------------------- the flutter loop


@pytest.mark.slow
def test_nominal_plant_agrees_with_the_401_gain_grid(nominal):
    """The shipped controller at the 24 design points: exact stable set against 401 gains."""
    sets = [_assert_agrees_with_grid(fam) for _, _, fam in nominal]
    # the test is not written for one design: at least one point has unstable and stable bands
    # alternating inside the interval (when the shipped design has such a point)
    alternating = [s for s in sets if len(s.bands) >= 3 and {b[2] for b in s.bands} == {True,
                                                                                       False}]
    assert len(sets) == 24 and (alternating or all(len(s.bands) <= 2 for s in sets))


@pytest.mark.parametrize("scale", [0.25, 0.5, 2.0])
@pytest.mark.slow
def test_scaled_designs_agree_with_the_401_gain_grid(ctrl, nominal, scale):
    """The same structure with K3 scaled (other designs, other band structures) at a third of
    the points, and the shipped one with its range cut to where it is stable at one point:
    both verdicts occur over the set of designs."""
    c2 = dataclasses.replace(ctrl, gains=dataclasses.replace(ctrl.gains, k3=ctrl.gains.k3
                                                             * scale))
    for _, mats, _ in nominal[::3]:
        _assert_agrees_with_grid(rank_one_family(c2, *mats))


@pytest.mark.slow
def test_a_stable_band_cut_out_of_the_range_is_stable_everywhere(ctrl, nominal):
    """Deliberately stable: restrict the range to the middle of a Hurwitz band of the exact
    set; the test then says stable everywhere, and so does the grid."""
    found = 0
    for _, _, fam in nominal:
        st = stable_set(fam)
        for lo, hi, ok in st.bands:
            if ok and hi - lo > 1e-3:
                inner = dataclasses.replace(fam, k_range=(lo + 0.1 * (hi - lo),
                                                          hi - 0.1 * (hi - lo)))
                assert _assert_agrees_with_grid(inner).stable_everywhere
                found += 1
                break
        if found >= 3:
            break
    assert found >= 1


@pytest.mark.slow
def test_worst_real_part_sign_follows_the_exact_verdict(nominal):
    for _, _, fam in nominal[::4]:
        ok, top = stable_everywhere(fam)
        val, k = worst_real_part(fam, stable=ok, top=top)
        _, grid = _grid_verdicts(fam, 41)
        assert (val < 0.0) == ok
        assert fam.k_range[0] <= k <= fam.k_range[1]
        if int(np.argmax(grid)) in (0, grid.size - 1):  # both grids hold the ends
            assert val >= grid.max() - 1e-12 * max(1.0, abs(grid.max()))


@pytest.mark.slow
def test_crossings_are_eigenvalues_on_the_axis(nominal):
    for _, _, fam in nominal[15:18]:
        for k, w in crossings(fam):
            lam = np.linalg.eigvals(fam.a(k))
            assert np.min(np.abs(lam - 1j * w)) < 1e-6 * max(1.0, w)


# --------------------------------------------------------------------------- robustness study


@pytest.fixture(scope="module")
def fuzzy_setup():
    return prepare_study(["fuzzy"])


def _max_real(fam: FrozenGainFamily, ks: np.ndarray) -> np.ndarray:
    """Largest real part of the frozen loop's eigenvalues at each gain of ``ks`` (1/s)."""
    return np.linalg.eigvals(np.stack([fam.a0 + np.outer(fam.c, fam.r(k))
                                       for k in ks])).real.max(axis=1)


def _perturbed_agreement(setup, samples):
    fz = setup.controllers[0]
    assert fz.rank_one is not None
    checked = 0
    for s in samples:
        p = sample_perturbation(setup.model, case_rng(123, s))
        got = evaluate_perturbation(setup, p)["fuzzy"]
        for i, mats in enumerate(perturbed_plants(setup, p)):
            fam = fz.rank_one.family(*mats)
            # every 10th gain of the 401 first: an unstable one there settles an unstable
            # verdict; otherwise (and for every stable verdict) all 401 gains are checked
            ks = np.linspace(*fam.k_range, GRID)
            coarse = _max_real(fam, ks[::10])
            if (coarse < 0.0).all():  # the other 360 gains
                rest = np.ones(GRID, bool)
                rest[::10] = False
                grid = np.concatenate([coarse, _max_real(fam, ks[rest])])
            else:
                grid = coarse
            assert (got[i] < 0.0) == bool((grid < 0.0).all()), (s, i)
            checked += 1
    return checked


@pytest.mark.slow
@pytest.mark.parametrize("first", range(0, 20, 10))
def test_twenty_perturbed_samples_agree_with_the_401_gain_grid(fuzzy_setup, first):
    """Samples 0-19 in two parametrized blocks of ten (the two workers share them): 480
    perturbed families, each on the 401-gain grid where it is stable (about 0.36 ms of CPU
    per 34-state eigenvalue problem, so about 35 s per block)."""
    assert _perturbed_agreement(fuzzy_setup, range(first, first + 10)) == 10 * 24


@pytest.mark.slow
def test_linear_controllers_keep_their_closed_loop_eigenvalues():
    """The study's linear values are the bare eigenvalues of the closed loops, bit for bit."""
    setup = prepare_study(["open-loop", "lqg", "reduced"])
    for p in (Perturbation(), sample_perturbation(setup.model, case_rng(123, 0))):
        got = evaluate_perturbation(setup, p)
        for name, stacks in perturbed_closed_loops(setup, p).items():
            assert got[name] == [float(np.linalg.eigvals(a).real.max()) for a in stacks]


@pytest.mark.slow
def test_a_narrow_unstable_band_between_grid_gains_is_found():
    """Damping 2.9999 - (6 k**0.5 - 3 k) < 0 only for |k**0.5 - 1| < sqrt(1e-4 / 3): a band
    of width 0.023 that falls between two gains of a 41-gain grid on [0.05, 2]. The grid calls
    the family stable everywhere; the exact test does not, and locates the band's ends."""
    fam = _companion(1.0, 2.9999, (0.0, -3.0), (0.0, 6.0), 0.5, (0.05, 2.0))
    _, grid = _grid_verdicts(fam, 41)
    assert (grid < 0.0).all()
    ok, _ = stable_everywhere(fam)
    assert not ok
    st = stable_set(fam)
    half = np.sqrt(1e-4 / 3.0)
    ends = [(1.0 - half) ** 2, (1.0 + half) ** 2]
    assert [k for k, _ in st.crossings] == pytest.approx(ends, rel=1e-9)
    assert [b[2] for b in st.bands] == [True, False, True]
    val, k = worst_real_part(fam, stable=ok)
    assert val > 0.0 and ends[0] < k < ends[1]


def test_the_study_checks_the_controller_a_fuzzy_law_carries(monkeypatch):
    """A law carrying its controller (diagnostics["controller"]) is used as it is when its
    frozen systems are that controller's, and refused when they are not."""
    import gncbench.flutter.studies.robustness.study as study

    real = study.build_controller
    ctrl = tuned_controller()
    carried = {}

    def patched(name, **kw):
        law = real(name, **kw)
        return dataclasses.replace(law, diagnostics={**law.diagnostics,
                                                     "controller": carried["c"]})

    monkeypatch.setattr(study, "build_controller", patched)
    pts = [DESIGN_POINTS.max_q_point]
    carried["c"] = ctrl
    st_ok = prepare_study(["fuzzy"], points=pts)
    fam = st_ok.controllers[0].rank_one.family(*perturbed_plants(st_ok, Perturbation())[0])
    assert np.array_equal(fam.a(0.5), rank_one_family(ctrl, *_plant_mats(pts[0])).a(0.5))
    carried["c"] = dataclasses.replace(ctrl, gains=dataclasses.replace(ctrl.gains,
                                                                       k3=2 * ctrl.gains.k3))
    with pytest.raises(InputError, match="controllers"):
        prepare_study(["fuzzy"], points=pts)


def _plant_mats(pt):
    p = plant(pt, outputs=("accel",), gust=False)
    a, b, c, d = (np.asarray(getattr(p, m), float) for m in "ABCD")
    return a, b[:, :1], c[:1], float(d[0, 0])


# --------------------------------------------------------------------------- judge


def _judge_matches_eigvals_path(fam: FrozenGainFamily) -> object:
    """judge against the eigvals path (stable_everywhere + worst_real_part): same verdict,
    and the same worst real part to rounding (every spectrum of judge is a secular root set,
    the other one numpy's)."""
    j = fg.judge(fam)
    ok, top = stable_everywhere(fam)
    val, k = worst_real_part(fam, stable=ok, top=top)
    assert j.stable == ok
    assert j.worst_real_part == pytest.approx(val, rel=1e-9, abs=1e-9)
    assert j.worst_gain == pytest.approx(k, rel=1e-6, abs=1e-6 * fam.k_range[1])
    assert (j.worst_real_part < 0.0) == j.stable
    return j


@pytest.mark.slow
def test_judge_agrees_with_the_eigvals_path_nominal_and_perturbed(nominal):
    for _, _, fam in nominal:
        _judge_matches_eigvals_path(fam)
    setup = prepare_study(["fuzzy"])
    fz = setup.controllers[0]
    # sample 341 of the benchmark's seed 7: a secular sweep met an exact zero divisor there
    for s in (0, 1, 341):
        for mats in perturbed_plants(setup, sample_perturbation(setup.model, case_rng(7, s))):
            _judge_matches_eigvals_path(fz.rank_one.family(*mats))


def test_judge_finds_the_narrow_band_the_grid_misses():
    fam = _companion(1.0, 2.9999, (0.0, -3.0), (0.0, 6.0), 0.5, (0.05, 2.0))
    j = fg.judge(fam)
    half = np.sqrt(1e-4 / 3.0)
    assert not j.stable and j.worst_real_part > 0.0
    assert (1.0 - half) ** 2 < j.worst_gain < (1.0 + half) ** 2


def test_secular_spectra_are_the_eigenvalues(nominal):
    """The Ehrlich-Aberth roots of the secular equation against numpy's eigenvalues of the
    assembled A(k), matched one to one, at gains across the range (warm-started along the
    coarse grid as judge walks it); no fallback to eigvals is needed on these loops."""
    for _, _, fam in nominal[::3]:
        res = fg._residues(fam)
        tr = fg._Traces.of(fam)
        start = None
        for k in np.linspace(*fam.k_range, 9)[::-1][1:]:
            rho = (k**fam.k4 - res.xr) * res.rho1 + (k - res.kr) * res.rho2
            z0 = res.mu + rho if start is None else start
            z, sweeps = fg._aberth(res.mu, rho, z0, fg.ABERTH_RTOL, fg.ABERTH_MAX_ITER)
            assert sweeps > 0
            lam = np.linalg.eigvals(fam.a(k))
            scale = np.abs(lam).max()
            start = fg._spectrum(res, fam, k, start, tr)
            for roots in (z, start):
                cost = np.abs(roots[:, None] - lam[None, :])
                rows, cols = scipy.optimize.linear_sum_assignment(cost)
                assert cost[rows, cols].max() <= 1e-8 * scale, (k, cost[rows, cols].max())


def test_a_wrong_spectrum_fails_the_trace_check_and_falls_back(nominal):
    """Residues off by a factor: the roots are not A(k)'s, the trace check refuses them and
    the spectrum comes from eigvals."""
    fam = nominal[0][2]
    res = fg._residues(fam)
    bad = dataclasses.replace(res, rho1=1.5 * res.rho1)
    k = 0.5 * sum(fam.k_range)
    got = fg._spectrum(bad, fam, k, None, fg._Traces.of(fam))
    assert np.array_equal(np.sort_complex(got), np.sort_complex(np.linalg.eigvals(fam.a(k))))


def _singular_reference_family(n: int = 8) -> FrozenGainFamily:
    """A(kmax) with an exactly zero first row (singular) and an eigenvalue at +1: the residues
    fail, the verdict (unstable at kmax) needs none."""
    rng = np.random.default_rng(3)
    c, r1, r2 = rng.normal(size=n), rng.normal(size=n), rng.normal(size=n)
    k4, k_range = 0.85, (0.1, 2.0)
    r = k_range[1] ** k4 * r1 + k_range[1] * r2
    d = np.diag(np.concatenate([[0.0, 1.0], -np.arange(1.0, n - 1)]))
    fam = FrozenGainFamily(d - np.outer(c, r), c, r1, r2, k4, k_range)
    assert not fam.a(k_range[1])[0].any()
    return fam


def test_judge_many_gives_the_judgement_of_each_family_alone(nominal):
    """The stacked eigendecompositions and solves of judge_many change no value: each
    Judgement equals judge's on its family alone, bit for bit (nominal loops stacked; a stack
    with a singular reference, and one mixing orders, which are taken one at a time)."""
    fams = [fam for _, _, fam in nominal[::4]]
    assert fg.judge_many(fams) == tuple(fg.judge(f) for f in fams)
    bad = _singular_reference_family()
    with pytest.raises(ConvergenceError, match="singular"):
        fg._residues(bad)
    mixed = [_random_family(0), bad, _random_family(1),
             _companion(1.0, 2.9999, (0.0, -3.0), (0.0, 6.0), 0.5, (0.05, 2.0))]
    got = fg.judge_many(mixed)
    assert got == tuple(fg.judge(f) for f in mixed)
    assert not got[1].stable and got[1].reference_abscissa == pytest.approx(1.0)
    assert fg.judge_many([]) == ()
    # one order, one member with a real spectrum: numpy gives it real alone, complex in the
    # stack; the stack hands each family's residues on as the family alone gives them (same
    # values, dtypes and layout, so the same compiled kernels run on the same numbers)
    real = _diagonal_family()
    assert not np.iscomplexobj(np.linalg.eigvals(real.a(real.k_range[1])))
    same = [_random_family(4, 5), real, _random_family(5, 5)]
    assert np.iscomplexobj(np.linalg.eigvals(same[0].a(same[0].k_range[1])))
    for res, f in zip(fg._residue_stack(same), same, strict=True):
        alone = fg._residue_stack((f,))[0]
        for name in ("mu", "rho1", "rho2"):
            a, b = getattr(res, name), getattr(alone, name)
            assert a.dtype == b.dtype and a.flags.c_contiguous == b.flags.c_contiguous
            assert np.array_equal(a, b), name
        assert (res.kr, res.xr, res.abscissa) == (alone.kr, alone.xr, alone.abscissa)


def _diagonal_family() -> FrozenGainFamily:
    """Diagonal A0 with c_j = 0 on two modes: their residues are exactly 0 (rho_j = 0)."""
    a0 = np.diag([-1.0, -2.0, -3.0, -4.0, -5.0])
    c = np.array([1.0, 0.0, 1.0, 0.0, 1.0])
    return FrozenGainFamily(a0, c, np.full(5, 0.3), np.full(5, -0.2), 0.85, (0.1, 2.0))


def test_a_start_on_a_pole_is_nudged_off_it_and_the_roots_are_the_eigenvalues():
    """Modes the rank-one term does not move (c_j = 0 on a diagonal A0: rho_j = 0) start the
    secular iteration exactly on their pole; the compiled kernel nudges them off, converges
    and passes the trace check, and the roots are numpy's eigenvalues."""
    fam = _diagonal_family()
    res = fg._residues(fam)
    mu = res.mu.astype(complex)  # eig gives a real spectrum here; the study's are complex
    assert np.count_nonzero(res.rho1 == 0.0) >= 2
    tr = fg._Traces.of(fam)
    for k in (0.1, 0.7, 1.3):
        rho = (k**fam.k4 - res.xr) * res.rho1 + (k - res.kr) * res.rho2
        z0 = mu + rho
        assert np.isin(z0, mu).sum() >= 2
        z, ok = fg._secular(mu, rho, z0, *tr.at(fam, k), fg.ABERTH_RTOL,
                            fg.ABERTH_MAX_ITER, fg.SPECTRUM_RTOL)
        assert ok
        lam = np.linalg.eigvals(fam.a(k))
        assert np.sort_complex(z) == pytest.approx(np.sort_complex(lam), abs=1e-12)
