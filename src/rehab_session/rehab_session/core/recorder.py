"""ROS-free part of the session recorder: parameters, topic selection, QoS choice, intake, stats.

The node's poll timer (``poll_period_s``, 200 ms) takes every queued message of each subscription
and hands the list to :meth:`RecorderCore.ingest` (receive-time stamping, sequence-gap counting,
buffering), then calls :meth:`RecorderCore.drain` to write the batch. Loss accounting (our
choice): ``messages_lost`` = messages dropped because the in-memory buffer was full
(``max_buffered``) + gaps in publisher sequence numbers reported by the node
(``lost_upstream``, see receive_time.SeqTracker) + messages the writer refused after a
disk error; the three parts are also reported separately (``lost_buffer``, ``lost_upstream``,
``lost_writer``). Subscription queues overflowing while the process is starved show up as
sequence gaps (``lost_upstream``), so the node subscribes with keep-last depth 5000 (5 s at 1 kHz)
and takes every queued message once more before closing the bag.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
import json
from operator import itemgetter
from pathlib import Path
import re
from typing import Any, Callable, Dict, List, Mapping, Optional, Pattern, Sequence, Tuple

from .bag_writer import BagWriter, BagWriterConfig, TopicSpec
from .msgdefs import MsgDefError, build_definition
from .receive_time import ClockMap, SeqTracker, parse_clock_cdr

CLOCK_TOPIC = '/clock'
Taken = Sequence[Tuple[bytes, Mapping[str, Any]]]  # (CDR bytes, rmw message info) as take_message returns


@dataclass(frozen=True)
class TopicFilter:
    """Which topics to record: explicit names, else all; then include/exclude regexes."""

    topics: Tuple[str, ...] = ()   # explicit topic names; empty = all topics
    topic_regex: str = ''          # record only topics matching (re.search); '' = no filter
    exclude_regex: str = ''        # never record topics matching; '' = none

    def __post_init__(self) -> None:
        for name in ('topic_regex', 'exclude_regex'):
            try:
                re.compile(getattr(self, name))
            except re.error as exc:
                raise ValueError(f'{name} must be a valid regex, got {getattr(self, name)!r} ({exc})') from None
        for t in self.topics:
            if not t.startswith('/'):
                raise ValueError(f'topics must be absolute names starting with "/", got {t!r}')

    def accepts(self, topic: str) -> bool:
        """Return True if ``topic`` is to be recorded."""
        if self.topics and topic not in self.topics:
            return False
        inc: Pattern[str] = re.compile(self.topic_regex)
        if self.topic_regex and not inc.search(topic):
            return False
        return not (self.exclude_regex and re.search(self.exclude_regex, topic))


def choose_qos(publishers: Sequence[Tuple[bool, bool]]) -> Tuple[bool, bool]:
    """Pick a subscription QoS compatible with every publisher (rosbag2's rule).

    Args:
        publishers: ``(reliable, transient_local)`` of each publisher.
    Returns:
        ``(reliable, transient_local)``: each True only if true for all publishers (and any exist).
    """
    if not publishers:
        return True, False
    return all(p[0] for p in publishers), all(p[1] for p in publishers)


def check_parameters(values: Mapping[str, Any], recording_dir: Optional[str]) -> Optional[str]:
    """Why a candidate parameter set is refused ('<name>: <why>'), or None.

    Args:
        values: all recorder parameters after the change.
        recording_dir: ``output_dir`` of the session being recorded, None while stopped.
    """
    if recording_dir is not None and values['output_dir'] != recording_dir:
        return 'output_dir: cannot change while recording'
    try:
        if not isinstance(json.loads(values['session_metadata'] or '{}'), dict):
            raise ValueError('not an object')
    except ValueError as exc:
        return f'session_metadata: invalid JSON ({exc})'
    try:
        topic_filter(values)
        writer_config(values)
    except ValueError as exc:
        return str(exc)
    return None


def topic_filter(values: Mapping[str, Any]) -> TopicFilter:
    """The :class:`TopicFilter` of parameters ``topics``/``topic_regex``/``exclude_regex``."""
    return TopicFilter(tuple(t for t in values['topics'] if t), values['topic_regex'], values['exclude_regex'])


def writer_config(values: Mapping[str, Any]) -> BagWriterConfig:
    """The :class:`BagWriterConfig` of parameters ``split_max_bytes``/``split_max_duration_s``/``chunk_size_bytes``."""
    return BagWriterConfig(split_max_bytes=values['split_max_bytes'],
                           split_max_duration_s=values['split_max_duration_s'],
                           chunk_size_bytes=values['chunk_size_bytes'])


def session_records(values: Mapping[str, Any], provenance: Mapping[str, str], start_wall_iso: str,
                    start_ros_ns: int) -> Tuple[Dict[str, Dict[str, str]], Dict[str, str]]:
    """MCAP metadata records of a session and the metadata.yaml ``custom_data``.

    Args:
        values: recorder parameters (``scenario_name``, ``session_metadata`` JSON object).
        provenance: git commit/dirty (core/provenance.py).
        start_wall_iso: start wall time, ISO 8601 UTC.
        start_ros_ns: start time on the ROS clock, ns.
    Returns:
        ``(records, head)``: record ``rehab_session`` = head (scalars of session_metadata included),
        plus one record per object-valued entry of session_metadata.
    """
    meta = json.loads(values['session_metadata'] or '{}')
    head = {'scenario_name': values['scenario_name'], **provenance,
            'start_wall_time': start_wall_iso, 'start_ros_time_ns': str(start_ros_ns)}
    records: Dict[str, Dict[str, str]] = {}
    for k, v in meta.items():
        if isinstance(v, dict):
            records[k] = {str(a): b if isinstance(b, str) else json.dumps(b) for a, b in v.items()}
        else:
            head[k] = v if isinstance(v, str) else json.dumps(v)
    return {'rehab_session': head, **records}, head


_LOG_TIME = itemgetter(1)  # of a buffered (tid, log time, CDR, publish time, publisher) item


def make_topic_spec(topic: str, type_name: str, publishers: Sequence[Tuple[bool, bool, Mapping[str, Any], str]],
                    warn: Callable[[str], None],
                    definition_of: Callable[[str], str] = build_definition) -> Tuple[TopicSpec, bool]:
    """Describe a discovered topic for the bag and choose the subscription's reliability.

    Args:
        publishers: per publisher ``(reliable, transient_local, rosbag2 QoS dict, topic type hash)``.
        warn: called with a note when the type has no message definition (recorded with an empty
            schema and no type hash: rosbags checks the hash against the schema and would refuse the bag).
        definition_of: ``pkg/msg/Type`` → ros2msg definition; raises MsgDefError.
    Returns:
        ``(spec, reliable)``.
    """
    reliable, latched = choose_qos([(p[0], p[1]) for p in publishers])
    type_hash = str(publishers[0][3] or '') if publishers else ''
    try:
        definition = definition_of(type_name)
    except MsgDefError as exc:
        definition, type_hash = '', ''
        warn(f'{topic}: no message definition ({exc}); recording with an empty schema')
    return TopicSpec(topic, type_name, definition, tuple(dict(p[2]) for p in publishers), latched,
                     type_hash), reliable


def closed_message(writer: Optional[BagWriter]) -> Tuple[bool, str]:
    """``(success, message)`` of ~/stop for the writer :meth:`RecorderCore.stop` returned (None: was not recording)."""
    if writer is None:
        return False, 'not recording'
    return True, f'{writer.message_count} messages in {len(writer.files)} file(s) at {writer.bag_dir}' + \
        (f'; error: {writer.error}' if writer.error else '')


class RecorderCore:
    """Topic registry, receive buffer and the current :class:`BagWriter` session."""

    def __init__(self, max_buffered: int = 200_000, sim_time: bool = False) -> None:
        """Args: max_buffered: messages held between drains before dropping (count); sim_time: stamp from /clock."""
        if max_buffered <= 0:
            raise ValueError(f'max_buffered must be > 0, got {max_buffered}')
        self.max_buffered = max_buffered
        self.sim_time = sim_time
        self.clock_map = ClockMap()
        self.clock_tid: Optional[int] = None  # topic id of a recorded /clock (feeds clock_map in ingest)
        self.seq = SeqTracker()
        self.specs: List[TopicSpec] = []
        self.received: List[int] = []
        self.lost_buffer = 0
        self._buf: List[Tuple[int, int, bytes, Optional[int], bytes]] = []  # (tid, log, CDR, publish, publisher)
        self._watermark: Optional[int] = None  # log time no later-taken message can precede (ns); None: any
        self.writer: Optional[BagWriter] = None

    @property
    def recording(self) -> bool:
        """True between :meth:`start` and :meth:`stop`."""
        return self.writer is not None

    def add_topic(self, spec: TopicSpec) -> int:
        """Register a topic (kept across sessions); returns its id. A recorded /clock feeds :attr:`clock_map`."""
        if spec.name == CLOCK_TOPIC:
            self.clock_tid = len(self.specs)
        self.specs.append(spec)
        self.received.append(0)
        if self.writer is not None:
            self.writer.add_topic(spec)
        return len(self.specs) - 1

    def start(self, bag_dir: Path, config: BagWriterConfig,
              records: Dict[str, Dict[str, str]], custom: Dict[str, str]) -> None:
        """Open a new bag folder and register every known topic."""
        if self.writer is not None:
            raise RuntimeError('already recording')
        writer = BagWriter(bag_dir, config, records, custom)
        for spec in self.specs:
            writer.add_topic(spec)
        self._buf.clear()
        self.writer = writer

    def add_metadata(self, name: str, data: Dict[str, str]) -> None:
        """Add an MCAP metadata record to the open bag (ignored while stopped)."""
        if self.writer is not None:
            self.writer.add_metadata(name, data)

    def add_clock(self, taken: Taken) -> None:
        """Register /clock messages (CDR) by their receive timestamps (see receive_time.ClockMap)."""
        for data, info in taken:
            self.clock_map.add(info.get('received_timestamp') or 0, parse_clock_cdr(data))

    def ingest(self, tid: int, taken: Taken, now_ns: int) -> None:
        """Stamp, gap-count and buffer the messages taken from one subscription (in arrival order).

        Log time = receive timestamp (wall), or with ``sim_time`` the /clock value last received
        at or before it; ``now_ns`` (ROS clock) if neither is known. Publish time = source timestamp.
        Samples of a recorded /clock (:attr:`clock_tid`) enter :attr:`clock_map` first (so a /clock
        sample is stamped with its own value): ingest /clock before the other topics of a poll
        (:meth:`ingest_poll`).
        """
        if tid == self.clock_tid and self.sim_time:
            self.add_clock(taken)
        lookup = self.clock_map.lookup if self.sim_time else None
        last, lost, buf = self.seq.last, 0, self._buf
        room = self.max_buffered - len(buf) if self.writer is not None else -1
        kept = 0
        for data, info in taken:
            recv = info.get('received_timestamp') or 0
            t = (lookup(recv) if lookup else recv) or now_ns
            gid, seq = info.get('publisher_gid'), info.get('publication_sequence_number')
            who = gid['data'] if gid else b''
            if seq:  # gaps per publisher (SeqTracker rule, inlined: this loop runs per message)
                key = (tid, who)
                prev = last.get(key)
                last[key] = seq
                if prev is not None and seq > prev + 1:
                    lost += seq - prev - 1
            if kept < room:
                buf.append((tid, t, data, info.get('source_timestamp') or t, who))
                kept += 1
            elif room >= 0:
                self.lost_buffer += 1
        self.seq.lost += lost
        if kept:
            self.received[tid] += kept

    def ingest_poll(self, taken: Sequence[Tuple[Optional[int], Taken]], now_ns: int) -> None:
        """One poll: :meth:`ingest` each ``(topic id, messages)`` in order (topic id None: /clock for the
        receive-time map only, :meth:`add_clock`), then :meth:`end_poll`. With ``sim_time`` put /clock first,
        taken after the others: every /clock received before a taken message is then known when it is stamped.
        """
        for tid, msgs in taken:
            if tid is None:
                self.add_clock(msgs)
            else:
                self.ingest(tid, msgs, now_ns)
        self.end_poll()
        # ``now_ns`` was read before the takes: a message taken by a later poll was received after it, so its log
        # time (receive time, or the /clock value then, which never runs backwards) is not earlier
        self._watermark = now_ns

    def end_poll(self) -> None:
        """Forget /clock points no later message needs (call after each poll's ingests)."""
        self.clock_map.trim()

    def push(self, tid: int, t_ns: int, data: bytes, pub_ns: Optional[int] = None, publisher: bytes = b'') -> None:
        """Buffer one received message (receive time ``t_ns``, publish time ``pub_ns``, ns; publisher GID; O(1))."""
        if self.writer is None:
            return
        if len(self._buf) >= self.max_buffered:
            self.lost_buffer += 1
            return
        self._buf.append((tid, t_ns, data, pub_ns, publisher))
        self.received[tid] += 1

    def drain(self, final: bool = False) -> int:
        """Write the buffered messages in log-time order up to the last poll's watermark (``final``: all), so
        every file holds its messages in log-time order, as rosbag2's do; returns messages written.

        One poll takes topic after topic, so a message received during the poll (after the first take) may
        belong before one taken by the next poll: those wait for the next drain.
        """
        if self.writer is None or not self._buf:
            return 0
        buf = self._buf
        buf.sort(key=_LOG_TIME)  # stable; each topic's run is already in arrival order
        cut = len(buf) if final or self._watermark is None else bisect_right(buf, self._watermark, key=_LOG_TIME)
        batch, self._buf = buf[:cut], buf[cut:]
        return self.writer.write_batch(batch) if batch else 0

    def stop(self) -> Optional[BagWriter]:
        """Drain, close the bag (summary + metadata.yaml) and return the closed writer."""
        writer = self.writer
        if writer is not None:
            self.drain(final=True)
            writer.close()
        self.writer = None
        return writer

    def stats(self) -> Dict[str, int]:
        """Counters for diagnostics: written, bytes, lost, buffered."""
        w = self.writer
        return {
            'messages_written': w.message_count if w else 0,
            'bytes_written': w.bytes_written if w else 0,
            'messages_lost': self.lost_buffer + self.seq.lost + (w.dropped if w else 0),
            'lost_buffer': self.lost_buffer,
            'lost_upstream': self.seq.lost,
            'lost_writer': w.dropped if w else 0,
            'buffered': len(self._buf),
        }

    def status(self) -> Tuple[bool, str, List[Tuple[str, str]]]:
        """``(error, message, key/values)`` for the /diagnostics status (counters + per-topic counts)."""
        w = self.writer
        values = [(k, str(v)) for k, v in self.stats().items()]
        values += [(f'count {spec.name}', str(w.topic_stats[tid].message_count if w else 0))
                   for tid, spec in enumerate(self.specs)]
        return bool(w and w.error), ((w.error or 'recording') if w else 'stopped'), values
