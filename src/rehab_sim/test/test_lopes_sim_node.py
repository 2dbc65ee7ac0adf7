"""lopes_sim as a real process over DDS: topics, lockstep, bad commands, stale stream, start-up errors."""
import math
import os
import subprocess

import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from rehab_common.ros.qos import STREAM_QOS
from rehab_common.testing.ros_graph import executable, isolated_domain, node_graph
from rehab_msgs.msg import ActuatorCommand, SeaState

ACTUATED = ('pelvis_forward', 'pelvis_sideways', 'left_hip_abduction', 'left_hip_flexion',
            'left_knee_flexion', 'right_hip_abduction', 'right_hip_flexion', 'right_knee_flexion')
LEGS = ACTUATED[2:]
ALL9 = ACTUATED[:2] + ('pelvis_vertical',) + LEGS


@pytest.fixture
def graph(tmp_path):
    with node_graph(tmp_path) as (procs, probe):
        yield procs, probe


def command(stamp, value=0.0, mode=ActuatorCommand.MODE_MOTOR_VELOCITY, names=ACTUATED):
    msg = ActuatorCommand(name=list(names), mode=[mode] * len(names), value=[value] * len(names))
    msg.header.stamp = stamp
    return msg


def ns(msg):
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def diag(probe):
    return probe.diagnostics.get('/lopes_sim', {})


def test_topics_and_lockstep_handshake(graph):
    procs, probe = graph
    got = {t: [] for t in ('joint', 'sea', 'cuff', 'truth', 'wearer')}
    pub = probe.node.create_publisher(ActuatorCommand, '/lopes/command', STREAM_QOS)
    for key, (typ, topic) in {'joint': (JointState, '/joint_states'), 'sea': (SeaState, '/lopes/sea_state'),
                              'cuff': (JointState, '/lopes/interaction_torques'),
                              'truth': (JointState, '/sim/lopes/ground_truth'),
                              'wearer': (JointState, '/sim/lopes/wearer_joint_states')}.items():
        probe.node.create_subscription(typ, topic, got[key].append, STREAM_QOS)
    procs.start('rehab_sim', 'lopes_sim', {'lockstep': True, 'command_timeout_s': 30.0})
    assert probe.wait_for_node('lopes_sim', 30.0)
    answered = set()

    def answer():
        for msg in got['joint']:
            if ns(msg) not in answered:
                answered.add(ns(msg))
                pub.publish(command(msg.header.stamp, 0.5))   # 0.5 rad/s motor velocity on every SEA
        return len(answered) >= 60

    assert probe.spin_until(answer, 90.0), f'only {len(answered)} ticks'
    stamps = sorted({ns(m) for m in got['joint']})
    assert stamps[:60] == [k * 1_000_000 for k in range(60)], 'ticks must be consecutive 1 ms steps'
    j, s = got['joint'][-1], got['sea'][-1]
    assert tuple(j.name) == ALL9 and len(j.position) == len(j.velocity) == len(j.effort) == 9
    assert all(math.isfinite(x) for x in list(j.position) + list(j.effort)) and j.effort[2] == 0.0
    assert tuple(s.name) == ACTUATED
    for field in ('motor_angle_rad', 'motor_velocity_rad_s', 'spring_deflection_rad', 'spring_torque_nm',
                  'motor_torque_nm', 'motor_velocity_ref_rad_s'):
        assert len(getattr(s, field)) == 8, field
    assert all(abs(r - 0.5) < 1e-12 for r in s.motor_velocity_ref_rad_s)
    assert max(s.motor_angle_rad[2:]) > 0.0          # the drives turned the motors forward
    by_stamp = {ns(m): m for m in got['sea']}
    j = [m for m in got['joint'] if ns(m) in by_stamp][-1]
    assert ns(j) > 0 and list(by_stamp[ns(j)].spring_torque_nm) == [j.effort[i] for i in (0, 1, 3, 4, 5, 6, 7, 8)]
    assert tuple(got['cuff'][-1].name) == LEGS and len(got['cuff'][-1].effort) == 6
    truth = got['truth'][-1]
    assert tuple(truth.name) == LEGS + ('gait_phase',) and len(truth.position) == 7 and truth.velocity[6] > 0
    assert len(got['wearer'][-1].position) == 6
    # a weakness change is applied while running
    results = probe.set_parameters('lopes_sim', [Parameter('wearer.weakness_left', value=0.5)])
    assert results[0].successful
    results = probe.set_parameters('lopes_sim', [Parameter('wearer.weakness_left', value=2.0)])
    assert not results[0].successful


def test_malformed_commands_dropped_counted_clamps_reported(graph):
    procs, probe = graph
    states = []
    pub = probe.node.create_publisher(ActuatorCommand, '/lopes/command', STREAM_QOS)
    probe.node.create_subscription(JointState, '/joint_states', states.append, STREAM_QOS)
    procs.start('rehab_sim', 'lopes_sim', {'lockstep': True, 'command_timeout_s': 30.0})
    assert probe.spin_until(lambda: len(states) > 0, 30.0)
    stamp = states[-1].header.stamp
    wrong_size = command(stamp)
    wrong_size.value = [0.0] * 7
    bad = [command(stamp, float('nan')), command(stamp, mode=7), command(stamp, names=ACTUATED[:7]),
           command(stamp, mode=ActuatorCommand.MODE_TORQUE), wrong_size]
    for msg in bad:
        pub.publish(msg)
    assert probe.spin_until(lambda: int(diag(probe).get('dropped_command', 0)) >= 5, 20.0), probe.diagnostics
    assert max(ns(s) for s in states) == 0, 'no bad command may release a lockstep tick'
    pub.publish(command(stamp, 1e3))          # beyond the motor velocity limit: clamped, applied
    assert probe.spin_until(lambda: int(diag(probe).get('clamped_motor_velocity', 0)) >= 1, 20.0)
    assert probe.spin_until(lambda: max(ns(s) for s in states) >= 1_000_000, 10.0)


def test_real_time_without_commands_enters_safe_state(graph):
    procs, probe = graph
    procs.start('rehab_sim', 'lopes_sim', {'lockstep': False, 'command_timeout_s': 0.05})
    assert probe.spin_until(lambda: 'stale' in diag(probe).get('_message', ''), 30.0), probe.diagnostics
    assert probe.spin_until(lambda: float(diag(probe).get('sim_time_s', 0)) > 0, 10.0)


@pytest.mark.parametrize('args, word', [(['-p', 'urdf_path:=/nonexistent/lopes.urdf'], 'urdf_path'),
                                        (['-p', 'wearer.weakness_right:=3.0'], 'wearer.weakness_right')])
def test_bad_start_up_stops_the_node_with_one_line(args, word):
    result = subprocess.run([executable('rehab_sim', 'lopes_sim'), '--ros-args'] + args,
                            capture_output=True, text=True, timeout=60,
                            env={**os.environ, 'ROS_DOMAIN_ID': isolated_domain()})
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith('error: ') and word in lines[0], result.stderr
