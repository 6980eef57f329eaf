"""``gncbench flutter boundary`` and ``gncbench flutter plant``."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from gncbench.flutter.analysis.boundary import flutter_boundary
from gncbench.flutter.model.conditions import FlightCondition
from gncbench.flutter.model.plant import plant_matrices


def test_flutter_plant_cli_boundary_json(run_cli):
    status, out, err = run_cli("flutter", "boundary", "--mach", "0.5", "0.77", "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert [d["mach"] for d in doc] == [0.5, 0.77]
    for d in doc:
        assert {"mach", "speed_of_sound_ftps", "flutter_q_psf", "flutter_freq_hz"} <= set(d)
        fp = flutter_boundary(d["mach"])
        assert d["flutter_q_psf"] == pytest.approx(fp.q_psf, rel=1e-12)
        assert d["flutter_freq_hz"] == pytest.approx(fp.freq_hz, rel=1e-12)
        assert d["speed_of_sound_ftps"] == 1100.0


def test_flutter_plant_cli_boundary_r12_text(run_cli):
    status, out, _ = run_cli("flutter", "boundary", "--medium", "r12", "--mach", "0.6")
    assert status == 0
    assert "r12" in out and "500.0" in out
    status, out, _ = run_cli("flutter", "boundary", "--speed-of-sound", "1050", "--mach", "0.6",
                             "--json")
    assert json.loads(out)[0]["speed_of_sound_ftps"] == 1050.0


def test_flutter_plant_cli_plant_json(run_cli):
    status, out, err = run_cli("flutter", "plant", "--mach", "0.77", "--q-psf", "225", "--json")
    assert status == 0, err
    doc = json.loads(out)
    lags = [f"lag{j}_{r}" for j in range(1, 6) for r in ("fh", "ftheta")]
    assert [s["name"] for s in doc["states"]] == ["h", "theta", "hdot", "thetadot", *lags,
                                                  "delta", "deltadot"]
    assert [s["unit"] for s in doc["states"]][:2] == ["m", "rad"]
    assert doc["inputs"][0] == {"name": "delta_cmd", "unit": "rad"}
    assert doc["outputs"][0] == {"name": "accel", "unit": "m/s^2"}
    fc = FlightCondition(0.77, 225)
    pm = plant_matrices(fc.mach, fc.q_pa, fc.speed_of_sound)
    np.testing.assert_allclose(np.array(doc["A"]), pm.A, rtol=1e-12)
    assert np.array(doc["C"]).shape == (10, 16)  # OUTPUT_NAMES x states
    assert doc["stable"] is False  # the maximum-q design point is above the boundary


@pytest.mark.parametrize(
    ("argv", "word"),
    [
        (("flutter", "boundary", "--mach", "0.95"), "not transonic"),
        (("flutter", "boundary", "--mach", "0.5", "--speed-of-sound", "0"), "--speed-of-sound"),
        (("flutter", "boundary", "--mach", "0.5", "--medium", "helium"), "invalid choice"),
        (("flutter", "plant", "--mach", "0.5", "--q-psf", "-3"), "--q-psf"),
        (("flutter", "plant", "--mach", "0.02", "--q-psf", "100"), "mach"),
        (("flutter", "plant", "--mach", "0.5"), "--q-psf"),
    ],
)
def test_flutter_plant_cli_bad_input_exit_2(run_cli, argv, word):
    status, out, err = run_cli(*argv)
    assert status == 2
    assert out == ""
    assert word in err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1].count("\n") == 0


@pytest.mark.slow
def test_flutter_plant_cli_subprocess_exit_status(subprocess_env):
    r = subprocess.run([sys.executable, "-m", "gncbench", "flutter", "boundary", "--mach", "0.9"],
                       capture_output=True, text=True, env=subprocess_env, timeout=120)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1
    assert "subsonic" in r.stderr
