"""The runner's own small ROS node: waits for the graph, starts the simulator, follows /clock."""
from __future__ import annotations

import time
from typing import Iterable, Set

from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.node import Node
from std_srvs.srv import Trigger

from rehab_common.ros.qos import DIAGNOSTICS_QOS


class GraphWatcher(Node):
    """Observer of a running scenario (never records, never publishes)."""

    def __init__(self, simulator: str) -> None:
        super().__init__('scenario_runner')
        self.simulator_status = '/' + simulator
        self.sim_time_s = 0.0
        self.sim_finished = False
        # The simulator's 1 Hz status says how far it got: no 1 kHz /clock subscriber needed here.
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, DIAGNOSTICS_QOS)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == self.simulator_status:
                values = {kv.key: kv.value for kv in status.values}
                self.sim_time_s = float(values.get('sim_time_s', self.sim_time_s))
                self.sim_finished = values.get('finished') == 'true'

    def spin_for(self, seconds: float) -> None:
        """Spin this node for `seconds` of wall time."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(self, timeout_sec=min(0.05, max(0.0, end - time.monotonic())))

    def node_names(self) -> Set[str]:
        """Names of the nodes in the graph."""
        return set(self.get_node_names())

    def recorder_missing(self, recorder: str, producers: Iterable[str]) -> Set[str]:
        """Topics published by `producers` that the recorder (or its `<recorder>_io` helper node)
        does not subscribe to yet."""
        producers = set(producers)
        missing = set()
        for topic, _types in self.get_topic_names_and_types():
            pubs = {i.node_name for i in self.get_publishers_info_by_topic(topic)}
            if not pubs & producers:
                continue
            subs = {i.node_name for i in self.get_subscriptions_info_by_topic(topic)}
            if not any(name == recorder or name.startswith(recorder + '_') for name in subs):
                missing.add(topic)
        return missing

    def not_listening(self, simulator: str, nodes: Iterable[str]) -> Set[str]:
        """Nodes among `nodes` that subscribe to none of the simulator's topics yet. Every node of
        a scenario reacts to the simulator's state; one started before its subscriptions exist
        would miss the first lockstep ticks."""
        sim_topics = {t for t, _ in self.get_topic_names_and_types()
                      if any(i.node_name == simulator for i in self.get_publishers_info_by_topic(t))}
        listening = {i.node_name for t in sim_topics for i in self.get_subscriptions_info_by_topic(t)}
        return set(nodes) - listening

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
