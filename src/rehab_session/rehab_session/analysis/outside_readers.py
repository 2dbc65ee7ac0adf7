"""Read a bag with every reader nobody here wrote, and check they agree (used by the tests that record).

The readers: the PyPI ``rosbags`` package (deserialises every message with the bag's own schemas),
``mcap-ros2-support`` (decodes every message of every file), ``tools/mcap_check`` (Foxglove's Go
MCAP library, when built) and our structural doctor.py; each file must hold its messages in log-time order
(as rosbag2 writes them; the mcap CLI's doctor warns otherwise). Topics recorded with an empty schema (type
not installed where it was recorded) cannot be decoded by anyone; they are counted, not decoded.
"""
from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Dict, List

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from rehab_session.analysis.doctor import doctor
from rehab_session.analysis.mcap_check import mcap_check
from rehab_session.core.bag_reader import bag_files


def read_everywhere(bag: Path, ordered: bool = True) -> Dict[str, int]:
    """Messages per topic, after every outside reader read the whole bag; AssertionError names a disagreement.

    ``ordered``: also require log-time order in each file (not after DDS repaired losses: a reliable reader
    holds a sample received early until the resent one before it arrives, so it is taken late).
    """
    files = bag_files(Path(bag))
    problems: List[str] = [f'doctor: {p}' for f in files for p in doctor(f)]
    problems += [f'mcap_check: {p}' for p in (mcap_check(files) or [])]
    assert not problems, '; '.join(problems)
    counts: Counter = Counter()
    decoded: Counter = Counter()
    decodable = set()
    for path in files:
        topics = _decodable_topics(path)
        decodable.update(topics)
        with open(path, 'rb') as fh:
            times = []
            for _, channel, message in make_reader(fh).iter_messages(log_time_order=False):  # file order
                counts[channel.topic] += 1
                times.append(message.log_time)
            late = sum(1 for a, b in zip(times, times[1:]) if b < a)
            assert not (ordered and late), f'{path}: {late} messages earlier than the one before them in the file'
            if topics:
                fh.seek(0)
                decoded.update(channel.topic for _, channel, _, _ in make_reader(
                    fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages(topics=topics))
    by_rosbags: Counter = Counter()
    with AnyReader([Path(bag)], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, _t, raw in reader.messages():
            if conn.topic in decodable:
                reader.deserialize(raw, conn.msgtype)
            by_rosbags[conn.topic] += 1
    assert by_rosbags == counts, f'rosbags counts {dict(by_rosbags)} != mcap counts {dict(counts)}'
    assert all(decoded[t] == counts[t] for t in decodable), f'decoded {dict(decoded)} of {dict(counts)}'
    return dict(counts)


def _decodable_topics(path: Path) -> List[str]:
    with open(path, 'rb') as fh:
        summary = make_reader(fh).get_summary()
    return [c.topic for c in summary.channels.values()
            if c.schema_id and summary.schemas[c.schema_id].data] if summary else []
