"""bag_replay: publish a recorded bag's topics with their original timing, or re-drive a live node.

Plays raw CDR (no decode) at ``rate`` (0 = as fast as possible) in the window
[start_offset_s, start_offset_s + duration_s) of bag time, optionally looping and publishing
/clock at each message's recorded time; ~/pause and ~/resume stop and continue the bag clock.
Re-drive (``redrive_output`` set): one message at a time, the next only after the live node
published ``redrive_output`` with the same header.stamp (see core/replay.py), so in lockstep the
re-driven output is the same on every run. Diagnostics: published, redrive_timeouts, finished.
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
from rehab_session.core.bag_reader import BagError, BagReader
from rehab_session.core.recorder import TopicFilter
from rehab_session.core.replay import Pacer, ReplayConfig, clock_cdr, header_stamp_ns, in_window, window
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
    ParamSpec('redrive_output', '', 're-drive: output topic awaited after each message ("" = plain play)',
              read_only=True),
    ParamSpec('redrive_timeout_s', 2.0, 're-drive: wall time to wait for each output [s]', 0.001, 600.0),
    ParamSpec('batch_max', 1000, 'most messages published per 1 ms tick [-]', 1, 10**7, read_only=True),
)


def _problem(v: Dict[str, Any]) -> Optional[str]:
    try:
        ReplayConfig(v['rate'], v['start_offset_s'], v['duration_s'], v['loop'])
        TopicFilter(tuple(t for t in v['topics'] if t), '', v['exclude_regex'])
    except ValueError as err:
        return str(err)
    if not v['bag']:
        return 'bag: must name a bag folder'
    return None


class BagReplay(Node):
    """Thin adapter: BagReader items → Pacer → raw publish (and the re-drive handshake)."""

    def __init__(self) -> None:
        super().__init__('bag_replay')
        self.params = p = ParameterTable(self, PARAMETERS, validate=_problem)
        self.cfg = ReplayConfig(p['rate'], p['start_offset_s'], p['duration_s'], p['loop'])
        try:
            self.bag = BagReader(Path(p['bag']))
            types = self.bag.topics()
            first = next(iter(self.bag.messages(decode=False)), None)
        except BagError as err:
            raise ValueError(f'bag: {err}') from None
        filt = TopicFilter(tuple(t for t in p['topics'] if t), '', p['exclude_regex'])
        self.played = sorted(t for t in types if filt.accepts(t) and t != p['redrive_output']
                             and not (p['publish_clock'] and t == '/clock'))
        self.pubs = {t: self.create_publisher(get_message_class(types[t]), t, self._qos(t)) for t in self.played}
        self.clock_pub = self.create_publisher(ClockMsg, '/clock', CLOCK_QOS) if p['publish_clock'] else None
        self.begin, self.end = window(first.log_time_ns if first else 0, self.cfg)
        self.pacer = Pacer(self.cfg.rate, self.begin)
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._open()
        self.diag = DiagnosticsReporter(self)
        self.published, self.finished, self.pending, self.sent_at, self.last_clock = 0, False, None, 0, -1
        self._update_diag()
        self.redrive, self._types, self._out_sub = p['redrive_output'], types, None
        self.create_service(Trigger, '~/pause', self._on_pause)
        self.create_service(Trigger, '~/resume', self._on_resume)
        self.pacer.start(self._now())
        if p['start_paused']:
            self.pacer.pause(self._now())
        self.create_timer(0.001, self._tick, clock=self.wall)

    def _qos(self, topic: str) -> QoSProfile:
        """Reliable, volatile, deep queue (our choice; rosbag2 play's default is similar)."""
        return QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)

    def _subscribe_output(self) -> bool:
        """Subscribe (raw) to the re-drive output once its type is known from the bag or the graph."""
        graph = dict(self.get_topic_names_and_types())
        type_name = self._types.get(self.redrive) or (graph.get(self.redrive) or [None])[0]
        if type_name is None:
            return False
        self._out_sub = self.create_subscription(get_message_class(type_name), self.redrive,
                                                 self._on_output, STREAM_QOS, raw=True)
        return True

    def _now(self) -> int:
        return time.monotonic_ns()

    def _open(self) -> None:
        items = ((m.topic, m.log_time_ns, m.data) for m in self.bag.messages(self.played, decode=False))
        self._it = in_window(items, self.begin, self.end)
        self._next = next(self._it, None)

    def _publish_next(self) -> None:
        topic, t_ns, data = self._next
        if self.clock_pub is not None and t_ns != self.last_clock:
            self.clock_pub.publish(clock_cdr(t_ns))
            self.last_clock = t_ns
        self.pubs[topic].publish(data)
        self.published += 1
        self._next = next(self._it, None)
        if self.redrive:
            self.pending, self.sent_at = header_stamp_ns(data), self._now()

    def _tick(self) -> None:
        if self.finished:
            return
        now = self._now()
        if self.redrive:
            if self._out_sub is None and not self._subscribe_output():
                return
            if self.pending is not None and now - self.sent_at > self.params['redrive_timeout_s'] * 1e9:
                self.diag.count('redrive_timeouts')
                self.pending = None
            if self.pending is None and self._next is not None and not self.pacer.paused:
                self._publish_next()
        else:
            n = 0
            while self._next is not None and n < self.params['batch_max'] and self.pacer.due(self._next[1], now):
                self._publish_next()
                n += 1
        if self._next is None and self.pending is None:
            self._end(now)
        self._update_diag()

    def _on_output(self, data: bytes) -> None:
        if self.pending is not None and header_stamp_ns(data) == self.pending:
            self.pending = None
            if self._next is not None and not self.pacer.paused:
                self._publish_next()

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
        self.diag.values.update(published=str(self.published), finished=str(self.finished).lower())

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
