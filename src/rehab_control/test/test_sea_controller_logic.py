"""Outer SEA loop (thesis eq. (2.5)-(2.6)): discrete PI, modes, clamps, safe state, config."""

import sys

import numpy as np
import pytest
from scipy import signal

from rehab_control.core.frequency_response import bandwidth_from_frf, estimate_frf, multisine
from rehab_control.core.sea_controller import SeaControllerConfig, SeaMode, SeaTorqueController, lopes_controller_config
from rehab_control.core.sea_impedance import displayed_stiffness, stiffness_gain_for_display

Z = np.zeros(2)
TQ = np.array([SeaMode.TORQUE, SeaMode.TORQUE])


def test_pi_law_and_1000_updates_per_second():
    c = SeaTorqueController(SeaControllerConfig(), 2)
    assert c.config.period_s == 0.001
    e = np.array([1.0, -2.0])
    for k in range(1000):
        o = c.step(c.config.period_s, Z, Z, Z, TQ, torque_ref_nm=e)
    assert c.counters.n_updates == 1000
    # w = P_o e + I_o * sum(e dt) with 999 prior integrations (forward Euler)
    np.testing.assert_allclose(o.motor_velocity_ref_rad_s, 0.8 * e + 0.8 / 3 * e * 0.999)


def test_zero_torque_mode_regulates_to_zero():
    c = SeaTorqueController(SeaControllerConfig(), 2)
    o = c.step(1e-3, np.array([2.0, -1.0]), Z, Z, np.zeros(2, dtype=int),
               torque_ref_nm=np.array([5.0, 5.0]))
    np.testing.assert_allclose(o.torque_ref_nm, 0.0)
    np.testing.assert_allclose(o.motor_velocity_ref_rad_s, [-1.6, 0.8])


def test_impedance_reference_and_gain_clamp():
    c = SeaTorqueController(SeaControllerConfig(max_stiffness_nm_per_rad=155.0), 2)
    modes = np.array([SeaMode.IMPEDANCE] * 2)
    o = c.step(1e-3, Z, np.array([0.1, 0.0]), np.array([0.0, 1.0]), modes,
               torque_ref_nm=np.array([1.0, 0.0]), angle_ref_rad=np.array([0.2, 0.0]),
               stiffness_nm_per_rad=np.array([50.0, 300.0]),
               damping_nm_s_per_rad=np.array([2.0, 0.0]))
    assert o.torque_ref_nm[0] == pytest.approx(1.0 + 50 * 0.1 + 2.0 * (0 - 0))
    assert o.gain_clamped.tolist() == [False, True]
    o = c.step(1e-3, Z, np.array([0.0, -0.1]), Z, modes,
               stiffness_nm_per_rad=np.array([50.0, 300.0]))
    assert o.gain_clamped.tolist() == [False, True]
    assert o.torque_ref_nm[1] == pytest.approx(155.0 * 0.1)


def test_torque_and_velocity_clamps_with_anti_windup():
    cfg = SeaControllerConfig(torque_ref_limit_nm=10.0, motor_velocity_limit_rad_s=2.0)
    c = SeaTorqueController(cfg, 2)
    for _ in range(2000):
        o = c.step(1e-3, Z, Z, Z, TQ, torque_ref_nm=np.array([50.0, 1.0]))
    assert o.torque_ref_nm.tolist() == [10.0, 1.0]
    assert o.torque_ref_clamped.tolist() == [True, False]
    assert o.velocity_clamped.tolist() == [True, False]
    assert c.counters.torque_ref_clamped.tolist() == [2000, 0]
    # integrator frozen: one step with opposite error leaves the clamp at once
    o = c.step(1e-3, np.array([10.0, 0.0]) + 1.0, Z, Z, TQ, torque_ref_nm=np.array([10.0, 1.0]))
    assert o.motor_velocity_ref_rad_s[0] < 2.0


@pytest.mark.parametrize("all_joints, expected", [(True, [True, True]), (False, [True, False])])
def test_range_of_motion_fault_latches_zero_torque(all_joints, expected):
    cfg = SeaControllerConfig(joint_lower_limit_rad=-1.0, joint_upper_limit_rad=1.0,
                              fault_all_joints=all_joints)
    c = SeaTorqueController(cfg, 2)
    o = c.step(1e-3, Z, np.array([1.2, 0.0]), Z, TQ, torque_ref_nm=np.array([3.0, 3.0]))
    assert o.rom_violation.tolist() == [True, False]
    assert o.fault.tolist() == expected
    assert o.torque_ref_nm.tolist() == [0.0 if f else 3.0 for f in expected]
    o = c.step(1e-3, Z, Z, Z, TQ, torque_ref_nm=np.array([3.0, 3.0]))   # back in range
    assert o.fault.tolist() == expected                                 # still latched
    c.clear_faults()
    o = c.step(1e-3, Z, Z, Z, TQ, torque_ref_nm=np.array([3.0, 3.0]))
    assert o.fault.tolist() == [False, False] and o.torque_ref_nm.tolist() == [3.0, 3.0]


