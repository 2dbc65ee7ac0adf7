"""vmc as a real process driven by a probe (fake lopes_sim): load, tau = J^T F, bounds, refusal.

The expected torques come from the same pure core (rehab_control.core.vmc) with LopesModel, so the
test checks the node's boundary (names, order, stamp, mode), not the VMC math (test_vmc_core.py).
"""
import math

import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from rehab_common.ros.qos import STREAM_QOS
from rehab_common.testing.ros_graph import node_graph
from rehab_control.core.vmc import VirtualModelController, VmcConfig
from rehab_description.lopes_model import LOPES_JOINT_NAMES, LopesModel
from rehab_msgs.msg import SeaReference

HIP, KNEE = 0.3, 0.5
OUT = ['left_hip_flexion', 'left_knee_flexion', 'right_hip_flexion', 'right_knee_flexion']


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    log_dir = tmp_path_factory.mktemp('vmc_node')
    with node_graph(log_dir) as (procs, probe):
        procs.start('rehab_control', 'vmc', {'reference.x_m': 0.0, 'reference.z_m': -0.78})
        assert probe.wait_for_node('vmc'), 'vmc did not start'
        box = []
        probe.node.create_subscription(SeaReference, '/lopes/torque_reference', box.append, STREAM_QOS)
        pub = probe.node.create_publisher(JointState, '/joint_states', STREAM_QOS)
        assert probe.spin_until(lambda: pub.get_subscription_count() > 0, 15.0)
        yield probe, pub, box, log_dir


def joint_state(k, q, velocity=None):
    js = JointState(name=list(LOPES_JOINT_NAMES), position=[float(x) for x in q],
                    velocity=[0.0] * len(q) if velocity is None else velocity)
    js.header.stamp.sec, js.header.stamp.nanosec = divmod(k * 1_000_000, 1_000_000_000)
    return js


def send(probe, pub, box, msg, timeout_s=5.0):
    n = len(box)
    pub.publish(msg)
    assert probe.spin_until(lambda: len(box) > n, timeout_s), 'no torque reference'
    return box[-1]


def test_torque_reference_is_jt_f_for_both_legs(graph):
    probe, pub, box, _ = graph
    model = LopesModel()
    q = model.leg_configuration(HIP, KNEE, 'left')
    q = model.leg_configuration(-0.2, 0.3, 'right', q=q)
    ref = send(probe, pub, box, joint_state(7, q))
    assert list(ref.name) == OUT and set(ref.mode) == {SeaReference.MODE_TORQUE}
    assert (ref.header.stamp.sec, ref.header.stamp.nanosec) == (0, 8_000_000)   # state stamp + lead 1 ms
    expected = [x for side in ('left', 'right') for x in VirtualModelController(VmcConfig(), model, side).step(
        q, np.zeros(model.nv), np.array([0.0, -0.78])).joint_torque_nm]
    assert list(ref.torque_nm) == pytest.approx(expected, abs=1e-9)
    assert any(abs(t) > 1.0 for t in ref.torque_nm)   # a real pull towards the reference [N*m]


def test_bounds_reported_and_malformed_states_dropped(graph):
    probe, pub, box, _ = graph
    bad = joint_state(20, [0.0] * 9)
    bad.position[4] = math.nan
    pub.publish(bad)
    pub.publish(joint_state(21, LopesModel().neutral()))   # straight legs: the App. B worst case
    key = '/vmc'

    def reported():
        d = probe.diagnostics.get(key, {})
        return d.get('dropped_joint_state') == '1' and 'left.step_length_bound_n_m' in d
    assert probe.spin_until(reported, 10.0), probe.diagnostics.get(key)
    d = probe.diagnostics[key]
    assert float(d['left.step_length_bound_n_m']) > 150.0 and float(d['left.bound_utilization']) <= 1.0
    assert d['left.bound_exceeded'] == 'false'


def test_stiffness_above_the_posture_bound_refused_unless_override(graph):
    probe, pub, box, log_dir = graph
    send(probe, pub, box, joint_state(30, LopesModel().neutral()))   # posture: straight legs, ~200 N/m
    res = probe.set_parameters('vmc', [Parameter('step_length_stiffness_n_m', value=400.0)])
    assert not res[0].successful
    assert res[0].reason.startswith('step_length_stiffness_n_m:') and 'App. B bound' in res[0].reason
    assert 'allow_exceed_bound' in res[0].reason
    ok = probe.set_parameters('vmc', [Parameter('step_length_stiffness_n_m', value=180.0)])
    assert ok[0].successful, ok[0].reason
    over = probe.set_parameters('vmc', [Parameter('allow_exceed_bound', value=True),
                                        Parameter('step_length_stiffness_n_m', value=400.0)])
    assert all(r.successful for r in over), [r.reason for r in over]
    assert probe.spin_until(lambda: 'OVERRIDE allow_exceed_bound' in (log_dir / 'vmc.log').read_text(), 5.0)
