"""Columnar reading of a bag folder: one numpy array per message field, without ROS.

Fast path (our choice, to analyse a 1 h, 1 kHz session in under a minute): for each MCAP chunk
the reader decompresses the records once, takes each channel's message offsets from the chunk's
MessageIndex records (``np.frombuffer``), and gathers every requested field of every message
whose record length and length prefixes equal those of the topic's first message (see
cdr_layout) with one numpy fancy-index per field. Messages that do not match that layout, and
topics asked for as decoded objects, go through mcap-ros2-support one by one (slow path).
Files without a summary (e.g. cut short) are read entirely through the slow path.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import mmap
from pathlib import Path
import struct
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import numpy as np

from rehab_session.analysis.cdr_layout import Layout, LayoutError, message_layout
from rehab_session.core.bag_reader import BagError, BagReader

Progress = Callable[[int, int], None]  # (done, total) in bytes of chunk data


@dataclass
class TopicColumns:
    """All messages of one topic: receive times (ns), field columns, or decoded objects."""

    topic: str
    type: str
    log_time_ns: np.ndarray
    publish_time_ns: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # -1: unknown
    columns: Dict[str, np.ndarray] = field(default_factory=dict)
    objects: List[Any] = field(default_factory=list)
    slow_messages: int = 0     # messages that needed a full decode
    first: Any = None          # the first message, decoded
    note: str = ''             # why a topic was skipped, if it was


class _Channel:
    def __init__(self, topic: str, type_name: str, schema: Any, encoding: str) -> None:
        self.topic, self.type, self.schema, self.encoding = topic, type_name, schema, encoding
        self.layout: Optional[Layout] = None
        self.layout_error = ''
        self.size = -1
        self.prefix_off = np.zeros(0, dtype=np.int64)
        self.prefix_val = np.zeros(0, dtype=np.uint32)


def _gather(buf: np.ndarray, starts: np.ndarray, width: int) -> np.ndarray:
    return buf[starts[:, None] + np.arange(width)]


def _values(buf: np.ndarray, starts: np.ndarray, dtype: str) -> np.ndarray:
    """Values of ``dtype`` at byte offsets ``starts``: a strided view when the offsets are evenly
    spaced (the usual case: topics interleave in a fixed order within a chunk), else a gather."""
    n, size = len(starts), np.dtype(dtype).itemsize
    if n > 1:
        d = int(starts[1] - starts[0])
        if d >= size and int(starts[-1] - starts[0]) == d * (n - 1) and (np.diff(starts) == d).all():
            return np.ndarray((n,), dtype, buffer=buf, offset=int(starts[0]), strides=(d,)).copy()
    if n == 0:
        return np.zeros(0, dtype)
    return _gather(buf, starts, size).view(dtype).ravel()


def _resolve(obj: Any, path: str) -> Any:
    for part in path.split('.'):
        name, _, idx = part.partition('[')
        obj = getattr(obj, name)
        while idx:
            i, _, idx = idx.partition(']')
            obj = obj[int(i)]
            idx = idx[1:] if idx.startswith('[') else idx
    return obj


class ColumnReader:
    """Read chosen fields of chosen topics from a bag folder into numpy arrays."""

    def __init__(self, bag_dir: Path) -> None:
        """Open the bag (raises :class:`BagError` on a missing, truncated or foreign folder)."""
        self.bag = BagReader(Path(bag_dir))
        self._decoders = DecoderFactory()

    def read(self, fields: Dict[str, Optional[Sequence[str]]], objects: Sequence[str] = (),
             progress: Optional[Progress] = None) -> Dict[str, TopicColumns]:
        """Return ``{topic: TopicColumns}`` for every topic in ``fields`` or ``objects``.

        Args:
            fields: topic -> leaf paths (``'header.stamp.sec'``, ``'position[0]'``), or None for every
                numeric leaf of the topic's first message.
            objects: topics to return as decoded message objects instead.
            progress: called with (bytes done, bytes total) after each chunk.
        """
        want = set(fields) | set(objects)
        acc: Dict[str, Dict[str, List[np.ndarray]]] = {}
        out: Dict[str, TopicColumns] = {}
        total = sum(f.stat().st_size for f in self.bag.files)
        done = 0
        for path in self.bag.files:
            size = path.stat().st_size
            tick = (lambda pos, base=done: progress(base + pos, total)) if progress else None
            self._read_file(path, fields, set(objects), want, acc, out, tick)
            done += size
        if progress:
            progress(total, total)
        for topic, tc in out.items():
            cols = acc.get(topic, {})
            tc.log_time_ns = np.concatenate(cols.pop('\0t', [np.zeros(0, np.int64)])).astype(np.int64)
            tc.publish_time_ns = np.concatenate(cols.pop('\0p', [np.zeros(0, np.int64)])).astype(np.int64)
            tc.columns = {k: np.concatenate(v) for k, v in cols.items()}
        return out

    # -- per file ----------------------------------------------------------------------------
    def _read_file(self, path: Path, fields: Dict[str, Optional[Sequence[str]]], objects: set,
                   want: set, acc: Dict[str, Dict[str, List[np.ndarray]]],
                   out: Dict[str, TopicColumns], tick: Optional[Callable[[int], None]] = None) -> None:
        with open(path, 'rb') as fh:
            summary = make_reader(fh).get_summary()
            if summary is None or not summary.chunk_indexes:
                self._slow_file(path, fields, objects, want, acc, out)
                return
            chans: Dict[int, _Channel] = {}
            for cid, ch in summary.channels.items():
                sch = summary.schemas.get(ch.schema_id)
                chans[cid] = _Channel(ch.topic, sch.name if sch else '', sch, ch.message_encoding)
                if ch.topic in want and ch.topic not in out:
                    out[ch.topic] = TopicColumns(ch.topic, chans[cid].type, np.zeros(0, np.int64))
            mm = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
            try:
                for ci in sorted(summary.chunk_indexes, key=lambda c: c.message_start_time):
                    used = {cid: off for cid, off in ci.message_index_offsets.items()
                            if cid in chans and chans[cid].topic in want}
                    if tick:
                        tick(ci.chunk_start_offset)
                    if used:
                        self._chunk(mm, ci, used, chans, fields, objects, acc, out)
            finally:
                mm.close()

    def _chunk(self, mm: mmap.mmap, ci: Any, used: Dict[int, int], chans: Dict[int, _Channel],
               fields: Dict[str, Optional[Sequence[str]]], objects: set,
               acc: Dict[str, Dict[str, List[np.ndarray]]], out: Dict[str, TopicColumns]) -> None:
        buf = _decompress(mm, ci)
        for cid, idx_off in used.items():
            ch = chans[cid]
            (n_bytes,) = struct.unpack_from('<I', mm, idx_off + 11)
            pairs = np.frombuffer(mm, dtype='<u8', count=n_bytes // 8, offset=idx_off + 15).reshape(-1, 2)
            order = np.argsort(pairs[:, 0], kind='stable')
            times, offs = pairs[order, 0].astype(np.int64), pairs[order, 1].astype(np.int64)
            a = acc.setdefault(ch.topic, {})
            a.setdefault('\0t', []).append(times)
            a.setdefault('\0p', []).append(_values(buf, offs + 23, '<u8').astype(np.int64))  # publish_time
            rec_len = _values(buf, offs + 1, '<u8').astype(np.int64)
            data_start, data_len = offs + 31, rec_len - 22
            if out[ch.topic].first is None and len(data_start):
                out[ch.topic].first = self._decode(ch, bytes(buf[data_start[0]:data_start[0] + data_len[0]]))
            if ch.topic in objects:
                for s, n in zip(data_start, data_len):
                    out[ch.topic].objects.append(self._decode(ch, bytes(buf[s:s + n])))
                continue
            self._columns(ch, buf, data_start, data_len, fields[ch.topic], a, out[ch.topic])

    def _columns(self, ch: _Channel, buf: np.ndarray, start: np.ndarray, length: np.ndarray,
                 paths: Optional[Sequence[str]], a: Dict[str, List[np.ndarray]], tc: TopicColumns) -> None:
        if ch.schema is None or not ch.schema.data:
            tc.note = 'no message definition in the bag (type unknown to the recorder)'
            return
        if ch.layout is None and not ch.layout_error and len(start):
            sample = bytes(buf[start[0]:start[0] + length[0]])
            try:
                ch.layout = message_layout(ch.type, ch.schema.data.decode() if ch.schema else '', sample)
                ch.size = int(length[0])
                ch.prefix_off = np.array([p for p, _ in ch.layout.prefixes], dtype=np.int64)
                ch.prefix_val = np.array([v for _, v in ch.layout.prefixes], dtype=np.uint32)
            except (LayoutError, UnicodeDecodeError) as exc:
                ch.layout_error = str(exc)
        leaves = {lf.path: lf for lf in ch.layout.leaves} if ch.layout else {}
        if paths is None:
            paths = [p for p, lf in leaves.items() if lf.dtype != 'string']
            if not leaves and not tc.note:
                tc.note = f'fields unknown ({ch.layout_error or "no messages"})'
        ok = length == ch.size
        for po, pv in zip(ch.prefix_off, ch.prefix_val):
            ok &= _values(buf, start + po, '<u4') == pv
        slow = np.flatnonzero(~ok)
        tc.slow_messages += len(slow)
        decoded = [self._decode(ch, bytes(buf[start[i]:start[i] + length[i]])) for i in slow]
        for p in paths:
            lf = leaves.get(p)
            is_str = lf is not None and lf.dtype == 'string'
            col = np.full(len(start), '' if is_str else np.nan, dtype=object if is_str else np.float64)
            if lf is not None and ok.any():
                if is_str:
                    col[ok] = [bytes(r).decode('utf-8', 'replace')
                               for r in _gather(buf, start[ok] + lf.offset, lf.length)]
                else:
                    col[ok] = _values(buf, start[ok] + lf.offset, lf.dtype)
            for i, obj in zip(slow, decoded):
                try:
                    col[i] = _resolve(obj, p) if obj is not None else col[i]
                except (AttributeError, IndexError, ValueError, TypeError):
                    pass
            a.setdefault(p, []).append(col)

    def _decode(self, ch: _Channel, data: bytes) -> Any:
        try:
            dec = self._decoders.decoder_for(ch.encoding, ch.schema)
            return dec(data) if dec else None
        except Exception:  # noqa: BLE001 - a foreign schema must not stop the analysis
            return None

    def _slow_file(self, path: Path, fields: Dict[str, Optional[Sequence[str]]], objects: set,
                   want: set, acc: Dict[str, Dict[str, List[np.ndarray]]],
                   out: Dict[str, TopicColumns]) -> None:
        rows: Dict[str, List[Tuple[int, Any]]] = {}
        for m in self.bag._iter_file(path, list(want), decode=True):
            rows.setdefault(m.topic, []).append((m.log_time_ns, m.message))
            if m.topic not in out:
                out[m.topic] = TopicColumns(m.topic, m.type, np.zeros(0, np.int64))
        for topic, items in rows.items():
            if out[topic].first is None and items:
                out[topic].first = items[0][1]
            a = acc.setdefault(topic, {})
            a.setdefault('\0t', []).append(np.array([t for t, _ in items], dtype=np.int64))
            a.setdefault('\0p', []).append(np.full(len(items), -1, dtype=np.int64))
            out[topic].slow_messages += len(items)
            if topic in objects:
                out[topic].objects.extend(o for _, o in items)
                continue
            for p in fields[topic] or []:
                vals = []
                for _, o in items:
                    try:
                        vals.append(float(_resolve(o, p)))
                    except (AttributeError, IndexError, ValueError, TypeError):
                        vals.append(np.nan)
                a.setdefault(p, []).append(np.array(vals))


def _decompress(mm: mmap.mmap, ci: Any) -> np.ndarray:
    pos = ci.chunk_start_offset + 9 + 8 + 8
    usize, _crc = struct.unpack_from('<QI', mm, pos)
    pos += 12
    (clen,) = struct.unpack_from('<I', mm, pos)
    comp = bytes(mm[pos + 4:pos + 4 + clen]).decode()
    pos += 4 + clen
    (rlen,) = struct.unpack_from('<Q', mm, pos)
    raw = mm[pos + 8:pos + 8 + rlen]
    if comp == 'zstd':
        import zstandard
        raw = zstandard.ZstdDecompressor().decompress(raw, max_output_size=usize)
    elif comp == 'lz4':
        import lz4.frame
        raw = lz4.frame.decompress(raw)
    elif comp:
        raise BagError(f'unknown chunk compression {comp!r}')
    return np.frombuffer(raw, dtype=np.uint8)
