"""Bags checked against readers nobody here wrote: rosbags (PyPI), rosbag2's MCAP storage rules, and
tools/mcap_check, built on Foxglove's Go MCAP library (every bag clean, corrupted copies reported).

``ros2 bag play`` is not installed here, so the fields rosbag2 reads are asserted the way its sources
read them (rosbag2_storage_mcap mcap_storage.cpp ``read_metadata``/``read_and_enqueue_message``,
rosbag2_storage yaml.hpp ``convert<BagMetadata>::decode``, qos.cpp ``convert<Rosbag2QoS>::decode``):
profile ``ros2``, schema encoding ``ros2msg`` named ``pkg/msg/Type``, message encoding ``cdr``,
channel metadata ``offered_qos_profiles`` (YAML list of v9 QoS maps, policies as rmw strings) and
``topic_type_hash``, a Metadata record ``rosbag2``/``serialized_metadata`` declaring version 9
(without it rosbag2 assumes version 8 and parses the policies as integers, which throws), a
Statistics record (``read_metadata`` dereferences it), message indexes (log-time read order),
and metadata.yaml v9 with every key ``decode`` requires.
"""

import math
import os
from pathlib import Path
import shutil
import subprocess
import sys
import zlib

from mcap.reader import make_reader
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState
from std_msgs.msg import String
import yaml

from rehab_session.analysis.doctor import doctor
from rehab_session.analysis.mcap_check import find_mcap_check, mcap_check
from rehab_session.bench.analysis import streams
from rehab_session.bench.fast_bag import write_fast_bag
from rehab_session.core.bag_metadata import qos_profile
from rehab_session.core.bag_writer import BagWriter, BagWriterConfig, TopicSpec
from rehab_session.core.msgdefs import build_definition

PREFIX = [Path(sys.prefix)]
# strings rmw_qos_*_policy_from_str accepts (rmw/qos_string_conversions.c), plus rosbag2's 'unknown'
POLICIES = {'history': {'system_default', 'keep_last', 'keep_all', 'unknown'},
            'reliability': {'system_default', 'reliable', 'best_effort', 'best_available', 'unknown'},
            'durability': {'system_default', 'transient_local', 'volatile', 'best_available', 'unknown'},
            'liveliness': {'system_default', 'automatic', 'manual_by_topic', 'best_available', 'unknown'}}
DURATIONS = ('deadline', 'lifespan', 'liveliness_lease_duration')


def check_qos_list(profiles, where):
    assert isinstance(profiles, list), where
    for q in profiles:
        for key, allowed in POLICIES.items():
            assert q[key] in allowed, f'{where}: {key}={q[key]!r}'
        assert isinstance(q['depth'], int) and q['depth'] >= 0, where
        for key in DURATIONS:
            assert {'sec', 'nsec'} <= set(q[key]) and all(isinstance(v, int) and v >= 0 for v in q[key].values()), where
        assert isinstance(q['avoid_ros_namespace_conventions'], bool), where


def check_bag_metadata(info, version_key='version'):
    """The keys and types rosbag2's convert<BagMetadata>::decode reads for version 9."""
    assert info[version_key] == 9 and info['storage_identifier'] == 'mcap'
    assert isinstance(info['duration']['nanoseconds'], int)
    assert isinstance(info['starting_time']['nanoseconds_since_epoch'], int)
    assert isinstance(info['message_count'], int)
    assert isinstance(info['compression_format'], str) and isinstance(info['compression_mode'], str)
    assert info['compression_mode'] != 'message'  # refused by the MCAP plugin
    assert all(isinstance(p, str) for p in info['relative_file_paths'])
    for f in info['files']:
        assert isinstance(f['path'], str) and isinstance(f['message_count'], int)
        assert isinstance(f['starting_time']['nanoseconds_since_epoch'], int)
        assert isinstance(f['duration']['nanoseconds'], int)
    assert all(isinstance(k, str) and isinstance(v, str) for k, v in info['custom_data'].items())
    assert isinstance(info['ros_distro'], str)
    for t in info['topics_with_message_count']:
        tm = t['topic_metadata']
        assert tm['serialization_format'] == 'cdr' and tm['type'].count('/') == 2
        assert isinstance(tm['type_description_hash'], str) and isinstance(t['message_count'], int)
        check_qos_list(tm['offered_qos_profiles'], tm['name'])


