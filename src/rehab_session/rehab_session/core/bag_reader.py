"""Read a rosbag2 MCAP bag folder offline (no ROS running), decoding with mcap-ros2-support.

Files come from ``metadata.yaml`` ``relative_file_paths`` when present, else ``*.mcap``
sorted by their number; a single ``.mcap`` file is read as a bag of one file.
Every failure is a :class:`BagError` with a one-line message.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import re
from typing import Any, Dict, Iterator, List, Optional, Sequence

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import yaml


class BagError(Exception):
    """The folder is missing, not a bag, or holds a truncated/corrupt MCAP file."""


@dataclass(frozen=True)
class BagMessage:
    """One message: topic, type ``pkg/msg/Type``, receive time (ns), decoded object, raw CDR bytes."""

    topic: str
    type: str
    log_time_ns: int
    message: Any
    data: bytes


def _file_index(path: Path) -> int:
    m = re.search(r'_(\d+)\.mcap$', path.name)
    return int(m.group(1)) if m else 0


def bag_files(bag_dir: Path, single_file: bool = True, use_metadata: bool = True) -> List[Path]:
    """Return the MCAP files of a bag folder, in order.

    Args:
        bag_dir: bag folder, or (``single_file``) one ``.mcap`` file, read as a bag of that file alone.
        use_metadata: take the files from ``metadata.yaml`` when there is one (else ``*.mcap`` by number).
    Returns:
        Existing file paths.
    Raises:
        BagError: folder missing or without MCAP files.
    """
    bag_dir = Path(bag_dir)
    if bag_dir.is_file() and bag_dir.suffix == '.mcap':
        if single_file:
            return [bag_dir]
        raise BagError(f'{bag_dir} is an MCAP file, not a bag folder (give its folder {bag_dir.parent})')
    if bag_dir.exists() and not bag_dir.is_dir():
        raise BagError(f'{bag_dir} is a file, not a bag folder (give the folder that holds metadata.yaml)')
    if not bag_dir.is_dir():
        raise BagError(f'bag folder not found: {bag_dir}')
    meta = bag_dir / 'metadata.yaml'
    names: Optional[List[str]] = None
    if use_metadata and meta.is_file():
        try:
            doc = yaml.safe_load(meta.read_text(encoding='utf-8'))
            names = [Path(p).name for p in doc['rosbag2_bagfile_information']['relative_file_paths']]
        except (yaml.YAMLError, KeyError, TypeError) as exc:
            raise BagError(f'not a bag: {meta} is not rosbag2 metadata ({exc.__class__.__name__})') from None
    files = [bag_dir / n for n in names] if names is not None else \
        sorted(bag_dir.glob('*.mcap'), key=_file_index)
    files = [f for f in files if f.is_file()]
    if not files:
        raise BagError(f'not a bag: no .mcap files in {bag_dir}')
    return files


def check_file(path: Path) -> None:
    """Raise :class:`BagError` unless ``path`` is a complete MCAP file (magic, footer, summary)."""
    try:
        with open(path, 'rb') as fh:
            head = fh.read(8)
            if head != b'\x89MCAP0\r\n':
                raise BagError(f'not an MCAP file: {path}')
            fh.seek(0)
            reader = make_reader(fh)
            reader.get_header()
            reader.get_summary()
    except BagError:
        raise
    except Exception as exc:  # mcap raises several types on truncation
        raise BagError(f'truncated or corrupt MCAP file {path} ({exc.__class__.__name__}); '
                       f'run bag_recover on the folder') from None


class BagReader:
    """Iterate decoded messages of a bag folder in log-time order per file."""

    def __init__(self, bag_dir: Path) -> None:
        """Open the folder and check every file; raises :class:`BagError`."""
        self.bag_dir = Path(bag_dir)
        self.files = bag_files(self.bag_dir)
        for f in self.files:
            check_file(f)

    def topics(self) -> Dict[str, str]:
        """Return ``{topic: type}`` over all files (from the MCAP summaries)."""
        out: Dict[str, str] = {}
        for f in self.files:
            with open(f, 'rb') as fh:
                s = make_reader(fh).get_summary()
                if s is not None:
                    for ch in s.channels.values():
                        out[ch.topic] = s.schemas[ch.schema_id].name if ch.schema_id else ''
                    continue
            for msg in self._iter_file(f, None, decode=False):
                out[msg.topic] = msg.type
        return out

    def offered_qos(self) -> Dict[str, str]:
        """``{topic: offered_qos_profiles YAML}`` from the MCAP summaries' channel metadata (first file wins)."""
        out: Dict[str, str] = {}
        for f in self.files:
            with open(f, 'rb') as fh:
                summary = make_reader(fh).get_summary()
            for ch in (summary.channels.values() if summary else ()):
                out.setdefault(ch.topic, ch.metadata.get('offered_qos_profiles', ''))
        return out

    def session_metadata(self) -> Dict[str, Dict[str, str]]:
        """Return the MCAP metadata records of the first file (``name → {key: value}``)."""
        try:
            with open(self.files[0], 'rb') as fh:
                return {m.name: dict(m.metadata) for m in make_reader(fh).iter_metadata()}
        except Exception as exc:
            raise BagError(f'cannot read metadata of {self.files[0]} ({exc.__class__.__name__})') from None

    def messages(self, topics: Optional[Sequence[str]] = None, decode: bool = True) -> Iterator[BagMessage]:
        """Yield :class:`BagMessage` items file after file.

        Args:
            topics: restrict to these topics (default: all).
            decode: decode with mcap-ros2-support (else ``message`` is None).
        """
        for f in self.files:
            yield from self._iter_file(f, topics, decode)

    @staticmethod
    def _iter_file(path: Path, topics: Optional[Sequence[str]], decode: bool) -> Iterator[BagMessage]:
        factory = DecoderFactory()
        try:
            with open(path, 'rb') as fh:
                for schema, channel, msg in make_reader(fh).iter_messages(topics=topics):
                    obj = None
                    if decode:
                        dec = factory.decoder_for(channel.message_encoding, schema)
                        if dec is None:
                            raise BagError(f'no ros2msg/cdr decoder for {channel.topic} in {path}')
                        obj = dec(msg.data)
                    yield BagMessage(channel.topic, schema.name if schema else '', msg.log_time, obj, msg.data)
        except BagError:
            raise
        except Exception as exc:
            raise BagError(f'cannot read {path} ({exc.__class__.__name__}: {exc})') from None
