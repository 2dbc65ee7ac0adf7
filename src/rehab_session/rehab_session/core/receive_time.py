"""Receive-time stamping and loss counting for batch-polled subscriptions (pure).

The recorder takes messages in batches (every ~10 ms) instead of one executor callback
per message, so it stamps each message from the middleware receive timestamp (system
clock, ns) rather than from the time it was taken:
- ``use_sim_time`` false: log time = receive timestamp.
- ``use_sim_time`` true: log time = value of the last ``/clock`` message received before
  the message (:class:`ClockMap`), i.e. the ROS clock at receive time, as rosbag2 means it.
  The map is fed from the recorded /clock samples themselves when /clock is recorded (their own
  receive timestamps), else from a separate /clock subscription.
Loss (our choice, documented): a gap in ``publication_sequence_number`` of one publisher
(keyed by topic and publisher gid) counts the missing numbers as lost.
"""

from __future__ import annotations

import bisect
import struct
from typing import Dict, Hashable, List, Optional


def parse_clock_cdr(data: bytes) -> int:
    """Return the time in ns of a CDR-serialized ROS 2 Clock message (encapsulation header + sec + nanosec)."""
    if len(data) < 12:
        raise ValueError(f'data must hold at least 12 bytes of CDR Clock, got {len(data)}')
    fmt = '<iI' if data[1] & 1 else '>iI'
    sec, nsec = struct.unpack_from(fmt, data, 4)
    return sec * 1_000_000_000 + nsec


class ClockMap:
    """Map receive timestamps (system clock, ns) to the ROS time published on /clock."""

    def __init__(self) -> None:
        self._recv: List[int] = []
        self._sim: List[int] = []

    def add(self, recv_ns: int, sim_ns: int) -> None:
        """Record that ``/clock`` read ``sim_ns`` when it arrived at ``recv_ns``."""
        if self._recv and recv_ns < self._recv[-1]:
            i = bisect.bisect_right(self._recv, recv_ns)
            self._recv.insert(i, recv_ns)
            self._sim.insert(i, sim_ns)
        else:
            self._recv.append(recv_ns)
            self._sim.append(sim_ns)

    def lookup(self, recv_ns: int) -> Optional[int]:
        """ROS time at ``recv_ns``: the last /clock value received at or before it (None if none yet)."""
        i = bisect.bisect_right(self._recv, recv_ns)
        if i == 0:
            return self._sim[0] if self._sim else None
        return self._sim[i - 1]

    @property
    def latest(self) -> Optional[int]:
        """The /clock value received last (ns), None before the first one."""
        return self._sim[-1] if self._sim else None

    def trim(self) -> None:
        """Forget all but the last point (call once per poll, after stamping)."""
        del self._recv[:-1]
        del self._sim[:-1]


class SeqTracker:
    """Count gaps in per-publisher sequence numbers."""

    def __init__(self) -> None:
        self.last: Dict[Hashable, int] = {}  # last sequence number per publisher key
        self.lost = 0

    def update(self, key: Hashable, seq: Optional[int]) -> int:
        """Register sequence number ``seq`` of publisher ``key``; returns newly detected losses."""
        if not seq:
            return 0
        last = self.last.get(key)
        self.last[key] = seq
        if last is None or seq <= last:
            return 0
        gap = seq - last - 1
        self.lost += gap
        return gap
