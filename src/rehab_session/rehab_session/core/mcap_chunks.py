"""A chunked MCAP writer whose per-message cost is one ``struct.pack`` and two list appends.

mcap.writer.Writer builds every Message record field by field through a BytesIO (~25 us per
message here, most of the recorder's CPU at 5 kHz). This writer keeps the chunk as a list of
byte strings (record header packed in one call + the payload, not copied), per-channel message
indexes as flat int lists, and does the per-chunk work once: ``b''.join``, CRC-32, zstd/lz4, one
``struct.pack`` per message index. Rare records (Header, Schema, Channel, Metadata, summary)
are written with mcap.records, so their layout is the library's. File layout (MCAP spec v0):
magic, Header, then in the data section Schema/Channel records (unchunked, written at once,
so a crashed file still declares them), Metadata, Chunk + its MessageIndex records; then DataEnd,
summary (Schema, Channel, Statistics, ChunkIndex, MetadataIndex groups + SummaryOffsets, CRC'd),
Footer, magic. DataEnd carries the CRC-32 of every byte before it (magic included), kept as a
running CRC of the writes, so damage outside chunks (Schema text, Channel or Metadata records) is
detectable too.
"""

from __future__ import annotations

import struct
from typing import Any, BinaryIO, Dict, List, Mapping, Tuple
import zlib

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    ChunkIndex,
    DataEnd,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b'\x89MCAP0\r\n'
_MSG = struct.Struct('<BQHIQQ')        # opcode, record length, channel id, sequence, log time, publish time
_MSG_FIXED = 2 + 4 + 8 + 8             # record body bytes before the payload
_CHUNK_HEAD = struct.Struct('<BQQQQI')  # opcode, length, start, end, uncompressed size, uncompressed crc
_IDX_HEAD = struct.Struct('<BQHI')      # opcode, length, channel id, byte length of the entries


def _records(*records: Any) -> bytes:
    rb = RecordBuilder()
    for r in records:
        r.write(rb)
    return bytes(rb.end())


def _compressor(name: str) -> Any:
    if name == 'zstd':
        import zstandard
        return zstandard.ZstdCompressor().compress
    if name == 'lz4':
        import lz4.frame
        return lz4.frame.compress
    if name in ('', 'none'):
        return None
    raise ValueError(f'compression must be zstd, lz4 or none, got {name!r}')


