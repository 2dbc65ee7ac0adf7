"""LOPES simulator core (no ROS): SEA coupling, cuffs, body-weight support, wearer, commands, config."""
import math
import time

import mujoco
import numpy as np
import pytest

from rehab_description import urdf_path
from rehab_sim.core.lopes_command import MODE_MOTOR_VELOCITY, MODE_OFF, MODE_TORQUE, LopesCommand, parse_command
from rehab_sim.core.lopes_gait import NormalGait, stride_frequency_hz
from rehab_sim.core.lopes_sim_config import LopesSimConfig
from rehab_sim.core.lopes_simulator import ACTUATED_JOINT_NAMES, EXO_JOINT_NAMES, LopesSimulator

URDF = urdf_path()
P_O, I_O = 0.8, 0.8 / 3.0   # thesis §2.4.1 outer-loop gains


def velocity(values):
    return LopesCommand(np.zeros(8, dtype=bool), np.asarray(values, dtype=float), 0)


def run_zero_torque(config, seconds=5.0, seed=1, skip_s=2.0):
    """Outer PI torque loop of thesis eq. (2.6) with tau_L,ref = 0; returns RMS over t > skip_s."""
    sim = LopesSimulator(config, URDF, seed=seed)
    integral, rows = np.zeros(8), []
    s = sim.state
    for i in range(int(seconds * 1000)):
        e = -s.spring_torque_nm
        integral += e * 1e-3
        sim.step(velocity(P_O * e + I_O * integral))
        if i >= skip_s * 1000:
            rows.append(np.concatenate([s.wearer_position_rad - s.desired_position_rad, s.spring_torque_nm,
                                        s.voluntary_torque_nm, s.cuff_torque_nm]))
    rms = np.sqrt(np.mean(np.array(rows) ** 2, axis=0))
    return sim, dict(err=rms[:6], tau_l=rms[6:14], vol=rms[14:20], cuff=rms[20:26])


def test_model_has_exo_wearer_and_cuffs():
    sim = LopesSimulator(LopesSimConfig(), URDF)
    assert sim.model.nv == 15 and sim.model.ntendon == 6
    assert sim.model.opt.timestep == 0.001
    # pelvis frame + 2 exo legs (21.3 kg, URDF) + the whole wearer (75 kg)
    assert sim.vertical_mass_kg == pytest.approx(21.3 + 75.0 * (0.678 + 2 * (0.100 + 0.061)) + 0.1, abs=0.01)
    bare = LopesSimulator(LopesSimConfig(wearer_enabled=False), URDF)
    assert bare.model.nv == 9 and bare.model.ntendon == 0


def test_spring_torque_drives_the_multibody():
    """tau_L = K (phi_A - phi_L) (thesis eq. (2.3)) is the generalized force MuJoCo receives."""
    sim = LopesSimulator(LopesSimConfig(wearer_enabled=False), URDF)
    k = np.array([j.spring_stiffness_nm_per_rad for j in sim.sea.config.joints])
    assert k[ACTUATED_JOINT_NAMES.index('left_knee_flexion')] == pytest.approx(155.07, abs=0.01)
    assert k[ACTUATED_JOINT_NAMES.index('left_hip_abduction')] == pytest.approx(252.7, abs=0.1)
    knee = ACTUATED_JOINT_NAMES.index('left_knee_flexion')
    ref = np.zeros(8)
    ref[knee] = 1.0
    knee_q = EXO_JOINT_NAMES.index('left_knee_flexion')
    for i in range(300):
        sim.step(velocity(ref))
        s = sim.state
        np.testing.assert_allclose(s.spring_torque_nm, k * s.spring_deflection_rad, rtol=1e-12)
        np.testing.assert_allclose(sim.data.qfrc_applied[sim._v_act], s.spring_torque_nm, rtol=1e-12)
        # deflection vs the MuJoCo joint angle: equal up to the in-tick load ramp (|q'| h)
        assert abs(s.spring_deflection_rad[knee] - (s.motor_angle_rad[knee] - s.joint_position[knee_q])) \
            <= abs(s.joint_velocity[knee_q]) * 1e-3 + 1e-3
    # the motor turned ~0.3 rad and pulled the knee into flexion through the spring
    assert s.motor_angle_rad[knee] == pytest.approx(0.3, abs=0.03)
    assert s.joint_position[knee_q] > 0.1
    assert s.joint_effort[EXO_JOINT_NAMES.index('pelvis_vertical')] == 0.0


