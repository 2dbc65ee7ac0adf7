"""ROS-free part of bag_replay: time window, rate-scaled pacing with pause, re-drive handshake.

Pacing (our choice, rosbag2 play semantics): a message recorded at bag time ``t`` is due when
``(t - begin) / rate`` seconds of unpaused wall time have passed since play started; rate 0
means as fast as possible. Re-drive: one input message is in flight at a time; the next one is
sent only once the live node's output carrying the same ``header.stamp`` came back (or the
wait timed out), so the re-driven outputs do not depend on machine speed.
"""
from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import Iterable, Iterator, Optional, Tuple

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

    def start(self, wall_ns: int) -> None:
        """Begin playing now."""
        self._origin = wall_ns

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
