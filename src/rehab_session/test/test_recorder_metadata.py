"""Graph test: recorder-side metadata (git commit, node parameters) and a type without .msg definition.

The recorder runs with an AMENT_PREFIX_PATH that lacks rehab_msgs (its share/ .msg files are
hidden) but a PYTHONPATH that still has the rehab_msgs Python module (raw subscriptions need it).
/probe_osc's publisher serves its type sources (get_type_description): recorded with the full schema;
/probe_silent's publisher does not (start_type_description_service false): recorded with an empty schema.
"""

import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import time

import rclpy
import rclpy.executors
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile

from rehab_msgs.msg import KneeGroundTruth, OscillatorState
from rehab_session.cli.analyze import main as analyze
from rehab_session.core.bag_reader import BagReader
from rehab_session.core.msgdefs import build_definition
from rehab_session.core.provenance import git_info

PKG = Path(__file__).resolve().parents[1]


def test_git_info_outside_checkout(tmp_path):
    assert git_info([tmp_path]) == {'git_commit': 'unknown', 'git_dirty': 'unknown'}
    sha = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=PKG, capture_output=True, text=True).stdout.strip()
    assert git_info([tmp_path, PKG])['git_commit'] == sha


def test_metadata_params_and_unknown_type(tmp_path, capsys):
    domain = random.randint(100, 230)
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', sys.prefix).split(os.pathsep)
                if p and not (Path(p) / 'share' / 'rehab_msgs' / 'msg').is_dir()]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               AMENT_PREFIX_PATH=os.pathsep.join(prefixes),
               PYTHONPATH=os.pathsep.join([str(PKG), os.environ.get('PYTHONPATH', '')]))
    bag, tag = tmp_path / 'bag', random.randint(0, 10**6)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    probe = rclpy.create_node('meta_probe', context=ctx)
    silent = rclpy.create_node('silent_probe', context=ctx, start_parameter_services=False,
                               parameter_overrides=[Parameter('start_type_description_service', value=False)])
    rec = None
    try:
        probe.declare_parameter('gain_nm_per_rad', 3.5)
        probe.declare_parameter('joints', ['knee', f'hip{tag}'])
        pub = probe.create_publisher(OscillatorState, '/probe_osc', QoSProfile(depth=100))
        pub_silent = silent.create_publisher(KneeGroundTruth, '/probe_silent', QoSProfile(depth=100))
        ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
        ex.add_node(probe)
        ex.add_node(silent)
        deadline = time.monotonic() + 20
        while len(probe.get_node_names()) < 2 and time.monotonic() < deadline:  # own graph is up
            ex.spin_once(timeout_sec=0.05)
        rec = subprocess.Popen([sys.executable, '-m', 'rehab_session.nodes.session_recorder', '--ros-args',
                                '-p', f'output_dir:={bag}', '-p', 'topic_regex:=^/probe_(osc|silent)$',
                                '-p', 'use_sim_time:=false', '-p', 'parameter_timeout_s:=2.0',
                                '-p', 'type_source_timeout_s:=2.5'],
                               cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        while min(pub.get_subscription_count(), pub_silent.get_subscription_count()) == 0 and \
                time.monotonic() < deadline:  # both subscribed at once; the schemas may come later
            ex.spin_once(timeout_sec=0.05)
        assert pub.get_subscription_count() > 0 and pub_silent.get_subscription_count() > 0
        for i in range(50):
            pub.publish(OscillatorState(joint_name=f'knee{tag}', phase_rad=0.01 * i))
            pub_silent.publish(KneeGroundTruth(human_torque_nm=0.01 * i))
            ex.spin_once(timeout_sec=0.01)
        end = time.monotonic() + 4.0  # > parameter_timeout_s and type_source_timeout_s: both silences reported
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        rec.send_signal(signal.SIGINT)
        log, _ = rec.communicate(timeout=30)
        assert rec.returncode == 0, log
        assert '/probe_silent: no message definition' in log and '/probe_osc: no message' not in log, log
        assert '/probe_silent: its publisher gave no type sources (no answer in time)' in log, log
    finally:
        probe.destroy_node()
        silent.destroy_node()
        rclpy.try_shutdown(context=ctx)
        if rec is not None and rec.poll() is None:
            rec.kill()
            rec.wait()
    rd = BagReader(bag)
    meta = rd.session_metadata()
    sha = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=PKG, capture_output=True, text=True).stdout.strip()
    assert meta['rehab_session']['git_commit'] == sha  # cwd is no checkout: found from the package path
    p = meta['parameters:/meta_probe']
    assert p['_status'] == 'ok' and p['gain_nm_per_rad'] == '3.5' and p['joints'] == f'["knee", "hip{tag}"]'
    assert meta['parameters:/silent_probe'] == {'_status': 'no answer within 2 s'}
    assert meta['parameters:/session_recorder']['_status'] == 'ok'
    assert rd.topics() == {'/probe_osc': 'rehab_msgs/msg/OscillatorState',
                           '/probe_silent': 'rehab_msgs/msg/KneeGroundTruth'}
    msgs = list(rd.messages(['/probe_osc'], decode=False))
    assert len(msgs) == 50 and len(list(rd.messages(['/probe_silent'], decode=False))) == 50
    assert f'knee{tag}'.encode() in msgs[0].data  # bytes as published
    from mcap.reader import make_reader
    with open(bag / 'bag_0.mcap', 'rb') as fh:
        summary = make_reader(fh).get_summary()
    schema_of = {c.topic: summary.schemas[c.schema_id].data.decode() for c in summary.channels.values()}
    assert schema_of['/probe_osc'] == build_definition('rehab_msgs/msg/OscillatorState')  # the publisher's
    assert schema_of['/probe_silent'] == ''
    from rosbags.highlevel import AnyReader
    with AnyReader([bag]) as r:  # the empty schema does not stop a rosbags reader; the served one decodes
        assert sorted(c.msgtype for c in r.connections) == ['rehab_msgs/msg/KneeGroundTruth',
                                                            'rehab_msgs/msg/OscillatorState']
        conn = next(c for c in r.connections if c.topic == '/probe_osc')
        first = r.deserialize(next(raw for _, _, raw in r.messages(connections=[conn])), conn.msgtype)
        assert first.joint_name == f'knee{tag}'
    code = analyze([str(bag), '--out', str(tmp_path / 'an'), '--quiet', '--no-plots'])
    assert code == 0
    err = capsys.readouterr().err
    assert 'note: /probe_silent (rehab_msgs/msg/KneeGroundTruth): no message definition' in err
    assert 'note: /probe_osc' not in err
