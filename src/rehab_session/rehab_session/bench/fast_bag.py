"""Bulk writer of a synthetic bag for the analysis benchmark: whole MCAP chunks built with numpy.

A 1 h, 1 kHz knee session is 18 M messages; writing them one by one through mcap.writer costs
~50 us each (15 min per hour). Here every control step has the same records (one message per
topic, fixed CDR sizes), so a chunk is one step's record bytes tiled ``steps_per_chunk`` times
with the log/publish times, header stamps and one value per message patched in as numpy
columns; message indexes are written from numpy arrays too. The file has the same records as
BagWriter's (Header ros2 profile, ros2msg schemas, cdr channels, Metadata, zstd Chunks,
MessageIndex, DataEnd, summary with Statistics/ChunkIndex/MetadataIndex, Footer; CRCs 0 = not
computed, which MCAP allows) and a rosbag2 v9 metadata.yaml. Bench code only (our choice).
"""
from __future__ import annotations

from pathlib import Path
import struct
from typing import List, Mapping, Sequence, Tuple

from mcap.data_stream import RecordBuilder
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
)
from mcap.writer import MCAP0_MAGIC
import numpy as np

from rehab_session.core.bag_metadata import (
    FileStats,
    TopicStats,
    build_metadata,
    dump_qos,
    qos_profile,
    rosbag2_record,
    write_metadata,
)

# (topic, type, definition, template CDR, byte offset of the patched float64 value)
Stream = Tuple[str, str, str, bytes, int]
_MSG_HEAD = 1 + 8 + 2 + 4 + 8 + 8   # opcode, length, channel id, sequence, log time, publish time


def _rec(*records) -> bytes:
    rb = RecordBuilder()
    for r in records:
        r.write(rb)
    return bytes(rb.end())


def write_fast_bag(bag_dir: Path, streams: Sequence[Stream], seconds: float, rate_hz: float,
                   values, metadata: Mapping[str, Mapping[str, str]], steps_per_chunk: int = 1000,
                   level: int = 1) -> int:
    """Write ``bag_dir/bag_0.mcap`` + metadata.yaml; returns the message count.

    Args:
        streams: the topics, one message of each per step of 1/rate_hz s.
        values: function of a time array (s) giving the patched value of every message.
        metadata: MCAP metadata records.
        steps_per_chunk: steps per chunk (1000 steps x 5 topics ~ 0.8 MB uncompressed).
        level: zstd level.
    """
    import zstandard
    bag_dir = Path(bag_dir)
    bag_dir.mkdir(parents=True, exist_ok=False)
    period = int(round(1e9 / rate_hz))
    n_steps = int(seconds * rate_hz)
    sizes = [_MSG_HEAD + len(s[3]) for s in streams]
    block = b''.join(b'\x05' + struct.pack('<QHIQQ', sz - 9, i + 1, 0, 0, 0) + s[3]
                     for i, (s, sz) in enumerate(zip(streams, sizes)))
    starts = np.cumsum([0] + sizes[:-1])
    comp = zstandard.ZstdCompressor(level=level)
    f = open(bag_dir / 'bag_0.mcap', 'xb')
    pos = 0

    def out(data: bytes) -> int:
        nonlocal pos
        at = pos
        f.write(data)
        pos += len(data)
        return at

    n, t_end = n_steps * len(streams), (n_steps - 1) * period
    qos = [qos_profile(True, False, 10)]
    doc = build_metadata([FileStats('bag_0.mcap', n, 0, t_end)],
                         [TopicStats(s[0], s[1], qos, n_steps) for s in streams], {'scenario_name': 'bench'}, 'jazzy')
    metadata = {**metadata, 'rosbag2': rosbag2_record(doc)}
    types = sorted({s[1]: s[2] for s in streams}.items())
    schema_ids = {t: i + 1 for i, (t, _) in enumerate(types)}
    head = [Schema(id=schema_ids[t], name=t, encoding='ros2msg', data=d.encode()) for t, d in types]
    head += [Channel(id=i + 1, topic=s[0], message_encoding='cdr', schema_id=schema_ids[s[1]],
                     metadata={'offered_qos_profiles': dump_qos(qos), 'topic_type_hash': ''})
             for i, s in enumerate(streams)]
    out(MCAP0_MAGIC)
    out(_rec(Header(profile='ros2', library='rehab_session-bench-fast_bag')))
    out(_rec(*head))
    meta_idx = []
    for name, data in metadata.items():
        rec = _rec(Metadata(name=name, metadata=dict(data)))
        meta_idx.append(MetadataIndex(offset=out(rec), length=len(rec), name=name))
    chunk_idx: List[ChunkIndex] = []
    for s0 in range(0, n_steps, steps_per_chunk):
        k = min(steps_per_chunk, n_steps - s0)
        t = (np.arange(s0, s0 + k, dtype=np.int64) * period)
        arr = np.frombuffer(block * k, dtype=np.uint8).reshape(k, len(block)).copy()
        sec, nsec = (t // 1_000_000_000).astype('<i4'), (t % 1_000_000_000).astype('<u4')
        val = np.asarray(values(t * 1e-9), dtype='<f8')
        for st, s in zip(starts, streams):
            for off, col in ((15, t.astype('<u8')), (23, t.astype('<u8')), (31 + 4, sec), (31 + 8, nsec),
                             (31 + s[4], val)):
                arr[:, st + off:st + off + col.itemsize] = col.view(np.uint8).reshape(k, col.itemsize)
        raw = arr.tobytes()
        data = comp.compress(raw)
        t0, t1 = int(t[0]), int(t[-1])
        chunk_start = out(_rec(Chunk(message_start_time=t0, message_end_time=t1, uncompressed_size=len(raw),
                                     uncompressed_crc=0, compression='zstd', data=data)))
        idx_start, offsets = pos, {}
        for i, st in enumerate(starts):
            pairs = np.empty((k, 2), dtype='<u8')
            pairs[:, 0] = t
            pairs[:, 1] = st + np.arange(k, dtype=np.int64) * len(block)
            body = pairs.tobytes()
            offsets[i + 1] = out(b'\x07' + struct.pack('<QHI', 2 + 4 + len(body), i + 1, len(body)) + body)
        chunk_idx.append(ChunkIndex(message_start_time=t0, message_end_time=t1, chunk_start_offset=chunk_start,
                                    chunk_length=idx_start - chunk_start, message_index_offsets=offsets,
                                    message_index_length=pos - idx_start, compression='zstd',
                                    compressed_size=len(data), uncompressed_size=len(raw)))
    out(_rec(DataEnd(data_section_crc=0)))
    stats = Statistics(message_count=n, schema_count=len(types), channel_count=len(streams), attachment_count=0,
                       metadata_count=len(meta_idx), chunk_count=len(chunk_idx), message_start_time=0,
                       message_end_time=t_end, channel_message_counts={i + 1: n_steps for i in range(len(streams))})
    summary_start = out(_rec(*head, stats, *chunk_idx, *meta_idx))
    out(_rec(Footer(summary_start=summary_start, summary_offset_start=0, summary_crc=0)) + MCAP0_MAGIC)
    f.close()
    write_metadata(bag_dir, doc)
    return n
