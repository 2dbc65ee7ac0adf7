"""bag_replay: publish a recorded bag's topics with their original timing, or re-drive a live node.

Plays raw CDR at ``rate`` (0 = as fast as possible) in [start_offset_s, +duration_s) of bag time,
optionally looping and publishing /clock; ~/pause and ~/resume stop and continue the bag clock. Topics
keep their recorded reliability/durability; play starts once each has a matched subscriber (or after
wait_for_subscribers_s). Re-drive (``redrive_output`` set): one tick group (inputs of one header stamp)
at a time, the next once the live node's output with that stamp came back (core/replay.py), so in
lockstep the output is the same every run. Diagnostics: published, redrive_ticks, redrive_timeouts,
late_inputs, finished.
"""
from __future__ import annotations

from pathlib import Path
import time
from typing import Any, Dict, Optional

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import Trigger

from rehab_common.ros.diagnostics import DiagnosticsReporter
from rehab_common.ros.main import spin
from rehab_common.ros.params import ParameterTable, ParamSpec
from rehab_common.ros.qos import CLOCK_QOS, STREAM_QOS
from rehab_session.core import replay as rp
from rehab_session.core.bag_reader import BagError, BagReader
from rehab_session.core.recorder import TopicFilter
from rehab_session.ros_util import get_message_class

PARAMETERS = (
    ParamSpec('bag', '', 'bag folder to play (metadata.yaml + *.mcap)', read_only=True),
    ParamSpec('rate', 1.0, 'playback speed factor, 0 = as fast as possible [-]', 0.0, 1000.0, read_only=True),
    ParamSpec('topics', [''], 'topics to play; empty = all', read_only=True),
    ParamSpec('exclude_regex', '', 'never play topics matching this regex', read_only=True),
    ParamSpec('publish_clock', False, 'publish /clock at each message\'s recorded time', read_only=True),
    ParamSpec('start_offset_s', 0.0, 'skip this much bag time [s]', 0.0, 1e7, read_only=True),
    ParamSpec('duration_s', 0.0, 'play this much bag time, 0 = to the end [s]', 0.0, 1e7, read_only=True),
    ParamSpec('loop', False, 'play the window again when it ends', read_only=True),
    ParamSpec('start_paused', False, 'wait for ~/resume before playing', read_only=True),
    ParamSpec('redrive_output', '', 're-drive: output topic awaited after each tick group ("" = plain play)',
              read_only=True),
    ParamSpec('redrive_timeout_s', 2.0, 're-drive: wall time to wait for each output [s]', 0.001, 600.0),
    ParamSpec('redrive_reorder_s', 1.0, 're-drive: log time a tick group waits for late (receive-lagged) '
              'members [s]', 0.0, 60.0, read_only=True),
    ParamSpec('wait_for_subscribers_s', 5.0, 'before the first message, wait up to this long (wall time) for '
              'a matched subscriber on every topic, 0 = do not wait [s]', 0.0, 600.0, read_only=True),
    ParamSpec('batch_max', 1000, 'most messages published per 1 ms tick [-]', 1, 10**7, read_only=True),
)


def _problem(v: Dict[str, Any]) -> Optional[str]:
    try:
        rp.ReplayConfig(v['rate'], v['start_offset_s'], v['duration_s'], v['loop'])
        TopicFilter(tuple(t for t in v['topics'] if t), '', v['exclude_regex'])
    except ValueError as err:
        return str(err)
    if not v['bag']:
        return 'bag: must name a bag folder'
    return None


