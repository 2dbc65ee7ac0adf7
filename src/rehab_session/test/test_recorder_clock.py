"""Sim time, /clock recorded vs excluded: one /clock reader only, receive stamps = ROS clock at receive time.

The recorder autostarts before /clock exists (late topic, as when the simulator starts after it); then
probe messages are published each right after a /clock message of a new value. Expected in both cases:
every /probe sample is stamped with the /clock value published just before it, a recorded /clock sample
with its own value, the recorder's /diagnostics header carries the last /clock value (its ROS clock is
set from the receive-time map), and the only /clock subscription of the recorder is on its I/O node.
"""

import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
import pytest
import rclpy
import rclpy.executors
from rclpy.qos import QoSProfile
import rclpy.time
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from rehab_session.analysis.outside_readers import read_everywhere
from rehab_session.core.bag_reader import BagReader

PKG = Path(__file__).resolve().parents[1]
T0_NS = 7 * 10**9
N = 60


@pytest.mark.parametrize('record_clock', [True, False])
def test_sim_time_stamps_with_clock_recorded_or_excluded(tmp_path, record_clock):
    domain = random.randint(100, 230)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), RMW_IMPLEMENTATION='rmw_fastrtps_cpp',
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONPATH=os.pathsep.join([str(PKG), os.environ.get('PYTHONPATH', '')]))
    bag = tmp_path / 'bag'
    regex = '^/(probe|clock)$' if record_clock else '^/probe$'
    rec = subprocess.Popen([sys.executable, '-m', 'rehab_session.nodes.session_recorder', '--ros-args',
                            '-p', 'use_sim_time:=true', '-p', f'output_dir:={bag}', '-p', f'topic_regex:={regex}',
                            '-p', 'record_node_parameters:=false', '-p', 'poll_period_s:=0.05'],
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('clock_probe', context=ctx)
    diags = []
    try:
        ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 10)
        deadline = time.monotonic() + 30

        def wait_for(cond):
            while not cond() and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.05)
            assert cond()
        pub = node.create_publisher(String, '/probe', QoSProfile(depth=1000))
        wait_for(lambda: pub.get_subscription_count() > 0)
        clock_pub = node.create_publisher(Clock, '/clock', QoSProfile(depth=1000))  # appears after the start
        wait_for(lambda: clock_pub.get_subscription_count() > 0)
        time.sleep(0.5)  # a recorder that would still subscribe /clock later does so by now
        assert clock_pub.get_subscription_count() == 1  # matched readers: no TimeSource one, no second raw one
        assert [i.node_name for i in node.get_subscriptions_info_by_topic('/clock')] == ['session_recorder_io']
        for i in range(N):
            clock_pub.publish(Clock(clock=rclpy.time.Time(nanoseconds=T0_NS + i * 10**6).to_msg()))
            time.sleep(0.005)
            pub.publish(String(data=str(i)))
            time.sleep(0.002)

        def recorder_stamps():
            return [d.header.stamp.sec * 10**9 + d.header.stamp.nanosec for d in diags
                    if any(s.name.startswith('session_recorder') for s in d.status)]
        wait_for(lambda: T0_NS + (N - 1) * 10**6 in recorder_stamps())  # ROS clock of the recorder = last /clock
        rec.send_signal(signal.SIGINT)
        out, _ = rec.communicate(timeout=20)
        assert rec.returncode == 0, out
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        if rec.poll() is None:
            rec.kill()
            rec.wait()
    msgs = list(BagReader(bag).messages())
    assert read_everywhere(bag)['/probe'] == N
    probe = [(int(m.message.data), m.log_time_ns) for m in msgs if m.topic == '/probe']
    assert [i for i, _ in probe] == list(range(N))
    # the /clock value published just before (a /clock sample arriving late, e.g. resent, leaves the earlier one)
    assert all(T0_NS <= t <= T0_NS + i * 10**6 for i, t in probe)
    assert [t for _, t in probe] == sorted(t for _, t in probe)
    assert sum(t == T0_NS + i * 10**6 for i, t in probe) >= 0.9 * N
    clock = [(m.message.clock.sec * 10**9 + m.message.clock.nanosec, m.log_time_ns)
             for m in msgs if m.topic == '/clock']
    assert clock == ([(T0_NS + i * 10**6,) * 2 for i in range(N)] if record_clock else [])

