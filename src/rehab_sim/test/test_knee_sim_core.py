"""Tests of the knee orthosis + wearer simulator core (report §3.1, ch. 1.2)."""
import dataclasses
import importlib
import math
import sys
import time

import mujoco
import numpy as np
import pytest

from rehab_sim.core.knee_movement import DesiredMovement, MovementConfig
from rehab_sim.core.knee_sim_config import KneeSimConfig
from rehab_sim.core.knee_simulator import KneeSimulator

G = 9.81


def _quiet(**kw):
    """Config without wearer, noise, friction or damping, overridable."""
    base = dict(wearer_enabled=False, force_noise_std_n=0.0, friction_extension_nm=0.0,
                friction_flexion_nm=0.0, arm_viscous_nms_rad=0.0, shank_damping_nms_rad=0.0)
    base.update(kw)
    return KneeSimConfig(**base)


def test_core_imports_without_rclpy(monkeypatch):
    monkeypatch.setitem(sys.modules, 'rclpy', None)
    for name in ('knee_movement', 'knee_sim_config', 'knee_simulator'):
        importlib.reload(importlib.import_module(f'rehab_sim.core.{name}'))


def test_reflected_inertia_matches_appendix_code():
    # Appendix [6]: (0.134e-4 + 0.360e-4) kg m^2 at the motor, n = 120.
    assert KneeSimConfig().reflected_inertia_kgm2 == pytest.approx(0.494e-4 * 120 ** 2, rel=1e-12)


def test_free_pendulum_period_matches_small_oscillation_formula():
    sim = KneeSimulator(_quiet(), MovementConfig(amplitude_rad=0.02, frequency_hz=0.5), seed=0)
    n = 8000
    ang = np.empty(n)
    for i in range(n):
        sim.step(0.0)
        ang[i] = sim.state.angle_rad
    t = (np.arange(n) + 1) * 1e-3
    up = np.where((ang[:-1] < 0.0) & (ang[1:] >= 0.0))[0]
    tc = t[up] - ang[up] * 1e-3 / (ang[up + 1] - ang[up])  # linear interpolation
    period = float(np.mean(np.diff(tc)))
    # Independent: linearised 2-DoF system M q'' + K q = 0, arm inertia (I_rotor + I_HD) n^2
    # + I_arm, shank I, gravity stiffness m g l, cuff stiffness k_c between them.
    ja = (0.134e-4 + 0.360e-4) * 120 ** 2 + 0.08
    js = 4.0 * 0.5 ** 2 / 3.0
    kc = 800.0
    mass = np.diag([ja, js])
    stiff = np.array([[G * 1.5 * 0.2 + kc, -kc], [-kc, G * 4.0 * 0.25 + kc]])
    w_slow = math.sqrt(min(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real))
    assert len(tc) >= 3
    assert period == pytest.approx(2 * math.pi / w_slow, rel=1e-3)
    # Rigid-cuff limit T = 2 pi sqrt(J_total / (g sum m l)) is within 1 %.
    rigid = 2 * math.pi * math.sqrt((ja + js) / (G * (1.5 * 0.2 + 4.0 * 0.25)))
    assert period == pytest.approx(rigid, rel=1e-2)


def test_cuff_force_is_the_tendon_spring_damper_law():
    sim = KneeSimulator(_quiet(), MovementConfig(amplitude_rad=0.0), seed=0)
    sim.step(5.0, n_steps=30)  # the motor drives the arm, the limp shank lags
    s = sim.state
    k, c, lever = 800.0, 8.0, 0.3
    law = (k * (s.shank_angle_rad - s.angle_rad)
           + c * (s.shank_velocity_rad_s - s.velocity_rad_s)) / lever
    assert abs(s.interaction_force_true_n) > 1.0
    assert s.interaction_force_true_n == pytest.approx(law, rel=1e-9)
    # The MJCF tendon applies exactly this torque to the arm joint.
    mujoco.mj_forward(sim.model, sim.data)
    applied = sim.data.qfrc_spring[0] + sim.data.qfrc_damper[0]
    assert s.interaction_force_true_n * lever == pytest.approx(applied, rel=1e-6)
    assert s.interaction_force_true_n < 0.0  # the arm leads: the wearer holds it back


