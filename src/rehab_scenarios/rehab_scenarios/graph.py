"""The runner's own small ROS node: waits for the graph, starts the simulator, follows /clock."""
from __future__ import annotations

import time
from typing import Iterable, Set

import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from rehab_common.ros.qos import CLOCK_QOS


class GraphWatcher(Node):
    """Observer of a running scenario (never records, never publishes)."""

    def __init__(self) -> None:
        super().__init__('scenario_runner')
        self.sim_time_s = 0.0
        self.create_subscription(Clock, '/clock', self._on_clock, CLOCK_QOS)

    def _on_clock(self, msg: Clock) -> None:
        self.sim_time_s = msg.clock.sec + msg.clock.nanosec * 1e-9

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(self, timeout_sec=min(0.05, max(0.0, end - time.monotonic())))

    def node_names(self) -> Set[str]:
        return set(self.get_node_names())

    def recorder_missing(self, recorder: str, producers: Iterable[str]) -> Set[str]:
        """Topics published by `producers` that the recorder does not subscribe to yet."""
        producers = set(producers)
        missing = set()
        for topic, _types in self.get_topic_names_and_types():
            pubs = {i.node_name for i in self.get_publishers_info_by_topic(topic)}
            if not pubs & producers:
                continue
            subs = {i.node_name for i in self.get_subscriptions_info_by_topic(topic)}
            if recorder not in subs:
                missing.add(topic)
        return missing

    def call_trigger(self, service: str, timeout_s: float) -> str:
        """Call a std_srvs/Trigger service; return '' on success or why it failed."""
        client = self.create_client(Trigger, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout_s):
                return f'service {service} not available after {timeout_s:.0f} s'
            future = client.call_async(Trigger.Request())
            end = time.monotonic() + timeout_s
            while not future.done() and time.monotonic() < end:
                rclpy.spin_once(self, timeout_sec=0.05)
            if not future.done():
                return f'service {service} did not answer within {timeout_s:.0f} s'
            result = future.result()
            return '' if result.success else f'{service} refused: {result.message}'
        finally:
            self.destroy_client(client)
