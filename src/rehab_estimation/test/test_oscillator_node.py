"""adaptive_oscillator as a real process: stamps carried through, learning, bad input, bad params."""
import math

import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from rehab_common.ros.qos import STREAM_QOS
from rehab_common.testing.ros_graph import node_graph
from rehab_msgs.msg import OscillatorState


@pytest.fixture
def graph(tmp_path):
    with node_graph(tmp_path) as (procs, probe):
        procs.start('rehab_estimation', 'adaptive_oscillator', {'initial_frequency_rad_s': 3.0})
        assert probe.wait_for_node('adaptive_oscillator')
        yield procs, probe


def joint_state(t, angle, name='knee'):
    msg = JointState(name=[name], position=[angle], velocity=[0.0])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(round(t * 1e9)), 10**9)
    return msg


def wire(probe):
    """A /joint_states publisher matched to the node, and the list its estimates land in."""
    out = []
    pub = probe.node.create_publisher(JointState, '/joint_states', STREAM_QOS)
    probe.node.create_subscription(OscillatorState, '/oscillator/state', out.append, STREAM_QOS)
    assert probe.spin_until(lambda: pub.get_subscription_count() > 0, 10.0)
    return pub, out


def test_learns_the_frequency_and_keeps_each_stamp(graph):
    _, probe = graph
    pub, out = wire(probe)
    omega, dt, n = 2 * math.pi * 0.8, 0.01, 2000   # 20 s of a ±0.4 rad movement sampled at 100 Hz
    for k in range(n):  # one sample at a time, as lockstep does (queues are shallow by design)
        pub.publish(joint_state(k * dt, 0.4 * math.sin(omega * k * dt)))
        assert probe.spin_until(lambda: len(out) > k, 5.0), f'{len(out)} of {n} estimates'
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in out]
    assert stamps == pytest.approx([k * dt for k in range(n)], abs=1e-9)
    assert out[-1].frequency_rad_s[0] == pytest.approx(omega, rel=0.03)
    assert out[-1].amplitude_rad[0] == pytest.approx(0.4, rel=0.1)


def test_bad_samples_are_dropped_and_counted(graph):
    _, probe = graph
    pub, out = wire(probe)
    wrong_size = joint_state(0.0, 0.1)
    wrong_size.position = [0.1, 0.2]
    for msg in (joint_state(0.0, float('nan')), joint_state(0.0, 0.1, name='hip'), wrong_size):
        pub.publish(msg)
    assert probe.spin_until(
        lambda: int(probe.diagnostics.get('/adaptive_oscillator', {}).get('dropped_joint_state', 0)) >= 3, 15.0)
    assert out == []


def test_out_of_range_and_inconsistent_parameters_are_refused(graph):
    _, probe = graph
    results = probe.set_parameters('adaptive_oscillator', [Parameter('epsilon', value=-1.0)])
    assert not results[0].successful and 'epsilon' in results[0].reason
    results = probe.set_parameters('adaptive_oscillator', [Parameter('frequency_max_rad_s', value=1.0)])
    assert not results[0].successful and 'frequency' in results[0].reason
    assert probe.set_parameters('adaptive_oscillator', [Parameter('epsilon', value=2.0)])[0].successful


def test_a_resent_state_gets_the_same_answer_and_an_older_one_none(graph):
    _, probe = graph
    pub, out = wire(probe)
    for k, t in enumerate((0.0, 0.01)):
        pub.publish(joint_state(t, 0.1 + 0.1 * k))
        assert probe.spin_until(lambda: len(out) > k, 5.0)
    pub.publish(joint_state(0.01, 0.3))   # lockstep re-send of the last state: same answer again
    assert probe.spin_until(lambda: len(out) == 3, 5.0)
    pub.publish(joint_state(0.0, 0.1))    # older: dropped, no answer
    assert probe.spin_until(
        lambda: int(probe.diagnostics.get('/adaptive_oscillator', {}).get('repeated_states', 0)) >= 1, 15.0)
    diag = probe.diagnostics['/adaptive_oscillator']
    assert len(out) == 3 and int(diag['resent_answers']) == 1
    assert out[2] == out[1] and out[2].header.stamp == out[1].header.stamp
    assert out[1] != out[0]