def test_friction_differs_by_direction():
    sim = KneeSimulator(KneeSimConfig(), MovementConfig(), seed=0)
    assert sim.friction_torque(1.0) == pytest.approx(-1.5, rel=1e-6)
    assert sim.friction_torque(-1.0) == pytest.approx(1.0, rel=1e-6)
    # Dynamics, no gravity: v(t) = (tau - F_dir) t / J.
    j = KneeSimConfig().orthosis_inertia_kgm2 + 4.0 * 0.25 / 3.0
    for tau, fric in ((4.0, 1.5), (-4.0, -1.0)):
        cfg = _quiet(gravity_m_s2=0.0, friction_extension_nm=1.5, friction_flexion_nm=1.0)
        sim = KneeSimulator(cfg, MovementConfig(amplitude_rad=0.0), seed=0)
        sim.step(tau, n_steps=500)
        assert sim.state.velocity_rad_s == pytest.approx((tau - fric) * 0.5 / j, rel=0.02)


def test_motor_torque_saturation_and_speed_limit():
    cfg = KneeSimConfig(wearer_enabled=False, gravity_m_s2=0.0)
    sim = KneeSimulator(cfg, MovementConfig(amplitude_rad=0.0), seed=0)
    assert sim.limit_motor_torque(30.0, 0.5) == 30.0
    assert sim.limit_motor_torque(30.0, 0.95 * cfg.speed_limit_rad_s) == pytest.approx(15.0)
    assert sim.limit_motor_torque(30.0, 1.1 * cfg.speed_limit_rad_s) == 0.0
    assert sim.limit_motor_torque(-30.0, 1.1 * cfg.speed_limit_rad_s) == -30.0
    sim.step(100.0)
    assert sim.state.motor_torque_applied_nm == 50.0
    vel = np.empty(1500)
    for i in range(1500):
        sim.step(100.0)
        vel[i] = sim.state.velocity_rad_s
    # The mean speed settles in the derating band, below 110 deg/s.
    mean_v = float(np.mean(vel[-500:]))
    assert math.radians(110.0) * 0.9 <= mean_v <= math.radians(110.0)
    sim.step(-100.0)  # braking is never derated
    assert sim.state.motor_torque_applied_nm == -50.0


def test_wearer_tracks_sine_with_orthosis_off():
    sim = KneeSimulator(KneeSimConfig(), MovementConfig(amplitude_rad=math.radians(25), frequency_hz=0.6),
                        seed=1)
    n = 10000
    err = np.empty(n)
    hum = np.empty(n)
    for i in range(n):
        sim.step(0.0)
        err[i] = sim.state.shank_angle_rad - sim.state.desired_angle_rad
        hum[i] = sim.state.human_torque_nm
    assert math.degrees(float(np.sqrt(np.mean(err ** 2)))) < 1.0
    assert np.max(np.abs(hum)) < 60.0


def test_frequency_step_is_phase_continuous():
    # Report simulation 2: omega 2 pi -> pi at 40 s.
    mv = DesiredMovement(MovementConfig(kind='step', amplitude_rad=math.pi / 2, frequency_hz=1.0,
                                        step_time_s=40.0, frequency_after_step_hz=0.5))
    eps = 1e-6
    a0, v0, _, w0, p0 = mv.evaluate(40.0 - eps)
    a1, v1, _, w1, p1 = mv.evaluate(40.0 + eps)
    assert w0 == pytest.approx(2 * math.pi) and w1 == pytest.approx(math.pi)
    assert abs(a1 - a0) < 1e-4
    assert abs((p1 - p0 + math.pi) % (2 * math.pi) - math.pi) < 1e-4
    assert 0.0 <= p0 < 2 * math.pi and 0.0 <= p1 < 2 * math.pi
    # Phase at 41 s = 40 * 2 pi + pi (mod 2 pi) = pi.
    assert mv.evaluate(41.0)[4] == pytest.approx(math.pi, abs=1e-9)
    # Velocity continuous in sign/shape, scaled by the new frequency.
    assert v1 == pytest.approx(v0 * 0.5, abs=1e-4)


def test_multi_harmonic_movement_and_derivatives():
    harm = ((0.3, 0.5, 0.0), (0.1, 1.5, 0.7))
    mv = DesiredMovement(MovementConfig(kind='multi', offset_rad=0.1, harmonics=harm))
    t = 1.234
    expected = 0.1 + sum(a * math.sin(2 * math.pi * f * t + p) for a, f, p in harm)
    ang, vel, acc, w, ph = mv.evaluate(t)
    assert ang == pytest.approx(expected, abs=1e-12)
    h = 1e-5
    assert vel == pytest.approx((mv.evaluate(t + h)[0] - mv.evaluate(t - h)[0]) / (2 * h), rel=1e-6)
    assert acc == pytest.approx((mv.evaluate(t + h)[1] - mv.evaluate(t - h)[1]) / (2 * h), rel=1e-5)
    assert w == pytest.approx(math.pi)
    assert ph == pytest.approx((math.pi * t) % (2 * math.pi))


