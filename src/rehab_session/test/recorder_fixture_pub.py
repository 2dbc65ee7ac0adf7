"""Test publisher process: high-rate JointState, late topic, best-effort topic, transient-local topic.

Usage: python recorder_fixture_pub.py N_JOINT RATE_HZ TAG. Prints one JSON line with what was sent.
"""

import hashlib
import json
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String


def joint_msg(i: int, tag: str) -> JointState:
    """Deterministic message number i (the test rebuilds it to compare bytes)."""
    m = JointState(name=[f'knee_{tag}'], position=[0.001 * i], velocity=[float(i)], effort=[-0.5 * i])
    m.header.stamp.sec, m.header.stamp.nanosec = i // 1000, (i % 1000) * 1_000_000
    m.header.frame_id = tag
    return m


def wait_matched(pub, deadline: float) -> bool:
    while pub.get_subscription_count() == 0:
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


def main() -> None:
    n, rate, tag = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
    rclpy.init()
    node = rclpy.create_node('recorder_fixture_pub')
    rel = QoSProfile(depth=1000)
    latched = node.create_publisher(String, '/latched', QoSProfile(
        depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    latched.publish(String(data=f'latched {tag}'))
    js = node.create_publisher(JointState, '/joint_states', rel)
    be = node.create_publisher(Float64, '/best_effort', QoSProfile(
        depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    deadline = time.monotonic() + 20.0
    ok = wait_matched(js, deadline) and wait_matched(be, deadline)
    time.sleep(0.3)
    period, t0 = 1.0 / rate, time.monotonic()
    late, n_late = None, 0
    digest = hashlib.sha256()
    for i in range(n):
        data = serialize_message(joint_msg(i, tag))
        digest.update(data)
        js.publish(data)
        if i % 10 == 0:
            be.publish(Float64(data=float(i)))
        if i == n // 4:
            late = node.create_publisher(String, '/late', rel)
        if late is not None and n_late < 50 and late.get_subscription_count() > 0:
            late.publish(String(data=f'late {n_late}'))
            n_late += 1
        sleep = t0 + (i + 1) * period - time.monotonic()
        if sleep > 0:
            time.sleep(sleep)
    while late is not None and n_late < 50 and time.monotonic() < deadline:
        if late.get_subscription_count() > 0:
            late.publish(String(data=f'late {n_late}'))
            n_late += 1
        time.sleep(0.002)
    time.sleep(1.0)
    print(json.dumps({'ok': ok, 'joint_states': n, 'late': n_late, 'best_effort': (n + 9) // 10,
                      'joint_sha256': digest.hexdigest(),
                      'elapsed_s': time.monotonic() - t0}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
