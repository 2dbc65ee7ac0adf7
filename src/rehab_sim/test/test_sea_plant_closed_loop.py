"""Plant + cascaded controller closed loop: SEA-T7 bandwidth, zero torque, impedance (SEA-C*)."""

import numpy as np
import pytest
from scipy import signal

from rehab_control.core.frequency_response import bandwidth_from_frf, estimate_frf, multisine
from rehab_control.core.sea_controller import SeaControllerConfig, SeaMode, SeaTorqueController
from rehab_sim.core.sea_params import SeaJointParams, SeaPlantConfig
from rehab_sim.core.sea_plant import SeaPlant

DT = 1e-3


def _expected_bw(v):
    """Independent: tau_L/tau_ref = K Gi Go / (J s^2 + (v + Gi) s + K (1 + Gi Go)), phi_L = 0."""
    J, K, Po, Pi = 0.13, 155.0, 0.8, 5.0
    Io, Ii = Po / 3, Pi / 3
    num = K * np.polymul([Pi, Ii], [Po, Io])
    den = np.polyadd(np.polymul([J, v, 0.0], [1.0, 0.0, 0.0]),
                     np.polymul([Pi, Ii], [1.0, 0.0, 0.0]))
    den = np.polyadd(den, K * np.polyadd(np.polymul([Pi, Ii], [Po, Io]), [1.0, 0.0, 0.0]))
    f = np.logspace(0, 2, 20001)
    _, h = signal.freqs(num, den, worN=2 * np.pi * f)
    return bandwidth_from_frf(f, h)


def _loop(v, modes, n, ref_fn=None, q_fn=None, **ctl_kw):
    plant = SeaPlant(SeaPlantConfig(joints=(SeaJointParams(motor_viscous_nm_s_per_rad=v),)))
    ctl = SeaTorqueController(SeaControllerConfig(), 1)
    o = plant.output
    y, tau_a = np.zeros(n), np.zeros(n)
    for k in range(n):
        q = np.zeros(1) if q_fn is None else q_fn(k * DT)
        qd = np.zeros(1) if q_fn is None else (q_fn(k * DT + 1e-6) - q) / 1e-6
        y[k] = o.spring_torque_nm[0]
        ref = {} if ref_fn is None else ref_fn(k)
        c = ctl.step(DT, o.spring_torque_nm, q, qd, modes, **ref, **ctl_kw)
        plant.step(DT, c.motor_velocity_ref_rad_s, joint_angle_rad=q, joint_velocity_rad_s=qd)
        tau_a[k] = o.motor_torque_nm[0]
    return y, tau_a, ctl


@pytest.mark.parametrize("v, bw_exp, ph_exp", [(4.0, 14.6, -111.0), (0.0, 17.0, -143.0)])
def test_sea_t7_restrained_joint_bandwidth(v, bw_exp, ph_exp):
    bw_lin, ph_lin = _expected_bw(v)       # continuous model, spec SEA-T7 numbers
    assert bw_lin == pytest.approx(bw_exp, abs=0.1) and ph_lin == pytest.approx(ph_exp, abs=1.0)
    period = 2.0
    f = np.arange(1, 61) * 0.5                 # 0.5..30 Hz, periodic over 2 s
    n = int(3 * period / DT)
    u = multisine(f, 0.05, DT, n)              # small: no saturation
    y, tau_a, _ = _loop(v, np.array([SeaMode.TORQUE]), n,
                        ref_fn=lambda k: {"torque_ref_nm": u[k:k + 1]})
    assert np.max(np.abs(tau_a)) < 40.0
    m = int(period / DT)
    bw, ph = bandwidth_from_frf(f, estimate_frf(u[m:], y[m:], f, DT, m * DT))
    # tolerance: 1 kHz ZOH + one-tick measurement adds ~0.5-1 ms delay (3-5 deg at 15 Hz)
    assert bw == pytest.approx(bw_lin, abs=1.5)
    assert ph == pytest.approx(ph_lin, abs=10.0)


def test_step_response_tracks_without_static_error():
    n = 3000
    y, _, _ = _loop(4.0, np.array([SeaMode.TORQUE]), n,
                    ref_fn=lambda k: {"torque_ref_nm": np.array([2.0])})
    t = np.arange(n) * DT
    assert np.max(y) < 2.0 * 1.3                      # bounded overshoot
    assert np.mean(np.abs(y[t > 0.1][:100] - 2.0)) < 0.4 * 2.0     # fast part ~ 10 ms
    # integrators remove the static error (continuous model DC gain = 1)
    assert y[-1] == pytest.approx(2.0, rel=0.05)


@pytest.mark.parametrize("v, fq", [(4.0, 1.0), (0.0, 1.0), (4.0, 0.5)])
def test_zero_torque_mode_is_transparent_while_load_moves(v, fq):
    # SEA-T8: phi_L = A sin(2 pi f t), tau_ref = 0. Independent linear prediction from (2.3),
    # (2.5)-(2.7): tau_L/phi_L = -M / (M/K + Gi Go + 1), M = J s^2 + (v + Gi) s.
    amp, J, K = 0.3, 0.13, 155.0
    s = 2j * np.pi * fq
    gi, go = 5.0 + 5.0 / 3.0 / s, 0.8 + 0.8 / 3.0 / s
    mm = J * s ** 2 + (v + gi) * s
    expected_peak = abs(-mm / (mm / K + gi * go + 1.0)) * amp
    n = int(2.0 / fq / DT) + 1500
    y, _, _ = _loop(v, np.array([SeaMode.ZERO_TORQUE]), n,
                    q_fn=lambda t: np.array([amp * np.sin(2 * np.pi * fq * t)]))
    peak = np.max(np.abs(y[1500:]))
    assert peak == pytest.approx(expected_peak, rel=0.1)
    assert peak < 5.0                          # thesis §2.4.1: hardware max ~5 Nm
    assert peak < 0.1 * K * amp                # far below the bare spring (46.5 Nm)


def test_impedance_mode_renders_static_stiffness():
    # Fig. 2.4: tau_ref = P (phi_ref - phi); static: tau_L = P * dphi (integrators on)
    P, dphi = 50.0, 0.1
    y, _, _ = _loop(4.0, np.array([SeaMode.IMPEDANCE]), 4000,
                    ref_fn=lambda k: {"angle_ref_rad": np.array([dphi]),
                                      "stiffness_nm_per_rad": np.array([P])})
    assert y[-1] == pytest.approx(P * dphi, rel=0.03)
