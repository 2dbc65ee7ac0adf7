"""rosbag2 ``metadata.yaml`` (version 9) and QoS-profile helpers shared by writer and recovery.

Version 9 is what ROS 2 Jazzy/Kilted rosbag2 writes and the newest rosbags 0.11.9
accepts (its reader rejects > 9). ``offered_qos_profiles`` is a YAML list in
metadata.yaml (v9) and a YAML string in the MCAP channel metadata, as rosbag2 does.
rosbag2's MCAP storage (mcap_storage.cpp ``read_metadata``) takes the metadata version from an
MCAP Metadata record ``rosbag2`` (key ``serialized_metadata``: the BagMetadata YAML) and, without
it, assumes version 8 and parses the channels' QoS policies as integers, which fails on v9's
strings ('reliable'), so every file carries that record (:func:`rosbag2_record`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Sequence

import yaml

METADATA_VERSION = 9
INFINITE_DURATION = {'sec': 9223372036, 'nsec': 854775807}
_DUMPER = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)  # libyaml: ~20x faster (checkpoint each 1 s)


def qos_profile(reliable: bool = True, transient_local: bool = False, depth: int = 0) -> Dict[str, Any]:
    """Return one rosbag2 v9 QoS profile dict (infinite deadline/lifespan/lease).

    Args:
        reliable: reliability RELIABLE (else BEST_EFFORT).
        transient_local: durability TRANSIENT_LOCAL (else VOLATILE).
        depth: history depth, messages.
    Returns:
        Dict with the keys rosbag2 and rosbags parse.
    """
    return {
        'history': 'keep_last' if depth > 0 else 'unknown',
        'depth': int(depth),
        'reliability': 'reliable' if reliable else 'best_effort',
        'durability': 'transient_local' if transient_local else 'volatile',
        'deadline': dict(INFINITE_DURATION),
        'lifespan': dict(INFINITE_DURATION),
        'liveliness': 'automatic',
        'liveliness_lease_duration': dict(INFINITE_DURATION),
        'avoid_ros_namespace_conventions': False,
    }


def dump_qos(profiles: Sequence[Mapping[str, Any]]) -> str:
    """Serialise QoS profiles to the YAML string stored in MCAP channel metadata."""
    if not profiles:
        return ''
    return yaml.safe_dump([dict(p) for p in profiles], default_flow_style=False).strip()


def load_qos(text: str) -> List[Dict[str, Any]]:
    """Parse the YAML string of ``offered_qos_profiles`` (empty string → empty list)."""
    if not text.strip():
        return []
    data = yaml.safe_load(text)
    return list(data) if isinstance(data, list) else []


@dataclass
class TopicStats:
    """Per-topic record for metadata.yaml; ``message_count`` in messages."""

    name: str
    type: str
    qos_profiles: List[Dict[str, Any]] = field(default_factory=list)
    message_count: int = 0
    type_hash: str = ''


@dataclass
class FileStats:
    """Per-file record for metadata.yaml; times in ns on the recording clock."""

    path: str
    message_count: int = 0
    start_ns: int = 0
    end_ns: int = 0


def build_metadata(files: Sequence[FileStats], topics: Sequence[TopicStats],
                   custom_data: Mapping[str, str], ros_distro: str) -> Dict[str, Any]:
    """Return the ``rosbag2_bagfile_information`` document (v9) as a dict.

    Args:
        files: stats of each MCAP file, in order.
        topics: stats of each recorded topic.
        custom_data: free-form string map (session info).
        ros_distro: distro name written in the metadata.
    Returns:
        Dict ready for YAML dump.
    """
    used = [f for f in files if f.message_count > 0]
    start = min((f.start_ns for f in used), default=0)
    end = max((f.end_ns for f in used), default=0)
    info = {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': max(0, end - start)},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(f.message_count for f in files),
        'topics_with_message_count': [{
            'topic_metadata': {
                'name': t.name, 'type': t.type, 'serialization_format': 'cdr',
                'offered_qos_profiles': [dict(q) for q in t.qos_profiles],
                'type_description_hash': t.type_hash,
            },
            'message_count': t.message_count,
        } for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in files],
        'files': [{
            'path': f.path,
            'starting_time': {'nanoseconds_since_epoch': f.start_ns if f.message_count else 0},
            'duration': {'nanoseconds': max(0, f.end_ns - f.start_ns) if f.message_count else 0},
            'message_count': f.message_count,
        } for f in files],
        'custom_data': {str(k): str(v) for k, v in custom_data.items()},
        'ros_distro': ros_distro,
    }
    return {'rosbag2_bagfile_information': info}


def rosbag2_record(document: Mapping[str, Any]) -> Dict[str, str]:
    """The MCAP Metadata record ``rosbag2`` of rosbag2's MCAP storage (update_metadata) for a metadata.yaml document."""
    info = document['rosbag2_bagfile_information']
    return {'serialized_metadata': yaml.dump(dict(info), Dumper=_DUMPER, default_flow_style=False, sort_keys=False)}


def write_metadata(bag_dir: Path, document: Mapping[str, Any]) -> None:
    """Write ``metadata.yaml`` atomically (temp file + rename) into ``bag_dir`` (same YAML as safe_dump)."""
    tmp = Path(bag_dir) / 'metadata.yaml.tmp'
    try:
        with open(tmp, 'w', encoding='utf-8') as fh:
            yaml.dump(dict(document), fh, Dumper=_DUMPER, default_flow_style=False, sort_keys=False)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, Path(bag_dir) / 'metadata.yaml')
    except OSError:  # e.g. disk full: leave the last good metadata.yaml, no half-written temp file
        tmp.unlink(missing_ok=True)
        raise
