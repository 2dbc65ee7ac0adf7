"""Load publisher for the starvation test: N_TOPICS reliable topics at RATE_HZ each for SECONDS.

Usage: python recorder_load_pub.py N_TOPICS RATE_HZ SECONDS TAG. Publishes pre-serialized JointState
payloads (unique per run through TAG), waits until every sample is acknowledged, prints one JSON line.
"""

import json
import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState


def main() -> None:
    n_topics, rate, seconds, tag = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
    rclpy.init()
    node = rclpy.create_node('recorder_load_pub')
    pubs = [node.create_publisher(JointState, f'/load_{k}', QoSProfile(depth=20000)) for k in range(n_topics)]
    deadline = time.monotonic() + 20.0
    while any(p.get_subscription_count() == 0 for p in pubs) and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(1.0)  # both sides of every match settled (DDS discovery is asynchronous)
    print(json.dumps({'event': 'started'}), flush=True)
    n, period, t0 = int(seconds * rate), 1.0 / rate, time.monotonic()
    for i in range(n):
        # all arrays filled: per empty float64[] rclpy's serialize_message (rmw_serialize) returns 4 bytes
        # beyond the data (its size estimate), which rosbags' strict size check refuses; a normal publish
        # sends the exact bytes. The recorder stores what it receives, so this pre-serialized load keeps them.
        m = JointState(name=[f'j_{tag}'], position=[float(i)], velocity=[0.0], effort=[0.0])
        m.header.stamp.sec, m.header.stamp.nanosec = i // 1000, (i % 1000) * 1_000_000
        data = serialize_message(m)
        for p in pubs:
            p.publish(data)
        sleep = t0 + (i + 1) * period - time.monotonic()
        if sleep > 0:
            time.sleep(sleep)
    acked = all(p.wait_for_all_acked(Duration(seconds=20.0)) for p in pubs)
    print(json.dumps({'event': 'done', 'per_topic': n, 'acked': acked,
                      'elapsed_s': time.monotonic() - t0}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
