"""Export of the fuzzy controller: .mat (gains, Kfuzz range, observer) + .fcl, round trip.

The round trip rebuilds the controller from what scipy.io.loadmat reads, by hand (the
observer, Eq. 9 through controller_matrices, the FCL read by gncbench.fuzzy.read_fcl), not
through the package's loader, and compares the frozen-gain K(jw) and Kfuzz with the original.
"""

from __future__ import annotations

import json
import os

import control
import numpy as np
import pytest
import scipy.io

from gncbench.errors import InputError
from gncbench.flutter.controllers.export_linear import controller_struct
from gncbench.flutter.controllers.fuzzy.controller import Eq9Gains, controller_matrices
from gncbench.flutter.controllers.fuzzy.export import (
    fcl_path_for,
    load_fuzzy_mat,
    save_fuzzy_mat,
)
from gncbench.flutter.controllers.fuzzy.tuning import tuned_controller
from gncbench.flutter.controllers.lqg import LinearController
from gncbench.flutter.model.conditions import DESIGN_POINTS
from gncbench.flutter.model.plant import plant
from gncbench.fuzzy import read_fcl

W = np.array([0.5, 5.0, 23.45, 60.0, 300.0])  # rad/s
X2 = np.array([-1e-2, -3e-5, -1e-6, 0.0, 2e-6, 1.5e-5, 4e-4, 0.3])   # rad
X4 = np.array([0.7, -0.2, 0.05, 0.0, -1.0, 0.3, 2.0, -5e-3])          # rad/s


@pytest.fixture(scope="module")
def ctrl():
    return tuned_controller(plant(DESIGN_POINTS.max_q_point))


def _freq(sys_, w):
    return np.array([complex(control.evalfr(sys_, 1j * x)) for x in w])


def _rebuild_by_hand(rec, fcl_path):
    """K(jw) at a frozen k and the Kfuzz system from the stored fields only."""
    ob = rec["observer"][0, 0]
    a, b, c, d, lg = (np.asarray(ob[k], float) for k in ("A", "B", "C", "D", "L"))

    class Obs:  # what controller_matrices reads
        A, B, C, D, L = a, b, c, d, lg
        n = a.shape[0]

    gains = Eq9Gains(*(float(np.asarray(rec[f"K{i}"]).item()) for i in range(1, 5)))

    def k_of(k):
        a2, a4 = gains.coefficients(k)
        return control.ss(*controller_matrices(Obs, gains.k3, float(a2), float(a4)))

    return k_of, read_fcl(fcl_path), np.asarray(rec["kfuzz_range"], float).ravel()


@pytest.mark.parametrize("design", ["max-q", "envelope"])
def test_round_trip_by_hand(ctrl, tmp_path, design):
    c = tuned_controller(plant(DESIGN_POINTS.max_q_point), design=design)
    name = "fuzzy" if design == "max-q" else "fuzzy-envelope"
    km = 0.5 * sum(c.k_range)  # inside the design's Kfuzz range
    mat, fcl = save_fuzzy_mat(c, tmp_path / "k.mat", design=design, name=name,
                              frozen_kfuzz=km, design_point=(0.77, 225.0))
    assert (mat, fcl) == (tmp_path / "k.mat", tmp_path / "k.fcl")
    raw = scipy.io.loadmat(mat, squeeze_me=False, struct_as_record=True)
    field = name.replace("-", "_")
    rec = raw[field][0, 0]
    assert str(rec["design"][0]) == design and str(rec["fcl_file"][0]) == "k.fcl"
    k_of, fis, k_range = _rebuild_by_hand(rec, tmp_path / str(rec["fcl_file"][0]))
    np.testing.assert_array_equal(k_range, c.k_range)
    for k in (c.k_range[0], km, c.k_range[1]):
        np.testing.assert_allclose(_freq(k_of(k), W), _freq(c.frozen(k), W), rtol=1e-12)
    ref = c.kfuzz(X2, X4)
    got = fis.evaluate({"x2hat": X2, "x4hat": X4})["kfuzz"]
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13)
    # the frozen struct: the linear controllers' layout, and the same K(jw)
    fr = raw[f"{field}_frozen"][0, 0]
    lin_fields = set(controller_struct(LinearController("x", c.frozen(km))))
    assert lin_fields | {"kfuzz"} == set(fr.dtype.names)
    assert float(fr["kfuzz"].item()) == km
    kf = control.ss(fr["A"], fr["B"], fr["C"], fr["D"])
    np.testing.assert_allclose(_freq(kf, W), _freq(c.frozen(km), W), rtol=1e-12)


