"""ROS-free part of bag_replay: window, pacing with pause, start wait, re-drive tick groups, QoS.

Pacing (our choice, rosbag2 play semantics): a message recorded at bag time ``t`` is due when
``(t - begin) / rate`` seconds of unpaused wall time have passed since play started; rate 0
means as fast as possible. Play starts once every replayed topic has a matched subscriber or
the start wait timed out (:class:`StartWait`).

Re-drive: inputs go out one *tick group* at a time (:class:`TickGrouper`): all messages of the
selected topics with the same tick key, the ``header.stamp`` for a message type whose first field
is a std Header, else the log time. In lockstep every message of a tick carries the state's stamp,
while log (receive) times may lag it by tens of ms, so stamps, not log times, form the groups. The
next group goes out only once the live node's output with ``header.stamp`` = the group's key came
back (or the wait timed out), so the re-driven outputs do not depend on machine speed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import heapq
import struct
from typing import Dict, Iterable, Iterator, List, Mapping, Optional, Set, Tuple

from rehab_session.core.bag_metadata import load_qos
from rehab_session.core.recorder import choose_qos

Item = Tuple[str, int, bytes]  # (topic, log time ns, CDR bytes)


@dataclass(frozen=True)
class ReplayConfig:
    """Which part of the bag to play and how fast."""

    rate: float = 1.0              # playback speed factor [-]; 0 = as fast as possible
    start_offset_s: float = 0.0    # skip this much bag time from the first message [s]
    duration_s: float = 0.0        # play this much bag time, 0 = to the end [s]
    loop: bool = False             # start again at the window's beginning when it ends

    def __post_init__(self) -> None:
        if not self.rate >= 0.0:
            raise ValueError(f'rate must be >= 0, got {self.rate}')
        if not self.start_offset_s >= 0.0:
            raise ValueError(f'start_offset_s must be >= 0, got {self.start_offset_s}')
        if not self.duration_s >= 0.0:
            raise ValueError(f'duration_s must be >= 0, got {self.duration_s}')


def window(first_ns: int, cfg: ReplayConfig) -> Tuple[int, Optional[int]]:
    """Bag-time window [begin, end) in ns (end None = open)."""
    begin = first_ns + int(round(cfg.start_offset_s * 1e9))
    return begin, (begin + int(round(cfg.duration_s * 1e9)) if cfg.duration_s > 0 else None)


def in_window(items: Iterable[Item], begin_ns: int, end_ns: Optional[int]) -> Iterator[Item]:
    """The items whose log time lies in [begin, end)."""
    for it in items:
        if it[1] < begin_ns:
            continue
        if end_ns is not None and it[1] >= end_ns:
            return
        yield it


class Pacer:
    """Maps bag time to (unpaused) wall time at a rate; wall times come in as arguments, ns."""

    def __init__(self, rate: float, begin_ns: int) -> None:
        """Args: rate: speed factor (0 = no waiting); begin_ns: bag time that plays at wall time 0."""
        self.rate, self.begin_ns = rate, begin_ns
        self._origin: Optional[int] = None
        self._paused_at: Optional[int] = None

    @property
    def paused(self) -> bool:
        """True between pause() and resume()."""
        return self._paused_at is not None

    @property
    def started(self) -> bool:
        """True after start()."""
        return self._origin is not None

    def start(self, wall_ns: int) -> None:
        """Begin playing now (if paused, the bag clock starts at resume())."""
        self._origin = wall_ns
        if self._paused_at is not None:
            self._paused_at = wall_ns

    def pause(self, wall_ns: int) -> None:
        """Stop the bag clock."""
        if self._paused_at is None:
            self._paused_at = wall_ns

    def resume(self, wall_ns: int) -> None:
        """Continue; the paused interval is not counted."""
        if self._paused_at is not None:
            if self._origin is not None:
                self._origin += wall_ns - self._paused_at
            self._paused_at = None

    def due(self, bag_ns: int, wall_ns: int) -> bool:
        """True if the message at ``bag_ns`` should be published at ``wall_ns``."""
        if self._origin is None or self._paused_at is not None:
            return False
        if self.rate == 0.0:
            return True
        return (bag_ns - self.begin_ns) / self.rate <= wall_ns - self._origin

    def restart(self, wall_ns: int) -> None:
        """Loop: play the window again from its beginning."""
        self._origin = wall_ns


def header_stamp_ns(data: bytes) -> Optional[int]:
    """``header.stamp`` (ns) of a little-endian CDR message whose first field is a std Header."""
    if len(data) < 12 or data[1] != 1:
        return None
    sec, nsec = struct.unpack_from('<iI', data, 4)
    return sec * 1_000_000_000 + nsec


def clock_cdr(t_ns: int) -> bytes:
    """CDR bytes of a rosgraph Clock message at ``t_ns``."""
    return b'\x00\x01\x00\x00' + struct.pack('<iI', t_ns // 1_000_000_000, t_ns % 1_000_000_000)


class StartWait:
    """Before the first message: wait until each topic has a subscriber, at most ``timeout_ns``."""

    def __init__(self, timeout_ns: int, since_ns: int) -> None:
        self.timeout_ns, self.since_ns = timeout_ns, since_ns
        self.done = False

    def check(self, subscribers: Mapping[str, int], now_ns: int) -> Optional[List[str]]:
        """None while waiting; once done, the topics that had no subscriber (empty: all matched)."""
        missing = sorted(t for t, n in subscribers.items() if n <= 0)
        if missing and now_ns - self.since_ns < self.timeout_ns:
            return None
        self.done = True
        return missing


@dataclass
class TickGroup:
    """Inputs of one tick: key = header stamp (``stamped``) or log time [ns], items in bag order."""

    key_ns: int
    stamped: bool = False
    items: List[Item] = field(default_factory=list)


class TickGrouper:
    """Forms tick groups from log-ordered items; a group is complete once the bag has moved
    ``reorder_ns`` of log time past its key (receive lag). Later members are dropped (``late``)."""

    def __init__(self, header_topics: Set[str], reorder_ns: int) -> None:
        self.header_topics, self.reorder_ns = header_topics, reorder_ns
        self.late = 0

    def groups(self, items: Iterable[Item]) -> Iterator[TickGroup]:
        """Yield the groups in key order."""
        open_: Dict[int, TickGroup] = {}
        keys: List[int] = []
        released = None
        for item in items:
            stamp = header_stamp_ns(item[2]) if item[0] in self.header_topics else None
            key = item[1] if stamp is None else stamp
            if released is not None and key <= released:
                self.late += 1
            else:
                if key not in open_:
                    open_[key] = TickGroup(key)
                    heapq.heappush(keys, key)
                open_[key].stamped |= stamp is not None
                open_[key].items.append(item)
            while keys and item[1] > keys[0] + self.reorder_ns:
                released = heapq.heappop(keys)
                yield open_.pop(released)
        while keys:
            yield open_.pop(heapq.heappop(keys))

    def window_groups(self, items: Iterable[Item], begin_ns: int, end_ns: Optional[int]) -> Iterator[TickGroup]:
        """The groups whose key lies in [begin, end); reads ``reorder_ns`` past the end for lagged members."""
        end = None if end_ns is None else end_ns + self.reorder_ns
        return (g for g in self.groups(in_window(items, begin_ns, end)) if end_ns is None or g.key_ns < end_ns)


def answers(group: Optional[TickGroup], output_stamp_ns: Optional[int]) -> bool:
    """True if an output with this header stamp answers the pending group (unstamped: any output)."""
    return group is not None and (not group.stamped or output_stamp_ns == group.key_ns)


def recorded_qos(offered_qos_profiles: str) -> Tuple[bool, bool]:
    """``(reliable, transient_local)`` to replay a topic with, from its ``offered_qos_profiles``
    YAML: each True only if every recorded publisher offered it (rosbag2 play's rule); no profile
    recorded gives reliable + volatile. Accepts v9 names and the older enum numbers."""
    profiles = [p for p in load_qos(offered_qos_profiles) if isinstance(p, dict)]
    if not profiles:
        return True, False
    return choose_qos([(p.get('reliability') in ('reliable', 1), p.get('durability') in ('transient_local', 1))
                       for p in profiles])