def test_undriven_oscillation_does_not_grow():
    """Staggered SEA/MuJoCo coupling at 1 ms: the held-motor spring oscillation stays bounded."""
    sim = LopesSimulator(LopesSimConfig(wearer_enabled=False, viscous_friction_nms_rad=0.0), URDF)
    knee_q = EXO_JOINT_NAMES.index('left_knee_flexion')
    sim.data.qpos[sim._q_exo[knee_q]] = 0.3      # spring stretched by 0.3 rad, motor at 0
    angles = []
    for _ in range(5000):
        sim.step(velocity(np.zeros(8)))
        angles.append(sim.state.joint_position[knee_q])
    a = np.array(angles)
    first, last = np.ptp(a[:1000]), np.ptp(a[-1000:])
    print(f'knee oscillation peak-to-peak first s {first:.4f} rad, last s {last:.4f} rad')
    assert np.all(np.isfinite(a)) and last <= 1.05 * first


def test_cuff_torque_is_the_tendon_force_on_the_exoskeleton():
    sim = LopesSimulator(LopesSimConfig(), URDF)
    for _ in range(700):
        sim.step(None)
    mujoco.mj_forward(sim.model, sim.data)
    cuff = sim.cuff_torque_nm()
    np.testing.assert_allclose(sim.data.qfrc_passive[sim._v_leg], cuff, atol=1e-9)
    np.testing.assert_allclose(sim.data.qfrc_passive[sim._v_w], -cuff, atol=1e-9)
    assert np.max(np.abs(cuff)) > 1.0    # the wearer does work on the device while walking


def test_passive_pelvis_vertical_with_weight_compensation():
    full, _ = run_zero_torque(LopesSimConfig(), seconds=3.0)
    z_full = full.state.joint_position[EXO_JOINT_NAMES.index('pelvis_vertical')]
    part, _ = run_zero_torque(LopesSimConfig(bws_fraction=0.8), seconds=3.0)
    z_part = part.state.joint_position[EXO_JOINT_NAMES.index('pelvis_vertical')]
    sag = 0.2 * part.vertical_mass_kg * 9.81 / 2000.0
    print(f'pelvis height: full support {z_full * 1e3:.2f} mm, 80 % support {z_part * 1e3:.1f} mm '
          f'(static {-sag * 1e3:.1f} mm)')
    assert abs(z_full) < 0.005
    assert z_part == pytest.approx(-sag, abs=0.01)


def test_wearer_walks_in_zero_torque_mode():
    sim, r = run_zero_torque(LopesSimConfig(), seconds=6.0)
    err_deg = np.degrees(r['err'])
    print('zero torque: tracking RMS deg', np.round(err_deg, 2), 'spring torque RMS Nm', np.round(r['tau_l'], 2))
    assert np.all(err_deg < 4.0)
    assert np.all(r['tau_l'] < 5.0)          # thesis §2.4.1 quotes < 5 Nm in zero-torque mode
    assert sim.gait.strides >= 2
    assert 2 * math.pi * stride_frequency_hz(0.8333) == pytest.approx(sim.state.gait_frequency_rad_s, rel=0.25)


def test_weakness_reduces_that_legs_voluntary_torque():
    _, healthy = run_zero_torque(LopesSimConfig(), seconds=4.0)
    _, weak = run_zero_torque(LopesSimConfig(weakness_left=0.7), seconds=4.0)
    print('voluntary RMS healthy', np.round(healthy['vol'], 2), 'left weak', np.round(weak['vol'], 2))
    # LEG order: left ab/ad, hip flexion, knee; right the same. The gait PD partly makes up for the
    # weakness with a larger error, so the torque drops less than the 0.3 strength factor (the
    # knee, which swings passively, about not at all); the tracking error grows.
    assert np.all(weak['vol'][0:2] < 0.75 * healthy['vol'][0:2])          # left ab/ad and hip
    assert weak['vol'][3:6] == pytest.approx(healthy['vol'][3:6], rel=0.15)  # right leg unchanged
    assert np.all(weak['err'][1:3] > healthy['err'][1:3])
    sim = LopesSimulator(LopesSimConfig(weakness_right=1.0), URDF)
    sim.step(None, 50)
    assert np.all(sim.state.voluntary_torque_nm[3:] == 0.0)
    sim.set_wearer(1.2, 0.0, 0.0)
    sim.step(None, 5)
    assert np.all(sim.state.voluntary_torque_nm[3:] != 0.0)


def test_deterministic_by_seed():
    def trace(seed):
        sim = LopesSimulator(LopesSimConfig(stride_time_cv=0.05), URDF, seed=seed)
        out = []
        for _ in range(4000):
            sim.step(velocity(np.full(8, 0.01)))
            out.append(np.concatenate([sim.state.joint_position, sim.state.spring_torque_nm,
                                       [sim.state.gait_phase_rad]]))
        return np.array(out)
    a, b, c = trace(3), trace(3), trace(4)
    assert np.array_equal(a, b)
    assert not np.allclose(a[-1], c[-1])


