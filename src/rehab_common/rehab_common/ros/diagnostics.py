"""A node's health on /diagnostics: counters of dropped or clamped input, and its safe state."""
from __future__ import annotations

from typing import Dict

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from rehab_common.ros.qos import DIAGNOSTICS_QOS


class DiagnosticsReporter:
    """Counts events and publishes one DiagnosticStatus per second of wall time.

    Publishing runs on the steady clock so a paused simulation (lockstep) still reports.
    The level is WARN while any 'dropped_*' or 'clamped_*' counter rose in the last period and
    ERROR while a safe state is active.
    """

    def __init__(self, node: Node, period_s: float = 1.0) -> None:
        self._node = node
        self._pub = node.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self.counters: Dict[str, int] = {}
        self.values: Dict[str, str] = {}
        self._last_counters: Dict[str, int] = {}
        self._safe_reason = ''
        self._timer = node.create_timer(period_s, self.publish,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))

    def count(self, key: str, n: int = 1) -> None:
        """Add n to counter `key`."""
        self.counters[key] = self.counters.get(key, 0) + n

    def drop(self, reason_key: str, detail: str) -> None:
        """Count a refused input and log it (throttled)."""
        self.count('dropped_' + reason_key)
        self._node.get_logger().warning(f'dropped {reason_key}: {detail}', throttle_duration_sec=5.0)

    def set_safe_state(self, reason: str) -> None:
        """Mark the node in its safe state ('' clears it)."""
        if reason and reason != self._safe_reason:
            self._node.get_logger().warning(f'safe state: {reason}')
        self._safe_reason = reason

    def publish(self) -> None:
        """Publish the current status now."""
        rising = [k for k, v in self.counters.items()
                  if k.startswith(('dropped_', 'clamped_')) and v > self._last_counters.get(k, 0)]
        self._last_counters = dict(self.counters)
        status = DiagnosticStatus(name=self._node.get_fully_qualified_name(),
                                  hardware_id=self._node.get_name())
        if self._safe_reason:
            status.level, status.message = DiagnosticStatus.ERROR, 'safe state: ' + self._safe_reason
        elif rising:
            status.level, status.message = DiagnosticStatus.WARN, 'rising: ' + ', '.join(sorted(rising))
        else:
            status.level, status.message = DiagnosticStatus.OK, 'ok'
        status.values = [KeyValue(key=k, value=str(v)) for k, v in sorted(self.counters.items())]
        status.values += [KeyValue(key=k, value=v) for k, v in sorted(self.values.items())]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self._node.get_clock().now().to_msg()
        self._pub.publish(msg)
