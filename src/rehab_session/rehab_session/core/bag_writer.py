"""rosbag2-compatible bag folder writer (MCAP storage, ``ros2`` profile) with split and ENOSPC handling.

Writes ``bag_0.mcap``, ``bag_1.mcap``, ... plus ``metadata.yaml`` (v9) into one folder.
Each file: zstd chunks, message indexes, summary and statistics (core/mcap_chunks.py),
schemas in ``ros2msg`` encoding, channels in ``cdr`` with rosbag2's channel metadata
(``offered_qos_profiles`` YAML string, ``topic_type_hash``), session ``Metadata`` records and
rosbag2's ``rosbag2`` record (bag_metadata.rosbag2_record, at the start of each file).
Payloads are stored byte-for-byte as received. The seeds say nothing about logging; choices:
- ``checkpoint()`` (called by the node, ~1 s) closes the open chunk, fsyncs and rewrites
  metadata.yaml, so a SIGKILL loses at most the data since the last checkpoint
  (the recovery tool restores every complete chunk).
- Split by size is checked at chunk boundaries (files exceed the limit by < one chunk);
  split by duration uses message log times. The last message of each publisher of a
  transient-local topic (as a late subscriber would get it: several nodes may latch one topic,
  e.g. /tf_static) is repeated, with its original timestamps, at the start of every new file
  (counted again in metadata.yaml).
- Any OSError while writing (ENOSPC, EIO) stops the bag: the file is cut back to the
  last complete record and sealed with DataEnd + a summary-less Footer (valid MCAP; if even
  that does not fit, cut back record by record until it does, mcap_io.TrackedFile.seal),
  ``error`` is set, later messages are counted in ``dropped``.
"""

from __future__ import annotations

from dataclasses import dataclass
import os
from pathlib import Path
from typing import Any, BinaryIO, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from .bag_metadata import FileStats, TopicStats, build_metadata, dump_qos, rosbag2_record, write_metadata
from .mcap_chunks import ChunkedMcapWriter
from .mcap_io import TrackedFile, count_messages, summary_less_end

_COMPRESSION = ('zstd', 'lz4', 'none')
LIBRARY = 'rehab_session-bag_writer'


@dataclass(frozen=True)
class BagWriterConfig:
    """Writer settings; 0 disables a split rule."""

    split_max_bytes: int = 0           # bytes per file before a split, 0 = never
    split_max_duration_s: float = 0.0  # s of log time per file, 0 = never
    chunk_size_bytes: int = 1 << 20    # uncompressed bytes per MCAP chunk
    compression: str = 'zstd'          # 'zstd' | 'lz4' | 'none'
    ros_distro: str = 'jazzy'          # written into metadata.yaml

    def __post_init__(self) -> None:
        if self.split_max_bytes < 0:
            raise ValueError(f'split_max_bytes must be >= 0, got {self.split_max_bytes}')
        if not self.split_max_duration_s >= 0.0:
            raise ValueError(f'split_max_duration_s must be >= 0, got {self.split_max_duration_s}')
        if self.chunk_size_bytes <= 0:
            raise ValueError(f'chunk_size_bytes must be > 0, got {self.chunk_size_bytes}')
        if self.compression not in _COMPRESSION:
            raise ValueError(f'compression must be one of {sorted(_COMPRESSION)}, got {self.compression!r}')
        if not self.ros_distro:
            raise ValueError(f'ros_distro must be non-empty, got {self.ros_distro!r}')


@dataclass(frozen=True)
class TopicSpec:
    """One recorded topic: type ``pkg/msg/Type``, ros2msg ``definition``, rosbag2 v9 QoS dicts."""

    name: str
    type: str
    definition: str
    qos_profiles: Tuple[Mapping[str, Any], ...] = ()
    transient_local: bool = False
    type_hash: str = ''

    def __post_init__(self) -> None:
        if not self.name.startswith('/'):
            raise ValueError(f'name must start with "/", got {self.name!r}')
        if self.type.count('/') != 2:
            raise ValueError(f'type must be pkg/msg/Type, got {self.type!r}')


def _default_opener(path: Path) -> BinaryIO:
    return open(path, 'xb', buffering=0)