def _trajectory(seed):
    sim = KneeSimulator(KneeSimConfig(), MovementConfig(), seed=seed)
    out = np.empty((500, 3))
    for i in range(500):
        sim.step(0.5 * math.sin(i * 1e-2))
        s = sim.state
        out[i] = (s.angle_rad, s.interaction_force_n, s.human_torque_nm)
    return out


def test_same_seed_same_trajectory_and_reset_repeats():
    a, b, c = _trajectory(7), _trajectory(7), _trajectory(8)
    assert np.array_equal(a, b)
    assert not np.array_equal(a[:, 1], c[:, 1])  # the noise differs
    sim = KneeSimulator(KneeSimConfig(), MovementConfig(), seed=7)
    sim.step(0.0, n_steps=100)
    f100 = sim.state.interaction_force_n
    sim.reset()
    assert sim.state.time_s == 0.0
    sim.step(0.0, n_steps=100)
    assert sim.state.interaction_force_n == f100


def test_state_is_updated_in_place_and_noise_level():
    sim = KneeSimulator(KneeSimConfig(force_noise_std_n=0.5), MovementConfig(), seed=3)
    state = sim.state
    diff = np.empty(4000)
    for i in range(4000):
        sim.step(0.0)
        diff[i] = state.interaction_force_n - state.interaction_force_true_n
    assert sim.state is state
    assert float(np.std(diff)) == pytest.approx(0.5, rel=0.05)


def test_step_cost_is_cheap():
    sim = KneeSimulator(KneeSimConfig(), MovementConfig(), seed=0)
    n = 5000
    t0 = time.perf_counter()
    for _ in range(n):
        sim.step(0.0)
    us = (time.perf_counter() - t0) / n * 1e6
    print(f'knee sim step: {us:.1f} us')  # reported, not asserted (loaded machine)


@pytest.mark.parametrize('field,value', [
    ('timestep_s', 0.0), ('timestep_s', 0.02), ('gear_ratio', 0.0), ('torque_limit_nm', -1.0),
    ('speed_limit_rad_s', 0.0), ('speed_derating_fraction', 0.0), ('speed_derating_fraction', 1.5),
    ('arm_mass_kg', -1.0), ('arm_inertia_kgm2', 0.05), ('arm_viscous_nms_rad', -0.1),
    ('friction_extension_nm', -1.0), ('friction_flexion_nm', -1.0), ('friction_smoothing_rad_s', 0.0),
    ('shank_mass_kg', 0.0), ('shank_com_m', 0.0), ('shank_inertia_kgm2', 0.2),
    ('shank_damping_nms_rad', -0.1), ('cuff_stiffness_nm_rad', 0.0), ('cuff_damping_nms_rad', -1.0),
    ('cuff_lever_arm_m', 0.0), ('force_noise_std_n', -0.1), ('wearer_kp_nm_rad', -1.0),
    ('wearer_ki_nm_rad_s', -1.0), ('wearer_kd_nms_rad', -1.0), ('wearer_torque_limit_nm', 0.0),
    ('wearer_enabled', 1), ('gravity_m_s2', float('nan')), ('motor_rotor_inertia_kgm2', -1e-5),
    ('harmonic_drive_inertia_kgm2', -1e-5),
])
def test_sim_config_validation(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(KneeSimConfig(), **{field: value})


@pytest.mark.parametrize('kw,field', [
    (dict(kind='square'), 'kind'), (dict(amplitude_rad=-0.1), 'amplitude_rad'),
    (dict(frequency_hz=0.0), 'frequency_hz'), (dict(frequency_after_step_hz=-1.0), 'frequency_after_step_hz'),
    (dict(step_time_s=-1.0), 'step_time_s'), (dict(offset_rad=float('inf')), 'offset_rad'),
    (dict(phase_rad=float('nan')), 'phase_rad'),
    (dict(harmonics=()), 'harmonics'), (dict(harmonics=((0.1, 0.0, 0.0),)), 'harmonics'),
    (dict(harmonics=((0.1, 1.0),)), 'harmonics'),
])
def test_movement_config_validation(kw, field):
    with pytest.raises(ValueError, match=field):
        MovementConfig(**kw)


def test_step_rejects_non_finite_torque():
    sim = KneeSimulator(KneeSimConfig(), MovementConfig(), seed=0)
    with pytest.raises(ValueError, match='motor_torque_nm'):
        sim.step(float('nan'))
