"""lopes_sim drive (P_i, I_i, T_d) and SEA-P4 transmission parameters: mapping, start-up refusal, read-only.

- The config mapping: defaults reproduce today's plant (thesis §2.4.1 drive, ideal transmission);
  set values reach the leg SEAs (pelvis SEAs: drive scaled by m_A/J_A, transmission ideal).
- A process started with an out-of-range or inconsistent value exits 2 with one line
  'error: <parameter>: <why>'.
- A running node refuses a live change (read-only) and still reports its values.
"""
import math
import os
import subprocess

import pytest
from rcl_interfaces.srv import GetParameters
from rclpy.parameter import Parameter

from rehab_common.testing.ros_graph import NodeProcesses, Probe, executable, isolated_domain
from rehab_sim.core.lopes_simulator import ACTUATED_JOINT_NAMES, sea_config
from rehab_sim.core.sea_params import lopes_joint_params
from rehab_sim.nodes.lopes_sim import PARAMETERS, build_config

DEFAULTS = {spec.name: spec.default for spec in PARAMETERS}


def test_defaults_reproduce_the_thesis_drive_and_an_ideal_transmission():
    joints = sea_config(build_config(DEFAULTS)).joints
    for name, got, ref in zip(ACTUATED_JOINT_NAMES, joints, lopes_joint_params()):
        assert got.drive_p_nm_s_per_rad == pytest.approx(ref.drive_p_nm_s_per_rad, rel=1e-12), name
        assert got.drive_i_nm_per_rad == pytest.approx(ref.drive_i_nm_per_rad, rel=1e-12), name
        assert not got.has_transmission_effects, name
        assert got.drive_velocity_filter_s == 0.0, name     # T_d = 0: the LOPES drive (thesis §2.4.1)


def test_drive_velocity_filter_reaches_all_eight_seas_unscaled():
    # T_d of thesis eq. (2.7) is a time constant: the pelvis SEAs get it without the m_A/J_A scaling
    config = build_config({**DEFAULTS, 'sea.drive_velocity_filter_s': 0.005})
    assert config.drive_velocity_filter_s == 0.005
    joints = sea_config(config).joints
    assert [j.drive_velocity_filter_s for j in joints] == [0.005] * len(ACTUATED_JOINT_NAMES)


def test_set_values_reach_the_leg_seas_and_the_pelvis_scaling():
    v = {**DEFAULTS, 'sea.drive_p_gain_nms_rad': 8.0, 'sea.drive_i_gain_nm_rad': 0.0,
         'sea.coulomb_friction_nm': 0.5, 'sea.static_friction_nm': 0.8, 'sea.backlash_rad': 0.002,
         'sea.cable_stiffness_nm_rad': 310.0, 'sea.spring_preload_torque_nm': 20.0}
    joints = dict(zip(ACTUATED_JOINT_NAMES, sea_config(build_config(v)).joints))
    knee, abad, pelvis = joints['left_knee_flexion'], joints['right_hip_abduction'], joints['pelvis_forward']
    assert (knee.drive_p_nm_s_per_rad, knee.drive_i_nm_per_rad) == (8.0, 0.0)
    assert (knee.coulomb_friction_nm, knee.static_friction_nm, knee.backlash_rad) == (0.5, 0.8, 0.002)
    assert knee.cable_stiffness_nm_per_rad == 310.0
    # preload torque T_p -> slack deflection d_0 = T_p / K, per spring stiffness
    assert knee.spring_preload_deflection_rad * knee.spring_stiffness_nm_per_rad == pytest.approx(20.0)
    assert abad.spring_preload_deflection_rad * abad.spring_stiffness_nm_per_rad == pytest.approx(20.0)
    assert pelvis.drive_p_nm_s_per_rad == pytest.approx(8.0 * 2.3 / 0.13)
    assert pelvis.drive_i_nm_per_rad == 0.0 and not pelvis.has_transmission_effects
    assert joints['left_hip_flexion'].cable_stiffness_nm_per_rad == 310.0


@pytest.mark.parametrize('override, word', [
    ({'sea.coulomb_friction_nm': 2.0, 'sea.static_friction_nm': 1.0}, 'sea.static_friction_nm'),
    ({'sea.drive_i_gain_nm_rad': math.nan}, 'sea.drive_i_gain_nm_rad'),
    ({'sea.drive_velocity_filter_s': -1e-3}, 'sea.drive_velocity_filter_s')])
def test_build_config_names_the_parameter(override, word):
    with pytest.raises(ValueError, match=f'^{word}: '):
        build_config({**DEFAULTS, **override})


@pytest.mark.parametrize('args, word, why', [
    (['-p', 'sea.drive_p_gain_nms_rad:=500.0'], 'sea.drive_p_gain_nms_rad', 'out of range'),
    (['-p', 'sea.drive_i_gain_nm_rad:=-1.0'], 'sea.drive_i_gain_nm_rad', 'out of range'),
    (['-p', 'sea.drive_velocity_filter_s:=-0.001'], 'sea.drive_velocity_filter_s', 'out of range'),
    (['-p', 'sea.backlash_rad:=0.5'], 'sea.backlash_rad', 'out of range'),
    (['-p', 'sea.cable_stiffness_nm_rad:=-3.0'], 'sea.cable_stiffness_nm_rad', 'out of range'),
    (['-p', 'sea.coulomb_friction_nm:=2.0', '-p', 'sea.static_friction_nm:=1.0'], 'sea.static_friction_nm: ',
     'must be 0 or >= coulomb_friction_nm')])
def test_out_of_range_drive_or_transmission_stops_the_node_with_the_reason(args, word, why):
    # range: rclpy's descriptor check at declare time; cross-parameter: build_config's '<name>: <why>'
    result = subprocess.run([executable('rehab_sim', 'lopes_sim'), '--ros-args'] + args,
                            capture_output=True, text=True, timeout=60,
                            env={**os.environ, 'ROS_DOMAIN_ID': isolated_domain()})
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith('error: '), result.stderr
    assert word in lines[0] and why in lines[0], lines[0]


def test_running_node_refuses_live_drive_and_transmission_changes(tmp_path):
    domain = isolated_domain()
    procs, probe = NodeProcesses(domain, tmp_path), Probe(domain)
    try:
        procs.start('rehab_sim', 'lopes_sim', {'wearer.enabled': False, 'start_on_request': True,
                                               'sea.drive_i_gain_nm_rad': 0.0, 'sea.backlash_rad': 0.001,
                                               'sea.drive_velocity_filter_s': 0.002})
        assert probe.wait_for_node('lopes_sim', 30.0)
        get = probe.node.create_client(GetParameters, '/lopes_sim/get_parameters')
        assert get.wait_for_service(timeout_sec=30.0)
        names = ['sea.drive_i_gain_nm_rad', 'sea.backlash_rad', 'sea.drive_velocity_filter_s']
        future = get.call_async(GetParameters.Request(names=names))
        assert probe.spin_until(future.done, 10.0)
        assert [v.double_value for v in future.result().values] == [0.0, 0.001, 0.002]
        for name, value in (('sea.drive_p_gain_nms_rad', 6.0), ('sea.coulomb_friction_nm', 1.0),
                            ('sea.drive_velocity_filter_s', 0.0)):
            result = probe.set_parameters('lopes_sim', [Parameter(name, value=value)])[0]
            assert not result.successful and 'read-only' in result.reason, result.reason
    finally:
        probe.close()
        procs.stop()
