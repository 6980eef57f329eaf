"""The open-loop claims of the flutter note, and the model's check against the measured points.

The report (:mod:`gncbench.report.flutter_plant_section`) computes the boundary, the design
points and the calibration with the model and analysis layers and renders the verdicts judged
here.
"""

from __future__ import annotations

from gncbench.claims import Claim

__all__ = ["MEASURED_TOLERANCE", "plant_claims"]

MEASURED_TOLERANCE: float = 0.05
"""Largest relative error in flutter pressure and frequency accepted against a measured point."""


def plant_claims(*, n_stable: int, consistent: bool, max_q_stable: bool,
                 max_q_max_real_eig: float, flutter_q_psf_077: float, flutter_hz_077: float,
                 max_q_error: float, max_f_error: float, loo_q_error_max: float,
                 uncalibrated_q_error_max: float) -> list[Claim]:
    """Judge the open-loop claims on the model's numbers.

    Parameters
    ----------
    n_stable : int
        Design points stable open loop (of 24).
    consistent : bool
        Open-loop stability agrees with ``q < q_f`` at every design point.
    max_q_stable : bool
        The maximum dynamic pressure point (Mach 0.77, 225 psf) is stable open loop.
    max_q_max_real_eig : float
        Largest real part of the open-loop eigenvalues there, 1/s.
    flutter_q_psf_077, flutter_hz_077 : float
        Open-loop flutter point at Mach 0.77: dynamic pressure, psf, and frequency, Hz.
    max_q_error, max_f_error : float
        Largest relative error against the measured flutter points in pressure and
        frequency (-).
    loo_q_error_max : float
        Largest leave-one-out relative error in pressure of the calibration (-).
    uncalibrated_q_error_max : float
        Largest relative error in pressure without the fitted factor (-).

    Returns
    -------
    list of Claim
        The three claims with their verdicts and evidence.
    """
    return [
        Claim(
            note="Flutter note, Sec. III (the design points)",
            claim="Design points below the open-loop flutter boundary are stable open loop; "
            "those above are not.",
            verdict="holds" if consistent else "fails",
            evidence=f"{n_stable} of 24 design points stable; stability agrees with q < q_f "
            f"at every point: {consistent}.",
        ),
        Claim(
            note="Flutter note, Sec. IV (the maximum dynamic pressure design point)",
            claim="The maximum dynamic pressure design point (Mach 0.77, 225 psf) needs "
            "flutter suppression (it is above the open-loop boundary).",
            verdict="holds" if not max_q_stable else "fails",
            evidence=f"open-loop flutter at Mach 0.77: {flutter_q_psf_077:.1f} psf, "
            f"{flutter_hz_077:.2f} Hz; max Re(eig) at 225 psf = {max_q_max_real_eig:+.3f} 1/s.",
        ),
        Claim(
            note="Model check: the measured open-loop flutter points of the wing in air "
            "(Benchmark Models Program; Rivera et al., NASA TM-104211)",
            claim="The model's flutter pressure and frequency are within 5 % of every "
            "measured point.",
            verdict="holds" if max(max_q_error, max_f_error) < MEASURED_TOLERANCE else "fails",
            evidence=f"max |q error| {100 * max_q_error:.1f} %, max |f error| "
            f"{100 * max_f_error:.1f} % with one fitted factor (leave-one-out q error up to "
            f"{100 * loo_q_error_max:.1f} %; without it "
            f"{100 * uncalibrated_q_error_max:.1f} %).",
        ),
    ]
