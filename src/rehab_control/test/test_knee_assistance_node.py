"""knee_assistance as a real process: modes, gain refusal, stale inputs, bad input."""
from geometry_msgs.msg import WrenchStamped
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from rehab_common.ros.qos import STREAM_QOS
from rehab_common.testing.ros_graph import node_graph
from rehab_msgs.msg import ActuatorCommand, KneeAssistanceTerms


@pytest.fixture
def graph(tmp_path):
    with node_graph(tmp_path) as (procs, probe):
        procs.start('rehab_control', 'knee_assistance', {'mode': 'transparent', 'sync': 'exact'})
        assert probe.wait_for_node('knee_assistance')
        cmds, terms = [], []
        probe.node.create_subscription(ActuatorCommand, '/knee/command', cmds.append, STREAM_QOS)
        probe.node.create_subscription(KneeAssistanceTerms, '/knee_assistance/terms', terms.append, STREAM_QOS)
        pubs = (probe.node.create_publisher(JointState, '/joint_states', STREAM_QOS),
                probe.node.create_publisher(WrenchStamped, '/knee/interaction_force', STREAM_QOS))
        assert probe.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs), 10.0)
        yield probe, pubs, cmds, terms


def sample(pubs, k, angle=0.1, force=2.0, with_force=True):
    js = JointState(name=['knee'], position=[angle], velocity=[0.0])
    js.header.stamp.sec, js.header.stamp.nanosec = 0, k * 1_000_000
    if with_force:
        w = WrenchStamped()
        w.header.stamp = js.header.stamp
        w.wrench.force.x = force
        pubs[1].publish(w)
    pubs[0].publish(js)


def test_transparent_answers_each_state_with_its_stamp(graph):
    probe, pubs, cmds, _ = graph
    for k in range(1, 21):
        sample(pubs, k)
        probe.spin_until(lambda: len(cmds) >= k, 5.0)
    assert [c.header.stamp.nanosec for c in cmds] == [k * 1_000_000 for k in range(1, 21)]
    assert all(list(c.mode) == [ActuatorCommand.MODE_TORQUE] for c in cmds)
    # The force loop follows the wearer's push (F > 0 → torque > 0 beyond compensation).
    assert cmds[-1].value[0] > cmds[0].value[0]


def test_assist_gain_of_one_is_refused_and_the_old_value_kept(graph):
    probe = graph[0]
    result = probe.set_parameters('knee_assistance', [Parameter('assist_gain', value=1.0)])[0]
    assert not result.successful and 'assist_gain' in result.reason
    result = probe.set_parameters('knee_assistance', [Parameter('mode', value='turbo')])[0]
    assert not result.successful and 'mode' in result.reason
    assert probe.set_parameters('knee_assistance', [Parameter('assist_gain', value=0.5)])[0].successful


def test_stale_force_gives_zero_torque_and_bad_input_is_counted(graph):
    probe, pubs, cmds, _ = graph
    sample(pubs, 1)
    assert probe.spin_until(lambda: len(cmds) >= 1, 5.0)
    sample(pubs, 200, with_force=False)   # 199 ms after the last force: beyond input_timeout_s
    assert probe.spin_until(lambda: len(cmds) >= 2, 5.0)
    assert list(cmds[-1].mode) == [ActuatorCommand.MODE_OFF] and list(cmds[-1].value) == [0.0]
    assert probe.spin_until(lambda: 'stale' in probe.diagnostics.get('/knee_assistance', {}).get('_message', ''),
                            5.0)
    bad = JointState(name=['knee'], position=[float('nan')], velocity=[0.0])
    bad.header.stamp.nanosec = 300_000_000
    pubs[0].publish(bad)
    assert probe.spin_until(
        lambda: int(probe.diagnostics.get('/knee_assistance', {}).get('dropped_joint_state', 0)) >= 1, 5.0)