def check_rosbag2_fields(bag: Path):
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    check_bag_metadata(info)
    assert sorted(info['relative_file_paths']) == sorted(p.name for p in bag.glob('*.mcap'))
    for name in info['relative_file_paths']:
        path = bag / name
        assert doctor(path) == [], name
        with open(path, 'rb') as fh:
            r = make_reader(fh)
            assert r.get_header().profile == 'ros2'
            summary = r.get_summary()
            assert summary.statistics is not None
            assert summary.chunk_indexes and all(ci.message_index_length > 0 for ci in summary.chunk_indexes)
            for ch in summary.channels.values():
                schema = summary.schemas[ch.schema_id]
                assert schema.encoding == 'ros2msg' and schema.name.count('/') == 2
                assert ch.message_encoding == 'cdr'
                assert {'offered_qos_profiles', 'topic_type_hash'} <= set(ch.metadata)
                qos_text = ch.metadata['offered_qos_profiles']
                check_qos_list(yaml.safe_load(qos_text) if qos_text else [], ch.topic)
            records = [m for m in r.iter_metadata() if m.name == 'rosbag2']
            assert records, f'{name}: no rosbag2 metadata record'
            check_bag_metadata(yaml.safe_load(records[-1].metadata['serialized_metadata']))


def fast_bag(tmp_path: Path) -> Path:
    """The benchmark's synthesised bag: 1250 messages in 3 zstd chunks."""
    bag = tmp_path / 'fast'
    n = write_fast_bag(bag, streams(), 0.25, 1000.0, lambda t: np.sin(3.77 * t),
                       {'rehab_session': {'scenario_name': 't'}}, steps_per_chunk=100)
    assert n == 1250
    return bag


def writer_bag(tmp_path: Path) -> Path:
    """BagWriter's bag: small chunks, a latched topic, a type without definition, one split (2 files)."""
    bag = tmp_path / 'w'
    w = BagWriter(bag, BagWriterConfig(chunk_size_bytes=2000), {'rehab_session': {'scenario_name': 's'}},
                  {'scenario_name': 's'})
    tj = w.add_topic(TopicSpec('/joint_states', 'sensor_msgs/msg/JointState',
                               build_definition('sensor_msgs/msg/JointState', PREFIX),
                               (qos_profile(True, False, 10),), False, ''))
    tl = w.add_topic(TopicSpec('/latched', 'std_msgs/msg/String', build_definition('std_msgs/msg/String', PREFIX),
                               (qos_profile(True, True, 1),), True))
    tu = w.add_topic(TopicSpec('/unknown', 'nowhere_msgs/msg/Thing', ''))  # no definition, no QoS known
    w.write(tl, serialize_message(String(data='config')), 1)
    for i in range(300):
        w.write(tj, serialize_message(JointState(name=['knee'], position=[float(i)], velocity=[0.0], effort=[0.0])),
                10 + i)
        if i == 150:
            w.split()
    w.write(tu, b'\x00\x01\x00\x00', 500)
    w.close()
    assert len(w.files) == 2
    return bag


def test_fast_bag_deserializes_with_rosbags(tmp_path):
    bag = fast_bag(tmp_path)
    seen = 0
    with AnyReader([bag]) as reader:
        for conn, t_ns, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            seen += 1
            if conn.topic == '/joint_states':
                assert msg.name == ['knee'] and math.isclose(msg.position[0], math.sin(3.77e-9 * t_ns), abs_tol=1e-12)
                assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == t_ns
    assert seen == 1250
    check_rosbag2_fields(bag)


