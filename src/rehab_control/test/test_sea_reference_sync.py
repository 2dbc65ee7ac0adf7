"""sea_torque_controller with reference_sync:=exact, as a real process driven by a probe.

Lockstep with a reference node that answers each state: the tick waits for the reference with
the state's stamp, so which reference a tick applies never depends on message arrival order.
"""
import os
import subprocess

import pytest
from sensor_msgs.msg import JointState

from rehab_common.ros.qos import STREAM_QOS
from rehab_common.testing.ros_graph import executable, isolated_domain, node_graph
from rehab_control.nodes.sea_messages import LOPES_JOINTS
from rehab_msgs.msg import ActuatorCommand, SeaReference, SeaState

JOINTS = list(LOPES_JOINTS)
ALL = JOINTS[:2] + ['pelvis_vertical'] + JOINTS[2:]
KNEE = JOINTS.index('left_knee_flexion')


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    with node_graph(tmp_path_factory.mktemp('sea_reference_sync')) as (procs, probe):
        procs.start('rehab_control', 'sea_torque_controller', {'reference_sync': 'exact'})
        assert probe.wait_for_node('sea_torque_controller')
        box = {'cmd': [], 'applied': []}
        probe.node.create_subscription(ActuatorCommand, '/lopes/command', box['cmd'].append, STREAM_QOS)
        probe.node.create_subscription(SeaReference, '/sea_torque_controller/applied_reference',
                                       box['applied'].append, STREAM_QOS)
        pubs = {'js': probe.node.create_publisher(JointState, '/joint_states', STREAM_QOS),
                'sea': probe.node.create_publisher(SeaState, '/lopes/sea_state', STREAM_QOS),
                'ref': probe.node.create_publisher(SeaReference, '/lopes/torque_reference', STREAM_QOS)}
        assert probe.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), 15.0)
        yield probe, pubs, box


def reference(k, torque):
    msg = SeaReference(name=['left_knee_flexion'], mode=[SeaReference.MODE_TORQUE], torque_nm=[torque],
                       angle_ref_rad=[0.0], velocity_ref_rad_s=[0.0], stiffness_nm_rad=[0.0], damping_nm_s_rad=[0.0])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 1_000_000, 1_000_000_000)
    return msg


def publish_state(pubs, k):
    js = JointState(name=ALL, position=[0.0] * 9, velocity=[0.0] * 9)
    sea = SeaState(name=JOINTS, spring_torque_nm=[0.0] * 8, motor_angle_rad=[0.0] * 8,
                   motor_velocity_rad_s=[0.0] * 8, spring_deflection_rad=[0.0] * 8)
    js.header.stamp.sec, js.header.stamp.nanosec = divmod(k * 1_000_000, 1_000_000_000)
    sea.header.stamp = js.header.stamp
    pubs['sea'].publish(sea)
    pubs['js'].publish(js)


def test_tick_waits_for_the_reference_with_its_own_stamp(graph):
    probe, pubs, box = graph
    pubs['ref'].publish(reference(1, torque=1.0))
    publish_state(pubs, 1)
    assert probe.spin_until(lambda: len(box['applied']) == 1, 5.0)
    assert box['applied'][0].torque_nm[KNEE] == pytest.approx(1.0)
    # tick 2's reference never comes: a later one releases the tick with the newest before it
    publish_state(pubs, 2)
    pubs['ref'].publish(reference(3, torque=9.0))
    assert probe.spin_until(lambda: len(box['applied']) == 2, 5.0)
    assert box['applied'][1].torque_nm[KNEE] == pytest.approx(1.0)
    # tick 4's state first, its reference later: no command until the matching reference is in
    publish_state(pubs, 4)
    assert not probe.spin_until(lambda: len(box['cmd']) > 2, 0.3), 'tick 4 must wait for its reference'
    pubs['ref'].publish(reference(4, torque=2.5))
    assert probe.spin_until(lambda: len(box['applied']) == 3, 5.0)
    applied = box['applied'][2]
    assert applied.header.stamp.nanosec == 4_000_000 and applied.torque_nm[KNEE] == pytest.approx(2.5)


def test_a_resent_state_gets_the_same_answer_and_a_pending_one_keeps_waiting(graph):
    probe, pubs, box = graph
    n_cmd, n_applied = len(box['cmd']), len(box['applied'])
    pubs['ref'].publish(reference(10, torque=3.0))
    publish_state(pubs, 10)
    assert probe.spin_until(lambda: len(box['applied']) == n_applied + 1 and len(box['cmd']) == n_cmd + 1, 5.0)
    publish_state(pubs, 10)   # lockstep re-send: the same two messages again, nothing recomputed
    assert probe.spin_until(lambda: len(box['applied']) == n_applied + 2 and len(box['cmd']) == n_cmd + 2, 5.0)
    assert box['cmd'][n_cmd + 1] == box['cmd'][n_cmd] and box['applied'][-1] == box['applied'][-2]
    publish_state(pubs, 11)   # waits for its reference; a re-send while pending must not release it
    publish_state(pubs, 11)
    assert not probe.spin_until(lambda: len(box['cmd']) > n_cmd + 2, 0.3), 'a re-send released a pending tick'
    pubs['ref'].publish(reference(11, torque=4.0))
    assert probe.spin_until(lambda: len(box['cmd']) == n_cmd + 3, 5.0)
    assert not probe.spin_until(lambda: len(box['cmd']) > n_cmd + 3, 0.3)
    assert box['applied'][-1].torque_nm[KNEE] == pytest.approx(4.0)
    assert probe.spin_until(lambda: int(probe.diagnostics.get('/sea_torque_controller', {})
                                        .get('resent_answers', 0)) == 1, 15.0)
    assert int(probe.diagnostics['/sea_torque_controller']['repeated_states']) >= 1


def test_exact_reference_needs_exact_state_pairing():
    result = subprocess.run([executable('rehab_control', 'sea_torque_controller'), '--ros-args',
                             '-p', 'reference_sync:=exact', '-p', 'sync:=latest'],
                            capture_output=True, text=True, timeout=60,
                            env={**os.environ, 'ROS_DOMAIN_ID': isolated_domain()})
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and 'reference_sync' in lines[0], result.stderr