def test_loader_rebuilds_the_controller(ctrl, tmp_path):
    save_fuzzy_mat(ctrl, tmp_path / "c.mat", design="max-q", frozen_kfuzz=ctrl.k_range[1])
    back = load_fuzzy_mat(tmp_path / "c.mat")
    assert back.design == "max-q" and back.controller.k_range == ctrl.k_range
    assert back.controller.gains == ctrl.gains
    np.testing.assert_allclose(back.controller.kfuzz(X2, X4), ctrl.kfuzz(X2, X4), atol=1e-13)
    for k in ctrl.frozen_gains(3):
        np.testing.assert_allclose(_freq(back.controller.frozen(k), W), _freq(ctrl.frozen(k), W),
                                   rtol=1e-12)
    k, sys_ = back.frozen
    assert k == ctrl.k_range[1]
    np.testing.assert_allclose(_freq(sys_, W), _freq(ctrl.frozen(k), W), rtol=1e-12)
    without = save_fuzzy_mat(ctrl, tmp_path / "d.mat", design="max-q")[0]
    assert load_fuzzy_mat(without).frozen is None


def test_export_bad_inputs_and_atomicity(ctrl, tmp_path, monkeypatch):
    with pytest.raises(InputError, match="frozen_kfuzz"):
        save_fuzzy_mat(ctrl, tmp_path / "k.mat", design="max-q", frozen_kfuzz=1.5)
    with pytest.raises(InputError, match="frozen_kfuzz"):
        save_fuzzy_mat(ctrl, tmp_path / "k.mat", design="max-q", frozen_kfuzz=float("nan"))
    with pytest.raises(InputError, match=r"\.fcl"):
        save_fuzzy_mat(ctrl, tmp_path / "k.fcl", design="max-q")
    with pytest.raises(InputError, match="existing folder"):
        save_fuzzy_mat(ctrl, tmp_path / "no" / "k.mat", design="max-q")
    assert fcl_path_for("a/b.mat") == fcl_path_for("a/b") == type(fcl_path_for("x"))("a/b.fcl")

    def boom(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(scipy.io, "savemat", boom)
    with pytest.raises(OSError):
        save_fuzzy_mat(ctrl, tmp_path / "k.mat", design="max-q")
    assert os.listdir(tmp_path) == []  # neither file, no temporary left


# --------------------------------------------------------------------------- CLI


def _one_line_exit_2(status, err):
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gncbench: error: "), err


@pytest.fixture
def no_evaluation(monkeypatch):
    # the command imports it when it runs: patched at its source
    monkeypatch.setattr("gncbench.flutter.evaluation.evaluate.evaluate_controller",
                        lambda *a, **k: pytest.fail("evaluated before the check"))


@pytest.mark.parametrize("k", ["1.5", "0.0", "nan", "-1"])
def test_cli_frozen_kfuzz_out_of_range_exits_2_before_the_evaluation(run_cli, tmp_path,
                                                                     no_evaluation, k):
    status, out, err = run_cli("flutter", "evaluate", "--controller", "fuzzy", "--export-mat",
                               str(tmp_path / "k.mat"), "--frozen-kfuzz", k)
    _one_line_exit_2(status, err)
    assert "--frozen-kfuzz" in err and out == ""
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("argv", [
    ("--controller", "fuzzy", "--frozen-kfuzz", "0.5"),                     # no --export-mat
    ("--controller", "lqg", "--export-mat", "{tmp}/k.mat", "--frozen-kfuzz", "0.5"),
    ("--controller", "fuzzy", "--export-mat", "{tmp}/k.fcl"),               # would be one file
])
def test_cli_export_usage_errors_exit_2_first(run_cli, tmp_path, monkeypatch, argv):
    monkeypatch.setattr("gncbench.flutter.evaluation.registry.build_controller",
                        lambda *a, **k: pytest.fail("controller designed before the check"))
    status, out, err = run_cli("flutter", "evaluate", *(a.format(tmp=tmp_path) for a in argv))
    _one_line_exit_2(status, err)
    assert out == ""


@pytest.mark.slow
def test_cli_export_round_trip_and_what_was_written(documented_run):
    """README.md's and docs/flutter_fuzzy.md's export line, run once per session (the same
    run as the ``fuzzy_evaluate_json`` fixture: one 24-point sweep), in the session's scratch
    folder, where it wrote ``fuzzy.mat`` and ``fuzzy.fcl``."""
    res = documented_run(("gncbench", "flutter", "evaluate", "--controller", "fuzzy", "--json",
                          "--export-mat", "fuzzy.mat", "--frozen-kfuzz", "0.5"))
    status, out, err = res.status, res.stdout, res.stderr
    assert status == 0, err
    doc = json.loads(out)
    assert doc["exported_mat"] == "fuzzy.mat" and doc["exported_fcl"] == "fuzzy.fcl"
    assert doc["exported_frozen_kfuzz"] == 0.5
    assert "wrote fuzzy.mat" in err and "fuzzy.fcl" in err  # --json: said on stderr
    ctrl = tuned_controller(plant(DESIGN_POINTS.max_q_point))
    raw = scipy.io.loadmat(res.folder / "fuzzy.mat", squeeze_me=False, struct_as_record=True)
    k_of, fis, _ = _rebuild_by_hand(raw["fuzzy"][0, 0], res.folder / "fuzzy.fcl")
    np.testing.assert_allclose(_freq(k_of(0.5), W), _freq(ctrl.frozen(0.5), W), rtol=1e-12)
    np.testing.assert_allclose(fis.evaluate({"x2hat": X2, "x4hat": X4})["kfuzz"],
                               ctrl.kfuzz(X2, X4), atol=1e-13)


class _Evaluated(Exception):
    """Raised in place of the 24-point evaluation."""


def test_cli_exports_the_envelope_design_before_its_evaluation(run_cli, tmp_path, monkeypatch):
    """``--controller fuzzy-envelope --export-mat FILE --frozen-kfuzz 0.95`` writes the envelope
    design (struct ``fuzzy_envelope``, its frozen-gain controller and its FCL) before the
    evaluation starts: checked here without the 24-point sweep, which the README's line
    ``gncbench flutter evaluate --controller fuzzy-envelope`` runs once per session."""
    def evaluated(*a, **k):
        raise _Evaluated

    monkeypatch.setattr("gncbench.flutter.evaluation.evaluate.evaluate_controller", evaluated)
    target = tmp_path / "env.mat"
    with pytest.raises(_Evaluated):
        run_cli("flutter", "evaluate", "--controller", "fuzzy-envelope", "--export-mat",
                str(target), "--frozen-kfuzz", "0.95")
    env = tuned_controller(plant(DESIGN_POINTS.max_q_point), design="envelope")
    raw = scipy.io.loadmat(target, squeeze_me=False, struct_as_record=True)
    rec = raw["fuzzy_envelope"][0, 0]
    assert str(rec["design"][0]) == "envelope" and str(rec["fcl_file"][0]) == "env.fcl"
    k_of, fis, k_range = _rebuild_by_hand(rec, tmp_path / "env.fcl")
    np.testing.assert_array_equal(k_range, env.k_range)
    np.testing.assert_allclose(_freq(k_of(0.95), W), _freq(env.frozen(0.95), W), rtol=1e-12)
    np.testing.assert_allclose(fis.evaluate({"x2hat": X2, "x4hat": X4})["kfuzz"],
                               env.kfuzz(X2, X4), atol=1e-13)
    fr = raw["fuzzy_envelope_frozen"][0, 0]
    frozen = control.ss(*(np.asarray(fr[k], float) for k in ("A", "B", "C", "D")))
    np.testing.assert_allclose(_freq(frozen, W), _freq(env.frozen(0.95), W), rtol=1e-12)
    assert float(np.asarray(fr["kfuzz"]).item()) == 0.95