def test_nonfinite_inputs_go_to_safe_state():
    c = SeaTorqueController(SeaControllerConfig(fault_all_joints=False), 3)
    modes = np.full(3, int(SeaMode.TORQUE))
    o = c.step(1e-3, np.array([np.nan, 1.0, 1.0]), np.array([0.0, np.inf, 0.0]), np.zeros(3),
               modes, torque_ref_nm=np.array([2.0, 2.0, np.nan]))
    assert o.nonfinite_input.tolist() == [True, True, True]
    assert o.fault.tolist() == [True, True, False]           # references do not latch
    assert o.motor_velocity_ref_rad_s[0] == 0.0               # tau_L unknown: hold motor
    assert o.motor_velocity_ref_rad_s[1] == pytest.approx(-0.8)   # zero-torque on tau_L=1
    assert o.effective_mode.tolist() == [0, 0, 0]
    assert np.all(np.isfinite(o.motor_velocity_ref_rad_s))


def test_step_argument_validation():
    c = SeaTorqueController(SeaControllerConfig(), 2)
    with pytest.raises(ValueError, match="dt_s"):
        c.step(0.0, Z, Z, Z, TQ)
    with pytest.raises(ValueError, match="dt_s"):
        c.step(0.5, Z, Z, Z, TQ)
    with pytest.raises(ValueError, match="modes"):
        c.step(1e-3, Z, Z, Z, np.array([0, 3]))
    with pytest.raises(ValueError, match="spring_torque_nm"):
        c.step(1e-3, np.zeros(3), Z, Z, TQ)
    with pytest.raises(ValueError, match="n_joints"):
        SeaTorqueController(SeaControllerConfig(), 0)
    with pytest.raises(ValueError, match="p_o_rad_s_per_nm"):
        SeaTorqueController(SeaControllerConfig(p_o_rad_s_per_nm=(0.8, 0.8, 0.8)), 2)


@pytest.mark.parametrize("kw, field", [
    (dict(period_s=0.0), "period_s"), (dict(max_dt_s=-1.0), "max_dt_s"),
    (dict(period_s=0.01, max_dt_s=0.005), "max_dt_s"),
    (dict(p_o_rad_s_per_nm=-0.1), "p_o_rad_s_per_nm"),
    (dict(i_o_rad_s_per_nm_s=float("nan")), "i_o_rad_s_per_nm_s"),
    (dict(d_o_rad_per_nm=-1.0), "d_o_rad_per_nm"), (dict(d_filter_s=-1.0), "d_filter_s"),
    (dict(d_o_rad_per_nm=0.05, d_filter_s=0.0), "d_filter_s"),
    (dict(torque_ref_limit_nm=0.0), "torque_ref_limit_nm"),
    (dict(motor_velocity_limit_rad_s=(1.0, -1.0)), "motor_velocity_limit_rad_s"),
    (dict(max_stiffness_nm_per_rad=-1.0), "max_stiffness_nm_per_rad"),
    (dict(max_damping_nm_s_per_rad=float("inf")), "max_damping_nm_s_per_rad"),
    (dict(joint_lower_limit_rad=float("nan")), "joint_lower_limit_rad"),
    (dict(joint_upper_limit_rad=float("nan")), "joint_upper_limit_rad"),
    (dict(joint_lower_limit_rad=1.0, joint_upper_limit_rad=0.0), "joint_upper_limit_rad")])
def test_config_validation(kw, field):
    with pytest.raises(ValueError, match=field):
        SeaControllerConfig(**kw)


def test_lopes_config_and_stiffness_mapping():
    c = SeaTorqueController(lopes_controller_config(), 8)
    assert c.n_joints == 8
    # (2.17): K_disp = P Po Pi/(1+Po Pi); P = 155 -> 124; inverse gives back 155
    assert displayed_stiffness(155.0, 0.8, 5.0) == pytest.approx(124.0)
    assert stiffness_gain_for_display(155.0, 0.8, 5.0) == pytest.approx(193.75)
    with pytest.raises(ValueError, match="p_o_rad_s_per_nm"):
        stiffness_gain_for_display(1.0, 0.0, 5.0)


def test_frf_estimate_and_bandwidth_of_a_known_filter():
    # 2nd-order low-pass, wn = 2 pi 10 Hz, zeta = 0.7, discretised exactly (ZOH) at 1 kHz
    wn, zeta, dt = 2 * np.pi * 10.0, 0.7, 1e-3
    sysd = signal.cont2discrete(([wn ** 2], [1, 2 * zeta * wn, wn ** 2]), dt, method="bilinear")
    f = np.arange(1, 61) * 0.5
    n = 4000
    u = multisine(f, 0.1, dt, n)
    _, y = signal.dlsim((sysd[0], sysd[1], sysd[2]), u)
    h = estimate_frf(u[2000:], y[2000:, 0], f, dt, 2.0)
    _, h_ref = signal.freqz(sysd[0].ravel(), sysd[1], worN=f, fs=1 / dt)
    np.testing.assert_allclose(h, h_ref, rtol=1e-6, atol=1e-8)
    bw, ph = bandwidth_from_frf(f, h)
    # exact continuous -3 dB frequency for zeta = 0.7 is 10 * 1.0075 Hz, phase ~ -90.4 deg
    z2 = 1 - 2 * zeta ** 2
    assert bw == pytest.approx(10.0 * np.sqrt(z2 + np.sqrt(z2 ** 2 + 1)), rel=0.01)
    assert ph == pytest.approx(-90.0, abs=3.0)
    with pytest.raises(ValueError):
        bandwidth_from_frf(f[:5], h[:5])


def test_core_imports_without_rclpy(monkeypatch):
    monkeypatch.setitem(sys.modules, "rclpy", None)
    import importlib

    import rehab_control.core.sea_controller as mod
    importlib.reload(mod)
