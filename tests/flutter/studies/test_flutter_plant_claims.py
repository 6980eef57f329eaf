"""The open-loop claims follow the numbers they are judged on."""

from __future__ import annotations

from gncbench.flutter.studies.plant import MEASURED_TOLERANCE, plant_claims

BASE = dict(n_stable=14, consistent=True, max_q_stable=False, max_q_max_real_eig=0.5,
            flutter_q_psf_077=170.0, flutter_hz_077=4.0, max_q_error=0.049, max_f_error=0.011,
            loo_q_error_max=0.06, uncalibrated_q_error_max=0.09)


def _verdicts(**kw):
    return [c.verdict for c in plant_claims(**{**BASE, **kw})]


def test_verdicts_hold_on_the_model_numbers_and_fail_when_they_change():
    assert _verdicts() == ["holds", "holds", "holds"]
    assert _verdicts(consistent=False)[0] == "fails"
    assert _verdicts(max_q_stable=True)[1] == "fails"
    assert _verdicts(max_q_error=MEASURED_TOLERANCE + 1e-6)[2] == "fails"
    assert _verdicts(max_f_error=MEASURED_TOLERANCE)[2] == "fails"


def test_evidence_carries_the_numbers():
    ev = [c.evidence for c in plant_claims(**BASE)]
    assert "14 of 24" in ev[0]
    assert "170.0 psf" in ev[1] and "+0.500 1/s" in ev[1]
    assert "4.9 %" in ev[2] and "6.0 %" in ev[2] and "9.0 %" in ev[2]