class ChunkedMcapWriter:
    """Write one MCAP file: ``start`` → schemas/channels/metadata/messages → ``finish``."""

    def __init__(self, stream: BinaryIO, chunk_size: int = 1 << 20, compression: str = 'zstd') -> None:
        """Args: stream: binary file with write/tell; chunk_size: uncompressed bytes per chunk; compression."""
        if chunk_size <= 0:
            raise ValueError(f'chunk_size must be > 0, got {chunk_size}')
        self._out = stream
        self._chunk_size = chunk_size
        self._compress = _compressor(compression)
        self._compression = compression if self._compress else ''
        self._schemas: List[Schema] = []
        self._channels: List[Channel] = []
        self._chunk_indexes: List[ChunkIndex] = []
        self._metadata_indexes: List[MetadataIndex] = []
        self._counts: Dict[int, int] = {}
        self.message_count = 0
        self.start_ns = 0
        self.end_ns = 0
        self._data_crc = 0
        self._reset_chunk()

    def _reset_chunk(self) -> None:
        self._parts: List[bytes] = []
        self._size = 0
        self._index: Dict[int, List[int]] = {}
        self._t0 = 2 ** 64 - 1
        self._t1 = 0

    def _write(self, data: bytes) -> int:
        at = self._out.tell()
        self._out.write(data)
        self._data_crc = zlib.crc32(data, self._data_crc)
        return at

    def start(self, profile: str, library: str) -> None:
        """Write the magic and the Header record."""
        self._write(MAGIC + _records(Header(profile=profile, library=library)))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Write a Schema record; returns its id (1, 2, ...)."""
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._write(_records(schema))
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: Mapping[str, str]) -> int:
        """Write a Channel record; returns its id (1, 2, ...)."""
        channel = Channel(id=len(self._channels) + 1, topic=topic, message_encoding=message_encoding,
                          schema_id=schema_id, metadata=dict(metadata))
        self._channels.append(channel)
        self._counts[channel.id] = 0
        self._write(_records(channel))
        return channel.id

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Write a Metadata record (indexed in the summary)."""
        rec = _records(Metadata(name=name, metadata=dict(data)))
        self._metadata_indexes.append(MetadataIndex(offset=self._write(rec), length=len(rec), name=name))

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        """Append one Message record (payload kept by reference) to the open chunk; times in ns."""
        idx = self._index.get(channel_id)
        if idx is None:
            idx = self._index[channel_id] = []
        idx.append(log_time)
        idx.append(self._size)
        self._parts.append(_MSG.pack(5, _MSG_FIXED + len(data), channel_id, sequence, log_time, publish_time))
        self._parts.append(data)
        self._size += 9 + _MSG_FIXED + len(data)
        self._counts[channel_id] += 1
        if log_time < self._t0:
            self._t0 = log_time
        if log_time > self._t1:
            self._t1 = log_time
        if self._size > self._chunk_size:
            self.close_chunk()

    def close_chunk(self) -> None:
        """Write the open chunk (if any message) and its message indexes."""
        if not self._parts:
            return
        raw = b''.join(self._parts)
        body = self._compress(raw) if self._compress else raw
        comp = self._compression.encode()
        n_msgs = sum(len(v) for v in self._index.values()) // 2
        head = _CHUNK_HEAD.pack(6, 8 * 3 + 4 + 4 + len(comp) + 8 + len(body), self._t0, self._t1, len(raw),
                                zlib.crc32(raw)) + struct.pack('<I', len(comp)) + comp + struct.pack('<Q', len(body))
        start = self._write(head + body)
        chunk_len = len(head) + len(body)
        offsets: Dict[int, int] = {}
        idx_parts, pos = [], start + chunk_len
        for cid in sorted(self._index):
            flat = self._index[cid]
            entries = struct.pack(f'<{len(flat)}Q', *flat)
            rec = _IDX_HEAD.pack(7, 2 + 4 + len(entries), cid, len(entries)) + entries
            offsets[cid] = pos
            pos += len(rec)
            idx_parts.append(rec)
        self._write(b''.join(idx_parts))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._t0, message_end_time=self._t1, chunk_start_offset=start,
            chunk_length=chunk_len, message_index_offsets=offsets, message_index_length=pos - start - chunk_len,
            compression=self._compression, compressed_size=len(body), uncompressed_size=len(raw)))
        self.start_ns = self._t0 if self.message_count == 0 else min(self.start_ns, self._t0)
        self.end_ns = max(self.end_ns, self._t1)
        self.message_count += n_msgs
        self._reset_chunk()

    def flush(self) -> None:
        """Close the open chunk and flush the stream (no fsync)."""
        self.close_chunk()
        self._out.flush()

    def finish(self) -> None:
        """Close the chunk, write DataEnd, the summary, the Footer and the magic."""
        self.close_chunk()
        self._write(_records(DataEnd(data_section_crc=self._data_crc)))
        summary_start = self._out.tell()
        stats = Statistics(message_count=self.message_count, schema_count=len(self._schemas),
                           channel_count=len(self._channels), attachment_count=0,
                           metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
                           message_start_time=self.start_ns, message_end_time=self.end_ns,
                           channel_message_counts={c: n for c, n in self._counts.items() if n})
        groups: List[Tuple[int, bytes]] = [
            (Opcode.SCHEMA, _records(*self._schemas)), (Opcode.CHANNEL, _records(*self._channels)),
            (Opcode.STATISTICS, _records(stats)), (Opcode.CHUNK_INDEX, _records(*self._chunk_indexes)),
            (Opcode.METADATA_INDEX, _records(*self._metadata_indexes))]
        offsets, pos = [], summary_start
        for opcode, data in groups:
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=pos, group_length=len(data)))
            pos += len(data)
        summary = b''.join(d for _, d in groups) + _records(*offsets)
        footer_head = struct.pack('<BQQQ', Opcode.FOOTER, 8 + 8 + 4, summary_start, pos)
        crc = zlib.crc32(footer_head, zlib.crc32(summary))
        self._write(summary + footer_head + struct.pack('<I', crc) + MAGIC)
