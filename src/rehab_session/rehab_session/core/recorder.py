"""ROS-free part of the session recorder: topic selection, QoS choice, batching buffer, stats.

The node's 10 ms poll loop only calls :meth:`RecorderCore.push` (one list append);
a timer calls :meth:`RecorderCore.drain` to write the batch. Loss accounting (our
choice): ``messages_lost`` = messages dropped because the in-memory buffer was full
(``max_buffered``) + gaps in publisher sequence numbers reported by the node
(``lost_upstream``, see receive_time.SeqTracker) + messages the writer refused after a
disk error; the three parts are also reported separately (``lost_buffer``, ``lost_upstream``,
``lost_writer``). Subscription queues overflowing while the process is starved show up as
sequence gaps (``lost_upstream``), so the node subscribes with keep-last depth 5000 (5 s at 1 kHz)
and takes every queued message once more before closing the bag.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import re
from typing import Dict, List, Optional, Pattern, Sequence, Tuple

from .bag_writer import BagWriter, BagWriterConfig, TopicSpec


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


class RecorderCore:
    """Topic registry, receive buffer and the current :class:`BagWriter` session."""

    def __init__(self, max_buffered: int = 200_000) -> None:
        """Args: max_buffered: messages held between drains before dropping (count)."""
        if max_buffered <= 0:
            raise ValueError(f'max_buffered must be > 0, got {max_buffered}')
        self.max_buffered = max_buffered
        self.specs: List[TopicSpec] = []
        self.received: List[int] = []
        self.lost_buffer = 0
        self.lost_upstream = 0  # sequence-number gaps reported by the node
        self._buf: List[Tuple[int, int, bytes, Optional[int]]] = []
        self.writer: Optional[BagWriter] = None

    @property
    def recording(self) -> bool:
        """True between :meth:`start` and :meth:`stop`."""
        return self.writer is not None

    def add_topic(self, spec: TopicSpec) -> int:
        """Register a topic (kept across sessions); returns its id."""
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

    def push(self, tid: int, t_ns: int, data: bytes, pub_ns: Optional[int] = None) -> None:
        """Buffer one received message (receive time ``t_ns``, publish time ``pub_ns``, ns; O(1))."""
        if self.writer is None:
            return
        if len(self._buf) >= self.max_buffered:
            self.lost_buffer += 1
            return
        self._buf.append((tid, t_ns, data, pub_ns))
        self.received[tid] += 1

    def drain(self) -> int:
        """Write the buffered batch; returns messages written."""
        if self.writer is None or not self._buf:
            return 0
        batch, self._buf = self._buf, []
        return self.writer.write_batch(batch)

    def stop(self) -> Optional[BagWriter]:
        """Drain, close the bag (summary + metadata.yaml) and return the closed writer."""
        writer = self.writer
        if writer is not None:
            self.drain()
            writer.close()
        self.writer = None
        return writer

    def stats(self) -> Dict[str, int]:
        """Counters for diagnostics: written, bytes, lost, buffered."""
        w = self.writer
        return {
            'messages_written': w.message_count if w else 0,
            'bytes_written': w.bytes_written if w else 0,
            'messages_lost': self.lost_buffer + self.lost_upstream + (w.dropped if w else 0),
            'lost_buffer': self.lost_buffer,
            'lost_upstream': self.lost_upstream,
            'lost_writer': w.dropped if w else 0,
            'buffered': len(self._buf),
        }
