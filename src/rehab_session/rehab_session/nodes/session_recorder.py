"""session_recorder: record topics into a rosbag2-compatible MCAP bag folder (raw CDR, no decode).

Subscriptions live on a never-spun node ``<name>_io``; a wall-clock timer (``poll_period_s``) takes every
queued message with ``take_message`` (no executor round trip per message) and hands it to the core:
stamping/loss/buffering core/recorder.py + receive_time.py, files core/bag_writer.py + mcap_chunks.py,
a type without an installed ``.msg`` gets its schema from the publisher's ``get_type_description``
service (type_sources.py; its subscription queues meanwhile; empty schema if none comes within
``type_source_timeout_s``, core.recorder.make_topic_spec), a type without a
Python module has no type support here and is skipped (warning, ``not_recorded`` in /diagnostics),
node parameters param_snapshot.py.
Sim time: one /clock reader feeds the receive-time map, the recording one (or, when /clock is not
recorded, its own); each poll takes it last and ingests it first, so every /clock received before a
taken sample stamps it. rclpy's TimeSource gets no /clock subscription (create_subscription below):
the ROS clock is set from the map after each poll. ``use_sim_time`` is read once, at construction.
Deviation from the brief: ``output_dir`` is not read-only; it may change only while stopped, so one
recorder can record several named sessions via ~/start.
"""

from __future__ import annotations

import datetime
from pathlib import Path
from typing import Any, Dict, List, Optional, Set, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from rehab_common.ros.params import ParameterTable, ParamSpec
from rehab_session import ros_util as ru
from rehab_session.core import recorder as rc
from rehab_session.core.msgdefs import MsgDefError, build_definition, definition_from_sources
from rehab_session.core.provenance import git_info
from rehab_session.param_snapshot import ParamSnapshot
from rehab_session.type_sources import PendingTypes

PARAMETERS = [
    ParamSpec('output_dir', '', 'bag folder of the next session (must not exist or be empty); '
              'changeable only while stopped'),
    ParamSpec('autostart', True, 'start recording at launch', read_only=True),
    ParamSpec('scenario_name', '', 'scenario name stored in the session metadata'),
    ParamSpec('session_metadata', '{}', 'JSON object: scalars -> record "rehab_session", '
              'objects -> one MCAP metadata record each'),
    ParamSpec('topics', [''], 'topics to record; empty = all', read_only=True),
    ParamSpec('topic_regex', '', 'record only topics matching this regex', read_only=True),
    ParamSpec('exclude_regex', '', 'never record topics matching this regex', read_only=True),
    ParamSpec('split_max_bytes', 0, 'split file after this size [bytes] (0 = never)', 0, 2**62),
    ParamSpec('split_max_duration_s', 0.0, 'split file after this log-time span [s] (0 = never)', 0.0, 1e7),
    ParamSpec('chunk_size_bytes', 1 << 20, 'MCAP chunk size, uncompressed [bytes]', 1024, 1 << 30, read_only=True),
    ParamSpec('discovery_period_s', 0.2, 'graph poll period [s] (wall clock; a multiple of poll_period_s)',
              0.01, 10.0, read_only=True),
    ParamSpec('poll_period_s', 0.2, 'period of taking queued messages [s] (wall clock); keep '
              'poll_period_s * topic rate well below queue_depth', 0.001, 1.0, read_only=True),
    ParamSpec('record_node_parameters', True, 'at start, write every node\'s parameters into MCAP metadata '
              'records "parameters:<node>"'),
    ParamSpec('parameter_timeout_s', 2.0, 'how long a node may take to answer list/get_parameters [s]', 0.1, 60.0),
    ParamSpec('type_source_timeout_s', 5.0, 'how long a publisher may take to serve the .msg texts of a type not '
              'installed here [s] (its messages queue meanwhile: keep below queue_depth / rate)', 0.1, 60.0),
    ParamSpec('queue_depth', 5000, 'subscription keep-last depth [messages]: must exceed the topic rate '
              'times the longest starvation of this process (5000 = 5 s at 1 kHz)', 1, 100000, read_only=True),
]