def test_restrained_joints_and_tick_count():
    sim = LopesSimulator(LopesSimConfig(restrained=True), URDF)
    ref = np.full(8, 0.1)
    for _ in range(1000):
        sim.step(velocity(ref))
    s = sim.state
    assert s.time_s == pytest.approx(1.0, abs=1e-9)
    assert np.all(s.joint_position == 0.0) and np.all(s.joint_velocity == 0.0)
    k = np.array([j.spring_stiffness_nm_per_rad for j in sim.sea.config.joints])
    np.testing.assert_allclose(s.spring_torque_nm, k * s.motor_angle_rad, rtol=1e-12)


def test_mode_off_relaxes_the_springs():
    sim = LopesSimulator(LopesSimConfig(wearer_enabled=False, restrained=True), URDF)
    sim.step(velocity(np.full(8, 0.05)), 200)
    before = np.abs(sim.state.spring_torque_nm).max()
    sim.step(None, 1000)
    after = np.abs(sim.state.spring_torque_nm).max()
    print(f'MODE_OFF: max spring torque {before:.2f} -> {after:.3f} Nm after 1 s')
    assert before > 1.0 and after < 0.1 * before


def test_command_parsing():
    names, lim = list(ACTUATED_JOINT_NAMES), np.full(8, 14.0)
    cmd, why = parse_command(names[::-1], [MODE_MOTOR_VELOCITY] * 8, list(range(8)), names, lim)
    assert why == '' and list(cmd.velocity_ref_rad_s) == list(range(8))[::-1] and not cmd.off.any()
    cmd, why = parse_command(names, [MODE_MOTOR_VELOCITY] * 7 + [MODE_OFF], [20.0] + [0.0] * 6 + [math.nan],
                             names, lim)
    assert why == '' and cmd.clamped == 1 and cmd.velocity_ref_rad_s[0] == 14.0 and cmd.off[7]
    bad = [
        (names[:7], [2] * 7, [0.0] * 7),                  # wrong size
        (names, [2] * 8, [0.0] * 7),                      # unequal arrays
        (names, [2] * 8, [0.0] * 7 + [math.inf]),         # non-finite
        (names, [2] * 7 + [9], [0.0] * 8),                # unknown mode
        (names, [MODE_TORQUE] * 8, [0.0] * 8),            # torque mode: not a LOPES drive input
        (names[:7] + ['pelvis_vertical'], [2] * 8, [0.0] * 8),
    ]
    for args in bad:
        cmd, why = parse_command(*args, names, lim)
        assert cmd is None and why


def test_config_and_urdf_validation(tmp_path):
    for kwargs in ({'weakness_left': 1.5}, {'walking_speed_m_s': -1.0}, {'timestep_s': 0.01},
                   {'wearer_enabled': 1}, {'cuff_stiffness_nm_rad': math.nan}):
        with pytest.raises(ValueError, match=next(iter(kwargs))):
            LopesSimConfig(**kwargs)
    with pytest.raises(ValueError, match='^urdf_path: cannot load'):
        LopesSimulator(LopesSimConfig(), str(tmp_path / 'missing.urdf'))
    broken = tmp_path / 'broken.urdf'
    broken.write_text('<robot name="x"><link name="a"')
    with pytest.raises(ValueError, match='^urdf_path: cannot load'):
        LopesSimulator(LopesSimConfig(), str(broken))
    other = tmp_path / 'other.urdf'
    other.write_text('<robot name="x"><link name="a"/></robot>')
    with pytest.raises(ValueError, match="no joint 'pelvis_forward'"):
        LopesSimulator(LopesSimConfig(), str(other))
    with pytest.raises(ValueError):
        NormalGait(0.5, stride_time_cv=0.5)


def test_standing_wearer_and_gait_pattern():
    g = NormalGait(0.0)
    g.step(0.1)
    assert np.all(g.desired_rad == 0.0) and g.phase_rad == 0.0
    g = NormalGait(1.2, 0.0)
    hip, knee = [], []
    for _ in range(int(1000 / stride_frequency_hz(1.2)) + 5):
        g.step(1e-3)
        hip.append(g.desired_rad[1])
        knee.append(g.desired_rad[2])
    assert math.degrees(max(knee)) == pytest.approx(60.0, abs=3.0)     # swing knee flexion
    assert math.degrees(min(hip)) == pytest.approx(-9.0, abs=3.0)      # terminal-stance hip extension
    assert g.strides == 1


def test_per_tick_wall_cost():
    sim = LopesSimulator(LopesSimConfig(), URDF)
    cmd = velocity(np.zeros(8))
    sim.step(cmd, 100)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(500):
            sim.step(cmd)
        best = min(best, (time.perf_counter() - t0) / 500)
    print(f'per-tick wall cost (8 SEAs + MuJoCo 15 DoF, 1 ms): {best * 1e6:.0f} us')
    assert best < 5e-3
