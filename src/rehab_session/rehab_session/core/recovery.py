"""Recover a bag whose recorder died (SIGKILL, power loss): keep every complete chunk and message.

Each file is streamed with mcap's non-seeking reader (chunks emitted whole, so a chunk
is kept only if it decompresses completely); reading stops at the first truncated or
corrupt record. Schemas, channels, messages and metadata records found before that are
rewritten into a new complete MCAP (summary, indexes, statistics); complete files are
copied unchanged. ``metadata.yaml`` is regenerated from what was recovered; a damaged one
(unparsable) is ignored, its files taken from ``*.mcap``, and copied as ``metadata.yaml.bad``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import shutil
from typing import Dict, List

from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer

from .bag_metadata import FileStats, TopicStats, build_metadata, load_qos, write_metadata
from .bag_reader import BagError, BagReader, bag_files, check_file


@dataclass
class RecoveryReport:
    """What was recovered: per-file message counts and whether each file was damaged."""

    out_dir: Path
    files: List[FileStats] = field(default_factory=list)
    damaged: List[str] = field(default_factory=list)

    @property
    def message_count(self) -> int:
        """Messages in the recovered bag."""
        return sum(f.message_count for f in self.files)


def _salvage(src: Path, dst: Path) -> FileStats:
    """Rewrite the readable prefix of ``src`` into a complete MCAP at ``dst``."""
    stats = FileStats(dst.name)
    schemas: Dict[int, Schema] = {}
    chan_map: Dict[int, int] = {}
    schema_map: Dict[int, int] = {}
    with open(src, 'rb') as fin, open(dst, 'xb') as fout:
        writer = Writer(fout, compression=CompressionType.ZSTD)
        writer.start(profile='ros2', library='rehab_session-recovery')

        def handle(rec: object) -> None:
            if isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel) and rec.id not in chan_map:
                sid = 0
                if rec.schema_id:
                    if rec.schema_id not in schema_map:
                        s = schemas[rec.schema_id]
                        schema_map[rec.schema_id] = writer.register_schema(s.name, s.encoding, s.data)
                    sid = schema_map[rec.schema_id]
                chan_map[rec.id] = writer.register_channel(rec.topic, rec.message_encoding, sid,
                                                           dict(rec.metadata))
            elif isinstance(rec, Message) and rec.channel_id in chan_map:
                writer.add_message(chan_map[rec.channel_id], rec.log_time, rec.data,
                                   rec.publish_time, rec.sequence)
                if stats.message_count == 0:
                    stats.start_ns = stats.end_ns = rec.log_time
                stats.start_ns = min(stats.start_ns, rec.log_time)
                stats.end_ns = max(stats.end_ns, rec.log_time)
                stats.message_count += 1
            elif isinstance(rec, Metadata):
                writer.add_metadata(rec.name, dict(rec.metadata))

        try:
            for rec in StreamReader(fin, emit_chunks=True).records:
                inner = breakup_chunk(rec, validate_crc=True) if isinstance(rec, Chunk) else [rec]
                for r in inner:
                    handle(r)
        except Exception:  # truncation/corruption ends the readable prefix
            pass
        writer.finish()
    return stats


def recover_bag(bag_dir: Path, out_dir: Path) -> RecoveryReport:
    """Write a readable copy of ``bag_dir`` into ``out_dir`` (must not exist).

    Args:
        bag_dir: damaged bag folder.
        out_dir: new folder for the recovered bag.
    Returns:
        :class:`RecoveryReport`.
    Raises:
        BagError: input missing / not a bag, or output exists.
    """
    bag_dir, out_dir = Path(bag_dir), Path(out_dir)
    files, bad_meta = _input_files(bag_dir)
    if out_dir.exists():
        raise BagError(f'output folder exists: {out_dir}')
    out_dir.mkdir(parents=True)
    report = RecoveryReport(out_dir)
    if bad_meta:
        shutil.copy2(bag_dir / 'metadata.yaml', out_dir / 'metadata.yaml.bad')
        report.damaged.append('metadata.yaml')
    for f in files:
        with open(f, 'rb') as fh:
            if fh.read(8) != b'\x89MCAP0\r\n':
                continue  # empty or garbage file: nothing to recover
        try:
            check_file(f)
            shutil.copy2(f, out_dir / f.name)
            stats = FileStats(f.name)
            for m in BagReader._iter_file(out_dir / f.name, None, decode=False):
                if stats.message_count == 0:
                    stats.start_ns = stats.end_ns = m.log_time_ns
                stats.start_ns, stats.end_ns = min(stats.start_ns, m.log_time_ns), max(stats.end_ns, m.log_time_ns)
                stats.message_count += 1
        except BagError:
            report.damaged.append(f.name)
            stats = _salvage(f, out_dir / f.name)
        report.files.append(stats)
    if not report.files:
        shutil.rmtree(out_dir, ignore_errors=True)
        raise BagError(f'nothing recoverable in {bag_dir}')
    _write_recovered_metadata(bag_dir, report)
    return report


def _input_files(bag_dir: Path) -> tuple:
    """(MCAP files of the bag, whether its metadata.yaml is damaged and was bypassed)."""
    try:
        return bag_files(bag_dir, single_file=False), False
    except BagError as err:
        if not (bag_dir / 'metadata.yaml').is_file():
            raise
        try:
            return bag_files(bag_dir, single_file=False, use_metadata=False), True
        except BagError:
            raise err from None


def _write_recovered_metadata(bag_dir: Path, report: RecoveryReport) -> None:
    """Regenerate metadata.yaml from the recovered files (topics from the MCAP channels)."""
    from mcap.reader import make_reader
    topics: Dict[str, TopicStats] = {}
    for f in report.files:
        with open(report.out_dir / f.path, 'rb') as fh:
            summary = make_reader(fh).get_summary()
        assert summary is not None and summary.statistics is not None
        for cid, ch in summary.channels.items():
            t = topics.setdefault(ch.topic, TopicStats(
                ch.topic, summary.schemas[ch.schema_id].name if ch.schema_id else '',
                load_qos(ch.metadata.get('offered_qos_profiles', '')), 0,
                ch.metadata.get('topic_type_hash', '')))
            t.message_count += summary.statistics.channel_message_counts.get(cid, 0)
    custom: Dict[str, str] = {}
    distro = 'jazzy'
    old = bag_dir / 'metadata.yaml'
    if old.is_file():
        import yaml
        try:
            info = yaml.safe_load(old.read_text())['rosbag2_bagfile_information']
            custom = dict(info.get('custom_data') or {})
            distro = info.get('ros_distro') or distro
        except Exception:
            pass
    custom['recovered_from'] = str(bag_dir)
    write_metadata(report.out_dir, build_metadata(report.files, list(topics.values()), custom, distro))
