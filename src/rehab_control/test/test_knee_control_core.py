"""Pure-math tests of the knee assistance controller (report §3.2.2, §4.1)."""
import dataclasses
import importlib
import math
import sys

import pytest

from rehab_control.core.knee_assistance import KneeAssistance
from rehab_control.core.knee_assistance_config import KneeAssistanceConfig
from rehab_control.core.knee_compensation import (
    augmentation_torque_nm,
    estimated_total_torque_nm,
    friction_compensation_nm,
    low_pass_coefficients,
)

DT = 0.001


def _settle(ctl, n, angle=0.0, vel=0.0, force=0.0, est=None, t0=0.0):
    cmd = None
    for i in range(n):
        cmd = ctl.step(t0 + i * DT, angle, vel, force, est)
    return cmd


def test_core_imports_without_rclpy(monkeypatch):
    monkeypatch.setitem(sys.modules, 'rclpy', None)
    for name in ('knee_compensation', 'knee_assistance_config', 'knee_assistance'):
        importlib.reload(importlib.import_module(f'rehab_control.core.{name}'))


@pytest.mark.parametrize('vel,expected', [
    (-1.0, -1.0), (-0.1, -1.0),       # w <= w-: Gamma-
    (0.1, 1.5), (2.0, 1.5),           # w >= w+: Gamma+
    (0.0, 0.25),                      # midpoint of the band
    (0.05, -1.0 + 2.5 * 0.75),        # 3/4 across the band
    (-0.05, -1.0 + 2.5 * 0.25),       # 1/4 across the band
])
def test_friction_compensation_follows_fig_4_8(vel, expected):
    # Gamma- = -1.0 N m, Gamma+ = +1.5 N m, w+ = -w- = 0.1 rad/s.
    assert friction_compensation_nm(vel, -1.0, 1.5, 0.1) == pytest.approx(expected, abs=1e-12)


def test_low_pass_matches_report_4_1_2():
    a, b = low_pass_coefficients(0.001, 1.0 / 20.0)
    assert a == pytest.approx(0.05 / 0.051) and b == pytest.approx(0.001 / 0.051)
    ctl = KneeAssistance(KneeAssistanceConfig(mode='off'))
    ctl.step(0.0, 0.0, 0.0, 0.0)       # filter starts at the first sample (0 N)
    for i in range(1, 51):
        cmd = ctl.step(i * DT, 0.0, 0.0, 1.0)
    assert cmd.filtered_force_n == pytest.approx(1.0 - a ** 50, rel=1e-12)


def test_eq_3_7_and_3_8_numbers():
    # m = 4 kg, l = 0.25 m, I = 1/3 kg m^2, b = 0.2 N m s/rad, theta = 0.3, th' = 1, th'' = -2.
    u_hat = estimated_total_torque_nm(0.3, 1.0, -2.0, 1.0 / 3.0, 4.0, 0.25, 0.2, 9.81)
    assert u_hat == pytest.approx(9.81 * math.sin(0.3) + 0.2 - 2.0 / 3.0, rel=1e-12)
    for k in (0.0, 0.25, 0.5, 0.9):
        u_aug = augmentation_torque_nm(u_hat, k)
        assert u_aug == pytest.approx(k * (u_hat - u_aug), abs=1e-12)  # eq. (3.8) fixed point
    assert augmentation_torque_nm(3.0, 0.5) == pytest.approx(1.0)  # K/(1+K) = 1/3


def test_transparent_at_rest_outputs_gravity_and_friction_midpoint():
    ctl = KneeAssistance(KneeAssistanceConfig(mode='transparent'))
    cmd = _settle(ctl, 200, angle=0.3)
    grav = 1.5 * 9.81 * 0.2 * math.sin(0.3)
    assert cmd.compensation_torque_nm == pytest.approx(grav + 0.25, rel=1e-9)
    assert cmd.torque_nm == pytest.approx(grav + 0.25, rel=1e-9)
    assert cmd.force_loop_torque_nm == 0.0


def test_force_loop_sign_follows_the_wearer():
    ctl = KneeAssistance(KneeAssistanceConfig(mode='transparent', arm_mass_kg=0.0,
                                              friction_extension_nm=0.0, friction_flexion_nm=0.0))
    cmd = _settle(ctl, 1, force=2.0)
    # First sample: filter = 2 N, P = l kp F = 0.3 * 2 * 2, I = l ki F dt.
    assert cmd.force_loop_torque_nm == pytest.approx(0.3 * 2.0 * 2.0 + 0.3 * 15.0 * 2.0 * DT)
    assert cmd.torque_nm > 0.0


def test_assist_setpoint_and_feedforward():
    cfg = KneeAssistanceConfig(mode='assist', assist_gain=0.5, arm_mass_kg=0.0,
                               friction_extension_nm=0.0, friction_flexion_nm=0.0)
    ctl = KneeAssistance(cfg)
    est = (0.3, 0.0, 0.0)
    u_aug = 0.5 / 1.5 * 4.0 * 9.81 * 0.25 * math.sin(0.3)
    f_des = -u_aug / 0.3
    cmd = _settle(ctl, 100, force=f_des, est=est)  # wearer receives exactly u_aug
    assert cmd.assist_torque_nm == pytest.approx(u_aug)
    assert cmd.force_setpoint_n == pytest.approx(f_des)
    assert cmd.force_loop_torque_nm == pytest.approx(0.0, abs=1e-9)
    assert cmd.torque_nm == pytest.approx(u_aug)


