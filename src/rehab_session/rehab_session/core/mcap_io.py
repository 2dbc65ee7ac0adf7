"""Low-level MCAP helpers: a byte-counting file that never leaves half a record, sealing, counting."""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO, Dict, List, Tuple

from mcap.data_stream import RecordBuilder
from mcap.records import DataEnd, Footer, Message
from mcap.stream_reader import StreamReader
from mcap.writer import MCAP0_MAGIC


class TrackedFile:
    """Unbuffered file that counts bytes and, on a failed write, cuts back to the last whole record."""

    def __init__(self, raw: BinaryIO) -> None:
        self.raw = raw
        self.pos = 0
        self.starts: List[int] = []  # where the last successful writes (whole records) began

    def write(self, data: bytes) -> int:
        """Write all of `data`; on OSError cut the file back to where this write began."""
        start, view = self.pos, memoryview(data)
        try:
            while view:
                n = self.raw.write(view)
                view = view[n or 0:]
                self.pos += n or 0
        except OSError:
            self.pos = start
            try:
                self.raw.truncate(start)
                self.raw.seek(start)
            except OSError:
                pass
            raise
        self.starts = self.starts[-7:] + [start]
        return len(data)

    def seal(self, tail: bytes) -> bool:
        """Append ``tail`` (e.g. :func:`summary_less_end`); if it does not fit, drop earlier writes until it does."""
        cuts = [self.pos] + self.starts[::-1]
        for at in cuts:
            try:
                if at != self.pos:
                    self.raw.truncate(at)
                    self.raw.seek(at)
                    self.pos = at
                self.write(tail)
                return True
            except OSError:
                continue
        return False

    def tell(self) -> int:
        """Bytes written so far."""
        return self.pos

    def flush(self) -> None:
        """Flush the underlying file."""
        self.raw.flush()


def summary_less_end() -> bytes:
    """Return DataEnd + a Footer without summary (summary_start = 0) + magic: closes a valid MCAP."""
    rb = RecordBuilder()
    DataEnd(0).write(rb)
    Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(rb)
    return bytes(rb.end()) + MCAP0_MAGIC


def count_messages(path: Path) -> Tuple[Dict[int, int], int, int, int]:
    """Stream-read ``path`` and count messages, stopping at the first unreadable record.

    Returns:
        (messages per channel id, total, first log time ns, last log time ns).
    """
    per: Dict[int, int] = {}
    total, t0, t1 = 0, 0, 0
    try:
        with open(path, 'rb') as fh:
            for rec in StreamReader(fh).records:
                if isinstance(rec, Message):
                    per[rec.channel_id] = per.get(rec.channel_id, 0) + 1
                    t0 = rec.log_time if total == 0 else min(t0, rec.log_time)
                    t1 = max(t1, rec.log_time)
                    total += 1
    except Exception:  # truncated/corrupt tail: keep what was counted
        pass
    return per, total, t0, t1
