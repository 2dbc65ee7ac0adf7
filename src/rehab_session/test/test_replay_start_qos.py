"""bag_replay start and QoS: as-fast-as-possible play loses nothing at the start (it waits for matched
subscribers), and each topic is published with its recorded reliability/durability, so a latched topic
reaches a subscriber that joins after it was played.
"""
from pathlib import Path

import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from rehab_common.testing.ros_graph import NodeProcesses, Probe, isolated_domain
from rehab_session.core.bag_metadata import qos_profile
from rehab_session.core.bag_writer import BagWriter, BagWriterConfig, TopicSpec
from rehab_session.core.msgdefs import build_definition

N = 3000


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('start_qos') / 'bag'
    w = BagWriter(path, BagWriterConfig(), {'rehab_session': {'scenario_name': 'synthetic'}})
    topics = {'/joint_states': ('sensor_msgs/msg/JointState', qos_profile(True, False)),
              '/robot_description': ('std_msgs/msg/String', qos_profile(True, True)),
              '/noisy': ('std_msgs/msg/String', qos_profile(False, False))}
    ids = {t: w.add_topic(TopicSpec(t, ty, build_definition(ty), (q,), transient_local=q['durability'] != 'volatile'))
           for t, (ty, q) in topics.items()}
    w.write(ids['/robot_description'], serialize_message(String(data='<robot name="knee"/>')), 0)
    for i in range(N):
        js = JointState(name=['knee'], position=[i * 1e-3], velocity=[0.0])
        js.header.stamp.sec, js.header.stamp.nanosec = divmod(i * 1_000_000, 10**9)
        w.write(ids['/joint_states'], serialize_message(js), i * 1_000_000)
        if i % 100 == 0:
            w.write(ids['/noisy'], serialize_message(String(data=str(i))), i * 1_000_000)
    w.close()
    return path


def _graph(tmp_path: Path, name: str):
    domain = isolated_domain()
    return NodeProcesses(domain, tmp_path), Probe(domain, name)


def _finished(probe) -> bool:
    return probe.diagnostics.get('/bag_replay', {}).get('finished') == 'true'


def test_fast_play_without_pause_loses_nothing(bag, tmp_path):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    procs, probe = _graph(tmp_path, 'start_probe')
    got = []
    try:
        probe.node.create_subscription(JointState, '/joint_states', got.append,
                                       QoSProfile(depth=N, reliability=ReliabilityPolicy.RELIABLE))
        procs.start('rehab_session', 'bag_replay', {'bag': str(bag), 'rate': 0.0, 'topics': "['/joint_states']"})
        assert probe.spin_until(lambda: _finished(probe), 60.0)
        probe.spin_until(lambda: len(got) >= N, 10.0)
    finally:
        probe.close()
        procs.stop()
    assert [m.position[0] for m in got] == [i * 1e-3 for i in range(N)]   # none lost, in order


def test_recorded_qos_latched_topic_reaches_a_late_subscriber(bag, tmp_path):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    procs, probe = _graph(tmp_path, 'qos_probe')
    got = []
    try:
        procs.start('rehab_session', 'bag_replay', {
            'bag': str(bag), 'rate': 0.0, 'topics': "['/robot_description', '/noisy']", 'wait_for_subscribers_s': 0.5})
        assert probe.spin_until(lambda: _finished(probe), 60.0)       # nobody listened: played anyway
        pubs = {t: probe.node.get_publishers_info_by_topic(t) for t in ('/robot_description', '/noisy')}
        assert pubs['/robot_description'][0].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        assert pubs['/robot_description'][0].qos_profile.reliability == ReliabilityPolicy.RELIABLE
        assert pubs['/noisy'][0].qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
        assert pubs['/noisy'][0].qos_profile.durability == DurabilityPolicy.VOLATILE
        probe.node.create_subscription(String, '/robot_description', got.append, QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        assert probe.spin_until(lambda: got, 10.0), 'latched message not delivered to a late subscriber'
    finally:
        probe.close()
        procs.stop()
    assert [m.data for m in got] == ['<robot name="knee"/>']