def test_assist_with_k_zero_equals_transparent():
    a = KneeAssistance(KneeAssistanceConfig(mode='assist', assist_gain=0.0))
    b = KneeAssistance(KneeAssistanceConfig(mode='transparent'))
    for i in range(300):
        args = (i * DT, 0.3 * math.sin(i * 0.01), 0.3 * math.cos(i * 0.01), math.sin(i * 0.03))
        ca = a.step(*args, estimate=(0.2, 1.0, -1.0))
        cb = b.step(*args)
        assert ca.torque_nm == cb.torque_nm


def test_assist_without_estimate_falls_back_to_transparent():
    ctl = KneeAssistance(KneeAssistanceConfig(mode='assist', assist_gain=0.5))
    assert ctl.step(0.0, 0.3, 0.0, 0.0, None).assist_torque_nm == 0.0


def test_clamp_and_rate_limit():
    ctl = KneeAssistance(KneeAssistanceConfig(mode='transparent'))
    cmd = ctl.step(0.0, 0.0, 0.0, 1000.0)
    assert cmd.clamped and cmd.rate_limited
    assert cmd.torque_nm == pytest.approx(500.0 * DT)  # 0.5 N m per 1 ms step
    prev = cmd.torque_nm
    for i in range(1, 200):
        cmd = ctl.step(i * DT, 0.0, 0.0, 1000.0)
        assert cmd.torque_nm - prev <= 500.0 * DT + 1e-12
        prev = cmd.torque_nm
    assert cmd.torque_nm == 50.0 and cmd.clamped and not cmd.rate_limited
    assert cmd.clamp_count == 200
    assert 99 <= cmd.rate_limit_count <= 100  # 50 N m at 0.5 N m per step (dt from t differences)


def test_assist_gain_validation():
    for bad in (-0.1, 1.0, 1.5, float('nan')):
        with pytest.raises(ValueError, match='assist_gain'):
            KneeAssistanceConfig(assist_gain=bad)
        with pytest.raises(ValueError, match='assist_gain'):
            KneeAssistance(KneeAssistanceConfig()).set_assist_gain(bad)
    ctl = KneeAssistance(KneeAssistanceConfig())
    ctl.set_assist_gain(0.99)
    assert ctl.assist_gain == 0.99


def test_mode_validation():
    with pytest.raises(ValueError, match='mode'):
        KneeAssistanceConfig(mode='boost')
    with pytest.raises(ValueError, match='mode'):
        KneeAssistance(KneeAssistanceConfig()).set_mode('boost')


def test_mode_switch_is_bumpless():
    ctl = KneeAssistance(KneeAssistanceConfig(mode='transparent', arm_mass_kg=0.0,
                                              friction_extension_nm=0.0, friction_flexion_nm=0.0))
    cmd = _settle(ctl, 1000, force=3.0)   # integrator winds up towards its 15 N m bound
    before = cmd.torque_nm
    assert before > 5.0
    ctl.set_mode('off')
    t = 1.0
    prev = before
    for i in range(200):
        cmd = ctl.step(t + i * DT, 0.0, 0.0, 3.0)
        assert abs(cmd.torque_nm - prev) <= 500.0 * DT + 1e-12
        prev = cmd.torque_nm
    assert cmd.torque_nm == 0.0
    ctl.set_mode('transparent')        # integrator was reset: only P + one I sample remains
    cmd = ctl.step(t + 0.2, 0.0, 0.0, 3.0)
    assert cmd.force_loop_torque_nm == pytest.approx(0.3 * 2.0 * 3.0 + 0.3 * 15.0 * 3.0 * DT, rel=1e-6)
    assert cmd.torque_nm == pytest.approx(500.0 * DT)


def test_non_finite_input_ramps_to_zero_and_counts():
    ctl = KneeAssistance(KneeAssistanceConfig(mode='transparent'))
    cmd = _settle(ctl, 100, angle=1.0)
    start = cmd.torque_nm
    assert start > 2.0
    cmd = ctl.step(0.1, float('nan'), 0.0, 0.0)
    assert not cmd.input_valid and cmd.invalid_input_count == 1
    assert cmd.torque_nm == pytest.approx(start - 0.5)
    cmd = ctl.step(0.101, 1.0, 0.0, 0.0, (0.0, float('inf'), 0.0))
    assert cmd.invalid_input_count == 2
    cmd = ctl.step(0.102, 1.0, 0.0, 0.0)
    assert cmd.input_valid


def test_reset_clears_state():
    ctl = KneeAssistance(KneeAssistanceConfig(mode='transparent'))
    _settle(ctl, 50, force=1000.0)
    ctl.reset()
    assert ctl.command.torque_nm == 0.0 and ctl.command.clamp_count == 0
    assert ctl.mode == 'transparent'


@pytest.mark.parametrize('field,value', [
    ('sample_time_s', 0.0), ('torque_limit_nm', 0.0), ('torque_rate_limit_nm_s', -1.0),
    ('cuff_lever_arm_m', 0.0), ('friction_band_rad_s', 0.0), ('force_filter_tau_s', 0.0),
    ('wearer_inertia_kgm2', 0.0), ('wearer_mass_kg', -1.0), ('wearer_com_m', 0.0),
    ('gravity_m_s2', -9.81), ('arm_mass_kg', -1.0), ('arm_com_m', -0.1),
    ('friction_extension_nm', -1.0), ('friction_flexion_nm', -1.0), ('force_kp', -1.0),
    ('force_ki_1_s', -1.0), ('integrator_limit_nm', -1.0), ('wearer_damping_nms_rad', -0.1),
    ('force_kp', float('nan')),
])
def test_config_validation(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(KneeAssistanceConfig(), **{field: value})