class BagReplay(Node):
    """Thin adapter: BagReader items → Pacer (or tick groups) → raw publish."""

    def __init__(self) -> None:
        super().__init__('bag_replay')
        self.params = p = ParameterTable(self, PARAMETERS, validate=_problem)
        self.cfg = rp.ReplayConfig(p['rate'], p['start_offset_s'], p['duration_s'], p['loop'])
        try:
            self.bag = BagReader(Path(p['bag']))
            types, qos = self.bag.topics(), self.bag.offered_qos()
            first = next(iter(self.bag.messages(decode=False)), None)
        except (BagError, OSError) as err:
            raise ValueError(f'bag: {err}') from None
        filt = TopicFilter(tuple(t for t in p['topics'] if t), '', p['exclude_regex'])
        self.played = sorted(t for t in types if filt.accepts(t) and t != p['redrive_output']
                             and not (p['publish_clock'] and t == '/clock'))
        classes = {t: get_message_class(types[t]) for t in self.played}
        self.pubs = {t: self.create_publisher(classes[t], t, self._qos(qos.get(t, ''))) for t in self.played}
        self.clock_pub = self.create_publisher(ClockMsg, '/clock', CLOCK_QOS) if p['publish_clock'] else None
        self.header_topics = {t for t, c in classes.items()
                              if next(iter(c.get_fields_and_field_types().values()), '') == 'std_msgs/Header'}
        self.begin, self.end = rp.window(first.log_time_ns if first else 0, self.cfg)
        self.pacer = rp.Pacer(self.cfg.rate, self.begin)
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.redrive, self._types, self._out_sub = p['redrive_output'], types, None
        self.diag = DiagnosticsReporter(self)
        self.published, self.finished, self.pending, self.sent_at, self.last_clock = 0, False, None, 0, -1
        self._open()
        self._update_diag()
        self.create_service(Trigger, '~/pause', self._on_pause)
        self.create_service(Trigger, '~/resume', self._on_resume)
        self.start_wait = rp.StartWait(int(p['wait_for_subscribers_s'] * 1e9), self._now())
        if p['start_paused']:
            self.pacer.pause(self._now())
        self.create_timer(0.001, self._tick, clock=self.wall)

    @staticmethod
    def _qos(offered: str) -> QoSProfile:
        """Recorded reliability/durability, keep-last 10000 (deep enough for fast playback)."""
        rel, latched = rp.recorded_qos(offered)
        return QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE if rel else ReliabilityPolicy.BEST_EFFORT,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)

    def _subscribe_output(self) -> bool:
        """Subscribe (raw) to the re-drive output once its type is known from the bag or the graph."""
        graph = dict(self.get_topic_names_and_types())
        type_name = self._types.get(self.redrive) or (graph.get(self.redrive) or [None])[0]
        if type_name is None:
            return False
        self._out_sub = self.create_subscription(get_message_class(type_name), self.redrive,
                                                 self._on_output, STREAM_QOS, raw=True)
        return True

    @staticmethod
    def _now() -> int:
        return time.monotonic_ns()

    def _open(self) -> None:
        items = ((m.topic, m.log_time_ns, m.data) for m in self.bag.messages(self.played, decode=False))
        if not self.redrive:
            self._it = rp.in_window(items, self.begin, self.end)
        else:
            self.grouper = rp.TickGrouper(self.header_topics, int(self.params['redrive_reorder_s'] * 1e9))
            self._it = self.grouper.window_groups(items, self.begin, self.end)
        self._next = next(self._it, None)

    def _publish(self, topic: str, t_ns: int, data: bytes) -> None:
        if self.clock_pub is not None and t_ns != self.last_clock:
            self.clock_pub.publish(rp.clock_cdr(t_ns))
            self.last_clock = t_ns
        self.pubs[topic].publish(data)
        self.published += 1

    def _send_next(self) -> None:
        """Plain play: the next message; re-drive: the next tick group, then await its answer."""
        if self.redrive:
            group = self.pending = self._next
            for topic, _, data in group.items:
                self._publish(topic, group.key_ns, data)
            self.sent_at = self._now()
            self.diag.count('redrive_ticks')
        else:
            self._publish(*self._next)
        self._next = next(self._it, None)

    def _ready(self, now: int) -> bool:
        """False until the start wait is over (then starts the pacer)."""
        if not self.start_wait.done:
            counts = {t: pub.get_subscription_count() for t, pub in self.pubs.items()}
            if self.redrive:
                counts[self.redrive] = self.count_publishers(self.redrive)
            missing = self.start_wait.check(counts, now)
            if missing is None:
                return False
            if missing:
                self.get_logger().warning(f'playing without a subscriber (or re-drive publisher) on: {missing}')
            self.pacer.start(now)
        return not self.pacer.paused

    def _tick(self) -> None:
        now = self._now()
        if self.finished or (self.redrive and self._out_sub is None and not self._subscribe_output()) \
                or not self._ready(now):
            return
        if self.redrive:
            if self.pending is not None and now - self.sent_at > self.params['redrive_timeout_s'] * 1e9:
                self.diag.count('redrive_timeouts')
                self.pending = None
            if self.pending is None and self._next is not None:
                self._send_next()
        else:
            n = 0
            while self._next is not None and n < self.params['batch_max'] and self.pacer.due(self._next[1], now):
                self._send_next()
                n += 1
        if self._next is None and self.pending is None:
            self._end(now)
        self._update_diag()

    def _on_output(self, data: bytes) -> None:
        if rp.answers(self.pending, rp.header_stamp_ns(data)):
            self.pending = None
            if self._next is not None and not self.pacer.paused:
                self._send_next()

    def _end(self, now: int) -> None:
        if self.cfg.loop and self.published:
            self._open()
            self.pacer.restart(now)
            self.diag.count('loops')
            return
        self.finished = True
        self._update_diag()
        self.get_logger().info(f'finished: {self.published} messages published')

    def _update_diag(self) -> None:
        late = str(self.grouper.late) if self.redrive else '0'
        self.diag.values.update(published=str(self.published), finished=str(self.finished).lower(), late_inputs=late)

    def _on_pause(self, _req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        self.pacer.pause(self._now())
        res.success, res.message = True, 'paused'
        return res

    def _on_resume(self, _req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        self.pacer.resume(self._now())
        res.success, res.message = True, 'playing'
        return res


def main(args=None) -> int:
    """Run bag_replay until Ctrl-C."""
    return spin(BagReplay, args)


if __name__ == '__main__':
    raise SystemExit(main())
