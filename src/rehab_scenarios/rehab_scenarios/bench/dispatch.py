"""CPU cost of dispatching one subscription callback, per executor (one process, no peers).

N messages are queued on a reliable depth-N subscription, then each executor is timed (process
CPU time) until it has delivered all of them. The subscription's own work (take = deserialize
a JointState, an empty callback) is included: that is the floor no executor can remove.
"""
from __future__ import annotations

import time
from typing import Dict

MESSAGES = 2000


def dispatch_cost_us(repeat: int = 3) -> Dict[str, float]:
    """Median CPU µs per delivered callback for LeanExecutor and SingleThreadedExecutor."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile
    from sensor_msgs.msg import JointState

    from rehab_common.ros.lean_executor import LeanExecutor
    context = Context()
    rclpy.init(context=context)
    try:
        node = Node('bench_dispatch', context=context)
        got = [0]
        qos = QoSProfile(depth=MESSAGES)
        node.create_subscription(JointState, 'bench_dispatch', lambda _m: got.__setitem__(0, got[0] + 1), qos)
        pub = node.create_publisher(JointState, 'bench_dispatch', qos)
        node.create_timer(1.0, lambda: None)
        msg = JointState(name=['knee'], position=[0.1], velocity=[0.2], effort=[0.0])
        samples: Dict[str, list] = {'lean': [], 'single': []}
        for _ in range(repeat):
            for kind, cls in (('lean', LeanExecutor), ('single', SingleThreadedExecutor)):
                executor = cls(context=context)
                executor.add_node(node)
                got[0] = 0
                for _k in range(MESSAGES):
                    pub.publish(msg)
                time.sleep(0.2)
                start = time.process_time()
                once = executor.spin_once_lean if kind == 'lean' else (lambda: executor.spin_once(timeout_sec=0.1))
                while got[0] < MESSAGES:
                    once()
                samples[kind].append((time.process_time() - start) / MESSAGES * 1e6)
                executor.remove_node(node)
                executor.shutdown()
        node.destroy_node()
        return {kind: sorted(v)[len(v) // 2] for kind, v in samples.items()}
    finally:
        rclpy.try_shutdown(context=context)