def _no_definition(type_name: str) -> str:
    raise MsgDefError(f'{type_name}: its publisher gave no .msg texts before the recording stopped')


class SessionRecorder(Node):
    """Subscribe raw to selected topics and write them through :class:`RecorderCore`."""

    def __init__(self) -> None:
        super().__init__('session_recorder')
        self.core = rc.RecorderCore(sim_time=bool(self.get_parameter('use_sim_time').value))
        self._recording_dir: Optional[str] = None
        self.params = ParameterTable(self, PARAMETERS, self._check)
        p = self.params
        self.filter = rc.topic_filter(p.values)
        self._subs: Dict[str, Tuple[int, Any]] = {}  # topic -> (topic id, raw subscription)
        self._polled: List[Tuple[int, Any]] = []  # self._subs but the sim-time /clock reader
        self._skipped: Set[str] = set()
        self._pending = PendingTypes(self, self.get_logger().info)  # types without a local .msg: asking
        self._snapshot: Optional[ParamSnapshot] = None
        self.io = Node(self.get_name() + '_io', namespace=self.get_namespace(), context=self.context,
                       start_parameter_services=False, enable_rosout=False, use_global_arguments=False)
        self._clock_reader: Optional[Tuple[Optional[int], Any]] = (None, ru.clock_subscription(self.io)) if (
            self.core.sim_time and not self.filter.accepts(rc.CLOCK_TOPIC)) else None  # else: the recorded one
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        # one wall-clock timer (an rclpy executor wake-up costs ~0.75 ms here): poll every beat, discovery and
        # the 1 s checkpoint/diagnostics every n-th beat (periods rounded to multiples of poll_period_s)
        self._every = [(max(1, round(p['discovery_period_s'] / p['poll_period_s'])), self._discover),
                       (max(1, round(1.0 / p['poll_period_s'])), self._tick)]
        self._beats = 0
        self.create_timer(p['poll_period_s'], self._beat, clock=self._wall)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        ru.trigger_services(self, {'~/start': self.start, '~/stop': self.stop, '~/split': self.split})
        if p['autostart']:
            ok, msg = self.start()
            (self.get_logger().info if ok else self.get_logger().error)(msg)

    def create_subscription(self, *args: Any, **kwargs: Any) -> Any:
        """None for /clock (only rclpy's TimeSource asks, in sim time; all recorded topics live on ``self.io``)."""
        topic = args[1] if len(args) > 1 else kwargs.get('topic')
        return None if topic == rc.CLOCK_TOPIC else super().create_subscription(*args, **kwargs)

    def _check(self, values: Dict[str, Any]) -> Optional[str]:
        return rc.check_parameters(values, self._recording_dir if self.core.recording else None)

    def start(self) -> Tuple[bool, str]:
        """Open a bag in ``output_dir``; returns (success, message)."""
        out = self.params['output_dir']
        if self.core.recording:
            return False, 'already recording'
        if not out:
            return False, 'output_dir parameter is empty'
        records, head = rc.session_records(self.params.values, git_info(),
                                        datetime.datetime.now(datetime.timezone.utc).isoformat(),
                                        self.get_clock().now().nanoseconds)
        try:
            self.core.start(Path(out), rc.writer_config(self.params.values), records, head)
        except (OSError, ValueError) as exc:
            return False, f'cannot start: {exc}'
        self._recording_dir = out
        if self.params['record_node_parameters']:
            self._snapshot = ParamSnapshot(self, self.params['parameter_timeout_s'],
                                           lambda n, rec: self.core.add_metadata(f'parameters:{n}', rec),
                                           exclude=[self.io.get_fully_qualified_name()])
        self._discover()
        return True, f'recording to {out}'

    def stop(self) -> Tuple[bool, str]:
        """Take what is still queued, close the bag; returns (success, message)."""
        for topic, sub, pubs, _ in self._pending.cancel_all('no answer before stop'):
            self._add(topic, pubs, sub, _no_definition)  # what is queued is recorded, with an empty schema
        if self.core.recording:
            self._poll()
        if self._snapshot is not None:
            self._snapshot.cancel()
            self._snapshot = None
        return rc.closed_message(self.core.stop())

    def split(self) -> Tuple[bool, str]:
        """Close the current file and continue in the next one; returns (success, message)."""
        if self.core.writer is None:
            return False, 'not recording'
        self._poll()
        self.core.writer.split()
        return True, f'now writing {self.core.writer.files[-1].path}'

    def _discover(self) -> None:
        if self._snapshot is not None:
            self._snapshot.poll(self._wall.now().nanoseconds)
        for topic, types in self.get_topic_names_and_types():
            if topic not in self._subs and topic not in self._skipped and topic not in self._pending \
                    and self.filter.accepts(topic):
                pubs = self.get_publishers_info_by_topic(topic)
                if pubs:
                    self._subscribe(topic, types[0], pubs)
        for topic, sub, pubs, sources in self._pending.answered(self._wall.now().nanoseconds):
            self._add(topic, pubs, sub, lambda t, src=sources: definition_from_sources(t, src))

    def _subscribe(self, topic: str, type_name: str, pubs: List[Any]) -> None:
        """Subscribe now; without a local .msg ask the publisher first (the queue keeps what arrives meanwhile)."""
        try:
            msg_cls = ru.get_message_class(type_name)
        except (ValueError, ImportError) as exc:
            self._skipped.add(topic)
            self.get_logger().warning(f'not recording {topic}: {exc}')
            return
        sub = self.io.create_subscription(msg_cls, topic, lambda m: None, raw=True,
                                          qos_profile=ru.subscription_qos(pubs, self.params['queue_depth']))
        try:
            local = build_definition(type_name)
        except MsgDefError:
            self._pending.ask(topic, type_name, pubs, sub, self._wall.now().nanoseconds + int(
                self.params['type_source_timeout_s'] * 1e9))
        else:
            self._add(topic, pubs, sub, lambda _t: local)

    def _add(self, topic: str, pubs: List[Any], sub: Any, definition_of: Any) -> None:
        """Register the subscribed topic with the bag (``definition_of``: type name -> ros2msg schema text)."""
        spec, _ = rc.make_topic_spec(topic, pubs[0].topic_type, ru.publisher_flags(pubs), self.get_logger().warning,
                                     definition_of)
        self._subs[topic] = (self.core.add_topic(spec), sub)
        if topic == rc.CLOCK_TOPIC and self.core.sim_time:
            self._clock_reader = self._subs[topic]
        else:
            self._polled.append(self._subs[topic])

    def _beat(self) -> None:
        self._beats += 1
        self._poll()
        for n, fn in self._every:
            if self._beats % n == 0:
                fn()

    def _poll(self) -> None:
        """Take every queued message (raw), stamp and buffer it (core.ingest_poll); then write the batch."""
        now = self.get_clock().now().nanoseconds
        taken = [(tid, ru.take_all(sub)) for tid, sub in self._polled]
        if self._clock_reader is not None:  # sim time: /clock taken last, ingested first
            taken.insert(0, (self._clock_reader[0], ru.take_all(self._clock_reader[1])))
        self.core.ingest_poll(taken, now)
        if self.core.sim_time and self.core.clock_map.latest is not None:
            ru.set_ros_time(self.get_clock(), self.core.clock_map.latest)
        self.core.drain()

    def _tick(self) -> None:
        self.core.drain()
        if self.core.writer is not None:
            self.core.writer.checkpoint()
        error, message, values = self.core.status()
        values.append(('not_recorded', ' '.join(sorted(self._skipped))))
        self.diag_pub.publish(ru.diagnostic_array(error, message, values, self.get_clock().now().to_msg()))

    def destroy_node(self) -> None:
        """Destroy the I/O node too."""
        self.io.destroy_node()
        super().destroy_node()


def main(args: Optional[List[str]] = None) -> None:
    """Run the recorder; SIGINT/SIGTERM close the bag cleanly (stop() before the node is destroyed)."""
    ru.spin_then_close(SessionRecorder, SessionRecorder.stop, 'session_recorder', args)


if __name__ == '__main__':
    main()
