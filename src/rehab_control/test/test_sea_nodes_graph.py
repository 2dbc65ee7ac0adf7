"""sea_torque_controller and joint_impedance as real processes, driven by a probe (fake lopes_sim).

Load, lockstep answers, passivity refusal over the real parameter service, override with a
warning, dropped/counted malformed references, stale reference -> zero torque, ROM fault.
"""
import pytest
from rcl_interfaces.srv import GetParameters
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from rehab_common.ros.qos import STREAM_QOS
from rehab_common.testing.ros_graph import node_graph
from rehab_msgs.msg import ActuatorCommand, SeaReference, SeaState

JOINTS = ['pelvis_forward', 'pelvis_sideways', 'left_hip_abduction', 'left_hip_flexion', 'left_knee_flexion',
          'right_hip_abduction', 'right_hip_flexion', 'right_knee_flexion']
ALL = JOINTS[:2] + ['pelvis_vertical'] + JOINTS[2:]


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    log_dir = tmp_path_factory.mktemp('sea_nodes')
    with node_graph(log_dir) as (procs, probe):
        procs.start('rehab_control', 'sea_torque_controller', {'reference_timeout_s': 0.02})
        procs.start('rehab_control', 'joint_impedance', {})
        assert probe.wait_for_node('sea_torque_controller') and probe.wait_for_node('joint_impedance')
        box = {'cmd': [], 'applied': [], 'ref': []}
        node = probe.node
        node.create_subscription(ActuatorCommand, '/lopes/command', box['cmd'].append, STREAM_QOS)
        node.create_subscription(SeaReference, '/sea_torque_controller/applied_reference', box['applied'].append,
                                 STREAM_QOS)
        node.create_subscription(SeaReference, '/lopes/torque_reference', box['ref'].append, STREAM_QOS)
        pubs = {'js': node.create_publisher(JointState, '/joint_states', STREAM_QOS),
                'sea': node.create_publisher(SeaState, '/lopes/sea_state', STREAM_QOS),
                'ref': node.create_publisher(SeaReference, '/lopes/torque_reference', STREAM_QOS)}
        assert probe.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), 15.0)
        yield probe, pubs, box, log_dir


def tick(probe, pubs, box, k, knee=0.2, tau=1.0):
    stamp_sec, stamp_ns = divmod(k * 1_000_000, 1_000_000_000)
    js = JointState(name=ALL, position=[0.0] * 9, velocity=[0.0] * 9)
    js.position[ALL.index('left_knee_flexion')] = knee
    sea = SeaState(name=JOINTS, spring_torque_nm=[tau] * 8, motor_angle_rad=[0.0] * 8,
                   motor_velocity_rad_s=[0.0] * 8, spring_deflection_rad=[0.0] * 8)
    js.header.stamp.sec = sea.header.stamp.sec = stamp_sec
    js.header.stamp.nanosec = sea.header.stamp.nanosec = stamp_ns
    n = len(box['cmd'])
    pubs['sea'].publish(sea)
    pubs['js'].publish(js)
    assert probe.spin_until(lambda: len(box['cmd']) > n, 5.0), f'no command for tick {k}'
    return box['cmd'][-1]


def reference(k, mode=SeaReference.MODE_TORQUE, torque=3.0, joints=('left_knee_flexion',)):
    n = len(joints)
    msg = SeaReference(name=list(joints), mode=[mode] * n, torque_nm=[torque] * n, angle_ref_rad=[0.0] * n,
                       velocity_ref_rad_s=[0.0] * n, stiffness_nm_rad=[0.0] * n, damping_nm_s_rad=[0.0] * n)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 1_000_000, 1_000_000_000)
    return msg


def test_answers_each_state_with_motor_velocity_and_its_stamp(graph):
    probe, pubs, box, _ = graph
    cmds = [tick(probe, pubs, box, k) for k in range(1, 6)]
    assert [c.header.stamp.nanosec for c in cmds] == [k * 1_000_000 for k in range(1, 6)]
    assert all(list(c.mode) == [ActuatorCommand.MODE_MOTOR_VELOCITY] * 8 and list(c.name) == JOINTS for c in cmds)
    # no reference yet: zero torque, so a +1 Nm spring torque is driven back (w_ref = -P_o * 1 Nm ...)
    assert cmds[0].value[4] == pytest.approx(-0.8, rel=1e-6)
    # joint_impedance answered each state one tick ahead, in zero-torque mode
    assert probe.spin_until(lambda: len(box['ref']) >= 5, 5.0)
    assert box['ref'][0].header.stamp.nanosec == 2_000_000 and set(box['ref'][0].mode) == {0}


