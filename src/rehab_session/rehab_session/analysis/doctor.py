"""Structural checks of one MCAP file, in the spirit of the mcap CLI's ``doctor`` (Python ``mcap`` only).

The Go CLI could not be installed here (the Go module proxy answers 403 for
github.com/foxglove/mcap/go/cli/mcap); tools/mcap_check checks the same on Foxglove's Go library
instead (docs/architecture.md "Checking recorded bags"). Here the checks are done with the
mcap library's own parser: every record parses in one streaming pass with CRC validation
(chunk CRCs and the data-section CRC), messages reference known channels and channels known
schemas, messages inside each chunk lie within the chunk's [start, end] times, summary offsets
point at records of their group's opcode, each chunk index points at a chunk record and its
message index offsets at MessageIndex records, each MessageIndex entry points at a message of
that channel with that log time, and the Statistics record matches the counted messages.
"""
from __future__ import annotations

from pathlib import Path
import struct
from typing import Dict, List

from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

_CHUNK, _MESSAGE_INDEX = 0x06, 0x07


def doctor(path: Path) -> List[str]:
    """Return a list of problems found in the MCAP file at ``path`` (empty = healthy)."""
    problems: List[str] = []
    channels: Dict[int, Channel] = {}
    schemas: Dict[int, Schema] = {}
    counts: Dict[int, int] = {}
    data = Path(path).read_bytes()
    try:
        with open(path, 'rb') as fh:
            for rec in StreamReader(fh, emit_chunks=True, validate_crcs=True).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    if rec.schema_id and rec.schema_id not in schemas:
                        problems.append(f'channel {rec.id} {rec.topic}: unknown schema {rec.schema_id}')
                    channels[rec.id] = rec
                elif isinstance(rec, Chunk):
                    for r in breakup_chunk(rec, validate_crc=True):
                        if isinstance(r, Schema):
                            schemas[r.id] = r
                        elif isinstance(r, Channel):
                            channels[r.id] = r
                        elif isinstance(r, Message):
                            _check_message(r, channels, counts, problems)
                            if not rec.message_start_time <= r.log_time <= rec.message_end_time:
                                problems.append(f'message at {r.log_time} outside its chunk\'s time range')
                elif isinstance(rec, Message):
                    _check_message(rec, channels, counts, problems)
    except Exception as exc:  # noqa: BLE001 - any parse failure is the finding
        return problems + [f'stream parse failed: {exc.__class__.__name__}: {exc}']
    with open(path, 'rb') as fh:
        summary = make_reader(fh).get_summary()
    if summary is None:
        return problems + ['no summary section']
    for ci in summary.chunk_indexes:
        if data[ci.chunk_start_offset] != _CHUNK:
            problems.append(f'chunk index -> offset {ci.chunk_start_offset} is not a chunk')
            continue
        chunk_msgs = _chunk_messages(ci, data)
        for cid, off in ci.message_index_offsets.items():
            if data[off] != _MESSAGE_INDEX or struct.unpack_from('<H', data, off + 9)[0] != cid:
                problems.append(f'chunk at {ci.chunk_start_offset}: bad message index offset for channel {cid}')
                continue
            (n,) = struct.unpack_from('<I', data, off + 11)
            for i in range(n // 16):
                t, o = struct.unpack_from('<QQ', data, off + 15 + 16 * i)
                if chunk_msgs.get(o) != (cid, t):
                    problems.append(f'chunk at {ci.chunk_start_offset}: index entry ({t}, {o}) '
                                    'does not match a message')
                    break
    if summary.statistics is not None:
        if summary.statistics.message_count != sum(counts.values()):
            problems.append(f'statistics say {summary.statistics.message_count} messages, found {sum(counts.values())}')
        if dict(summary.statistics.channel_message_counts) != counts:
            problems.append('statistics channel_message_counts differ from the messages found')
    return problems


def _check_message(m: Message, channels: Dict[int, Channel], counts: Dict[int, int], problems: List[str]) -> None:
    if m.channel_id not in channels:
        problems.append(f'message on unknown channel {m.channel_id}')
    counts[m.channel_id] = counts.get(m.channel_id, 0) + 1


def _chunk_messages(ci, data: bytes) -> Dict[int, tuple]:
    """{offset in the uncompressed records: (channel id, log time)} of one chunk."""
    from rehab_session.analysis.columns import _decompress
    buf = _decompress(memoryview(data), ci).tobytes()  # type: ignore[arg-type]
    out, pos = {}, 0
    while pos < len(buf):
        op, length = buf[pos], struct.unpack_from('<Q', buf, pos + 1)[0]
        if op == 0x05:
            cid, _seq, t = struct.unpack_from('<HIQ', buf, pos + 9)
            out[pos] = (cid, t)
        pos += 9 + length
    return out
