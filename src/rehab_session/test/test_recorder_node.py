"""Node-level test: load, services start/split/stop, parameter validation, diagnostics, sim-time stamps, SIGTERM."""

import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
import rclpy.executors
from rclpy.qos import QoSProfile
import rclpy.time
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from std_srvs.srv import Trigger

from rehab_session.analysis.outside_readers import read_everywhere
from rehab_session.core.bag_reader import BagReader
from rehab_session.core.receive_time import ClockMap, SeqTracker, parse_clock_cdr

PKG = Path(__file__).resolve().parents[1]
SIM_NS = 42 * 10**9 + 500_000_000


def test_receive_time_helpers():
    from rclpy.serialization import serialize_message
    assert parse_clock_cdr(serialize_message(Clock(clock=rclpy.time.Time(nanoseconds=SIM_NS).to_msg()))) == SIM_NS
    cm = ClockMap()
    assert cm.lookup(5) is None
    cm.add(100, 1000)
    cm.add(200, 2000)
    cm.add(150, 1500)  # out of order arrival is sorted in
    assert [cm.lookup(t) for t in (50, 100, 149, 150, 199, 250)] == [1000, 1000, 1000, 1500, 1500, 2000]
    cm.trim()
    assert cm.lookup(120) == 2000
    s = SeqTracker()
    assert [s.update('a', q) for q in (1, 2, 5, 6, None, 3)] == [0, 0, 2, 0, 0, 0] and s.lost == 2


def call(ex, client, req, timeout=10.0):
    assert client.wait_for_service(timeout_sec=timeout)
    fut = client.call_async(req)
    ex.spin_until_future_complete(fut, timeout_sec=timeout)
    assert fut.done()
    return fut.result()


def test_services_params_diagnostics_simtime_sigterm(tmp_path):
    domain = random.randint(100, 200)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), RMW_IMPLEMENTATION='rmw_fastrtps_cpp',
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               AMENT_PREFIX_PATH=os.environ.get('AMENT_PREFIX_PATH', sys.prefix),
               PYTHONPATH=os.pathsep.join([str(PKG), os.environ.get('PYTHONPATH', '')]))
    bag, tag = tmp_path / 'bag', f'p{random.randint(0, 10**6)}'
    rec = subprocess.Popen([sys.executable, '-m', 'rehab_session.nodes.session_recorder', '--ros-args',
                            '-p', 'autostart:=false', '-p', 'use_sim_time:=true', '-p', f'output_dir:={bag}',
                            '-p', 'topic_regex:=^/probe'], env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('recorder_probe', context=ctx)
    diags = []
    try:
        clock_pub = node.create_publisher(Clock, '/clock', 10)
        pub = node.create_publisher(String, '/probe', QoSProfile(depth=1000))
        node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 10)
        ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        deadline = time.monotonic() + 20
        while 'session_recorder' not in node.get_node_names() and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.1)
        assert 'session_recorder' in node.get_node_names()
        clock_pub.publish(Clock(clock=rclpy.time.Time(nanoseconds=SIM_NS).to_msg()))
        start = node.create_client(Trigger, '/session_recorder/start', )
        assert call(ex, start, Trigger.Request()).success
        assert not call(ex, start, Trigger.Request()).success  # already recording
        setp = node.create_client(SetParameters, '/session_recorder/set_parameters')
        res = call(ex, setp, SetParameters.Request(parameters=[Parameter(
            name='output_dir', value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value='/x'))]))
        assert not res.results[0].successful and 'output_dir' in res.results[0].reason
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        for k in range(2):
            for i in range(100):
                clock_pub.publish(Clock(clock=rclpy.time.Time(nanoseconds=SIM_NS).to_msg()))
                pub.publish(String(data=f'{tag} {k} {i}'))
                time.sleep(0.001)
            time.sleep(0.5)
            if k == 0:
                assert call(ex, node.create_client(Trigger, '/session_recorder/split'), Trigger.Request()).success
        while not any(s.name.startswith('session_recorder') for d in diags for s in d.status) \
                and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.1)
        status = [s for d in diags for s in d.status if s.name.startswith('session_recorder')][-1]
        assert {kv.key for kv in status.values} >= {'messages_written', 'bytes_written', 'messages_lost'}
        stop = call(ex, node.create_client(Trigger, '/session_recorder/stop'), Trigger.Request())
        assert stop.success and '2 file(s)' in stop.message
        rec.send_signal(signal.SIGTERM)
        out, _ = rec.communicate(timeout=15)
        assert rec.returncode == 0, out
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        if rec.poll() is None:
            rec.kill()
            rec.wait()
    msgs = list(BagReader(bag).messages())
    assert read_everywhere(bag) == {'/probe': 200}
    assert len(msgs) == 200 and {m.topic for m in msgs} == {'/probe'}
    assert [m.message.data for m in msgs] == [f'{tag} {k} {i}' for k in range(2) for i in range(100)]
    assert {m.log_time_ns for m in msgs} == {SIM_NS}  # ROS (sim) clock at receive time