class BagWriter:
    """Write serialized messages into a rosbag2 MCAP bag folder."""

    def __init__(self, bag_dir: Path, config: BagWriterConfig,
                 session_records: Optional[Mapping[str, Mapping[str, str]]] = None,
                 custom_data: Optional[Mapping[str, str]] = None,
                 opener: Callable[[Path], BinaryIO] = _default_opener) -> None:
        """Create the folder (must not exist or be empty) and open ``bag_0.mcap``.

        Args:
            bag_dir: output folder.
            config: writer settings.
            session_records: MCAP metadata records (name → str map) written into every file.
            custom_data: str map for metadata.yaml ``custom_data``.
            opener: opens a new file for binary writing (tests inject failures here).
        """
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists() and any(self.bag_dir.iterdir()):
            raise FileExistsError(f'bag folder {self.bag_dir} exists and is not empty')
        self.bag_dir.mkdir(parents=True, exist_ok=True)
        self.config = config
        self._records = {k: dict(v) for k, v in (session_records or {}).items()}
        self._custom = dict(custom_data or {})
        self._opener = opener
        self.topics: List[TopicSpec] = []
        self._latching: List[bool] = []
        self.topic_stats: List[TopicStats] = []
        self.files: List[FileStats] = []
        self._latched: Dict[Tuple[int, bytes], Tuple[int, int, bytes]] = {}  # (topic, publisher) -> last
        self._channels: Dict[int, int] = {}
        self._schemas: Dict[str, int] = {}
        self._closed_bytes = 0
        self.error: Optional[str] = None
        self.dropped = 0
        self.closed = False
        self._writer: Optional[ChunkedMcapWriter] = None
        self._file: Optional[TrackedFile] = None
        self._guard(self._open_file)

    @property
    def message_count(self) -> int:
        """Messages written so far (all files)."""
        return sum(f.message_count for f in self.files)

    @property
    def bytes_written(self) -> int:
        """Bytes on disk so far (all files)."""
        return self._closed_bytes + (self._file.pos if self._file else 0)

    def add_topic(self, spec: TopicSpec) -> int:
        """Register a topic; returns its id for :meth:`write`."""
        self.topics.append(spec)
        self._latching.append(spec.transient_local)
        self.topic_stats.append(TopicStats(spec.name, spec.type, [dict(q) for q in spec.qos_profiles],
                                           0, spec.type_hash))
        tid = len(self.topics) - 1
        if self.files:
            self._file_counts.append(0)
        if self._writer is not None:
            self._guard(self._register, tid)
        return tid

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Add an MCAP metadata record now (current file) and at the start of every later file."""
        self._records[name] = {str(k): str(v) for k, v in data.items()}
        if self._writer is not None:
            self._guard(self._writer.add_metadata, name, self._records[name])

    def write(self, topic_id: int, data: bytes, log_time_ns: int,
              publish_time_ns: Optional[int] = None, publisher: bytes = b'') -> bool:
        """Append one serialized message; returns False (and counts a drop) once the bag failed.

        Args:
            topic_id: id from :meth:`add_topic`.
            data: CDR bytes exactly as received.
            log_time_ns: receive time on the recording clock, ns.
            publish_time_ns: publish time, ns (default ``log_time_ns``).
            publisher: the publisher's GID (its last message of a transient-local topic is repeated).
        """
        if self._writer is None:
            self.dropped += 1
            return False
        pub = log_time_ns if publish_time_ns is None else publish_time_ns
        return self._guard(self._write, topic_id, data, log_time_ns, pub, publisher)

    def write_batch(self, items: Sequence[Tuple[int, int, bytes, Optional[int], bytes]]) -> int:
        """Write ``(topic_id, log_time_ns, data, publish_time_ns or None, publisher GID)`` items; returns the
        number written."""
        if self._writer is None:
            self.dropped += len(items)
            return 0
        done = 0

        def run() -> None:
            nonlocal done
            write = self._write
            for tid, t_ns, data, pub_ns, who in items:
                write(tid, data, t_ns, t_ns if pub_ns is None else pub_ns, who)
                done += 1
        if not self._guard(run):
            self.dropped += len(items) - done - 1  # the failing message itself is counted by _fail
        return done

    def split(self) -> None:
        """Close the current file and continue in the next ``bag_<n>.mcap``."""
        if self._writer is not None:
            self._guard(self._split)

    def checkpoint(self) -> None:
        """Close the open chunk, fsync, and rewrite metadata.yaml (crash safety)."""
        if self._writer is not None and self._guard(self._writer.flush):
            try:
                os.fsync(self._file.raw.fileno())  # type: ignore[union-attr]
            except (OSError, AttributeError, ValueError):
                pass
        self._write_metadata()

    def close(self) -> None:
        """Finish the current file (summary, footer) and write metadata.yaml; idempotent."""
        if self.closed:
            return
        if self._writer is not None:
            self._guard(self._finish_file)
        self.closed = True
        self._write_metadata()

    # -- internals ---------------------------------------------------------------------
    def _guard(self, fn: Callable[..., Any], *args: Any) -> bool:
        if self.error is not None:
            return False
        try:
            fn(*args)
            return True
        except OSError as exc:
            self._fail(exc)
            return False

    def _fail(self, exc: OSError) -> None:
        self.error = f'{os.strerror(exc.errno) if exc.errno else exc} while writing {self.files[-1].path}' \
            if self.files else str(exc)
        self.dropped += 1
        f, self._writer, self._file = self._file, None, None
        if f is not None:
            f.seal(summary_less_end())
            self._closed_bytes += f.pos
            try:
                f.raw.close()
            except OSError:
                pass
            self._rescan(self.bag_dir / self.files[-1].path)
        self._write_metadata()

    def _rescan(self, path: Path) -> None:
        """Recount the sealed file so stats and metadata.yaml match what is on disk."""
        by_channel = {cid: tid for tid, cid in self._channels.items()}
        cur, before = self.files[-1], self.files[-1].message_count
        per_channel, cur.message_count, cur.start_ns, cur.end_ns = count_messages(path)
        for cid, n in per_channel.items():
            if cid in by_channel:
                tid = by_channel[cid]
                self.topic_stats[tid].message_count += n - self._file_counts[tid]
        self.dropped += max(0, before - cur.message_count)

    def _open_file(self) -> None:
        name = f'bag_{len(self.files)}.mcap'
        self.files.append(FileStats(name))
        self._file = TrackedFile(self._opener(self.bag_dir / name))
        cfg = self.config
        self._writer = ChunkedMcapWriter(self._file, cfg.chunk_size_bytes, cfg.compression)  # type: ignore[arg-type]
        self._writer.start(profile='ros2', library=LIBRARY)
        self._channels.clear()
        self._schemas.clear()
        for name_, data in self._records.items():
            self._writer.add_metadata(name_, data)
        for tid in range(len(self.topics)):
            self._register(tid)
        self._writer.add_metadata('rosbag2', rosbag2_record(build_metadata(
            [FileStats(name)], [], self._custom, cfg.ros_distro)))  # what rosbag2 takes from it: version 9
        self._file_counts = [0] * len(self.topics)  # messages per topic in this file
        self._file_t0_ns: Optional[int] = None  # first fresh (not repeated) log time, ns
        self._repeating = True
        for (tid, who), (t_ns, pub, data) in sorted(self._latched.items(), key=lambda kv: kv[1][0]):
            self._write(tid, data, t_ns, pub, who)
        self._repeating = False

    def _register(self, tid: int) -> None:
        spec = self.topics[tid]
        assert self._writer is not None
        if spec.type not in self._schemas:
            self._schemas[spec.type] = self._writer.register_schema(
                spec.type, 'ros2msg', spec.definition.encode())
        meta = {'offered_qos_profiles': dump_qos(spec.qos_profiles), 'topic_type_hash': spec.type_hash}  # as rosbag2
        self._channels[tid] = self._writer.register_channel(
            spec.name, 'cdr', self._schemas[spec.type], meta)

    def _write(self, tid: int, data: bytes, t_ns: int, pub: int, who: bytes = b'') -> None:
        cfg, cur, t0 = self.config, self.files[-1], self._file_t0_ns
        if not self._repeating:
            if t0 is None:
                self._file_t0_ns = t_ns
            elif ((cfg.split_max_bytes and self._file is not None and self._file.pos >= cfg.split_max_bytes)
                  or (cfg.split_max_duration_s and t_ns - t0 >= cfg.split_max_duration_s * 1e9)):
                self._split()
                cur = self.files[-1]
                self._file_t0_ns = t_ns
        self._writer.add_message(self._channels[tid], t_ns, data, pub)  # type: ignore[union-attr]
        if self._latching[tid]:
            self._latched[(tid, who)] = (t_ns, pub, data)
        if cur.message_count == 0:
            cur.start_ns = cur.end_ns = t_ns
        elif t_ns > cur.end_ns:
            cur.end_ns = t_ns
        elif t_ns < cur.start_ns:
            cur.start_ns = t_ns
        cur.message_count += 1
        self.topic_stats[tid].message_count += 1
        self._file_counts[tid] += 1

    def _finish_file(self) -> None:
        assert self._writer is not None and self._file is not None
        self._writer.finish()
        self._closed_bytes += self._file.pos
        self._file.raw.close()
        self._writer, self._file = None, None

    def _split(self) -> None:
        self._finish_file()
        self._write_metadata()
        self._open_file()

    def _write_metadata(self) -> None:
        doc = build_metadata(self.files, self.topic_stats, self._custom, self.config.ros_distro)
        try:
            write_metadata(self.bag_dir, doc)
        except OSError as exc:
            if self.error is None:
                self.error = f'metadata.yaml: {exc}'
