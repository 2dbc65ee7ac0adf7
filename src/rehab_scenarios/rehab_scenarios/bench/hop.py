"""One DDS hop between two rclpy processes: a JointState ping-pong (benchmark helper).

`python -m rehab_scenarios.bench.hop echo` answers; `… ping N` prints the median and p99 round
trip in µs as JSON. Both use the stack's own QoS and executor (rehab_common).
"""
from __future__ import annotations

import json
import sys
import time

import numpy as np
import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState

from rehab_common.ros.main import make_executor
from rehab_common.ros.qos import STREAM_QOS


def echo() -> None:
    """Answer every ping with a pong."""
    node = Node('bench_echo')
    pub = node.create_publisher(JointState, '/bench/pong', STREAM_QOS)
    node.create_subscription(JointState, '/bench/ping', pub.publish, STREAM_QOS)
    executor = make_executor()
    executor.add_node(node)
    try:
        executor.spin()
    except KeyboardInterrupt:
        pass


def ping(count: int) -> None:
    """Send `count` pings one after another and print the round-trip statistics."""
    node = Node('bench_ping')
    pub = node.create_publisher(JointState, '/bench/ping', STREAM_QOS)
    rtts = []
    sent = [0.0]

    def on_pong(_msg: JointState) -> None:
        rtts.append(time.perf_counter() - sent[0])
        if len(rtts) < count:
            sent[0] = time.perf_counter()
            pub.publish(JointState(name=['knee'], position=[0.0], velocity=[0.0]))

    node.create_subscription(JointState, '/bench/pong', on_pong, STREAM_QOS)
    executor = make_executor()
    executor.add_node(node)
    deadline = time.monotonic() + 30.0
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    time.sleep(0.5)
    sent[0] = time.perf_counter()
    pub.publish(JointState(name=['knee'], position=[0.0], velocity=[0.0]))
    deadline = time.monotonic() + 60.0
    while len(rtts) < count and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    us = np.asarray(rtts) * 1e6
    print(json.dumps({'round_trips': len(rtts), 'median_us': float(np.median(us)),
                      'p99_us': float(np.percentile(us, 99))}))


def main() -> int:
    """Entry point (`ros2 run` executable)."""
    rclpy.init(args=None)
    try:
        echo() if sys.argv[1] == 'echo' else ping(int(sys.argv[2]))
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