def test_torque_reference_applied_then_stale_reference_gives_zero_torque(graph):
    probe, pubs, box, _ = graph
    pubs['ref'].publish(reference(10))
    probe.spin_until(lambda: False, 0.3)
    tick(probe, pubs, box, 10, tau=0.0)
    assert probe.spin_until(lambda: box['applied'] and box['applied'][-1].header.stamp.nanosec == 10_000_000, 5.0)
    applied = box['applied'][-1]
    assert applied.mode[4] == SeaReference.MODE_TORQUE and applied.torque_nm[4] == pytest.approx(3.0)
    tick(probe, pubs, box, 40, tau=0.0)     # 30 ms later: older than reference_timeout_s = 20 ms
    assert probe.spin_until(lambda: box['applied'][-1].header.stamp.nanosec == 40_000_000, 5.0)
    assert list(box['applied'][-1].mode) == [0] * 8 and box['applied'][-1].torque_nm[4] == 0.0
    assert probe.spin_until(lambda: probe.diagnostics.get('/sea_torque_controller', {}).get('reference', '')
                            .startswith('stale'), 5.0)


def test_malformed_references_are_dropped_and_counted(graph):
    probe, pubs, _, _ = graph
    bad = [reference(50, torque=float('nan')), reference(50, mode=7), reference(50, joints=('tail',))]
    short = reference(50)
    short.torque_nm = []
    for msg in bad + [short]:
        pubs['ref'].publish(msg)
    key = 'dropped_reference'
    assert probe.spin_until(lambda: int(probe.diagnostics.get('/sea_torque_controller', {}).get(key, 0)) >= 4, 5.0)


def get_double(probe, node, name):
    client = probe.node.create_client(GetParameters, f'/{node}/get_parameters')
    try:
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(GetParameters.Request(names=[name]))
        assert probe.spin_until(future.done, 10.0)
        return future.result().values[0].double_value
    finally:
        probe.node.destroy_client(client)


def last(results):
    """SetParameters sets one parameter after the other: the result of the last one."""
    return results[-1]


def test_non_passive_gains_refused_with_frequency_and_size_then_override(graph):
    probe, _, _, log_dir = graph
    res = probe.set_parameters('sea_torque_controller', [Parameter('drive.td_s', value=0.005)])[0]
    assert not res.successful and 'gains' in res.reason and 'rad/s' in res.reason and '|Z|' in res.reason
    res = probe.set_parameters('joint_impedance', [Parameter('stiffness_nm_rad', value=150.0),
                                                   Parameter('mode', value='impedance')])[-1]
    assert not res.successful and 'stiffness_nm_rad' in res.reason  # integrators at 1/3: bound 0.83
    no_int = [Parameter('gains.i_o', value=0.0), Parameter('drive.i_i', value=0.0)]
    res = last(probe.set_parameters('joint_impedance', no_int + [Parameter('mode', value='impedance'),
                                                            Parameter('stiffness_nm_rad', value=200.0)]))
    assert not res.successful and '75.4' in res.reason and 'Hz' in res.reason and 'bound 193.7' in res.reason
    res = last(probe.set_parameters('joint_impedance', no_int + [Parameter('mode', value='impedance'),
                                                            Parameter('stiffness_nm_rad', value=190.0)]))
    assert res.successful
    res = probe.set_parameters('joint_impedance', [Parameter('stiffness_nm_rad', value=200.0)])[0]
    assert not res.successful                 # old value 190 kept
    assert get_double(probe, 'joint_impedance', 'stiffness_nm_rad') == 190.0
    res = last(probe.set_parameters('joint_impedance', [Parameter('allow_non_passive', value=True),
                                                        Parameter('stiffness_nm_rad', value=200.0)]))
    assert res.successful
    assert probe.spin_until(lambda: 'OVERRIDE' in (log_dir / 'joint_impedance.log').read_text(), 5.0)
    assert probe.spin_until(lambda: probe.diagnostics.get('/joint_impedance', {}).get('passive') == 'false', 5.0)


def test_range_of_motion_violation_latches_zero_torque(graph):
    probe, pubs, box, _ = graph
    pubs['ref'].publish(reference(60))
    probe.spin_until(lambda: False, 0.3)
    tick(probe, pubs, box, 60, knee=2.5, tau=0.0)     # knee ROM is [-0.1, 1.75] rad
    assert probe.spin_until(lambda: box['applied'][-1].header.stamp.nanosec == 60_000_000, 5.0)
    assert list(box['applied'][-1].mode) == [0] * 8
    assert probe.spin_until(lambda: 'fault' in probe.diagnostics.get('/sea_torque_controller', {})
                            .get('_message', ''), 5.0)