def test_bag_writer_fields_rosbag2_reads(tmp_path):
    bag = writer_bag(tmp_path)
    check_rosbag2_fields(bag)
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic != '/unknown']
        got = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=conns)]
    assert len(got) == 302  # 300 + the latched message, repeated at the split


def go_checker() -> Path:
    """tools/mcap_check (Foxglove's Go MCAP library): skip only where go is absent, else it must be built."""
    try:
        exe = find_mcap_check()
    except FileNotFoundError as e:
        pytest.fail(str(e))
    if exe is None:
        pytest.skip('tools/mcap_check is not built and go is not on PATH (scripts/setup builds it with go)')
    return exe


@pytest.mark.parametrize('make', [fast_bag, writer_bag])
def test_go_mcap_check_passes_every_bag(tmp_path, make):
    go_checker()
    files = sorted(make(tmp_path).glob('*.mcap'))
    assert files and mcap_check(files) == []


def test_go_mcap_check_reports_a_flipped_chunk_byte_and_a_truncation(tmp_path):
    exe = go_checker()
    clean = (fast_bag(tmp_path) / 'bag_0.mcap').read_bytes()
    with open(tmp_path / 'fast' / 'bag_0.mcap', 'rb') as fh:
        ci = make_reader(fh).get_summary().chunk_indexes[1]
    data = bytearray(clean)
    # MCAP spec "Chunk": opcode+length (9 bytes), times/size/crc (28), compression string (4 + n), records (8 + n)
    records = ci.chunk_start_offset + 9 + 28 + 4 + len(ci.compression) + 8
    data[records + ci.compressed_size // 2] ^= 0xFF
    (tmp_path / 'flipped.mcap').write_bytes(bytes(data))
    (tmp_path / 'truncated.mcap').write_bytes(clean[:ci.chunk_start_offset + 100])
    for name, want in (('flipped', f'chunk at offset {ci.chunk_start_offset}: '), ('truncated', 'truncated')):
        res = subprocess.run([str(exe), str(tmp_path / f'{name}.mcap')], capture_output=True, text=True, timeout=60)
        assert res.returncode == 1, res.stdout + res.stderr
        assert want in res.stdout and ': ok (' not in res.stdout, res.stdout
        assert 'goroutine' not in res.stdout + res.stderr and 'panic' not in res.stdout + res.stderr


def test_data_section_crc_covers_records_outside_chunks(tmp_path):
    """DataEnd holds the CRC-32 of every byte before it (MCAP spec "Data End"), so a flipped byte in a
    Schema record, which no chunk CRC covers, is reported by doctor.py and by the Go checker."""
    path = writer_bag(tmp_path) / 'bag_0.mcap'
    clean = path.read_bytes()
    data_end = clean.index(b'\x0f\x04\x00\x00\x00\x00\x00\x00\x00')  # opcode 0x0F, record length 4
    crc = int.from_bytes(clean[data_end + 9:data_end + 13], 'little')
    assert crc != 0 and crc == zlib.crc32(clean[:data_end])
    data = bytearray(clean)
    at = clean.index(b'float64[] position')  # the JointState schema text, in the data section
    data[at] ^= 0x20                          # 'f' -> 'F': still parses, only the CRC can tell
    bad = tmp_path / 'schema_flipped.mcap'
    bad.write_bytes(bytes(data))
    assert doctor(path) == [] and doctor(bad) != []
    if find_mcap_check() is not None:
        assert mcap_check([path]) == [] and mcap_check([bad])


def test_mcap_check_go_unit_tests_pass():
    """tools/mcap_check's own Go tests (files written by Foxglove's Go writer must check clean)."""
    if shutil.which('go') is None:
        pytest.skip('go is not on PATH')
    tool = Path(__file__).resolve().parents[3] / 'tools' / 'mcap_check'
    env = dict(os.environ, GOFLAGS='-mod=readonly -buildvcs=false', GOTOOLCHAIN='local')
    res = subprocess.run(['go', 'test', './...'], cwd=tool, env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
