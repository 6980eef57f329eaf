"""A small synthetic aeroelastic plant for testing the linear-design machinery.

Not the package's plant (``gncbench.flutter.model.plant``): a pitch-plunge typical section with the
PAPA mass/stiffness data, quasi-steady circulatory lift filtered by R. T. Jones' two-lag
approximation of Theodorsen's function, a lumped trailing-edge flap and a second-order actuator.
It has the contract's 8 states in the contract's order and flutters between the design
pressures, so the design machinery can be exercised independently of the real plant.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

FT = 0.3048
SLUG = 14.593902937206364
PSF = 47.88025898033584
STATES = ["h", "theta", "hdot", "thetadot", "lag1", "lag2", "delta", "deltadot"]


@dataclass(frozen=True)
class Cond:
    mach: float
    q_psf: float
    speed_of_sound_ftps: float = 1100.0  # the design points' air (airspeed() assumes none)


POINTS = tuple(
    Cond(m, q) for m in (0.50, 0.60, 0.70, 0.77) for q in (100.0, 125.0, 150.0, 175.0, 200.0, 225.0)
)
MAX_Q = Cond(0.77, 225.0)


def synth_plant(cond: Cond, *, outputs=("accel",), gust: bool = False) -> control.StateSpace:
    m = 6.01 * SLUG
    i_th = 2.78 * SLUG * FT**2
    k_h = 2659.0 * 4.4482216152605 / FT
    k_th = 2897.0 * 4.4482216152605 * FT
    b = 8 * 0.0254
    span = 32 * 0.0254
    s_ref = 2 * b * span
    v = cond.mach * 1100.0 * FT
    q = cond.q_psf * PSF
    rho = 2 * q / v**2
    lift_scale = 0.65  # finite span, compressibility (made up; synthetic)
    cla = 2 * np.pi * lift_scale / np.sqrt(1 - cond.mach**2)
    cld, cmd = 0.9 * cla / (2 * np.pi) * 3.0, -0.5
    c_h = 2 * 0.01 * np.sqrt(k_h * m)
    c_th = 2 * 0.01 * np.sqrt(k_th * i_th)
    wa, za = 2 * np.pi * 25.0, 0.7
    # downwash at 3/4 chord: w = V theta + hdot + b/2 thetadot (+ gust)
    wv = np.array([0.0, v, 1.0, b / 2, 0, 0, 0, 0])
    q_eff = 0.5 * wv + np.array([0, 0, 0, 0, 0.165 * 0.0455 * v / b, 0.335 * 0.3 * v / b, 0, 0])
    lift = 0.5 * rho * v * s_ref * cla * q_eff  # lift (up) per state
    lift[6] += q * s_ref * cld * 0.3
    mom = lift * (b / 2)
    mom[6] = 0.5 * q * s_ref * cla * 0.5 * (b / 2) * 0.0 + q * s_ref * 2 * b * cmd * 0.3 * 0.2
    a = np.zeros((8, 8))
    a[0, 2] = a[1, 3] = 1.0
    a[2, :] = -lift / m
    a[2, 0] -= k_h / m
    a[2, 2] -= c_h / m
    a[3, :] = mom / i_th
    a[3, 1] -= k_th / i_th
    a[3, 3] -= c_th / i_th
    a[4, :] = wv
    a[4, 4] -= 0.0455 * v / b
    a[5, :] = wv
    a[5, 5] -= 0.3 * v / b
    a[6, 7] = 1.0
    a[7, 6] = -(wa**2)
    a[7, 7] = -2 * za * wa
    b_u = np.zeros((8, 1))
    b_u[7, 0] = wa**2
    # flap apparent-mass coupling through deltaddot: gives the accelerometer a feed-through
    a[2, 6:] += -1e-4 * a[7, 6:]
    a[3, 6:] += 5e-4 * a[7, 6:]
    b_u[2, 0], b_u[3, 0] = -1e-4 * wa**2, 5e-4 * wa**2
    b_w = np.zeros((8, 1))
    gl = 0.5 * rho * v * s_ref * cla * 0.5
    b_w[2, 0], b_w[3, 0], b_w[4, 0], b_w[5, 0] = -gl / m, gl * b / 2 / i_th, 1.0, 1.0
    bb = np.hstack([b_u, b_w]) if gust else b_u
    rows = []
    for o in outputs:
        if o == "accel":
            rows.append(-(a[2] + b * a[3]))
        else:
            rows.append(np.eye(8)[STATES.index(o)])
    c = np.array(rows)
    d = np.zeros((len(outputs), bb.shape[1]))
    if "accel" in outputs:
        i = list(outputs).index("accel")
        d[i, :] = -(bb[2] + b * bb[3])
    inputs = ["delta_cmd", "w_gust"] if gust else ["delta_cmd"]
    return control.ss(a, bb, c, d, states=STATES, inputs=inputs, outputs=list(outputs))
