"""knee_sim as a real process over DDS: lockstep handshake, bad commands, stale commands, bad params."""
import math
import subprocess

import pytest
from sensor_msgs.msg import JointState

from rehab_common.ros.qos import STREAM_QOS
from rehab_common.testing.ros_graph import executable, isolated_domain, node_graph
from rehab_msgs.msg import ActuatorCommand


@pytest.fixture
def graph(tmp_path):
    with node_graph(tmp_path) as (procs, probe):
        yield procs, probe


def command(stamp, value=0.0, mode=ActuatorCommand.MODE_TORQUE, names=('knee',)):
    msg = ActuatorCommand(name=list(names), mode=[mode] * len(names), value=[value] * len(names))
    msg.header.stamp = stamp
    return msg


def test_lockstep_advances_one_tick_per_answered_state(graph):
    procs, probe = graph
    states = []
    pub = probe.node.create_publisher(ActuatorCommand, '/knee/command', STREAM_QOS)
    probe.node.create_subscription(JointState, '/joint_states', states.append, STREAM_QOS)
    procs.start('rehab_sim', 'knee_sim', {'lockstep': True, 'command_timeout_s': 30.0})
    assert probe.wait_for_node('knee_sim')
    answered = set()

    def answer():
        for msg in states:
            key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
            if key not in answered:
                answered.add(key)
                pub.publish(command(msg.header.stamp, 1.0))
        return len(answered) >= 50

    assert probe.spin_until(answer, 60.0), f'only {len(answered)} ticks'
    stamps = sorted({s.header.stamp.sec * 10**9 + s.header.stamp.nanosec for s in states})
    assert stamps[:50] == [k * 1_000_000 for k in range(50)], 'ticks must be consecutive 1 ms steps'
    assert all(len(s.name) == 1 and s.name[0] == 'knee' and math.isfinite(s.position[0]) for s in states)
    # The applied torque reaches the joint state's effort (the motor torque after saturation).
    assert any(abs(s.effort[0] - 1.0) < 1e-9 for s in states[-10:])


def test_malformed_commands_are_dropped_counted_and_do_not_advance(graph):
    procs, probe = graph
    states = []
    pub = probe.node.create_publisher(ActuatorCommand, '/knee/command', STREAM_QOS)
    probe.node.create_subscription(JointState, '/joint_states', states.append, STREAM_QOS)
    procs.start('rehab_sim', 'knee_sim', {'lockstep': True, 'command_timeout_s': 30.0})
    assert probe.spin_until(lambda: len(states) > 0, 30.0)
    stamp = states[-1].header.stamp
    bad = [command(stamp, float('nan')), command(stamp, 1.0, mode=7), command(stamp, 1.0, names=('hip',))]
    wrong_size = command(stamp, 1.0)
    wrong_size.value = [1.0, 2.0]
    for msg in bad + [wrong_size]:
        pub.publish(msg)
    assert probe.spin_until(lambda: int(probe.diagnostics.get('/knee_sim', {}).get('dropped_command', 0)) >= 4,
                            15.0), probe.diagnostics
    newest = max(s.header.stamp.sec * 10**9 + s.header.stamp.nanosec for s in states)
    assert newest == 0, 'no bad command may release a lockstep tick'


def test_real_time_without_commands_enters_safe_state(graph):
    procs, probe = graph
    procs.start('rehab_sim', 'knee_sim', {'lockstep': False, 'command_timeout_s': 0.05})
    assert probe.spin_until(lambda: 'stale' in probe.diagnostics.get('/knee_sim', {}).get('_message', ''), 20.0)


def test_out_of_range_parameter_stops_the_node_with_one_line(tmp_path):
    result = subprocess.run([executable('rehab_sim', 'knee_sim'), '--ros-args', '-p', 'human.frequency_hz:=10.0'],
                            capture_output=True, text=True, timeout=60,
                            env={**__import__('os').environ, 'ROS_DOMAIN_ID': isolated_domain()})
    assert result.returncode != 0
    assert 'human.frequency_hz' in result.stderr + result.stdout
    assert 'Traceback' not in result.stderr
